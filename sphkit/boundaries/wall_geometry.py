"""Wall geometry for semi-analytic walls: flat element arrays, a spatial index, checks.

A wall is a set of elements with unit normals pointing **into the fluid**:

- 2D: segments A-B (``(n, 2)`` arrays), from a polyline (the fluid lies to the left of the
  direction of travel, SPHERA's convention), a tank box, or a 2D path file trimesh reads
  (DXF, SVG);
- 3D: triangles ``T`` (``(n, 3, 3)``), from a tank box or a mesh file trimesh reads (STL,
  OBJ, PLY).

Checks at load: degenerate elements are removed with a notice; a mesh whose faces are not
consistently wound is repaired by trimesh, or refused; an open mesh (boundary edges) is
refused unless the scene says ``allow_open = true``; a closed polyline or mesh is oriented
so that its normals point into the fluid (inside it, unless the scene says
``fluid_inside = false``), reversed with a notice when they do not; fluid particles that
start behind a wall are an error (:func:`check_orientation`).

:class:`ElementGrid` is a uniform grid of cells of the support radius R; each cell lists
every element whose R-dilated bounding box overlaps it, so a particle finds all elements
within R of it by reading one cell: near-wall work scales with the particles near walls,
not with particles x elements.

Signed distances use pseudo-normals at vertices and edges (Baerentzen & Aanaes 2005, IEEE
TVCG 11(3):243-253): the sign of (x - c) . n_pseudo, c the closest point, is exact for
closed, consistently oriented walls.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numba
import numpy as np

from ..vec import add, dot, scale, sub

from ..scene.errors import SceneError


class WallGeometryError(SceneError):
    """Invalid wall geometry (the message names the file or key and what was expected)."""


@dataclass(eq=False)
class WallGeometry:
    """Elements of one wall description, normals into the fluid.

    2D: ``A``, ``B`` (n, 2) segment ends, ``N`` (n, 2) unit normals, ``PN`` (n, 2, 2)
    pseudo-normals at (A, B). 3D: ``T`` (n, 3, 3) vertices, ``N`` (n, 3), ``PN`` (n, 7, 3)
    pseudo-normals of (3 vertices, 3 edges v0v1, v1v2, v2v0, face).
    ``group``: elements on the same line/plane (same normal and offset) share a group id;
    ``open_edge`` (n, 2) ends / (n, 3) edges v0v1, v1v2, v2v0 not shared with another element
    of the group: where a coplanar wall ends (a corner or a hole).
    """

    dim: int
    N: np.ndarray
    A: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    B: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    T: np.ndarray = field(default_factory=lambda: np.zeros((0, 3, 3)))
    PN: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 2)))
    V: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))   # element velocity [m/s]
    group: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    open_edge: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.bool_))
    source: str = ""
    notices: list = field(default_factory=list)

    @property
    def n_elements(self) -> int:
        return len(self.N)

    def vertices(self) -> np.ndarray:
        return np.vstack([self.A, self.B]) if self.dim == 2 else self.T.reshape(-1, 3)

    def polylines(self) -> list[np.ndarray]:
        """2D: chains of consecutive segments as point arrays (for drawing)."""
        out, cur = [], [self.A[0], self.B[0]] if len(self.A) else []
        for k in range(1, len(self.A)):
            if np.allclose(self.A[k], cur[-1]):
                cur.append(self.B[k])
            else:
                out.append(np.array(cur))
                cur = [self.A[k], self.B[k]]
        if cur:
            out.append(np.array(cur))
        return out


# ---- constructors ------------------------------------------------------------------
def segments(A, B, source="", notices=None, V=None) -> WallGeometry:
    """2D wall from segment ends (and optional tangential velocities V [m/s]); drops
    zero-length segments (with a notice)."""
    A = np.asarray(A, dtype=np.float64).reshape(-1, 2)
    B = np.asarray(B, dtype=np.float64).reshape(-1, 2)
    V = np.zeros_like(A) if V is None else np.asarray(V, dtype=np.float64).reshape(-1, 2)
    notices = list(notices or [])
    ln = np.linalg.norm(B - A, axis=1)
    keep = ln > 1e-12 * max(1.0, float(np.abs(np.vstack([A, B])).max(initial=0.0)))
    if not keep.all():
        notices.append(f"{source}: removed {int((~keep).sum())} zero-length wall segment(s)")
        A, B, V, ln = A[keep], B[keep], V[keep], ln[keep]
    if len(A) == 0:
        raise WallGeometryError(f"{source}: expected at least one wall segment of non-zero length")
    t = (B - A) / ln[:, None]
    N = np.stack([-t[:, 1], t[:, 0]], axis=1)
    PN = np.repeat(N[:, None, :], 2, axis=1).copy()
    # Vertex pseudo-normals: sum of the normals of the segments sharing the vertex.
    ends = np.vstack([A, B])
    key = {tuple(np.round(p, 12)): [] for p in ends}
    for k in range(len(A)):
        key[tuple(np.round(A[k], 12))].append((k, 0))
        key[tuple(np.round(B[k], 12))].append((k, 1))
    for users in key.values():
        s = sum(N[k] for k, _ in users)
        nrm = np.linalg.norm(s)
        if nrm > 0:
            for k, e in users:
                PN[k, e] = s / nrm
    group = _plane_groups(N, np.sum(N * A, axis=1))
    open_edge = _open_edges(group, [[A[k], B[k]] for k in range(len(A))], closed=False)
    return WallGeometry(dim=2, A=A, B=B, N=N, PN=PN, V=V, group=group, open_edge=open_edge,
                        source=source, notices=notices)


def _plane_groups(N, offset):
    """Group id per element: same unit normal and offset n . x (to 1e-9 relative)."""
    scale = max(1.0, float(np.abs(offset).max(initial=0.0)))
    keys = np.round(np.column_stack([N, offset / scale]), 9)
    _, group = np.unique(keys, axis=0, return_inverse=True)
    return group.reshape(-1).astype(np.int64)


def _open_edges(group, verts, closed):
    """2D (closed=False): an end is open unless another segment of the group shares it.
    3D (closed=True, triangles): an edge is open unless another triangle of the group
    shares it."""
    def key(p):
        return tuple(np.round(p, 10))
    count: dict = {}
    ends = []
    for k, vs in enumerate(verts):
        if closed:
            items = [tuple(sorted((key(vs[c]), key(vs[(c + 1) % 3])))) for c in range(3)]
        else:
            items = [key(v) for v in vs]
        ends.append(items)
        for it in items:
            count[(group[k], it)] = count.get((group[k], it), 0) + 1
    return np.array([[count[(group[k], it)] < 2 for it in items] for k, items in enumerate(ends)],
                    dtype=np.bool_).reshape(len(verts), -1)


def polyline(points, closed=False, source="", fluid_inside=True) -> WallGeometry:
    """Segments of a polyline, fluid to the left of the direction of travel. A closed
    polyline is oriented counter-clockwise if the fluid is inside it (clockwise if
    outside), reversed with a notice when it is not."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 2:
        raise WallGeometryError(f"{source}: expected a list of at least 2 points [x, y], got shape {p.shape}")
    notices = []
    if closed:
        area = 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])
        if (area < 0) == fluid_inside:
            p = p[::-1]
            notices.append(f"{source}: the closed polyline ran {'clockwise' if fluid_inside else 'counter-clockwise'}"
                           f" with the fluid {'inside' if fluid_inside else 'outside'}; reversed it")
        p = np.vstack([p, p[:1]])
    return segments(p[:-1], p[1:], source, notices)


