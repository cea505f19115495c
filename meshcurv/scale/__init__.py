"""Scale-out with Dask.

Many files (:mod:`~meshcurv.scale.batch`) and one mesh too large for one process
(:mod:`~meshcurv.scale.chunked`).
"""
