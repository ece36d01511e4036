"""Radial part of the SA wall integrals: exact primitives of the kernels' shape functions.

Holds the kernels' piecewise polynomials f(q) in exact rational arithmetic, the float
tables derived from them (Horner coefficients per piece, knots, support, sigma_d), the
kernel ids the numba code uses (:func:`kernel_id`) and the numba evaluation of the radial
primitives I_k(rho), J_k(rho) (:func:`sa_radial`, :func:`sa_prims_2d`,
:func:`sa_prims_3d`). The maths is in :mod:`sphkit.boundaries.sa_integrals`.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numba
import numpy as np

from ..kernels import Kernel, kernel_from_name

# ---------------------------------------------------------------------------------------
# Exact piecewise polynomials of the kernels' shape functions f(q) (2D/3D forms)
# ---------------------------------------------------------------------------------------
_F = Fraction


def _padd(a, b):
    n = max(len(a), len(b))
    return [(a[i] if i < len(a) else _F(0)) + (b[i] if i < len(b) else _F(0)) for i in range(n)]


def _pscale(c, a):
    return [c * x for x in a]


def _pmul(a, b):
    out = [_F(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def _ppow(a, n):
    out = [_F(1)]
    for _ in range(n):
        out = _pmul(out, a)
    return out


def _pderiv(a):
    return [i * a[i] for i in range(1, len(a))] or [_F(0)]


def _pint(a):
    """Antiderivative vanishing at 0."""
    return [_F(0)] + [a[i] / (i + 1) for i in range(len(a))]


def _peval(a, x):
    acc = _F(0)
    for c in reversed(a):
        acc = acc * x + c
    return acc


def _pshift(a, m):
    """Coefficients of p(m + x) in powers of x."""
    out = [_F(0)] * len(a)
    for i, c in enumerate(a):
        # c (m + x)^i
        for j in range(i + 1):
            out[j] += c * math.comb(i, j) * m ** (i - j)
    return out


def _lin(c0, c1):  # c0 + c1 q
    return [_F(c0), _F(c1)]


def _kernel_pieces():
    """name -> (knots, [polynomial of f on each piece]) with exact rational coefficients."""
    a3 = _ppow(_lin(3, -1), 5)
    a2 = _ppow(_lin(2, -1), 5)
    a1 = _ppow(_lin(1, -1), 5)
    return {
        "cubic": (
            [_F(0), _F(1), _F(2)],
            [
                [_F(1), _F(0), _F(-3, 2), _F(3, 4)],
                _pscale(_F(1, 4), _ppow(_lin(2, -1), 3)),
            ],
        ),
        "quintic": (
            [_F(0), _F(1), _F(2), _F(3)],
            [
                _padd(_padd(a3, _pscale(_F(-6), a2)), _pscale(_F(15), a1)),
                _padd(a3, _pscale(_F(-6), a2)),
                a3,
            ],
        ),
        "wendland-c2": (
            [_F(0), _F(2)],
            [_pmul(_ppow(_lin(1, _F(-1, 2)), 4), _lin(1, 2))],
        ),
    }


KERNEL_IDS = {"cubic": 0, "quintic": 1, "wendland-c2": 2}
_NAMES = tuple(KERNEL_IDS)
_NK = len(_NAMES)
_MAXPIECE = 3
_NC = 10  # coefficients per piece (degree <= 9: f of degree 5 times q^3, integrated)


def _build_tables():
    """Exact primitives -> float tables.

    _COEF[kid, p, j, i]: coefficient of x**i, x = rho - _MID[kid, j], of primitive p on piece j
    (_MID: piece midpoint, support S on the last piece);
    p = 0..3 -> I_p, p = 4..7 -> J_(p-4).
    """
    coef = np.zeros((_NK, 8, _MAXPIECE, _NC))
    mid = np.zeros((_NK, _MAXPIECE))
    knots = np.zeros((_NK, _MAXPIECE + 1))
    npiece = np.zeros(_NK, dtype=np.int64)
    exact = {}
    for kid, name in enumerate(_NAMES):
        kn, polys = _kernel_pieces()[name]
        npc = len(polys)
        npiece[kid] = npc
        knots[kid, : npc + 1] = [float(x) for x in kn]
        dpolys = [_pderiv(p) for p in polys]
        for p in range(8):
            k = p % 4
            base = polys if p < 4 else dpolys
            qk = [_F(0)] * k + [_F(1)]
            antis = [_pint(_pmul(base[j], qk)) for j in range(npc)]
            full = [_peval(antis[j], kn[j + 1]) - _peval(antis[j], kn[j]) for j in range(npc)]
            for j in range(npc):
                tail = sum(full[j + 1:], _F(0))
                # I(rho) = A_j(b_j) - A_j(rho) + tail
                poly = _pscale(_F(-1), antis[j])
                poly[0] += _peval(antis[j], kn[j + 1]) + tail
                exact[(name, p, j)] = poly
                # expansion point: the piece midpoint, or the support for the last piece
                # (where every primitive vanishes to high order: exact zero coefficients,
                # hence small values near S keep their sign and relative accuracy)
                m = kn[j + 1] if j == npc - 1 else (kn[j] + kn[j + 1]) / 2
                mid[kid, j] = float(m)
                sh = _pshift(poly, m)
                if len(sh) > _NC:
                    assert all(c == 0 for c in sh[_NC:])
                    sh = sh[:_NC]
                coef[kid, p, j, : len(sh)] = [float(c) for c in sh]
    return coef, mid, knots, npiece, exact


# _EXACT[(name, p, piece)]: the primitives as exact rational polynomials in rho (reference)
_COEF, _MID, _KNOTS, _NPIECE, _EXACT = _build_tables()
_SUPPORT = np.array([_KNOTS[k, _NPIECE[k]] for k in range(_NK)])
_SIGMA2 = np.array([kernel_from_name(n).sigma(2) for n in _NAMES])
_SIGMA3 = np.array([kernel_from_name(n).sigma(3) for n in _NAMES])


def kernel_id(kernel) -> int:
    """Integer id of a kernel (instance, class or registered name) for the numba functions."""
    if isinstance(kernel, str):
        name = kernel
    elif isinstance(kernel, Kernel) or (isinstance(kernel, type) and issubclass(kernel, Kernel)):
        name = kernel.name
    else:
        raise TypeError(f"not a kernel: {kernel!r}")
    if name not in KERNEL_IDS:
        raise ValueError(f"no SA integrals for kernel {name!r}; known: {', '.join(KERNEL_IDS)}")
    return KERNEL_IDS[name]


# ---------------------------------------------------------------------------------------
# numba: radial primitives
# ---------------------------------------------------------------------------------------
@numba.njit(cache=True)
def _piece(kid, rho):
    n = _NPIECE[kid]
    for j in range(n):
        if rho < _KNOTS[kid, j + 1]:
            return j
    return -1


@numba.njit(cache=True)
def sa_radial(kid, p, rho):
    """One radial primitive (dimensionless, no sigma): p = 0..3 -> I_p(rho) =
    int_rho^S f q^p dq, p = 4..7 -> J_(p-4)(rho) = int_rho^S f' q^(p-4) dq. 0 for rho >= S."""
    j = _piece(kid, rho)
    if j < 0:
        return 0.0
    x = rho - _MID[kid, j]
    acc = 0.0
    for i in range(_NC - 1, -1, -1):
        acc = acc * x + _COEF[kid, p, j, i]
    return acc


@numba.njit(cache=True)
def _prims4(kid, rho, p0, p1, p2, p3):
    j = _piece(kid, rho)
    if j < 0:
        return 0.0, 0.0, 0.0, 0.0
    x = rho - _MID[kid, j]
    a = 0.0
    b = 0.0
    c = 0.0
    d = 0.0
    for i in range(_NC - 1, -1, -1):
        a = a * x + _COEF[kid, p0, j, i]
        b = b * x + _COEF[kid, p1, j, i]
        c = c * x + _COEF[kid, p2, j, i]
        d = d * x + _COEF[kid, p3, j, i]
    return a, b, c, d


@numba.njit(cache=True)
def sa_prims_2d(kid, rho):
    """(I1, J0, J1, J2)(rho): the primitives the 2D integrals need."""
    return _prims4(kid, rho, 1, 4, 5, 6)


@numba.njit(cache=True)
def sa_prims_3d(kid, rho):
    """(I2, J1, J2, J3)(rho): the primitives the 3D integrals need."""
    return _prims4(kid, rho, 2, 5, 6, 7)