def triangles(T, source="", notices=None) -> WallGeometry:
    """3D wall from triangles (vertex order: normal = (v1-v0) x (v2-v0), into the fluid)."""
    T = np.asarray(T, dtype=np.float64).reshape(-1, 3, 3)
    notices = list(notices or [])
    g = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
    area2 = np.linalg.norm(g, axis=1)
    scale = max(1.0, float(np.abs(T).max(initial=0.0)))
    keep = area2 > 1e-12 * scale**2
    if not keep.all():
        notices.append(f"{source}: removed {int((~keep).sum())} degenerate (zero-area) triangle(s)")
        T, g, area2 = T[keep], g[keep], area2[keep]
    if len(T) == 0:
        raise WallGeometryError(f"{source}: expected at least one triangle of non-zero area")
    N = g / area2[:, None]
    group = _plane_groups(N, np.sum(N * T[:, 0], axis=1))
    open_edge = _open_edges(group, list(T), closed=True)
    return WallGeometry(dim=3, T=T, N=N, PN=_pseudo_normals_3d(T, N), V=np.zeros((len(T), 3)),
                        group=group, open_edge=open_edge, source=source, notices=notices)


def _pseudo_normals_3d(T, N):
    """Angle-weighted vertex normals, edge normals (sum of the two faces), face normals."""
    verts, inv = np.unique(np.round(T.reshape(-1, 3), 12), axis=0, return_inverse=True)
    inv = inv.reshape(-1, 3)
    vn = np.zeros((len(verts), 3))
    for c in range(3):
        a = T[:, (c + 1) % 3] - T[:, c]
        b = T[:, (c + 2) % 3] - T[:, c]
        cosang = np.sum(a * b, 1) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
        ang = np.arccos(np.clip(cosang, -1.0, 1.0))
        np.add.at(vn, inv[:, c], ang[:, None] * N)
    vn /= np.maximum(np.linalg.norm(vn, axis=1, keepdims=True), 1e-300)
    en: dict[tuple[int, int], np.ndarray] = {}
    for k in range(len(T)):
        for c in range(3):
            e = tuple(sorted((inv[k, c], inv[k, (c + 1) % 3])))
            en[e] = en.get(e, 0.0) + N[k]
    PN = np.zeros((len(T), 7, 3))
    for k in range(len(T)):
        for c in range(3):
            PN[k, c] = vn[inv[k, c]]
            e = en[tuple(sorted((inv[k, c], inv[k, (c + 1) % 3])))]
            PN[k, 3 + c] = e / max(np.linalg.norm(e), 1e-300)
        PN[k, 6] = N[k]
    return PN


