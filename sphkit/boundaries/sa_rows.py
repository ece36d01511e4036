"""The wall integrals of every fluid particle near a semi-analytic wall (numba).

Per row i: the elements within the support radius R (an
:class:`~sphkit.boundaries.wall_distance.ElementGrid` finds the candidates), the signed
distance zeta_i to the nearest element, its velocity u_w and the unit gradient n_zeta of
zeta; then the integrals over V', the part of the support beyond the elements, into the
rate fields (:mod:`sphkit.fields`):

    Omega = int W [-],  G = int grad W = -grad_i Omega [1/m],
    M = int (x - x_i) (x) grad W [-],  L = int W'/r [1/m2],
    TL = sum_e L_e n_e n_e^T,  TLn = sum_e L_n,e n_e n_e^T [1/m2],
    KB = sum_e K3_e min(u_n,e, 0)^2 n_e [1/(m s2)],  KG = sum_e K3_e |min(u_n,e, 0)| [1/(m2 s)]

with K3 = int_V' (n . r_hat)^3 W'/r^2 (:mod:`sphkit.boundaries.sa_beta`), u_n,e the normal
velocity relative to element e. On flat walls (solids apart, or 3D right-angled edges)
they are sums of tables (:mod:`sphkit.boundaries.sa_planes`), elsewhere the
``order``-point Gauss-Legendre angular quadrature of :mod:`sphkit.boundaries.sa_integrals`
(radial parts exact).

The dimension is chosen while numba types the functions, not at run time: the 2D
geometry has ``T = None`` (:func:`~sphkit.boundaries.wall_distance.element_arrays`),
``if T is None`` branches are pruned before typing and :func:`_quadrature` is an
overload on the type of ``T``, so a run compiles only its own dimension's code.
"""
from __future__ import annotations

import numba
import numpy as np
from numba import prange, types
from numba.extending import overload

from . import wall_distance as wd
from .sa_integrals import sa_elements_2d, sa_elements_3d
from .sa_planes import MAX_PLANES, _plane_row, _plane_value, _separate_planes_into
from .sa_wedge import wedge_values


@numba.njit(cache=True)
def _near_elements_into(x, i, geom_A, geom_B, geom_T, PN, dim, lo, inv, dims, off, idx, R, buf):
    """The elements within R of particle i into buf[:m] (buf at least as long as the
    longest cell list); returns m, the signed distance to the nearest element and its
    index (-1 if none)."""
    c = wd.cell_of(x, i, lo, inv, dims)
    if c < 0:
        return 0, np.inf, -1
    m = 0
    best = np.inf
    near = np.inf
    nearest = -1
    for jj in range(off[c], off[c + 1]):
        e = idx[jj]
        d, s = wd.closest(x, i, geom_A, geom_B, geom_T, PN, e)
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
def _add_flat_plane(i, e, zeta, weight, s, v, V, N, tab, R, om, G, M, L, TL, TLn, KB, KG):
    """weight x the infinite-plane integrals of element e's plane at distance zeta, for a
    row whose smoothing length is h_i = h/s (the table's h: columns scale as s^0, s, s^2,
    s^2, s^0, s^0, s^3 at zeta s, the kernel being W(r, h) = f(r/h)/h^D)."""
    dim = N.shape[1]
    k, w = _plane_row(tab, zeta * s, R)
    s2 = s * s
    r0 = (1.0 - w) * tab[k, 0] + w * tab[k + 1, 0]
    r1 = ((1.0 - w) * tab[k, 1] + w * tab[k + 1, 1]) * s
    r2 = ((1.0 - w) * tab[k, 2] + w * tab[k + 1, 2]) * s2
    r3 = ((1.0 - w) * tab[k, 3] + w * tab[k + 1, 3]) * s2
    r4 = (1.0 - w) * tab[k, 4] + w * tab[k + 1, 4]
    r5 = (1.0 - w) * tab[k, 5] + w * tab[k + 1, 5]
    r6 = ((1.0 - w) * tab[k, 6] + w * tab[k + 1, 6]) * (s2 * s)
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
def _add_wedge_plane(i, ea, eb, sa, sb, s, v, V, N, tab, wedge, R, vals, om, G, M, L, TL, TLn,
                     KB, KG):
    """Plane a's share at a right-angled edge with plane b (sa_wedge), in the frame
    (n_a, n_b, t = n_a x n_b); its beta term as the quadrature path takes it. h_i = h/s
    as in :func:`_add_flat_plane` (columns 1-2 scale as s, 3-4 as s^2)."""
    sa = sa * s
    sb = sb * s
    wedge_values(wedge, sa, sb, R, vals)
    for c in range(1, 5):
        vals[c] *= s if c < 3 else s * s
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
    _add_beta(i, v, V, N, ea, vals[4] * _plane_value(tab, sa, R, 7) * s, KB, KG)


