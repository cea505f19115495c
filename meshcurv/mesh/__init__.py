"""The mesh as connectivity: CSR adjacency, topology checks, flags, orientation, vertex order.

Nothing here computes curvature. :mod:`~meshcurv.mesh.adjacency` builds the CSR arrays every
stage reads; :mod:`~meshcurv.mesh.topology` finds what makes a vertex unusable (non-manifold
fans, boundaries, degenerate faces) and :mod:`~meshcurv.mesh.flags` names the bits it sets;
:mod:`~meshcurv.mesh.orientation` makes the winding consistent; :mod:`~meshcurv.mesh.reorder`
and :mod:`~meshcurv.mesh.ordering` reorder vertices for locality and sparse factorisations.
"""