def box(lower, upper, open_top=True, source="tank box", periodic=(), velocity=(),
        extend=0.0) -> WallGeometry:
    """The walls of a tank box whose interior holds the fluid (upper side of the last axis
    left open if ``open_top``). 2D only: no walls along ``periodic`` axes, the others
    extended by ``extend`` [m] beyond the period (so that a particle near the seam sees the
    wall continue); ``velocity``: (side, vector) pairs ("x_lower", "y_upper", ...) of
    sliding sides [m/s]."""
    lo, up = np.asarray(lower, float), np.asarray(upper, float)
    periodic = tuple(periodic) or (False,) * len(lo)
    if len(lo) == 2:
        (x0, y0), (x1, y1) = lo, up
        ex = extend if periodic[0] else 0.0
        ey = extend if periodic[1] else 0.0
        sides = {"y_lower": ((x0 - ex, y0), (x1 + ex, y0)), "x_upper": ((x1, y0 - ey), (x1, y1 + ey)),
                 "y_upper": ((x1 + ex, y1), (x0 - ex, y1)), "x_lower": ((x0, y1 + ey), (x0, y0 - ey))}
        keep = [k for k in ("x_lower", "y_lower", "x_upper", "y_upper")
                if not periodic["xy".index(k[0])] and not (k == "y_upper" and open_top)]
        vel = dict(velocity)
        A = [sides[k][0] for k in keep]
        B = [sides[k][1] for k in keep]
        V = [vel.get(k, (0.0, 0.0)) for k in keep]
        return segments(A, B, source, V=V)
    if any(periodic) or velocity:
        raise WallGeometryError(f"{source}: periodic axes and sliding sides of semi-analytic "
                                f"walls are 2D only")
    x0, y0, z0 = lo
    x1, y1, z1 = up
    v = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                  [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]])
    quads = [(0, 1, 2, 3), (0, 4, 5, 1), (1, 5, 6, 2), (2, 6, 7, 3), (3, 7, 4, 0)]
    if not open_top:
        quads.append((4, 7, 6, 5))
    tris = []
    for a, b, c_, d in quads:       # each quad wound so its normal points inside
        tris += [(a, b, c_), (a, c_, d)]
    return triangles(v[np.array(tris)], source)


def load_file(path, dim: int, *, allow_open: bool = False, fluid_inside: bool = True) -> WallGeometry:
    """A 2D path (DXF, SVG, ...) or 3D mesh (STL, OBJ, PLY, ...) read with trimesh."""
    import trimesh

    path = Path(path)
    src = str(path)
    if not path.exists():
        raise WallGeometryError(f"{src}: wall geometry file not found")
    try:
        if dim == 2:
            geom = trimesh.load_path(str(path))
        else:
            geom = trimesh.load(str(path), force="mesh", process=False)
    except Exception as err:  # trimesh raises many types; report them uniformly
        raise WallGeometryError(f"{src}: trimesh could not read it as a {dim}D "
                                f"{'path' if dim == 2 else 'mesh'}: {err}") from err
    if dim == 2:
        pts = []
        A, B = [], []
        for line in geom.discrete:
            line = np.asarray(line, float)[:, :2]
            pts.append(line)
            A.append(line[:-1])
            B.append(line[1:])
        if not A:
            raise WallGeometryError(f"{src}: expected at least one polyline in the 2D path file")
        return segments(np.vstack(A), np.vstack(B), src)
    return mesh_geometry(geom, src, allow_open=allow_open, fluid_inside=fluid_inside)