def _quadrature(x, i, h, kid, A, B, T, N, elems, order):
    """The quadrature rows (sphkit.boundaries.sa_integrals, ROW_2D / ROW_3D layout) of
    row i of x against the elements ``elems``: :func:`sa_elements_2d` if ``T`` is None
    (2D geometry, :func:`~sphkit.boundaries.wall_distance.element_arrays`), else
    :func:`sa_elements_3d`."""
    if T is None:
        out = np.zeros((len(elems), 8))
        sa_elements_2d(x[i, 0], x[i, 1], h, kid, A, B, N, elems, True, order, out)
    else:
        out = np.zeros((len(elems), 12))
        sa_elements_3d(x[i, 0], x[i, 1], x[i, 2], h, kid, T, N, elems, True, order, out)
    return out


@overload(_quadrature)
def _quadrature_by_dimension(x, i, h, kid, A, B, T, N, elems, order):
    """numba: the 2D or the 3D quadrature chosen from the type of ``T`` while typing, so a
    run compiles only its own dimension's quadrature (a run-time ``if`` would compile both:
    each is several seconds of compilation)."""
    # exits = np.bool_(True): a bool typed as the Python wrappers pass it
    # (sa_integrals.polyline_integrals, used by the set-up's plane table); a literal True
    # would be typed Literal[bool] and compile a second copy of the whole quadrature.
    if isinstance(T, types.NoneType):
        def impl(x, i, h, kid, A, B, T, N, elems, order):
            out = np.zeros((len(elems), 8))
            sa_elements_2d(x[i, 0], x[i, 1], h, kid, A, B, N, elems, np.bool_(True), order, out)
            return out
    else:
        def impl(x, i, h, kid, A, B, T, N, elems, order):
            out = np.zeros((len(elems), 12))
            sa_elements_3d(x[i, 0], x[i, 1], x[i, 2], h, kid, T, N, elems, np.bool_(True), order,
                           out)
            return out
    return impl


@numba.njit(cache=True)
def _integrals_row(i, x, v, A, B, T, N, PN, lo, inv, dims, off, idx, h, s, kid, R, order,
                   group, open_edge, tab, wedge, V, om, G, M, L, TL, TLn, zeta, uw, KB, KG, nz,
                   work, iwork, partners):
    """The integrals of row i, whose smoothing length is h (support R); the tables are
    built for h s (s = 1 with one h for all rows). Work arrays of the calling thread (no
    allocation per row on the tabulated path): work (2 MAX_PLANES + 1, 4) floats (planes,
    others, zetas), iwork (2, MAX_PLANES + max(longest cell list, 2 MAX_PLANES)) integers
    (near elements; firsts and the per-plane elements), partners (MAX_PLANES, 2) integers."""
    dim = x.shape[1]
    R_tab = R * s
    _clear_row(i, om, G, M, L, TL, TLn, zeta, uw, KB, KG, nz)
    m, zeta[i], nearest = _near_elements_into(x, i, A, B, T, PN, dim, lo, inv, dims, off, idx, R,
                                              iwork[0])
    elems = iwork[0, :m]
    for a in range(dim):
        uw[i, a] = V[nearest, a] if nearest >= 0 else 0.0
        nz[i, a] = 0.0
    if nearest >= 0:
        wd.distance_gradient(x, i, A, B, T, PN, nearest, nz[i])
    if m == 0:
        return
    zetas = work[2 * MAX_PLANES]
    firsts = iwork[1, :MAX_PLANES]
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
                _add_flat_plane(i, e, zetas[q], 1.0, s, v, V, N, tab, R_tab, om, G, M, L, TL, TLn,
                                KB, KG)
                continue
            if T is None:               # 2D: never (no partners); the edge code below is
                continue                # then pruned before typing, so 2D does not compile it
            for k in range(2):          # right-angled edges (sa_wedge)
                p = partners[q, k]
                if p >= 0:
                    _add_wedge_plane(i, e, firsts[p], zetas[q], zetas[p], s, v, V, N, tab,
                                     wedge, R_tab, vals, om, G, M, L, TL, TLn, KB, KG)
            if partners[q, 1] >= 0:     # a strip: half-plane + half-plane - plane
                _add_flat_plane(i, e, zetas[q], -1.0, s, v, V, N, tab, R_tab, om, G, M, L, TL, TLn,
                                KB, KG)
        return
    out = _quadrature(x, i, h, kid, A, B, T, N, elems, order)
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
            ze += (x[i, a] - (A[e, a] if T is None else T[e, 0, a])) * N[e, a]
        if 0.0 <= ze < R:
            _add_beta(i, v, V, N, e, lapn * _plane_value(tab, ze * s, R_tab, 7) * s, KB, KG)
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


