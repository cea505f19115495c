"""The moment sums of the jet for degrees 4 and 2, written out (speed only).

:func:`meshcurv.estimators.jet.height_moments` computes every moment ``sum x^i y^j`` and
``sum z x^i y^j`` of a fit of any degree with two nested loops. For the two degrees the default
calls use, these functions compute the same sums as independent running sums, one line per
moment: the compiler may then add several samples at once (:func:`meshcurv._jit.reduction_kernel`
allows reordering the additions), about 1.5x faster than the loops. The tests check them against
:func:`~meshcurv.estimators.jet.height_moments` to rounding. Nothing else lives here.
"""

from __future__ import annotations

from .._jit import reduction_kernel


@reduction_kernel
def quartic_moments(xs, ys, zs, count, mom, rhs):
    """The moment sums for ``order = 4``, written out: the same sums, about 1.5x faster.

    The loop form is :func:`~meshcurv.estimators.jet.height_moments`.

    Each of the 45 moments ``sum x^i y^j`` (``i + j <= 8``) and the 15 ``sum z x^i y^j``
    (``i + j <= 4``) is a running sum in a local variable, updated once per sample, so the
    default jet's moments take one pass over the samples with no inner loops (it is the
    costliest step of the default estimator). ``tests/test_quadric.py`` checks it against
    :func:`~meshcurv.estimators.jet.height_moments`.
    """
    m00 = m01 = m02 = m03 = m04 = m05 = m06 = m07 = m08 = m10 = m11 = m12 = m13 = m14 = m15 = 0.0
    m16 = m17 = m20 = m21 = m22 = m23 = m24 = m25 = m26 = m30 = m31 = m32 = m33 = m34 = m35 = 0.0
    m40 = m41 = m42 = m43 = m44 = m50 = m51 = m52 = m53 = m60 = m61 = m62 = m70 = m71 = m80 = 0.0
    r00 = r01 = r02 = r03 = r04 = r10 = r11 = r12 = r13 = r20 = r21 = r22 = r30 = r31 = r40 = 0.0
    for q in range(count):
        x1, y1, z = xs[q], ys[q], zs[q]
        x2, y2 = x1 * x1, y1 * y1
        x3, y3 = x2 * x1, y2 * y1
        x4, y4 = x3 * x1, y3 * y1
        x5, y5 = x4 * x1, y4 * y1
        x6, y6 = x5 * x1, y5 * y1
        x7, y7 = x6 * x1, y6 * y1
        x8, y8 = x7 * x1, y7 * y1
        m01 += y1
        m02 += y2
        m03 += y3
        m04 += y4
        m05 += y5
        m06 += y6
        m07 += y7
        m08 += y8
        m10 += x1
        m11 += x1 * y1
        m12 += x1 * y2
        m13 += x1 * y3
        m14 += x1 * y4
        m15 += x1 * y5
        m16 += x1 * y6
        m17 += x1 * y7
        m20 += x2
        m21 += x2 * y1
        m22 += x2 * y2
        m23 += x2 * y3
        m24 += x2 * y4
        m25 += x2 * y5
        m26 += x2 * y6
        m30 += x3
        m31 += x3 * y1
        m32 += x3 * y2
        m33 += x3 * y3
        m34 += x3 * y4
        m35 += x3 * y5
        m40 += x4
        m41 += x4 * y1
        m42 += x4 * y2
        m43 += x4 * y3
        m44 += x4 * y4
        m50 += x5
        m51 += x5 * y1
        m52 += x5 * y2
        m53 += x5 * y3
        m60 += x6
        m61 += x6 * y1
        m62 += x6 * y2
        m70 += x7
        m71 += x7 * y1
        m80 += x8
        zx1, zx2, zx3, zx4 = z * x1, z * x2, z * x3, z * x4
        r00 += z
        r01 += z * y1
        r02 += z * y2
        r03 += z * y3
        r04 += z * y4
        r10 += zx1
        r11 += zx1 * y1
        r12 += zx1 * y2
        r13 += zx1 * y3
        r20 += zx2
        r21 += zx2 * y1
        r22 += zx2 * y2
        r30 += zx3
        r31 += zx3 * y1
        r40 += zx4
    m00 = float(count)
    mom[0, 0] = m00
    mom[0, 1] = m01
    mom[0, 2] = m02
    mom[0, 3] = m03
    mom[0, 4] = m04
    mom[0, 5] = m05
    mom[0, 6] = m06
    mom[0, 7] = m07
    mom[0, 8] = m08
    mom[1, 0] = m10
    mom[1, 1] = m11
    mom[1, 2] = m12
    mom[1, 3] = m13
    mom[1, 4] = m14
    mom[1, 5] = m15
    mom[1, 6] = m16
    mom[1, 7] = m17
    mom[2, 0] = m20
    mom[2, 1] = m21
    mom[2, 2] = m22
    mom[2, 3] = m23
    mom[2, 4] = m24
    mom[2, 5] = m25
    mom[2, 6] = m26
    mom[3, 0] = m30
    mom[3, 1] = m31
    mom[3, 2] = m32
    mom[3, 3] = m33
    mom[3, 4] = m34
    mom[3, 5] = m35
    mom[4, 0] = m40
    mom[4, 1] = m41
    mom[4, 2] = m42
    mom[4, 3] = m43
    mom[4, 4] = m44
    mom[5, 0] = m50
    mom[5, 1] = m51
    mom[5, 2] = m52
    mom[5, 3] = m53
    mom[6, 0] = m60
    mom[6, 1] = m61
    mom[6, 2] = m62
    mom[7, 0] = m70
    mom[7, 1] = m71
    mom[8, 0] = m80
    rhs[0, 0] = r00
    rhs[0, 1] = r01
    rhs[0, 2] = r02
    rhs[0, 3] = r03
    rhs[0, 4] = r04
    rhs[1, 0] = r10
    rhs[1, 1] = r11
    rhs[1, 2] = r12
    rhs[1, 3] = r13
    rhs[2, 0] = r20
    rhs[2, 1] = r21
    rhs[2, 2] = r22
    rhs[3, 0] = r30
    rhs[3, 1] = r31
    rhs[4, 0] = r40