def mesh_geometry(mesh, source: str, *, allow_open: bool = False, fluid_inside: bool = True) -> WallGeometry:
    """Check and convert a trimesh.Trimesh (merges duplicate vertices first). A closed mesh
    is oriented so that its normals point into the fluid (inward if ``fluid_inside``),
    flipped with a notice when they do not; an open one is used as given."""
    notices = []
    mesh = mesh.copy()
    mesh.merge_vertices()
    if len(mesh.faces) == 0:
        raise WallGeometryError(f"{source}: expected a triangle mesh, found no faces")
    bad = ~mesh.nondegenerate_faces()
    if bad.any():
        notices.append(f"{source}: removed {int(bad.sum())} degenerate face(s)")
        mesh.update_faces(~bad)
    if not mesh.is_winding_consistent:
        import trimesh

        trimesh.repair.fix_winding(mesh)
        if not mesh.is_winding_consistent:
            raise WallGeometryError(f"{source}: faces are not consistently oriented and "
                                    f"trimesh could not repair the winding (non-manifold mesh?)")
        notices.append(f"{source}: face winding was inconsistent; repaired with trimesh.repair.fix_winding")
    if not mesh.is_watertight and not allow_open:
        import trimesh

        open_edges = len(trimesh.grouping.group_rows(mesh.edges_sorted, require_count=1))
        raise WallGeometryError(
            f"{source}: the mesh is open ({open_edges} boundary edges, not watertight): particles "
            f"could leave through the holes; close it, or set walls.allow_open = true if the "
            f"opening is intended (e.g. an open-top tank)")
    if mesh.is_watertight and (mesh.volume > 0) == fluid_inside:
        mesh.invert()
        notices.append(f"{source}: the normals pointed {'out of' if fluid_inside else 'into'} the closed "
                       f"mesh; flipped them to point into the fluid ({'inside' if fluid_inside else 'outside'})")
    return triangles(mesh.vertices[mesh.faces], source, notices)


def check_orientation(geom: WallGeometry, fluid_x: np.ndarray, support: float) -> None:
    """Raise if fluid particles start behind the wall (normals pointing away from them)."""
    if len(fluid_x) == 0:
        return
    grid = ElementGrid.build(geom, support)
    d = signed_distance(geom, grid, fluid_x)
    behind = np.flatnonzero(np.isfinite(d) & (d < 0))
    if len(behind):
        i = behind[0]
        raise WallGeometryError(
            f"{geom.source}: {len(behind)} fluid particles start behind the wall (first at "
            f"{fluid_x[i].tolist()}, {-d[i]:.3g} m behind it): the wall normals point away from "
            f"the fluid. 2D polylines: the fluid must lie to the left of the direction of travel "
            f"(reverse the points); meshes: flip the faces, or set walls.fluid_inside")


