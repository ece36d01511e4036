"""Water-sediment interface by columns, grain states and the bed pressure (numba).

Columns (paper sec. 2.3; SPHERA ``CalcVarLength``, reference/sediment_model.md 1): the
horizontal plane is cut into columns of side w = 2h (2D: intervals along x; 3D: squares
in x-y) from the domain's lower corner. Each step every column stores

* its highest *bed* grain (state HIDDEN or EXPOSED): the bed top z_top(c) [m];
* its lowest *fluid* particle above the bed top (a liquid particle or an eroded grain):
  the reference b(c) for the bed pressure;
* its highest fluid particle (the free surface, for the output profile).

States (int32; sediment_model.md 2, steps B and E):

    FLUID   = -1  particles of other phases (not sediment)
    HIDDEN  =  0  bed grain more than tol below z_top(c) (tol = 2h in 2D, 4h in 3D), or
                  with no liquid neighbour above it within 2h: part of the boundary
    EXPOSED =  1  bed grain within tol of the bed top with a liquid partner b above it
                  within 2h: the erosion model tests it against the shear of b
    ERODED  =  2  mobile grain: a very viscous fluid in the balance equations
    DRAINED =  3  any particle drained by an outlet (sphkit.outlets): ignored here

The partner b of a bed grain (``partner``) is its closest *liquid* neighbour within 2h
lying above it (z_b > z_i). An eroded grain gets a partner only when it touches the bed (a
bed grain within 2h), so that re-deposition is tested: its closest liquid neighbour
above, or failing that its closest eroded neighbour above (step E: pure fluid preferred).
NO_PARTNER (-1) means "not tested", DEPOSIT (-2) an eroded grain on the bed with no
fluid above it (SPHERA deposits it).

Decision (differs from SPHERA, which also lets a mobile grain above expose a fixed one):
a bed grain covered by eroded grains is hidden ("under other grains"). With SPHERA's
choice the partner's viscosity (750 Pa s) makes the log law's viscous-sublayer shear
mu U / z exceed the critical shear (~0.13 Pa) at any speed above ~4 um/s, so the grain
under a just-eroded grain would erode in the same step and the bed would go layer by
layer within a few steps.

Bed pressure (paper eq. 13 with the water part taken from the fluid resting on the bed;
README "Sediment"; SPHERA doc eq. 4.55, reference/sediment_model.md section 2): for a bed
grain at height z in column c,

    p = p_b + rho_b g (z_b - z_s) + 1/2 rho_b |u_b|^2 + rho_sat g (z_s - z)       [Pa]

(b = b(c), g = -g_z, z_s = z_top + dx/2 the bed surface, half a spacing above the top
grain's centre, u_b [m/s] the velocity of b; without a fluid in the column
p = rho_sat g (z_s - z)). b is never a prescribed particle (an outlet's buffer, whose
velocity is imposed: its pressure answers that motion, in flushing-2d -89 to +61 kPa at
the opening's buffer grains, which then set the pressure of the whole column beside the
wall); a column without its own b takes the nearest column's (column_references). The velocity term is SPHERA's 1/2 rho_b |u_b - u_0|^2 with the
grain at rest (u_0 = 0): the dynamic pressure of the fluid above the bed brought to rest
on it (Bernoulli along the streamline from b to the stagnant bed). For a bed at rest
under still water p_b + rho_b g (z_b - z_top) = rho_w g h_w and u_b = 0, which is eq. 13
as README "Sediment" states it.
The interface normal n(c) points out of the bed: n ~ (-dz_top/dx, [-dz_top/dy,] 1) by
differences of the bed tops of the neighbouring columns.
"""
from __future__ import annotations

import math

import numba
import numpy as np

FLUID, HIDDEN, EXPOSED, ERODED, DRAINED = -1, 0, 1, 2, 3
STATE_NAMES = {FLUID: "fluid", HIDDEN: "hidden", EXPOSED: "exposed", ERODED: "eroded",
               DRAINED: "drained"}
NO_PARTNER, DEPOSIT = -1, -2


