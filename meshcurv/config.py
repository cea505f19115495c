"""Every tolerance and threshold of meshcurv, in one place, each beside what it decides.

The modules that use a value import it from here under the same name (so
``meshcurv.stages.geometry.DEGENERATE_FACE_RTOL`` is this module's value). Changing one changes
results: the tests pin each default. The C++ module's own constants, which
:mod:`meshcurv.reference.btm` reproduces, stay there (``BTM_*``).
"""

# --- Input validation (:mod:`meshcurv._validate`) -------------------------------------------------
#: Largest accepted ``|coordinate|``. The kernels square lengths and signed volumes cube them,
#: so much larger coordinates would overflow float64; rescale such meshes (curvatures transform
#: as ``K s^2``, ``H s``, ``k s`` under ``V -> V / s``).
MAX_ABS_COORDINATE = 1e60

#: Smallest accepted extent (largest of the coordinate ranges) of a mesh whose vertices are not
#: all at one point: squared edge lengths of smaller meshes underflow float64 (below ~1e-300) and
#: lose their digits. Only a mesh that is tiny as a whole is affected: a small feature of a
#: normal-sized mesh cannot be smaller than the rounding of its coordinates anyway.
MIN_EXTENT = 1e-130

# --- Face geometry (:mod:`meshcurv.stages.geometry`) ----------------------------------------------
#: A face is degenerate when twice its area is at most this fraction of its longest edge squared
#: (for a sliver this is about the sine of its smallest angle).
DEGENERATE_FACE_RTOL = 1e-12

#: A face whose longest edge is shorter than this (absolute) length is degenerate as well, and its
#: corners count as coincident (angles pi/3). Below it the products of coordinate differences
#: (squared lengths, cross products) near the smallest normal float64 (~2e-308) lose their digits
#: to underflow, so area, angles and cotangents cannot be computed; above it every non-degenerate
#: face has twice its area above 1e-292, so no mixed area is subnormal and no K = defect / A
#: overflows. Only a tiny feature near the origin of a normal-sized mesh can be this small
#: (:data:`MIN_EXTENT` rejects tiny meshes as a whole).
TINY_EDGE_LENGTH = 1e-140

TINY_EDGE_LENGTH_SQ = TINY_EDGE_LENGTH * TINY_EDGE_LENGTH

# --- Vertex normals (:mod:`meshcurv.stages.normals`) ----------------------------------------------
#: The vertex normal is undefined when the length of the weighted sum of face normals is at most
#: this fraction of the sum of the weights (all weights are positive and scale with the mesh).
NORMAL_CANCEL_RTOL = 1e-12

# --- The one-ring least-squares fit (:mod:`meshcurv.stages.principal`) ----------------------------
#: Smallest normalised spread ``(S_uu S_vv - S_uv^2) / (S_uu + S_vv)^2`` of the neighbour offsets
#: in the tangent plane for which the fit is trusted (the isotropic maximum is 0.25).
FIT_MIN_SPREAD = 1e-8

# --- Shape classes (:mod:`meshcurv.stages.shape`) -------------------------------------------------
#: Default ``flat_tolerance``: a principal curvature counts as zero when its radius of curvature
#: exceeds 100 mean edge lengths, i.e. ``|k| * mean_edge_length <= 0.01``.
DEFAULT_FLAT_TOLERANCE = 1e-2

# --- Orientation (:mod:`meshcurv.mesh.orientation`) -----------------------------------------------
#: A closed component counts as "volume zero, undecided" when its signed volume is at most this
#: fraction of the sum of the absolute tetrahedron volumes (scale-free).
VOLUME_RTOL = 1e-9

# --- Mesh report (:mod:`meshcurv.report`) ---------------------------------------------------------
#: Two vertices at different positions closer than this fraction of the bounding-box diagonal
#: are *near-coincident* (a weld with a tolerance would merge them).
NEAR_COINCIDENT_RTOL = 1e-10

# --- Polynomial fits: jet and quadric (:mod:`meshcurv.estimators.jet`) ------------------------
#: Smallest pivot, relative to its diagonal entry of the scaled normal equations, for which a
#: polynomial fit is trusted.
QUADRIC_MIN_PIVOT = 1e-10

#: Fewest neighbours (the vertex itself not counted) for a jet of degree 3 and 4 (index = degree);
#: with fewer the degree is lowered. About 1.4 samples per coefficient (9 and 14 coefficients):
#: a full 2-ring (18 neighbours on a regular grid) supports degree 3, a full 3-ring (36) degree 4.
JET_MIN_NEIGHBOURS = (0, 0, 5, 12, 20)

#: A neighbour whose vertex normal is more than this angle away from ``n_v`` is not part of the
#: patch of ``v`` (the fit never reaches across a crease sharper than this).
CREASE_ANGLE_DEGREES = 60.0

