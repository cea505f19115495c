"""Reference data.

The C++ module's numbers (:mod:`~meshcurv.reference.btm`) and surfaces with exact curvature
(:mod:`~meshcurv.reference.meshes`).
"""