# ---- spatial index --------------------------------------------------------------------
@dataclass(eq=False)
class ElementGrid:
    """Cells of side ``cell`` over the elements' bounding box dilated by ``cell``; CSR
    lists ``offsets``/``index`` of the elements whose dilated bounding box meets a cell."""

    lo: np.ndarray
    cell: float
    dims: np.ndarray
    offsets: np.ndarray
    index: np.ndarray

    @classmethod
    def build(cls, geom: WallGeometry, radius: float) -> "ElementGrid":
        if geom.dim == 2:
            ends = np.stack([geom.A, geom.B], axis=1)
        else:
            ends = geom.T
        emin, emax = ends.min(axis=1) - radius, ends.max(axis=1) + radius
        lo = emin.min(axis=0)
        dims = np.maximum(1, np.ceil((emax.max(axis=0) - lo) / radius).astype(np.int64))
        if np.prod(dims.astype(float)) > 5e7:
            raise WallGeometryError(f"{geom.source}: the wall's bounding box is too large for its "
                                    f"support radius ({dims.tolist()} cells)")
        c0 = np.floor((emin - lo) / radius).astype(np.int64)
        c1 = np.minimum(np.floor((emax - lo) / radius).astype(np.int64), dims - 1)
        cells: list[list[int]] = [[] for _ in range(int(np.prod(dims)))]
        strides = np.cumprod(np.r_[1, dims[::-1][:-1]])[::-1]
        for e in range(len(emin)):
            ranges = [range(a, b + 1) for a, b in zip(c0[e], c1[e])]
            for c in np.array(np.meshgrid(*ranges, indexing="ij")).reshape(geom.dim, -1).T:
                cells[int(c @ strides)].append(e)
        offsets = np.zeros(len(cells) + 1, dtype=np.int64)
        offsets[1:] = np.cumsum([len(c) for c in cells])
        index = np.array([e for c in cells for e in c], dtype=np.int64)
        return cls(lo=lo.astype(np.float64), cell=float(radius), dims=dims, offsets=offsets, index=index)


@numba.njit(cache=True)
def cell_of(x, i, lo, inv_cell, dims):
    """Flat cell index of row i of x, or -1 outside the grid."""
    c = 0
    for d in range(x.shape[1]):
        k = int(math.floor((x[i, d] - lo[d]) * inv_cell))
        if k < 0 or k >= dims[d]:
            return -1
        c = c * dims[d] + k
    return c


