#!/usr/bin/python3
"""Writes polygons.obj: a polygon-rich test prop for `seamgen cut` (tests/apps
check_seams.py --cut). Prisms over an L, a U, a 5-pointed star and a
16-gon (caps are single concave or convex polygons, sides are quads), a quad
box, and a 4x4 grid of non-planar quads bent over a saddle. No UVs.

    /usr/bin/python3 tests/data/polygons/make_polygons.py > tests/data/polygons/polygons.obj
"""
import math

verts, faces = [], []


def prism(outline, h, x0, z0):
    """Caps are one polygon each (the outline, counter-clockwise seen from +y)."""
    n = len(outline)
    base = len(verts)
    for y in (0.0, h):
        for x, z in outline:
            verts.append((x0 + x, y, z0 + z))
    # an outline counter-clockwise in (x, z) is clockwise seen from +y
    faces.append([base + n + i for i in range(n)][::-1])
    faces.append([base + i for i in range(n)])
    for i in range(n):
        j = (i + 1) % n
        faces.append([base + i, base + n + i, base + n + j, base + j])


L = [(0, 0), (2, 0), (2, 0.6), (0.6, 0.6), (0.6, 2), (0, 2)]
U = [(0, 0), (2, 0), (2, 2), (1.5, 2), (1.5, 0.5), (0.5, 0.5), (0.5, 2), (0, 2)]
star = [((1.0 if k % 2 == 0 else 0.4) * math.cos(math.pi * k / 5), (1.0 if k % 2 == 0 else 0.4) * math.sin(math.pi * k / 5))
        for k in range(10)]
ngon = [(math.cos(2 * math.pi * k / 16), math.sin(2 * math.pi * k / 16)) for k in range(16)]
box = [(0, 0), (1, 0), (1, 1), (0, 1)]
prism(L, 0.5, 0, 0)
prism(U, 0.8, 3, 0)
prism(star, 0.3, 7, 1)
prism(ngon, 1.5, 10, 1)
prism(box, 1.0, 12.5, 0)
# saddle grid of non-planar quads
base = len(verts)
N = 4
for i in range(N + 1):
    for j in range(N + 1):
        x, z = i / N * 2 - 1, j / N * 2 - 1
        verts.append((x + 16, 0.6 * x * z, z))
for i in range(N):
    for j in range(N):
        a = base + i * (N + 1) + j
        faces.append([a, a + 1, a + N + 2, a + N + 1])
print("# seamgen test prop: polygon caps (L, U, star, 16-gon), quad box, non-planar quads")
for v in verts:
    print("v %.6f %.6f %.6f" % v)
for f in faces:
    print("f " + " ".join(str(i + 1) for i in f))