@numba.njit(cache=True)
def column_index(x, lo, inv_w, ncol, n, col):
    """col[i] = the column of particle i < n (clamped to the grid); lo [m], inv_w [1/m]."""
    dim = x.shape[1]
    for i in range(n):
        cx = int(math.floor((x[i, 0] - lo[0]) * inv_w))
        cx = min(max(cx, 0), ncol[0] - 1)
        if dim == 3:
            cy = int(math.floor((x[i, 1] - lo[1]) * inv_w))
            cy = min(max(cy, 0), ncol[1] - 1)
            cx += ncol[0] * cy
        col[i] = cx


@numba.njit(cache=True)
def column_extremes(x, state, col, n, top_bed, low_fluid, top_fluid):
    """Per column: z of the highest bed grain (-inf if none), index of the lowest fluid
    particle above it (-1 if none; above everything if the column has no bed) and z of
    the highest fluid particle (-inf if none)."""
    dim = x.shape[1]
    top_bed[:] = -np.inf
    top_fluid[:] = -np.inf
    low_fluid[:] = -1
    for i in range(n):
        s = state[i]
        if s == HIDDEN or s == EXPOSED:
            if x[i, dim - 1] > top_bed[col[i]]:
                top_bed[col[i]] = x[i, dim - 1]
    for i in range(n):
        s = state[i]
        if s == FLUID or s == ERODED:
            c = col[i]
            z = x[i, dim - 1]
            if z > top_fluid[c]:
                top_fluid[c] = z
            if z >= top_bed[c]:
                b = low_fluid[c]
                if b < 0 or z < x[b, dim - 1]:
                    low_fluid[c] = i


@numba.njit(cache=True)
def column_references(x, state, col, n, top_bed, skip, ncol, low_fluid):
    """The bed pressure's reference b(c) of each column among the rows not ``skip``ped
    (prescribed rows: an outlet's buffer, whose velocity is imposed, so that its pressure
    answers the imposed motion, not the water above the bed): the lowest such fluid particle
    above the bed top; a column with a bed and none of its own takes that of the nearest
    column along x (the same y row in 3D) that has one; failing both, low_fluid[c] is left
    as column_extremes found it."""
    dim = x.shape[1]
    nc = top_bed.shape[0]
    ref = np.full(nc, -1, dtype=np.int64)
    for i in range(n):
        s = state[i]
        if skip[i] or not (s == FLUID or s == ERODED):
            continue
        c = col[i]
        z = x[i, dim - 1]
        if z >= top_bed[c] and (ref[c] < 0 or z < x[ref[c], dim - 1]):
            ref[c] = i
    nx = ncol[0]
    for c in range(nc):
        if ref[c] >= 0:
            low_fluid[c] = ref[c]
            continue
        if not top_bed[c] > -np.inf:
            continue
        cx = c % nx
        for k in range(1, nx):
            lo, hi = cx - k, cx + k
            if lo >= 0 and ref[c - k] >= 0:
                low_fluid[c] = ref[c - k]
                break
            if hi < nx and ref[c + k] >= 0:
                low_fluid[c] = ref[c + k]
                break


@numba.njit(cache=True)
def column_normals(top_bed, ncol, inv_w, normals):
    """Unit interface normals (ncells, D) from central (or one-sided) differences of the
    bed tops of the neighbouring columns; vertical where the slope is unknown."""
    dim = normals.shape[1]
    nx = ncol[0]
    ny = ncol[1] if dim == 3 else 1
    for c in range(top_bed.shape[0]):
        cx = c % nx
        cy = c // nx
        gx = _slope(top_bed, c, cx, nx, 1, inv_w)
        gy = _slope(top_bed, c, cy, ny, nx, inv_w) if dim == 3 else 0.0
        norm = math.sqrt(1.0 + gx * gx + gy * gy)
        normals[c, 0] = -gx / norm
        if dim == 3:
            normals[c, 1] = -gy / norm
        normals[c, dim - 1] = 1.0 / norm