# --- The noise-adaptive jet (:mod:`meshcurv.estimators.adaptive`) ------------------------------
#: Noise (standard deviation of the positions, as sensed from the fits' residuals) over the mean
#: edge length at or below which a mesh is clean (0.02% of an edge: below what a scanner resolves).
NOISE_MIN_RATIO = 2e-4

#: Largest ``kappa h`` (RMS curvature of the cubic 3-ring fit times the mean edge length) of a mesh
#: the adaptive jet treats as noisy: coarser meshes keep the default fit (a 14 x 8 torus: 0.45).
NOISE_MAX_KAPPA_H = 0.25

#: The patches the adaptive jet chooses from on a noisy mesh: ``(degree, radius in mean edge
#: lengths)``, fitted with a constant term.
NOISE_CANDIDATES = (
    (3, 3.0), (3, 4.0), (3, 5.0), (3, 6.0), (3, 8.0),
    (4, 3.0), (4, 4.0), (4, 5.0), (4, 6.0), (4, 7.0), (4, 8.0), (4, 10.0), (4, 12.0),
)  # fmt: skip

#: Bias constant ``B_d`` of a fit of degree ``d`` over a ball of radius ``rho``: the curvature
#: error is about ``B_d kappa^(p+1) rho^p`` (``p = 2`` for degree 3, 4 for degree 4), measured on
#: tori (0.95 and 0.87) and rounded up.
NOISE_BIAS = {3: 0.5, 4: 0.5}

#: A candidate ball is thinned (every k-th vertex in breadth-first order) to about this many
#: samples: the standard error still falls as ``rho^-2``, the cost stays that of a 5-ring.
NOISE_MAX_SAMPLES = 120

#: The adaptive jet takes the smallest candidate ball whose expected error is within this factor
#: of the smallest expected error.
NOISE_ERROR_SLACK = 1.25

#: Vertices of that subset where the default fit's residual is looked at first: a mesh whose
#: median residual is at most half of NOISE_MIN_RATIO of an edge is clean without further fits.
NOISE_GATE_VERTICES = 64

#: Vertices (an evenly spaced subset, by index) at which every candidate is tried.
NOISE_SAMPLE_VERTICES = 400

# --- Normal covariance (:mod:`meshcurv.estimators.normal_covariance`) -----------------------------
#: Smallest normalised spread ``det M / (tr M)^2`` of the face centroids for which the estimate is
#: trusted (the isotropic maximum is 0.25).
COVARIANCE_MIN_SPREAD = 1e-8

# --- Neighbourhoods of the estimators (:mod:`meshcurv.estimators`) --------------------------------
#: ``k = ceil(n ** 0.25 / RING_SCALE_DIVISOR)`` (``"edge_tensor_literal"``): 2 rings up to 6.5k
#: vertices, 4 at 100k, 8 at 1M.
RING_SCALE_DIVISOR = 4.5

#: Fewest rings of a default that grows with the mesh (see :func:`.default_neighbourhood`).
SCALED_MIN_RINGS = 2

#: ``radius = RADIUS_SCALE * h * n ** 0.25`` (``"normal_covariance"``): 1.5 h at 1k vertices,
#: 4.4 h at 100k.
RADIUS_SCALE = 0.25

#: ``radius = EDGE_RADIUS_SCALE * h * n ** 0.25`` (``"normal_cycle"``, ``"edge_tensor"``): 3.0 h at
#: 12.8k vertices, 5.0 h at 100k, 8.9 h at 1M. The best of 0.28, 0.30 and 0.33 on tori of 3.2k to
#: 51.2k vertices (``docs/accuracy.md``).
EDGE_RADIUS_SCALE = 0.28

#: Smallest default ball of the edge tensors, in mean edge lengths: below it (``n < 2,603``
#: vertices) their default is the :data:`SCALED_MIN_RINGS`-ring (a ball of one or two edges
#: samples the mesh too coarsely: on 128- and 512-vertex tori its error is 0.18-0.26).
EDGE_MIN_BALL = 2.0

#: Largest accepted ``rings`` (Numba's int64 holds it; a ring that wide covers any mesh).
MAX_RINGS = 2**31 - 1

#: Largest accepted ``smooth_iterations`` (each step is one pass over the mesh; far more than
#: that are diffusion to a constant tensor).
MAX_SMOOTH_ITERATIONS = 10_000

#: Largest ring count (or radius in mean edge lengths) for which the jet uses degree 4.
JET_HIGH_DEGREE_MAX_RINGS = 3

# --- Heat geodesics (:mod:`meshcurv.applications.geodesic`) ---------------------------------
#: Up to this many sources, the distance to the nearest is the minimum of the sources' own
#: heat-method distances (exact at each source); more are solved together (one solve).
SEPARATE_SOURCES_MAX = 32

# --- Curvature flow (:mod:`meshcurv.applications.flow`) -------------------------------------
#: Largest accepted ``steps`` of one flow call (each step is a sparse solve; a longer flow
#: takes a larger time step: the implicit steps are stable at any step size).
MAX_FLOW_STEPS = 100_000