@reduction_kernel
def quadratic_moments(xs, ys, zs, count, mom, rhs):
    """The moment sums for ``order = 2``, written out like :func:`quartic_moments`.

    The loop form is :func:`~meshcurv.estimators.jet.height_moments`.

    The 15 moments ``sum x^i y^j`` (``i + j <= 4``) and the 6 ``sum z x^i y^j`` (``i + j <= 2``)
    of the quadric and of the jets over large neighbourhoods, as independent running sums.
    """
    m00 = m01 = m02 = m03 = m04 = m10 = m11 = m12 = m13 = m20 = m21 = m22 = m30 = m31 = m40 = 0.0
    r00 = r01 = r02 = r10 = r11 = r20 = 0.0
    for q in range(count):
        x1, y1, z = xs[q], ys[q], zs[q]
        x2, y2 = x1 * x1, y1 * y1
        x3, y3 = x2 * x1, y2 * y1
        x4, y4 = x3 * x1, y3 * y1
        m01 += y1
        m02 += y2
        m03 += y3
        m04 += y4
        m10 += x1
        m11 += x1 * y1
        m12 += x1 * y2
        m13 += x1 * y3
        m20 += x2
        m21 += x2 * y1
        m22 += x2 * y2
        m30 += x3
        m31 += x3 * y1
        m40 += x4
        zx1, zx2 = z * x1, z * x2
        r00 += z
        r01 += z * y1
        r02 += z * y2
        r10 += zx1
        r11 += zx1 * y1
        r20 += zx2
    m00 = float(count)
    mom[0, 0] = m00
    mom[0, 1] = m01
    mom[0, 2] = m02
    mom[0, 3] = m03
    mom[0, 4] = m04
    mom[1, 0] = m10
    mom[1, 1] = m11
    mom[1, 2] = m12
    mom[1, 3] = m13
    mom[2, 0] = m20
    mom[2, 1] = m21
    mom[2, 2] = m22
    mom[3, 0] = m30
    mom[3, 1] = m31
    mom[4, 0] = m40
    rhs[0, 0] = r00
    rhs[0, 1] = r01
    rhs[0, 2] = r02
    rhs[1, 0] = r10
    rhs[1, 1] = r11
    rhs[2, 0] = r20