@numba.njit(cache=True)
def _slope(top, c, k, nk, stride, inv_w):
    if not top[c] > -np.inf:
        return 0.0
    lo_ok = k > 0 and top[c - stride] > -np.inf
    hi_ok = k < nk - 1 and top[c + stride] > -np.inf
    if lo_ok and hi_ok:
        return 0.5 * (top[c + stride] - top[c - stride]) * inv_w
    if hi_ok:
        return (top[c + stride] - top[c]) * inv_w
    if lo_ok:
        return (top[c] - top[c - stride]) * inv_w
    return 0.0


@numba.njit(cache=True)
def classify(x, state, col, top_bed, sediment, n, off, idx, r_contact, tol, new_state, partner):
    """New states of the sediment particles (``sediment[i]`` True) and their partners
    (module docstring). Reads ``state`` (previous states), writes ``new_state`` and
    ``partner`` for row i only (gather)."""
    dim = x.shape[1]
    r2 = r_contact * r_contact
    for i in range(n):
        s = state[i]
        if not sediment[i] or s == DRAINED:
            new_state[i] = s
            partner[i] = NO_PARTNER
            continue
        bed = s == HIDDEN or s == EXPOSED
        zi = x[i, dim - 1]
        if bed and zi < top_bed[col[i]] - tol:
            new_state[i] = HIDDEN
            partner[i] = NO_PARTNER
            continue
        best_l, d_l, best_e, d_e = -1, np.inf, -1, np.inf
        touches_bed = False
        for jj in range(off[i], off[i + 1]):
            j = idx[jj]
            if j >= n:
                continue                       # wall particles
            d2 = 0.0
            for a in range(dim):
                d = x[j, a] - x[i, a]
                d2 += d * d
            if d2 >= r2:
                continue
            sj = state[j]
            if sj == HIDDEN or sj == EXPOSED:
                touches_bed = True
                continue
            if not x[j, dim - 1] > zi:
                continue
            if sj == FLUID:
                if d2 < d_l:
                    best_l, d_l = j, d2
            elif sj == ERODED and d2 < d_e:
                best_e, d_e = j, d2
        if bed:
            # only a liquid partner exposes a bed grain: a grain under eroded grains is
            # covered (hidden), see the module docstring
            new_state[i] = EXPOSED if best_l >= 0 else HIDDEN
            partner[i] = best_l if best_l >= 0 else NO_PARTNER
            continue
        b = best_l if best_l >= 0 else best_e
        new_state[i] = ERODED
        if not touches_bed:
            partner[i] = NO_PARTNER
        else:
            partner[i] = b if b >= 0 else DEPOSIT


@numba.njit(cache=True)
def bed_pressure(x, v, p, rho, state, col, top_bed, low_fluid, n, g, rho_sat, half, out):
    """out[i] = the bed pressure of every bed grain i (module docstring) [Pa]; v [m/s]
    the velocities; rho_sat per particle [kg/m^3]; g >= 0 the downward gravity [m/s^2];
    the bed surface is ``half`` = dx/2 [m] above the top grain's centre (a lattice bed)."""
    dim = x.shape[1]
    for i in range(n):
        s = state[i]
        if not (s == HIDDEN or s == EXPOSED):
            continue
        c = col[i]
        zt = top_bed[c] + half
        pw = 0.0
        b = low_fluid[c]
        if b >= 0:
            u2 = 0.0
            for a in range(dim):
                u2 += v[b, a] * v[b, a]
            pw = p[b] + rho[b] * g * (x[b, dim - 1] - zt) + 0.5 * rho[b] * u2
        out[i] = pw + rho_sat[i] * g * (zt - x[i, dim - 1])


def __getattr__(name):
    """``erosion_test``: the erosion test loop of the default model (the scene's default,
    :data:`sphkit.erosion.base.DEFAULT_MODEL`), signature of
    :func:`sphkit.erosion.criterion.erosion_test_for`."""
    if name == "erosion_test":
        from .base import DEFAULT_MODEL, model_class
        from .criterion import erosion_test_for
        return erosion_test_for(model_class(DEFAULT_MODEL))
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