@numba.njit(cache=True)
def _closest_point_segment(px, py, A, B, PN, e):
    """Closest point (cx, cy) of segment e to (px, py) and the (pseudo-)normal (nx, ny)
    there (not unit inside the segment)."""
    ax, ay = A[e, 0], A[e, 1]
    ex, ey = B[e, 0] - ax, B[e, 1] - ay
    t = ((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey)
    if t <= 0.0:
        return ax, ay, PN[e, 0, 0], PN[e, 0, 1]
    if t >= 1.0:
        return B[e, 0], B[e, 1], PN[e, 1, 0], PN[e, 1, 1]
    return ax + t * ex, ay + t * ey, -ey, ex


@numba.njit(cache=True)
def _closest_segment(px, py, A, B, PN, e):
    """(distance, signed distance by pseudo-normal) from (px, py) to segment e."""
    cx, cy, nx, ny = _closest_point_segment(px, py, A, B, PN, e)
    dx, dy = px - cx, py - cy
    dist = math.sqrt(dx * dx + dy * dy)
    s = dx * nx + dy * ny
    return dist, (dist if s >= 0.0 else -dist)


@numba.njit(cache=True)
def _closest_point_triangle(p, T, e):
    """Closest point q of triangle e to point p (3-tuple) and its feature k (0-2
    vertices, 3-5 edges, 6 face: the index into PN) (Ericson 2005, 5.1.5 regions).
    Tuples throughout: this runs for every particle and near element at every step."""
    a = (T[e, 0, 0], T[e, 0, 1], T[e, 0, 2])
    b = (T[e, 1, 0], T[e, 1, 1], T[e, 1, 2])
    c = (T[e, 2, 0], T[e, 2, 1], T[e, 2, 2])
    ab = sub(b, a)
    ac = sub(c, a)
    ap = sub(p, a)
    d1 = dot(ab, ap)
    d2 = dot(ac, ap)
    if d1 <= 0.0 and d2 <= 0.0:
        return a, 0
    bp = sub(p, b)
    d3 = dot(ab, bp)
    d4 = dot(ac, bp)
    if d3 >= 0.0 and d4 <= d3:
        return b, 1
    cp = sub(p, c)
    d5 = dot(ab, cp)
    d6 = dot(ac, cp)
    vc = d1 * d4 - d3 * d2
    vb = d5 * d2 - d1 * d6
    va = d3 * d6 - d5 * d4
    if d6 >= 0.0 and d5 <= d6:
        return c, 2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        return add(a, scale(d1 / (d1 - d3), ab)), 3
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        return add(a, scale(d2 / (d2 - d6), ac)), 5
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        return add(b, scale((d4 - d3) / ((d4 - d3) + (d5 - d6)), sub(c, b))), 4
    den = 1.0 / (va + vb + vc)
    return add(a, add(scale(vb * den, ab), scale(vc * den, ac))), 6


@numba.njit(cache=True)
def _closest_triangle(p, T, PN, e):
    """(distance, signed distance) from point p (3-tuple) to triangle e."""
    q, k = _closest_point_triangle(p, T, e)
    dv = sub(p, q)
    dist = math.sqrt(dot(dv, dv))
    s = dv[0] * PN[e, k, 0] + dv[1] * PN[e, k, 1] + dv[2] * PN[e, k, 2]
    return dist, (dist if s >= 0.0 else -dist)


@numba.njit(cache=True)
def closest(x, i, A, B, T, PN, e):
    """(distance, signed distance) from row i of x to element e (segment in 2D, triangle
    in 3D)."""
    if x.shape[1] == 2:
        return _closest_segment(x[i, 0], x[i, 1], A, B, PN, e)
    return _closest_triangle((x[i, 0], x[i, 1], x[i, 2]), T, PN, e)


@numba.njit(cache=True)
def distance_gradient(x, i, A, B, T, PN, e, out):
    """Unit gradient of the signed distance s to element e at row i of x, into out (D):
    sign(s) (x_i - q)/|x_i - q| with q the closest point, the (pseudo-)normal at q if x_i
    is on the element. It points into the fluid side."""
    dim = x.shape[1]
    if dim == 2:
        cx, cy, nx, ny = _closest_point_segment(x[i, 0], x[i, 1], A, B, PN, e)
        d0, d1, d2 = x[i, 0] - cx, x[i, 1] - cy, 0.0
        n0, n1, n2 = nx, ny, 0.0
    else:
        q, k = _closest_point_triangle((x[i, 0], x[i, 1], x[i, 2]), T, e)
        d0, d1, d2 = x[i, 0] - q[0], x[i, 1] - q[1], x[i, 2] - q[2]
        n0, n1, n2 = PN[e, k, 0], PN[e, k, 1], PN[e, k, 2]
    dist = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    s = d0 * n0 + d1 * n1 + d2 * n2
    if dist > 0.0:
        f = (1.0 if s >= 0.0 else -1.0) / dist
        g0, g1, g2 = d0 * f, d1 * f, d2 * f
    else:
        f = 1.0 / math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        g0, g1, g2 = n0 * f, n1 * f, n2 * f
    out[0] = g0
    out[1] = g1
    if dim == 3:
        out[2] = g2


@numba.njit(cache=True)
def _signed_distance(x, A, B, T, PN, lo, inv_cell, dims, off, idx, out):
    for i in range(x.shape[0]):
        out[i] = np.inf
        c = cell_of(x, i, lo, inv_cell, dims)
        if c < 0:
            continue
        best = np.inf
        for jj in range(off[c], off[c + 1]):
            d, s = closest(x, i, A, B, T, PN, idx[jj])
            if d < best:
                best, out[i] = d, s


@numba.njit(cache=True)
def _signed_distance_all(x, A, B, T, PN, out):
    for i in range(x.shape[0]):
        best = np.inf
        for e in range(PN.shape[0]):
            d, s = closest(x, i, A, B, T, PN, e)
            if d < best:
                best, out[i] = d, s


def element_arrays(geom: WallGeometry):
    """(A, B, T, PN) for the numba functions (placeholders for the other dimension)."""
    if geom.dim == 2:
        return geom.A, geom.B, np.zeros((1, 3, 3)), np.ascontiguousarray(geom.PN)
    return np.zeros((1, 2)), np.zeros((1, 2)), geom.T, np.ascontiguousarray(geom.PN)


def signed_distance_all(geom: WallGeometry, x: np.ndarray) -> np.ndarray:
    """Pseudo-normal signed distance [m] of each point to the nearest element, however far
    (every element is tried: for set-up, not for time steps)."""
    x = np.ascontiguousarray(x, dtype=np.float64).reshape(-1, geom.dim)
    out = np.full(len(x), np.inf)
    _signed_distance_all(x, *element_arrays(geom), out)
    return out


def signed_distance(geom: WallGeometry, grid: ElementGrid, x: np.ndarray) -> np.ndarray:
    """Pseudo-normal signed distance [m] of each point to the wall (> 0 on the fluid side);
    +inf where no element is within the grid's cell size."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    out = np.empty(len(x))
    _signed_distance(x, *element_arrays(geom), grid.lo, 1.0 / grid.cell, grid.dims,
                     grid.offsets, grid.index, out)
    out[np.abs(out) > grid.cell] = np.inf
    return out