@numba.njit(cache=True)
def _clear_row(i, om, G, M, L, TL, TLn, zeta, uw, KB, KG, nz):
    """Row i without wall terms: omega = 0, zeta = inf, every other field 0. (Loops, not
    slice assignments: inside a prange body each slice assignment becomes a nested parfor,
    seconds of compilation each.)"""
    dim = G.shape[1]
    om[i] = 0.0
    L[i] = 0.0
    zeta[i] = np.inf
    KG[i] = 0.0
    for a in range(dim):
        G[i, a] = 0.0
        uw[i, a] = 0.0
        KB[i, a] = 0.0
        nz[i, a] = 0.0
        for b in range(dim):
            M[i, a, b] = 0.0
            TL[i, a, b] = 0.0
            TLn[i, a, b] = 0.0


@numba.njit(parallel=True, cache=True)
def _integrals(n, x, v, held, A, B, T, N, PN, lo, inv, dims, off, idx, h, hs, kid, R, order,
               group, open_edge, tab, wedge, V, out, chunks):
    """Integrals of every fluid particle into the rate fields of ``out`` (a
    :class:`~sphkit.fields.Rates`), with the tables' h and support R (``hs`` None), or
    with h_i = hs[i] and R_i = R hs[i]/h (per-particle h; the ``hs is not None`` branch
    is pruned before typing when hs is None, so a fixed-h plan compiles without it). The
    skipped rows (``held``: bed grains and drained particles, SemiAnalyticRuntime.run)
    and those whose grid cell lists no element get zeros (omega = 0: no wall terms;
    zeta = inf). The rows are dealt to ``chunks`` strided sets, each with its own work
    arrays."""
    # bound once, outside the parallel loop (stores through the named tuple inside a
    # prange body are not reliable in numba)
    om, G, M, L, TL, TLn = out.om, out.G, out.M, out.L, out.TL, out.TLn
    zeta, uw, KB, KG, nz = out.zeta, out.uw, out.KB, out.KG, out.nz
    longest = 1
    for c in range(off.shape[0] - 1):
        longest = max(longest, off[c + 1] - off[c])
    chunks = min(n, chunks)
    for chunk in prange(chunks):
        work = np.empty((2 * MAX_PLANES + 1, 4))          # planes, others; zetas (last row)
        iwork = np.empty((2, MAX_PLANES + max(longest, 2 * MAX_PLANES)), dtype=np.int64)
        partners = np.empty((MAX_PLANES, 2), dtype=np.int64)
        # strided: the rows near walls are spread over all chunks (in contiguous blocks
        # the rows near a wall, which hold all the work, would fall to few threads)
        for i in range(chunk, n, chunks):
            c = wd.cell_of(x, i, lo, inv, dims)
            if held[i] or c < 0 or off[c + 1] == off[c]:       # held, or no element near
                if om[i] == 0.0 and zeta[i] == np.inf:
                    continue        # cleared before (only this loop writes these rows)
                _clear_row(i, om, G, M, L, TL, TLn, zeta, uw, KB, KG, nz)
                continue
            hi, s, Ri = h, 1.0, R
            if hs is not None:
                hi = hs[i]
                s = h / hi
                Ri = R * (hi / h)
            _integrals_row(i, x, v, A, B, T, N, PN, lo, inv, dims, off, idx, hi, s, kid, Ri,
                           order, group, open_edge, tab, wedge, V, om, G, M, L, TL, TLn, zeta,
                           uw, KB, KG, nz, work, iwork, partners)

