"""Write the wall meshes of flushing-3d and flushing-duct-3d (run from this folder):

    python flushing_3d_walls.py

The flushing-2d reservoir (0.41 x 1.0 m) extruded 0.03 m along y: floor, lid, left wall,
the right wall below z = 0.10 and above z = 0.20 m, front (y = 0) and back (y = 0.03 m)
walls, and the bottom opening as a hole through the right wall with a floor (z = 0.10),
a roof (z = 0.20) and side walls (the front and back walls run on over it). The hole is
0.06 m long in flushing-3d (its 0.03 m outlet buffer and a kernel support more) and
0.26 m in flushing-duct-3d (the 0.20 m duct, then the same 0.06 m). Two triangles per
rectangle, normals into the fluid, vertices shared where rectangles meet (front and back
walls split at z = 0.10 and 0.20 m to meet the right wall's edges); open at the hole's
far end. Why the hole runs on past the buffer: flushing-2d.toml's header.
"""
from __future__ import annotations

import numpy as np

L, W, H, Z0, Z1 = 0.41, 0.03, 1.0, 0.10, 0.20     # reservoir, width, lid, opening [m]


def rectangles(hole: float) -> list[tuple]:
    """Corners (a, b, c, d) of each rectangle, (b - a) x (c - a) into the fluid."""
    X = L + hole
    r = [((0, 0, 0), (L, 0, 0), (L, W, 0), (0, W, 0)),            # floor
         ((0, 0, H), (0, W, H), (L, W, H), (L, 0, H)),            # lid
         ((0, 0, 0), (0, W, 0), (0, W, H), (0, 0, H)),            # left wall
         ((L, 0, 0), (L, 0, Z0), (L, W, Z0), (L, W, 0)),          # right wall, below
         ((L, 0, Z1), (L, 0, H), (L, W, H), (L, W, Z1))]          # right wall, above
    for za, zb in ((0, Z0), (Z0, Z1), (Z1, H)):
        r.append(((0, 0, za), (0, 0, zb), (L, 0, zb), (L, 0, za)))  # front
        r.append(((0, W, za), (L, W, za), (L, W, zb), (0, W, zb)))  # back
    r += [((L, 0, Z0), (L, 0, Z1), (X, 0, Z1), (X, 0, Z0)),       # hole: front side
          ((L, W, Z0), (X, W, Z0), (X, W, Z1), (L, W, Z1)),       # back side
          ((L, 0, Z0), (X, 0, Z0), (X, W, Z0), (L, W, Z0)),       # floor
          ((L, 0, Z1), (L, W, Z1), (X, W, Z1), (X, 0, Z1))]       # roof
    return r


def write(path: str, hole: float, header: str) -> None:
    verts: list[tuple] = []
    faces = []

    def vid(p):
        p = tuple(round(float(c), 12) for c in p)
        if p not in verts:
            verts.append(p)
        return verts.index(p) + 1

    for a, b, c, d in rectangles(hole):
        ia, ib, ic, id_ = map(vid, (a, b, c, d))
        faces += [(ia, ib, ic), (ia, ic, id_)]
    with open(path, "w") as f:
        f.write("".join(f"# {line}\n" for line in header.splitlines()))
        f.writelines("v " + " ".join(f"{c:g}" for c in v) + "\n" for v in verts)
        f.writelines("f %d %d %d\n" % t for t in faces)


if __name__ == "__main__":
    note = "written by flushing_3d_walls.py (read its docstring); see {}.toml"
    write("flushing-3d-walls.obj", 0.06, note.format("flushing-3d") + "\nhole x 0.41..0.47 m")
    write("flushing-duct-3d-walls.obj", 0.26,
          note.format("flushing-duct-3d") + "\nduct x 0.41..0.61 m, run on to 0.67 m")
