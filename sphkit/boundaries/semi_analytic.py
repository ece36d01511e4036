"""Semi-analytic walls (Di Monaco, Manenti, Gallati, Sibilla, Agate, Guandalini 2011, Eng.
Appl. Comput. Fluid Mech. 5(1):1-15; Manenti et al. eq. 8).

The part V' of particle i's kernel support beyond the wall is a continuum at rest (fixed
walls) with the particle's density and a hydrostatic pressure field anchored to the
fluid around i:

    rho_SA = rho_i,   u_SA = 0,   p_SA(x) = pw_i + rho_i g . (x - x_i),
    pw_i = sum_j V_j W_ij [p_j + rho_j g . (x_i - x_j)] / sum_j V_j W_ij    (j = i included)

(pw_i is the Shepard average of the neighbours' pressures shifted hydrostatically to x_i,
as Adami et al. 2012 extrapolate to wall particles). Substituting it for the neighbours
beyond the wall in the SPH sums of :mod:`sphkit.terms` and integrating over V' gives, per
fluid particle:

    continuity     drho_i/dt += -rho_i u_i . G                                    [kg/m3/s]
    pressure       dv_i/dt   += (p_i + pw_i) / rho_i G + M g                      [m/s2]
    Monaghan AV    dv_i/dt   += 2 alpha c_i h TLn u_i                             [m/s2]
                            + 4 beta h^2 sum_e K3_e min(u_n,e, 0)^2 n_e            [m/s2]
    laminar        dv_i/dt   += 4 nu_i [s L u_i + (1 - s) TL u_i]   (s = 1 no-slip) [m/s2]
    energy (gas)   de_i/dt   += (p_i / rho_i^2) drho_wall - u_i . a_AV,wall       [W/kg]
    reaction       dv_i/dt   += -c_i^2 ln((h + max(zeta, 0) - zeta_min)/h)/h n_zeta
                                if zeta < zeta_min and approaching (SPHERA; zeta_min = dx/4) [m/s2]
                   n_zeta = grad zeta: the unit gradient of the signed distance zeta to the
                   nearest element (its normal over a face, from the closest point at an
                   edge); approaching: the drift d_i = x_i - x_i(previous evaluation) has
                   d_i . n_zeta < 0 (the velocity u_i . n_zeta < 0 when d_i = 0)

with the integrals of :mod:`sphkit.boundaries.sa_integrals` over the union of the elements
near i: Omega = int W, G = int grad W = -grad_i Omega [1/m], M = int (x - x_i) (x) grad W
[-], L = int W'/r [1/m2], and per element e with normal n_e: TL = sum_e L_e n_e n_e^T,
TLn = sum_e L_n,e n_e n_e^T. For the viscous and AV terms the wall velocity is mirrored
(u_SA - u_i = -2 u_n n, and -2 u_t for no-slip).

Why this form: the p_i part pairs exactly with the continuity term (the power they
exchange cancels), and the pw part is -grad(pw Omega)/rho for a pressure field that moves
with the fluid, not with particle i. SPHERA's p_SA = p_i + rho g . (x - x_i) ties the wall
pressure to particle i, which makes M g a non-conservative (curl-carrying) force along side
walls; with it and without pressure smoothing our hydrostatic tank gained energy until it
blew up (measured, see the closing note of issue 3).

Pressure smoothing (Manenti et al. eq. 7) runs in a wall-aware form
(:mod:`sphkit.terms.smoothing`): the neighbours' pressures are shifted hydrostatically to
x_i, the wall's share Omega_i completes the support, and only a support deficit (a free
surface) pulls towards p_ref. Measured on the tanks at rest (dx = 0.04 m, 32 s,
theta_p = 0.2; benchmarks/results/WALLS_RESULTS.md): rms / max pressure error 0.5 / 2.1 %
(flat), 1.0 / 2.2 % (tilted), 3.0 / 4.7 % (wedge), against 4.9 / 30, 3.9 / 19 and
16 / 148 % without smoothing. Two earlier forms failed: the paper's eq. 7 with the wall's
share in S_i and the hydrostatic wall part rho_i g . int_V' (x - x_i) W went unstable
within 4 s (23 % rms); without the clamp, the slight over-completeness of the support at
a wall (S_i + Omega_i = 1.03 on the first row) pushed the floor pressure up every step
and the tank oscillated (58 % rms at 8 s).

Why "approaching" is read from the drift and not from u_i: in the symplectic scheme the
predictor's velocity v* = v^n + dt/2 a^n already carries half of the reaction's kick, so
a particle stopped by it looks as if it were leaving at the corrector, the reaction is
off there, and the step v^{n+1} = v^n + dt a(*) keeps the approach velocity (measured,
flushing-3d, issue 5: id 7813 at zeta = 8e-6 m, v_y = +0.295 m/s; reaction on at the
predictor (a_y = -1.6e4 m/s2), off at the corrector (v*_y = -0.063 m/s), and the particle
left through the back wall with v_y = +0.297 m/s). Why along n_zeta and not along G
(as before): the barrier is a function of zeta, so its force is along grad zeta; and the
predictor can land a fast particle just behind the wall (zeta* < 0), where the wall's
elements are back-facing and G has lost their part (measured, the same scene with the
outlet duct open at the sides, t = 0.164 s: id 7812 at zeta = 4.9e-6 m, v_y = 0.33 m/s,
zeta* = -2.7e-6 m; G there pointed out of the fluid, so neither the approach test nor
the direction held). n_zeta is the same on both sides of the wall. The drift between
consecutive evaluations is dt/2 v^n at both evaluations of a symplectic step (x* - x^n,
and x^{n+1} - x*_{n} = dt/2 v^{n+1}), dt v^n for Euler and about dt v for ``pec`` (one
evaluation per step, at the half-step states): its sign is that of the velocity the
particle moves with over the step, so the switch no longer undoes itself.

The artificial viscosity acts on the normal velocity: its alpha part whether the particle
approaches or leaves (as in SPHERA), its quadratic beta part (Monaghan 1992), with
K3 = int_V' (n . r_hat)^3 W'/r^2 dV of :mod:`sphkit.boundaries.sa_beta`, only on approach,
as between particles. Without the beta part the wall was far softer than a particle
contact at high speed: in explosion-crown-2d with gamma_W = 1.4 (dx = 0.01) water reached
the wall at 920 m/s and went through it at 0.082 ms, the time step (CFL 0.25, 0.1, 0.05)
and the reaction range (dx/4 or the compressed spacing) making no difference; with it the
same run ends at 0.2 ms with no particle nearer the wall than 0.3 dx (measured, issue 4).
Its time step limit is :meth:`SemiAnalyticRuntime.max_damping_rate`. Walls may slide in their
own plane (2D tank-box sides): every velocity above is then relative to the nearest
element's velocity u_w.

The integrals are computed once per rate evaluation for the fluid particles near a wall
(an :class:`~sphkit.boundaries.wall_geometry.ElementGrid` finds their elements), with
``order``-point Gauss-Legendre angular pieces (radial parts exact; see sa_integrals).
Where the near elements lie on flat planes whose solids do not meet inside the support
they come from the infinite-plane table (:func:`plane_table`), and in 3D also at a
right-angled edge between two of them (:mod:`sphkit.boundaries.sa_wedge`); elsewhere
(corners, open edges, other angles) from the quadrature. In flushing-3d the edge table
cut the wall integrals from 132 to 51 ms an evaluation (loaded machine).

The "implicit" viscous update (:mod:`sphkit.implicit`) takes the laminar wall term of
its phases out of the rates (``explicit`` per phase, :meth:`SemiAnalyticRuntime.viscous_blocks`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numba import prange

from ..outlets import inside_outlets
from ..periodic import moved2
from ..stages import WallStage
from ..terms.smoothing import PressureSmoothingSumHydrostatic, PressureSmoothingWalls
from ..terms.base import Term
from ..vec import dot, like
from . import wall_geometry as wg
from .base import BoundaryModel
from .sa_beta import plane_k3, plane_ratio
from .sa_wedge import wedge_table, wedge_values
from .sa_integrals import (kernel_id, mesh_integrals, polyline_integrals, sa_elements_2d,
                           sa_elements_3d)

_REF = "Di Monaco et al. 2011; Manenti et al. eq. 8"


# ---- plan entries (descriptions; the numerics are the numba functions below) ----------
@dataclass(frozen=True, kw_only=True)
class SAIntegrals(Term):
    order: int
    name = "semi-analytic wall integrals"
    kind = "wall"
    writes = ("om",)
    equation = "Omega, G, M, L, TL, TLn, K3 over V' (support beyond the wall)"
    reference = "Di Monaco et al. 2011 sec. 3"

    def describe(self):
        return f"{super().describe()} ({self.order}-point Gauss angular pieces)"


def _wall_term(name, equation):
    cls = type(name.title().replace(" ", "").replace("-", ""), (Term,),
               {"name": name, "kind": "wall", "equation": equation, "reference": _REF,
                "__annotations__": {}})
    return dataclass(frozen=True, kw_only=True)(cls)


SAContinuity = _wall_term("wall continuity", "drho_i/dt += -rho_i u_i . G")
SAPressure = _wall_term("wall pressure", "dv_i/dt += (p_i + pw_i)/rho_i G + M g")
SAReaction = _wall_term("wall elastic reaction",
                        "dv_i/dt += -c_i^2 ln((h + max(zeta, 0) - dx/4)/h)/h grad zeta, zeta < dx/4, approaching")
SAArtificialViscosity = _wall_term("wall artificial viscosity", "dv_i/dt += 2 alpha c_i h TLn u_i")
SAArtificialViscosityBeta = _wall_term("wall artificial viscosity (quadratic)",
                                       "dv_i/dt += 4 beta h^2 sum_e K3_e min(u_n,e, 0)^2 n_e")
SANoSlip = _wall_term("wall laminar viscosity (no-slip)", "dv_i/dt += 4 nu_i L u_i")
SAFreeSlip = _wall_term("wall laminar viscosity (free-slip)", "dv_i/dt += 4 nu_i TL u_i")
SAEnergy = _wall_term("wall energy", "de_i/dt += (p_i/rho_i^2) drho_wall - u_i . a_AV,wall")


@numba.njit(inline="always")
def _wall_pressure_pair(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, p_i, p_j):
    """P = g (D components); dx = x_i - x_j."""
    vw = m_j / rho_j * w
    return vw, vw * (p_j + rho_j * dot(like(P, dx), dx))


@dataclass(frozen=True, kw_only=True)
class SAWallPressureSums(Term):
    """The sums of the wall pressure pw_i [Pa]: sum_j V_j W_ij and
    sum_j V_j W_ij (p_j + rho_j g . (x_i - x_j)) over the fluid (self term added later)."""

    g: tuple[float, ...]
    name = "wall pressure sums"
    reads = ("m", "rho", "p")
    writes = ("sw", "swp")
    body = _wall_pressure_pair
    equation = "pw_i = sum_j V_j W_ij (p_j + rho_j g.(x_i - x_j)) / sum_j V_j W_ij  (j = i included)"
    reference = "Adami et al. 2012 eq. 27 (hydrostatic Shepard extrapolation)"

    def params(self):
        return tuple(float(a) for a in self.g)


# ---- numba: integrals ------------------------------------------------------------------
@numba.njit(cache=True)
def _near_elements_into(x, i, geom_A, geom_B, geom_T, PN, dim, lo, inv, dims, off, idx, R, buf):
    """The elements within R of particle i into buf[:m] (buf at least as long as the
    longest cell list); returns m, the signed distance to the nearest element and its
    index (-1 if none)."""
    c = wg.cell_of(x, i, lo, inv, dims)
    if c < 0:
        return 0, np.inf, -1
    m = 0
    best = np.inf
    near = np.inf
    nearest = -1
    for jj in range(off[c], off[c + 1]):
        e = idx[jj]
        d, s = wg.closest(x, i, geom_A, geom_B, geom_T, PN, e)
        if d < R:
            buf[m] = e
            m += 1
        if d < best:
            best, near, nearest = d, s, e
    return m, near, nearest


@numba.njit(cache=True)
def _near_elements(x, i, geom_A, geom_B, geom_T, PN, dim, lo, inv, dims, off, idx, R):
    """Elements within R of particle i, the signed distance to the nearest one and its
    index (-1 if none)."""
    buf = np.empty(max(idx.shape[0], 1), dtype=np.int64)
    m, near, nearest = _near_elements_into(x, i, geom_A, geom_B, geom_T, PN, dim, lo, inv, dims,
                                           off, idx, R, buf)
    return buf[:m], near, nearest


@numba.njit(cache=True, inline="always")
def _on_a_plane(p, planes, n_planes):
    """True if the point p lies on one of planes[:n_planes] (rows: normal, offset)."""
    for k in range(n_planes):
        r = planes[k, 3]
        for a in range(p.shape[0]):
            r -= planes[k, a] * p[a]
        if abs(r) < 1e-9:
            return True
    return False


@numba.njit(cache=True)
def _inside_one_plane(x, i, elems, A, B, T, N, group, open_edge, R, others, n_others):
    """Signed distance zeta to the plane if every near element lies on one line/plane and
    the part of the support on it (radius sqrt(R^2 - zeta^2) about the foot point) is
    covered by them (foot point on an element, no open edge within that radius, except
    edges that lie on one of the planes ``others[:n_others]`` (rows: normal, offset): the
    plane ends there at another wall); else -1."""
    dim = x.shape[1]
    e0 = elems[0]
    for k in range(1, elems.shape[0]):
        if group[elems[k]] != group[e0]:
            return -1.0
    zeta = 0.0
    for a in range(dim):
        zeta += (x[i, a] - (A[e0, a] if dim == 2 else T[e0, 0, a])) * N[e0, a]
    if zeta < 0.0 or zeta >= R:
        return -1.0
    rd2 = R * R - zeta * zeta
    # the foot point f (scalars: this runs per particle, and array temporaries here cost
    # a heap allocation each, most of the 3D integrals' time before)
    f0 = x[i, 0] - zeta * N[e0, 0]
    f1 = x[i, 1] - zeta * N[e0, 1]
    f2 = x[i, 2] - zeta * N[e0, 2] if dim == 3 else 0.0
    covered = False
    for k in range(elems.shape[0]):
        e = elems[k]
        if dim == 2:
            ex = B[e, 0] - A[e, 0]
            ey = B[e, 1] - A[e, 1]
            t = ((f0 - A[e, 0]) * ex + (f1 - A[e, 1]) * ey) / (ex * ex + ey * ey)
            if 0.0 <= t <= 1.0:
                covered = True
            for c in range(2):
                if open_edge[e, c]:
                    px = A[e, 0] if c == 0 else B[e, 0]
                    py = A[e, 1] if c == 0 else B[e, 1]
                    if (f0 - px) ** 2 + (f1 - py) ** 2 < rd2:
                        if not _on_a_plane(A[e] if c == 0 else B[e], others, n_others):
                            return -1.0
        else:
            inside = True
            for c in range(3):
                c1 = (c + 1) % 3
                ed0 = T[e, c1, 0] - T[e, c, 0]
                ed1 = T[e, c1, 1] - T[e, c, 1]
                ed2 = T[e, c1, 2] - T[e, c, 2]
                rel0 = f0 - T[e, c, 0]
                rel1 = f1 - T[e, c, 1]
                rel2 = f2 - T[e, c, 2]
                # side test: (ed x rel) . n >= 0 for a counter-clockwise triangle about n
                cx = ed1 * rel2 - ed2 * rel1
                cy = ed2 * rel0 - ed0 * rel2
                cz = ed0 * rel1 - ed1 * rel0
                if cx * N[e, 0] + cy * N[e, 1] + cz * N[e, 2] < 0.0:
                    inside = False
                if open_edge[e, c]:
                    t = min(1.0, max(0.0, (rel0 * ed0 + rel1 * ed1 + rel2 * ed2)
                                     / (ed0 * ed0 + ed1 * ed1 + ed2 * ed2)))
                    d0 = rel0 - t * ed0
                    d1 = rel1 - t * ed1
                    d2 = rel2 - t * ed2
                    if d0 * d0 + d1 * d1 + d2 * d2 < rd2 and not (
                            _on_a_plane(T[e, c], others, n_others)
                            and _on_a_plane(T[e, c1], others, n_others)):
                        return -1.0
            if inside:
                covered = True
    return zeta if covered else -1.0


MAX_PLANES = 4      # separate planes summed from the table (e.g. the two faces of a slab);
                    # also the row length of _integrals' float work array


@numba.njit(cache=True)
def _add_partner(partners, p, q, N, firsts):
    """Record q as a right-angle partner of plane p: the first, or a second one facing the
    first (n . n' = -1); False if p cannot take it."""
    if partners[p, 0] < 0:
        partners[p, 0] = q
        return True
    if partners[p, 1] < 0:
        c = 0.0
        for a in range(N.shape[1]):
            c += N[firsts[partners[p, 0]], a] * N[firsts[q], a]
        if c < -1.0 + 1e-12:
            partners[p, 1] = q
            return True
    return False


@numba.njit(cache=True)
def _separate_planes(x, i, elems, A, B, T, N, group, open_edge, R, zetas, firsts, partners):
    """:func:`_separate_planes_into` with its work arrays allocated here."""
    return _separate_planes_into(x, i, elems, A, B, T, N, group, open_edge, R, zetas, firsts,
                                 partners, np.empty(elems.shape[0], dtype=np.int64),
                                 np.empty((MAX_PLANES, 4)), np.empty((MAX_PLANES, 4)))


@numba.njit(cache=True)
def _separate_planes_into(x, i, elems, A, B, T, N, group, open_edge, R, zetas, firsts, partners,
                          sub, planes, others):
    """How many planes (lines in 2D) the near elements lie on, if the table can be summed
    over them: each plane's part of the support is covered by its elements (as in
    :func:`_inside_one_plane`) and the solid half-spaces behind any two planes do not meet
    inside the support sphere, so the integrals (volume integrals over the solid) add.
    Fills zetas[k] (signed distance) and firsts[k] (an element) per plane; -1 if not.

    Two half-spaces s_1 < 0, s_2 < 0 seen from x with s_1, s_2 > 0 meet within R of x
    unless: the planes are parallel and face each other (n_1 . n_2 < 0), or the closest
    point of their intersection to x is at least R away. That closest point is the foot
    on plane 1 if it is behind plane 2, the foot on plane 2 if behind plane 1, else the
    foot on the intersection line (a point in 2D). In 3D two perpendicular planes p, q may
    meet within R: q is then a partner of p (partners[p, k] = q, -1 for none) and p one of
    q. The fluid fills the quadrant between them (each foot point is on its plane's
    elements), and sa_wedge's table gives each plane's share. A plane may have two
    partners if they face each other (a wall strip between two parallel walls); any
    other meeting within R returns -1. Work arrays: sub (at least len(elems)), planes
    and others (MAX_PLANES, 4)."""
    dim = x.shape[1]
    m = elems.shape[0]
    count = 0
    for k in range(m):                       # distinct groups, in order of appearance
        g = group[elems[k]]
        seen = False
        for q in range(count):
            if group[firsts[q]] == g:
                seen = True
        if not seen:
            if count == MAX_PLANES:
                return -1
            firsts[count] = elems[k]
            count += 1
    for q in range(count):                     # normal, offset of each plane
        e = firsts[q]
        planes[q, 3] = 0.0
        for a in range(dim):
            planes[q, a] = N[e, a]
            planes[q, 3] += N[e, a] * (A[e, a] if dim == 2 else T[e, 0, a])
    for q in range(count):
        ns = 0
        for k in range(m):
            if group[elems[k]] == group[firsts[q]]:
                sub[ns] = elems[k]
                ns += 1
        no = 0                                 # the other planes: an edge may end on one
        for r in range(count):
            if r != q:
                others[no] = planes[r]
                no += 1
        zetas[q] = _inside_one_plane(x, i, sub[:ns], A, B, T, N, group, open_edge, R, others, no)
        if zetas[q] < 0.0:
            return -1
    for p in range(count):
        partners[p, 0] = -1
        partners[p, 1] = -1
    for p in range(count):
        n1 = N[firsts[p]]
        s1 = zetas[p]
        for q in range(p + 1, count):
            n2 = N[firsts[q]]
            s2 = zetas[q]
            c = 0.0
            for a in range(dim):
                c += n1[a] * n2[a]
            if 1.0 - c * c < 1e-12:          # parallel
                if c < 0.0:
                    continue                 # facing: the fluid lies between them
                return -1
            # foot on plane 1: x - s1 n1; its distance to plane 2: s2 - s1 c
            if s2 - s1 * c <= 0.0 or s1 - s2 * c <= 0.0:
                return -1                    # that foot (at s1 or s2 < R) is behind the other plane
            # foot on the intersection: x - a n1 - b n2 with a + b c = s1, a c + b = s2
            det = 1.0 - c * c
            a1 = (s1 - c * s2) / det
            b2 = (s2 - c * s1) / det
            d2 = a1 * a1 + b2 * b2 + 2.0 * a1 * b2 * c
            if d2 < R * R:
                # a right-angled edge within the support (3D): tabulated too (sa_wedge), if
                # neither plane meets a third one within the support
                if not (dim == 3 and abs(c) < 1e-9 and _add_partner(partners, p, q, N, firsts)
                        and _add_partner(partners, q, p, N, firsts)):
                    return -1
    return count


@numba.njit(cache=True, inline="always")
def _plane_row(tab, zeta, R):
    """Row k and weight w of the linear interpolation in the infinite-plane table (rows
    at zeta_k = k R/(n-1)): a value is (1 - w) tab[k, c] + w tab[k + 1, c]."""
    n = tab.shape[0]
    s = zeta / R * (n - 1)
    k = min(int(s), n - 2)
    return k, s - k


@numba.njit(cache=True, inline="always")
def _plane_value(tab, zeta, R, c):
    """Column c of the infinite-plane table at zeta (linear interpolation)."""
    k, w = _plane_row(tab, zeta, R)
    return (1.0 - w) * tab[k, c] + w * tab[k + 1, c]


@numba.njit(cache=True)
def _add_beta(i, v, V, N, e, k3, KB, KG):
    """KB_i += K3_e min(u_n, 0)^2 n_e and KG_i += K3_e |min(u_n, 0)|, u_n = (v_i - V_e) . n_e
    (sphkit.boundaries.sa_beta)."""
    dim = v.shape[1]
    un = 0.0
    for a in range(dim):
        un += (v[i, a] - V[e, a]) * N[e, a]
    if un < 0.0:
        for a in range(dim):
            KB[i, a] += k3 * un * un * N[e, a]
        KG[i] -= k3 * un


@numba.njit(cache=True)
def _add_flat_plane(i, e, zeta, weight, v, V, N, tab, R, om, G, M, L, TL, TLn, KB, KG):
    """weight x the infinite-plane integrals of element e's plane at distance zeta."""
    dim = N.shape[1]
    k, w = _plane_row(tab, zeta, R)
    r0 = (1.0 - w) * tab[k, 0] + w * tab[k + 1, 0]
    r1 = (1.0 - w) * tab[k, 1] + w * tab[k + 1, 1]
    r2 = (1.0 - w) * tab[k, 2] + w * tab[k + 1, 2]
    r3 = (1.0 - w) * tab[k, 3] + w * tab[k + 1, 3]
    r4 = (1.0 - w) * tab[k, 4] + w * tab[k + 1, 4]
    r5 = (1.0 - w) * tab[k, 5] + w * tab[k + 1, 5]
    r6 = (1.0 - w) * tab[k, 6] + w * tab[k + 1, 6]
    om[i] += weight * r0
    L[i] += weight * r2
    _add_beta(i, v, V, N, e, weight * r6, KB, KG)
    for a in range(dim):
        G[i, a] += weight * r1 * N[e, a]
        for b in range(dim):
            nn = N[e, a] * N[e, b]
            M[i, a, b] += weight * (r4 * nn + r5 * ((1.0 if a == b else 0.0) - nn))
            TL[i, a, b] += weight * (r2 * nn)
            TLn[i, a, b] += weight * (r3 * nn)


@numba.njit(cache=True)
def _add_wedge_plane(i, ea, eb, sa, sb, v, V, N, tab, wedge, R, vals, om, G, M, L, TL, TLn,
                     KB, KG):
    """Plane a's share at a right-angled edge with plane b (sa_wedge), in the frame
    (n_a, n_b, t = n_a x n_b); its beta term as the quadrature path takes it."""
    wedge_values(wedge, sa, sb, R, vals)
    na, nb = N[ea], N[eb]
    t = (na[1] * nb[2] - na[2] * nb[1], na[2] * nb[0] - na[0] * nb[2], na[0] * nb[1] - na[1] * nb[0])
    om[i] += vals[0]
    L[i] += vals[3]
    for a in range(3):
        G[i, a] += vals[1] * na[a] + vals[2] * nb[a]
        for b in range(3):
            TL[i, a, b] += vals[3] * na[a] * na[b]
            TLn[i, a, b] += vals[4] * na[a] * na[b]
            M[i, a, b] += (vals[5] * na[a] * na[b] + vals[6] * nb[a] * nb[b] + vals[7] * t[a] * t[b]
                           + vals[8] * (na[a] * nb[b] + nb[a] * na[b]))
    _add_beta(i, v, V, N, ea, vals[4] * _plane_value(tab, sa, R, 7), KB, KG)


@numba.njit(cache=True)
def _integrals_row(i, x, v, A, B, T, N, PN, lo, inv, dims, off, idx, h, kid, R, order,
                   group, open_edge, tab, wedge, V, om, G, M, L, TL, TLn, zeta, uw, KB, KG, nz,
                   work, iwork):
    """The integrals of row i. Work arrays of the calling thread (no allocation per row
    on the tabulated path): work (2 MAX_PLANES + 1, 4) floats (planes, others, zetas),
    iwork (3, MAX_PLANES + max(longest cell list, 2 MAX_PLANES)) integers (near elements;
    firsts and the per-plane elements; partners)."""
    dim = x.shape[1]
    om[i] = 0.0
    L[i] = 0.0
    KG[i] = 0.0
    for a in range(dim):
        G[i, a] = 0.0
        KB[i, a] = 0.0
        for b in range(dim):
            M[i, a, b] = 0.0
            TL[i, a, b] = 0.0
            TLn[i, a, b] = 0.0
    m, zeta[i], nearest = _near_elements_into(x, i, A, B, T, PN, dim, lo, inv, dims, off, idx, R,
                                              iwork[0])
    elems = iwork[0, :m]
    for a in range(dim):
        uw[i, a] = V[nearest, a] if nearest >= 0 else 0.0
        nz[i, a] = 0.0
    if nearest >= 0:
        wg.distance_gradient(x, i, A, B, T, PN, nearest, nz[i])
    if m == 0:
        return
    zetas = work[2 * MAX_PLANES]
    firsts = iwork[1, :MAX_PLANES]
    partners = iwork[2, : 2 * MAX_PLANES].reshape((MAX_PLANES, 2))
    planes = _separate_planes_into(x, i, elems, A, B, T, N, group, open_edge, R, zetas, firsts,
                                   partners, iwork[1, MAX_PLANES:], work[:MAX_PLANES],
                                   work[MAX_PLANES: 2 * MAX_PLANES])
    if planes > 0 and wedge.shape[0] == 2:      # no edge table: edges take the quadrature
        for q in range(planes):
            if partners[q, 0] >= 0:
                planes = -1
    if planes > 0:              # flat walls, solids apart or at right-angled edges: tabulated
        vals = np.empty(9)
        for q in range(planes):
            e = firsts[q]
            if partners[q, 0] < 0:      # flat
                _add_flat_plane(i, e, zetas[q], 1.0, v, V, N, tab, R, om, G, M, L, TL, TLn, KB, KG)
                continue
            for k in range(2):          # right-angled edges (sa_wedge)
                p = partners[q, k]
                if p >= 0:
                    _add_wedge_plane(i, e, firsts[p], zetas[q], zetas[p], v, V, N, tab,
                                     wedge, R, vals, om, G, M, L, TL, TLn, KB, KG)
            if partners[q, 1] >= 0:     # a strip: half-plane + half-plane - plane
                _add_flat_plane(i, e, zetas[q], -1.0, v, V, N, tab, R, om, G, M, L, TL, TLn, KB, KG)
        return
    if dim == 2:
        out = np.zeros((m, 8))
        sa_elements_2d(x[i, 0], x[i, 1], h, kid, A, B, N, elems, True, order, out)
    else:
        out = np.zeros((m, 12))
        sa_elements_3d(x[i, 0], x[i, 1], x[i, 2], h, kid, T, N, elems, True, order, out)
    for k in range(m):
        e = elems[k]
        row = out[k]
        om[i] += row[0]
        for a in range(dim):
            G[i, a] += row[1 + a]
        lap = row[1 + dim]
        lapn = row[2 + dim]
        L[i] += lap
        ze = 0.0                  # distance to the element's line / plane
        for a in range(dim):
            ze += (x[i, a] - (A[e, a] if dim == 2 else T[e, 0, a])) * N[e, a]
        if 0.0 <= ze < R:
            _add_beta(i, v, V, N, e, lapn * _plane_value(tab, ze, R, 7), KB, KG)
        q = 3 + dim
        for a in range(dim):
            for b in range(a, dim):
                M[i, a, b] += row[q]
                q += 1
                TL[i, a, b] += lap * N[e, a] * N[e, b]
                TLn[i, a, b] += lapn * N[e, a] * N[e, b]
    for a in range(dim):
        for b in range(a):
            M[i, a, b] = M[i, b, a]
            TL[i, a, b] = TL[i, b, a]
            TLn[i, a, b] = TLn[i, b, a]


@numba.njit(parallel=True, cache=True)
def _integrals(n, x, v, held, A, B, T, N, PN, lo, inv, dims, off, idx, h, kid, R, order,
               group, open_edge, tab, wedge, V, om, G, M, L, TL, TLn, zeta, uw, KB, KG, nz,
               chunks):
    """Integrals of every fluid particle; the skipped ones (``held``: bed grains and
    drained particles, SemiAnalyticRuntime.run) and those whose grid cell lists no
    element get zeros (omega = 0: no wall terms; zeta = inf). The rows are dealt to
    ``chunks`` strided sets, each with its own work arrays."""
    longest = 1
    for c in range(off.shape[0] - 1):
        longest = max(longest, off[c + 1] - off[c])
    chunks = min(n, chunks)
    for chunk in prange(chunks):
        work = np.empty((2 * MAX_PLANES + 1, 4))          # planes, others; zetas (last row)
        iwork = np.empty((3, MAX_PLANES + max(longest, 2 * MAX_PLANES)), dtype=np.int64)
        # strided: the rows near walls are spread over all chunks (contiguous blocks gave
        # one thread most of them: 2 threads were slower than 1 on flushing-2d)
        for i in range(chunk, n, chunks):
            c = wg.cell_of(x, i, lo, inv, dims)
            if held[i] or c < 0 or off[c + 1] == off[c]:       # held, or no element near
                if om[i] == 0.0 and zeta[i] == np.inf:
                    continue        # cleared before (only this loop writes these rows)
                om[i] = 0.0
                L[i] = 0.0
                zeta[i] = np.inf
                G[i, :] = 0.0
                M[i, :, :] = 0.0
                TL[i, :, :] = 0.0
                TLn[i, :, :] = 0.0
                uw[i, :] = 0.0
                KB[i, :] = 0.0
                KG[i] = 0.0
                nz[i, :] = 0.0
                continue
            _integrals_row(i, x, v, A, B, T, N, PN, lo, inv, dims, off, idx, h, kid, R, order,
                           group, open_edge, tab, wedge, V, om, G, M, L, TL, TLn, zeta, uw, KB,
                           KG, nz, work, iwork)


# ---- numba: rates ------------------------------------------------------------------------
@numba.njit(cache=True)
def _rates_row(i, v, m, rho, p, c, phase, mu, drho, dv, de, om, G, M, L, TL, TLn, zeta, uw,
               KB, sw, swp, alpha, beta, gas, explicit, g, slip, h, w0):
    if om[i] <= 0.0:            # no wall within the support
        return
    dim = v.shape[1]
    ph = phase[i]
    rho_i = rho[i]
    # velocity relative to the nearest wall element (sliding walls; zero for fixed ones)
    u0 = v[i, 0] - uw[i, 0]
    u1 = v[i, 1] - uw[i, 1]
    u2 = v[i, 2] - uw[i, 2] if dim == 3 else 0.0
    un = u0 * G[i, 0] + u1 * G[i, 1] + (u2 * G[i, 2] if dim == 3 else 0.0)
    dr = -rho_i * un
    drho[i] += dr
    vw0 = m[i] / rho_i * w0
    pw = (swp[i] + vw0 * p[i]) / (sw[i] + vw0)
    k_av = 2.0 * alpha[ph] * c[i] * h
    k_beta = 4.0 * beta[ph] * h * h
    nu = mu[i] / rho_i * explicit[ph] if mu.shape[0] > 0 else 0.0
    work_av = 0.0
    for a in range(dim):
        ua = u0 if a == 0 else (u1 if a == 1 else u2)
        acc = (p[i] + pw) / rho_i * G[i, a]
        av = 0.0
        visc = 0.0
        for b in range(dim):
            ub = u0 if b == 0 else (u1 if b == 1 else u2)
            acc += M[i, a, b] * g[b]
            av += TLn[i, a, b] * ub
            visc += TL[i, a, b] * ub
        av = av * k_av + k_beta * KB[i, a]
        if nu > 0.0:
            visc = 4.0 * nu * (slip * L[i] * ua + (1.0 - slip) * visc)
        else:
            visc = 0.0
        dv[i, a] += acc + av + visc
        work_av += av * ua
    if gas[ph]:
        de[i] += p[i] / (rho_i * rho_i) * dr - work_av


@numba.njit(cache=True)
def _reaction_row(i, v, c, zeta, uw, h, zmin, drift, nz, dv):
    """Elastic reaction (SPHERA, Di Monaco et al. 2011 sec. 3.4): a log barrier within
    zmin of the nearest element, for approaching particles only, along n_zeta = grad zeta.
    Approaching: the drift since the previous evaluation points at the wall (module
    docstring: the predictor's velocity would switch the reaction off at the corrector).
    Also behind the wall (zeta < 0, where Omega may be 0): the barrier's full height."""
    dim = v.shape[1]
    dn = 0.0
    vn = 0.0
    for a in range(dim):
        dn += drift[i, a] * nz[i, a]
        vn += (v[i, a] - uw[i, a]) * nz[i, a]
    if dn == 0.0:               # no drift recorded (first evaluation): the velocity's sign
        dn = vn
    if dn < 0.0:
        k = -c[i] * c[i] * np.log((h + max(zeta[i], 0.0) - zmin) / h) / h
        for a in range(dim):
            dv[i, a] += k * nz[i, a]


@numba.njit(parallel=True, cache=True)
def _rates(n, v, m, rho, p, c, phase, mu, drho, dv, de, om, G, M, L, TL, TLn, zeta, uw,
           KB, sw, swp, alpha, beta, gas, explicit, g, slip, h, w0, zmin, drift, nz):
    for i in prange(n):
        if om[i] > 0.0:         # a wall within the support (the call itself costs per array)
            _rates_row(i, v, m, rho, p, c, phase, mu, drho, dv, de, om, G, M, L, TL, TLn, zeta,
                       uw, KB, sw, swp, alpha, beta, gas, explicit, g, slip, h, w0)
        if zeta[i] < zmin:      # within the reaction range, or behind the wall
            _reaction_row(i, v, c, zeta, uw, h, zmin, drift, nz, dv)


@numba.njit(cache=True)
def _viscous_blocks(rows, mu, rho, om, L, TL, uw_all, slip, B, uw):
    """B_k = -4 nu_i (s L_i I + (1 - s) TL_i) and uw_k = u_w,i for i = rows[k]; B_k = 0
    with no wall within the support (SemiAnalyticRuntime.viscous_blocks)."""
    d = B.shape[1]
    for k in range(len(rows)):
        i = rows[k]
        f = -4.0 * mu[i] / rho[i] if om[i] > 0.0 else 0.0
        for a in range(d):
            uw[k, a] = uw_all[i, a]
            for b in range(d):
                B[k, a, b] = f * (slip * L[i] * (1.0 if a == b else 0.0) + (1.0 - slip) * TL[i, a, b])


@numba.njit(cache=True)
def _crossing_candidates(x, x_prev, zeta, held, margin, R, period):
    """Rows that may have reached a wall element since x_prev (SemiAnalyticRuntime.crossings):
    min(|zeta|, R) <= drift + margin (zeta = inf: no element within R), zeta < 0, or held
    (no zeta) and moved."""
    out = np.empty(x.shape[0], dtype=np.int64)
    k = 0
    for i in range(x.shape[0]):
        drift = np.sqrt(moved2(x, x_prev, i, period))
        if min(abs(zeta[i]), R) <= drift + margin or zeta[i] < 0.0 or (held[i] and drift > 0.0):
            out[k] = i
            k += 1
    return out[:k]


@numba.njit(cache=True)
def _max_damping(n, alpha, beta, phase, c, TLn, KG, h, skip):
    """max over rows not skipped of 2 alpha c h |tr TLn| + 8 beta h^2 KG (max_damping_rate)."""
    best = 0.0
    masked = len(skip) > 0
    dim = TLn.shape[1]
    for i in range(n):
        if masked and skip[i]:
            continue
        tr = 0.0
        for a in range(dim):
            tr -= TLn[i, a, a]
        ph = phase[i]
        best = max(best, 2.0 * alpha[ph] * c[i] * h * tr + 8.0 * beta[ph] * (h * h) * KG[i])
    return best


# ---- the model -------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True, eq=False)
class SemiAnalyticWall(BoundaryModel):
    """Semi-analytic walls on ``geometry`` (normals into the fluid); ``slip`` "no-slip" or
    "free-slip" (laminar viscosity only); ``order`` Gauss points per angular piece."""

    geometry: wg.WallGeometry
    slip: str = "no-slip"
    order: int = 4
    name = "semi-analytic (Di Monaco et al. 2011)"
    has_particles = False
    supports_pressure_smoothing = True

    def __post_init__(self):
        if self.slip not in ("no-slip", "free-slip"):
            raise ValueError(f"slip must be 'no-slip' or 'free-slip', got {self.slip!r}")
        if not 1 <= self.order <= 16:
            raise ValueError(f"order must be 1..16, got {self.order}")

    def particles(self, dx, dim):
        return np.zeros((0, dim)), np.zeros(0)

    def stages(self, *, wall_phase, fluid_phases, eos, gravity, no_slip):
        return [WallStage("semi-analytic wall integrals", "integrals", (SAIntegrals(order=self.order),))]

    def fluid_pair_terms(self, gravity):
        return (SAWallPressureSums(g=tuple(gravity)),)

    def smoothing_terms(self, gravity):
        """Hydrostatically shifted sums and the wall's share Omega_i in the support
        (sphkit.terms.smoothing)."""
        return PressureSmoothingSumHydrostatic(g=tuple(gravity)), PressureSmoothingWalls

    def rate_stages(self, phases):
        terms = [SAContinuity(), SAPressure(), SAReaction()]
        if any(p.alpha > 0 for p in phases):
            terms.append(SAArtificialViscosity())
        if any(p.beta > 0 for p in phases):
            terms.append(SAArtificialViscosityBeta())
        if any(p.viscosity > 0 for p in phases):
            terms.append(SANoSlip() if self.slip == "no-slip" else SAFreeSlip())
        if any(p.kind == "gas" for p in phases):
            terms.append(SAEnergy())
        return [WallStage("wall terms of the balance equations", "rates", tuple(terms))]

    def keep_inside(self, x, dx):
        """Mask of points at least dx/2 on the fluid side of the wall (region clipping)."""
        return wg.signed_distance_all(self.geometry, x) >= 0.5 * dx * (1 - 1e-9)

    def bind(self, sim):
        return SemiAnalyticRuntime(self, sim)


PLANE_ROWS = 1025


def _has_right_angle(geometry) -> bool:
    """True if two element groups (planes) of the geometry are perpendicular."""
    first = {}
    for e, g in enumerate(np.asarray(geometry.group)):
        first.setdefault(int(g), e)
    normals = np.asarray(geometry.N)[list(first.values())]
    c = np.abs(normals @ normals.T)
    return bool(np.any(c < 1e-9))


def plane_table(kernel, h, dim, rows=PLANE_ROWS):
    """Integrals of an infinite flat wall at distances zeta_k = k R/(rows-1), columns
    (Omega, G.n, L, L_n, M_nn, M_tt, K3, K3/L_n) [-, 1/m, 1/m2, 1/m2, -, -, 1/m3, 1/m];
    computed with one element much larger than the support (8-point Gauss pieces), K3 as
    in :mod:`sphkit.boundaries.sa_beta`. Linear interpolation between rows errs by < 1e-5
    of the largest value in each column (tested)."""
    R = kernel.support * h
    big = 1e3 * R
    out = np.zeros((rows, 8))
    for k, z in enumerate(np.linspace(0.0, R, rows)):
        if dim == 2:
            wi = polyline_integrals([0.0, z], [[big, 0.0]], [[-big, 0.0]], [[0.0, 1.0]], h, kernel)
            out[k, :6] = wi.omega, wi.grad[1], wi.lap, wi.lap_n, wi.moment[1, 1], wi.moment[0, 0]
        else:
            tri = [[[-big, -big, 0.0], [big, -big, 0.0], [0.0, big, 0.0]]]
            wi = mesh_integrals([0.0, 0.0, z], tri, [[0.0, 0.0, 1.0]], h, kernel)
            out[k, :6] = wi.omega, wi.grad[2], wi.lap, wi.lap_n, wi.moment[2, 2], wi.moment[0, 0]
    out[:, 6] = plane_k3(kernel, h, dim, np.linspace(0.0, R, rows))
    out[:, 7] = plane_ratio(out[:, 6], out[:, 3])
    return out


class SemiAnalyticRuntime:
    """Per-simulation state of a semi-analytic wall: the oriented geometry, its element
    grid and the integrals of the current positions."""

    def __init__(self, model: SemiAnalyticWall, sim):
        s = sim.scene
        self.model, self.sim = model, sim
        self.n = n = sim.n_fluid
        self.dim = d = s.dimension
        self.R = sim.plan.support_radius
        self.geometry = model.geometry
        x0 = sim.F.x[:n]                # points past an opening (outlets) are not behind a wall
        wg.check_orientation(self.geometry, x0[~inside_outlets(s, x0)], self.R)
        sim.notices += self.geometry.notices
        self.grid = wg.ElementGrid.build(self.geometry, self.R)
        self.kid = kernel_id(sim.plan.kernel)
        self.table = plane_table(sim.plan.kernel, s.h, d)
        # the edge table (a 2 x 2 stand-in: none, edges take the quadrature)
        self.wedge = (wedge_table(self.kid, s.h, self.R) if d == 3 and _has_right_angle(self.geometry)
                      else np.zeros((2, 2, 9)))
        g = self.geometry
        A, B, T, PN = wg.element_arrays(g)
        self._geo = (A, B, T, np.ascontiguousarray(g.N), PN, self.grid.lo, 1.0 / self.grid.cell,
                     self.grid.dims, self.grid.offsets, self.grid.index)
        self.omega = sim.R.om            # the wall's share (a rate field: smoothing reads it)
        self.G = np.zeros((n, d))
        self.M = np.zeros((n, d, d))
        self.TL, self.TLn = np.zeros((n, d, d)), np.zeros((n, d, d))
        self.L = np.zeros(n)
        self.zeta = np.full(n, np.inf)     # signed distance to the nearest element [m]
        self.uw = np.zeros((n, d))         # velocity of the nearest element [m/s]
        self.KB = np.zeros((n, d))         # sum_e K3_e min(u_n,e, 0)^2 n_e [1/(m s2)]
        self.KG = np.zeros(n)              # sum_e K3_e |min(u_n,e, 0)| [1/(m2 s)]
        self.nz = np.zeros((n, d))         # grad zeta: unit, into the fluid [-]
        phases = s.phases
        self.alpha = np.array([p.alpha for p in phases], dtype=np.float64)
        self.beta = np.array([p.beta for p in phases], dtype=np.float64)
        self.gas = np.array([p.kind == "gas" for p in phases], dtype=np.bool_)
        # 1: the phase's wall viscosity is a rate; 0: it is in the implicit update (viscous_blocks)
        self.explicit = np.array([p.viscous_update != "implicit" for p in phases], dtype=np.float64)
        self.g = np.asarray(s.gravity, dtype=np.float64)
        self.slip = 1.0 if model.slip == "no-slip" else 0.0
        self.h = s.h
        # Elastic reaction range [m], SPHERA's dx/4. dx/2 delayed the crossing of the crown
        # scene (gamma_W = 1.4) from 0.074 to 0.127 ms but made the tank at rest at dx = 0.08
        # blow up after 0.37 s (measured), so it is not used.
        self.zmin = 0.25 * s.dx
        self.w0 = float(sim.plan.kernel.W(np.zeros(1), s.h, d)[0])
        self._none_held = np.zeros(n, dtype=np.bool_)
        self._held = self._none_held             # held at the last integrals (no zeta)
        self._period = (np.zeros(d) if sim.box is None else np.asarray(sim.box.period, dtype=np.float64))
        # positions at the previous evaluation and the drift since then [m] (the reaction's
        # approach test, module docstring); no drift before the first evaluation
        self._x_prev = None
        self.drift = np.zeros((n, d))

    def _record_drift(self, x):
        if self._x_prev is None:
            self.drift[:] = 0.0
        else:
            np.subtract(x, self._x_prev, out=self.drift)
            if self.sim.box is not None:        # a particle that crossed a seam moved little
                self.drift[:] = self.sim.box.min_image(self.drift)
        self._x_prev = x.copy()

    def state(self) -> dict:
        """What a checkpoint must hold so that a resumed run repeats an uninterrupted one:
        the positions of the previous evaluation (the reaction's drift)."""
        return {} if self._x_prev is None else {"wall_x_prev": self._x_prev.copy()}

    def load_state(self, arrays: dict):
        self._x_prev = arrays["wall_x_prev"].copy() if "wall_x_prev" in arrays else None

    def run(self, action, F, R):
        if action == "integrals":
            self._record_drift(F.x[: self.n])
            # skipped: the held rows (bed grains, drained particles), whose wall terms
            # would be zeroed. The erosion stage runs before this one, so a grain it erodes
            # gets its wall terms at once (flushing-3d, t = 4.858 s, when the erosion came
            # after the integrals and skipped grains got none: a grain eroded 3.7e-6 m from
            # the back wall took 1678 m/s2 into it from its bed pressure, 62 kPa, with no
            # wall pressure against it, and went through; measured by replay)
            held, _ = self.sim.held_masks()
            self._held = self._none_held if held is None else held
            _integrals(self.n, F.x, F.v, self._held, *self._geo, self.h, self.kid, self.R, self.model.order,
                       self.geometry.group, self.geometry.open_edge, self.table, self.wedge,
                       np.ascontiguousarray(self.geometry.V), self.omega, self.G, self.M, self.L,
                       self.TL, self.TLn, self.zeta, self.uw, self.KB, self.KG, self.nz,
                       16 * numba.get_num_threads())
        elif action == "rates":
            de = R.de if len(R.de) else np.zeros(1)
            _rates(self.n, F.v, F.m, F.rho, F.p, F.c, F.phase, F.mu, R.drho, R.dv, de, self.omega,
                   self.G, self.M, self.L, self.TL, self.TLn, self.zeta, self.uw, self.KB, R.sw,
                   R.swp, self.alpha, self.beta, self.gas, self.explicit, self.g, self.slip, self.h, self.w0,
                   self.zmin, self.drift, self.nz)
        else:
            raise KeyError(f"unknown wall action {action!r}")

    def viscous_blocks(self, rows, F):
        """The wall's laminar term of the given rows as dv_i/dt = -B_i (v_i - u_w,i) for the
        implicit update (sphkit.implicit): B_i = -4 nu_i (s L_i I + (1 - s) TL_i), s = 1
        for no-slip [1/s] (positive semi-definite: L_i and TL_i are <= 0), and u_w,i."""
        B = np.empty((len(rows), self.dim, self.dim))
        uw = np.empty((len(rows), self.dim))
        _viscous_blocks(rows, F.mu, F.rho, self.omega, self.L, self.TL, self.uw, self.slip, B, uw)
        return B, uw

    def max_damping_rate(self, F, skip):
        """Largest rate gamma_i [1/s] over the rows not skipped at which the wall's
        artificial viscosity damps the normal velocity: the derivative of its
        acceleration with respect to u_n,

            gamma_i = 2 alpha c_i h |tr TLn_i| + 8 beta h^2 sum_e K3_e |min(u_n,e, 0)|,

        so that a step with gamma dt <= 1 cannot reverse u_n (see time_step_limits). In
        explosion-crown-2d at dx = 0.005 the CFL step came to gamma dt = 0.96 (gamma_W = 1.4)
        and 0.77 (gamma_W = 7) at most, so this limit did not bind there (measured)."""
        return _max_damping(self.n, self.alpha, self.beta, F.phase, F.c, self.TLn, self.KG,
                            self.h, skip)

    def penetrations(self, x, dx):
        """Fluid particles on the solid side of the wall (pseudo-normal signed distance < 0)."""
        d = wg.signed_distance(self.geometry, self.grid, x)
        return np.flatnonzero(d < 0.0)

    def crossings(self, x, dx):
        """:meth:`penetrations` of the current positions x of the fluid rows, tested only
        where a crossing is possible since the last wall integrals: a particle whose
        nearest element was |zeta| away there (zeta = inf: none within R) and which has
        moved less than |zeta| since cannot have reached any element. Tested: particles
        with min(|zeta|, R) <= drift + dx/4 or zeta < 0, and particles held at the
        integrals (no zeta) that have moved. The exact test of all particles took 21 % of a
        flushing-3d step (measured with py-spy)."""
        if self._x_prev is None or len(x) != len(self._x_prev):
            return self.penetrations(x, dx)
        idx = _crossing_candidates(x, self._x_prev, self.zeta, self._held, 0.25 * dx, self.R,
                                   self._period)
        return idx[self.penetrations(x[idx], dx)]
