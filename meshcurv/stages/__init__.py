"""The curvature pipeline, one module per stage, in the order it runs.

Read them in this order: :mod:`~meshcurv.stages.geometry` (per-face normals, areas, angles,
cotangents), :mod:`~meshcurv.stages.normals` (vertex normals, tangent frames),
:mod:`~meshcurv.stages.areas` (mixed Voronoi areas), :mod:`~meshcurv.stages.gaussian` (angle
defect), :mod:`~meshcurv.stages.mean` (cotangent Laplacian), :mod:`~meshcurv.stages.principal`
(the one-ring normal-difference least squares of the C++ module), :mod:`~meshcurv.stages.shape`
(shape index, curvedness, classes) and :mod:`~meshcurv.stages.pipeline`, the one place that
knows the order of the stages and fuses them into one pass.
"""
