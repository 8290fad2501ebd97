#!/usr/bin/python3
"""Independent check of `seamgen seams` on real UV'd OBJ files.

Reads each OBJ itself (v / vt / f only, no OpenMesh; polygons triangulated by
seamgen's documented rule, re-implemented here), welds vertices closer
than 1e-6 of the bounding-box diagonal, drops triangles with a repeated vertex, zero area or the
same vertex set as an earlier one, and counts an edge as a seam when its two
triangles disagree on the UV of either endpoint (tolerance 1e-5 of the UV
extent, at least 1e-5). Edges with more than two triangles, or whose two
triangles run them in the same direction, are ambiguous (seamgen repairs
them); every edge touching such an edge's vertices is left out of the
comparison on both sides. Then compares with the
seam_edges seamgen reports, in input vertex ids.

usage: check_seams.py --seamgen BIN [--cut] [--dir DIR | FILE.obj ...]

With --cut it runs `seamgen cut` on each file instead and reads the OBJ it
wrote the same way: its seams must be exactly those of the seams JSON, and
its charts, non-disk charts and seam edges those of the report.
Exit 0 when every file agrees, 1 on a disagreement, 4 when there is no input.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile


def read_obj(path):
    pos, uvs, faces = [], [], []
    with open(path, "r", errors="replace") as f:
        for line in f:
            p = line.split()
            if not p:
                continue
            if p[0] == "v":
                pos.append(tuple(float(x) for x in p[1:4]))
            elif p[0] == "vt":
                uvs.append((float(p[1]), float(p[2]) if len(p) > 2 else 0.0))
            elif p[0] == "f":
                corners = []
                for c in p[1:]:
                    parts = c.split("/")
                    v = int(parts[0])
                    v = v - 1 if v > 0 else len(pos) + v
                    t = None
                    if len(parts) > 1 and parts[1]:
                        t = int(parts[1])
                        t = t - 1 if t > 0 else len(uvs) + t
                    corners.append((v, t))
                faces.append(corners)
    return pos, uvs, faces


def triangulate(P):
    """seamgen's documented polygon rule (engine/src/mesh/triangulate.h):
    project onto Newell's plane; a strictly convex polygon is fanned from
    its first corner, any other ear-clipped, the best-shaped ear (twice the
    area over the sum of squared sides) first, flat corners never cut while
    an ear exists; above 512 corners, the fan."""
    n = len(P)
    fan = [(0, i, i + 1) for i in range(1, n - 1)]
    if n <= 3 or n > 512:
        return fan
    N = [0.0, 0.0, 0.0]
    for i in range(n):
        a, b = P[i], P[(i + 1) % n]
        N[0] += (a[1] - b[1]) * (a[2] + b[2])
        N[1] += (a[2] - b[2]) * (a[0] + b[0])
        N[2] += (a[0] - b[0]) * (a[1] + b[1])
    ln = math.sqrt(sum(x * x for x in N))
    if not ln > 0:
        return fan
    N = [x / ln for x in N]
    ax = min(range(3), key=lambda d: (abs(N[d]), d))
    e = [0.0, 0.0, 0.0]
    e[ax] = 1.0
    cross = lambda x, y: (x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0])
    u = cross(N, e)
    ul = math.sqrt(sum(x * x for x in u))
    u = [x / ul for x in u]
    v = cross(N, u)
    q = [(sum((p[k] - P[0][k]) * u[k] for k in range(3)), sum((p[k] - P[0][k]) * v[k] for k in range(3))) for p in P]
    xs, ys = [0.0] + [x for x, _ in q], [0.0] + [y for _, y in q]
    eps = 1e-12 * ((max(xs) - min(xs)) ** 2 + (max(ys) - min(ys)) ** 2)
    orient = lambda a, b, c: (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    if all(orient(q[i - 1], q[i], q[(i + 1) % n]) > eps for i in range(n)):
        return fan
    prev = [(i - 1) % n for i in range(n)]
    nxt = [(i + 1) % n for i in range(n)]
    co = lambda i: orient(q[prev[i]], q[i], q[nxt[i]])
    d2 = lambda a, b: (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2
    out, start = [], 0
    for remaining in range(n, 3, -1):
        best, bq, fb, fo = -1, -math.inf, -1, -math.inf
        i = start
        for _ in range(remaining):
            a, c = prev[i], nxt[i]
            o = co(i)
            if o > fo:
                fb, fo = i, o
            if o > eps:
                empty = True
                j = nxt[c]
                while j != a and empty:
                    if co(j) <= eps and q[j] not in (q[a], q[i], q[c]):
                        x = q[j]
                        empty = not (orient(q[a], q[i], x) > -eps and orient(q[i], q[c], x) > -eps
                                     and orient(q[c], q[a], x) > -eps)
                    j = nxt[j]
                if empty:
                    qual = o / (d2(q[a], q[i]) + d2(q[i], q[c]) + d2(q[c], q[a]))
                    if qual > bq:
                        best, bq = i, qual
            i = nxt[i]
        cut = best if best >= 0 else fb
        out.append((prev[cut], cut, nxt[cut]))
        nxt[prev[cut]] = nxt[cut]
        prev[nxt[cut]] = prev[cut]
        start = nxt[cut]
    out.append((prev[start], start, nxt[start]))
    return out


def seams_of(path, charts=False):
    pos, uvs, faces = read_obj(path)
    used = sorted({v for f in faces for v, _ in f})
    lo = [min(pos[v][d] for v in used) for d in range(3)]
    hi = [max(pos[v][d] for v in used) for d in range(3)]
    diag = math.sqrt(sum((hi[d] - lo[d]) ** 2 for d in range(3)))
    # weld: each vertex joins the lowest earlier representative within
    # 1e-6 of the diagonal (exporters write positions with ~7 digits)
    tol = 1e-6 * diag
    cell = {}
    weld = list(range(len(pos)))
    for i in used:
        p = pos[i]
        c = tuple(math.floor(x / tol) for x in p) if tol > 0 else p
        best = None
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    key = (c[0] + dx, c[1] + dy, c[2] + dz) if tol > 0 else c
                    for r in cell.get(key, ()):
                        if math.dist(pos[r], p) <= tol and (best is None or r < best):
                            best = r
        if best is None:
            cell.setdefault(c, []).append(i)
            best = i
        weld[i] = best
    min_area = 0.5 * (1e-7 * diag) ** 2
    tris, seen = [], set()
    for f in faces:
        for i0, i1, i2 in triangulate([pos[v] for v, _ in f]):
            c = [f[i0], f[i1], f[i2]]
            vs = [weld[v] for v, _ in c]
            if len(set(vs)) < 3:
                continue
            a, b, d = (pos[v] for v in vs)
            u = [b[k] - a[k] for k in range(3)]
            w = [d[k] - a[k] for k in range(3)]
            cr = (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])
            if 0.5 * math.sqrt(sum(x * x for x in cr)) <= min_area:
                continue
            key = tuple(sorted(vs))
            if key in seen:
                continue
            seen.add(key)
            tris.append([(vs[k], uvs[c[k][1]] if c[k][1] is not None and c[k][1] < len(uvs) else None)
                         for k in range(3)])
    all_uv = [uv for t in tris for _, uv in t if uv is not None]
    ext = max([1.0] + [max(x[d] for x in all_uv) - min(x[d] for x in all_uv) for d in range(2)]) if all_uv else 1.0
    tol = 1e-5 * ext
    edges = {}
    for t in tris:
        for k in range(3):
            (a, ua), (b, ub) = t[k], t[(k + 1) % 3]
            edges.setdefault((min(a, b), max(a, b)), []).append((a, ua, b, ub))
    seams, ambiguous = set(), set()
    bad_vertices = set()
    for e, lst in edges.items():
        if len(lst) > 2 or (len(lst) == 2 and lst[0][0] == lst[1][0]):
            bad_vertices.update(e)
    for e, lst in edges.items():
        if e[0] in bad_vertices or e[1] in bad_vertices:
            ambiguous.add(e)
            continue
        if len(lst) == 1:
            continue
        (a0, ua0, b0, ub0), (a1, ua1, b1, ub1) = lst
        # the second triangle runs the edge b -> a
        if (ua0 is None) != (ua1 is None):
            seams.add(e)
            continue
        if ua0 is None:
            continue
        differ = any(abs(x[0] - y[0]) > tol or abs(x[1] - y[1]) > tol for x, y in ((ua0, ub1), (ub0, ua1)))
        if differ:
            seams.add(e)
    if not charts:
        return seams, ambiguous
    return seams, ambiguous, chart_stats(tris, edges, seams)


def chart_stats(tris, edges, seams):
    """(charts, non-disk charts) of the triangles joined across every
    two-triangle edge that is not a seam. A chart is a disk when its
    Euler characteristic V - E + F is 1 and its border is one loop; its
    corners are one vertex where they meet across a joined edge."""
    parent = list(range(len(tris)))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x
    tri_of = {}
    for ti, t in enumerate(tris):
        for k in range(3):
            a, b = t[k][0], t[(k + 1) % 3][0]
            tri_of.setdefault((min(a, b), max(a, b)), []).append(ti)
    joined = set()
    for e, ts in tri_of.items():
        if len(ts) == 2 and e not in seams:
            parent[find(ts[0])] = find(ts[1])
            joined.add(e)
    # corners (triangle, vertex) united across joined edges
    cp = {}

    def cfind(x):
        cp.setdefault(x, x)
        while cp[x] != x:
            cp[x] = cp[cp[x]]
            x = cp[x]
        return x
    for e in joined:
        t0, t1 = tri_of[e]
        for v in e:
            cp[cfind((t0, v))] = cfind((t1, v))
    by_chart = {}
    for ti in range(len(tris)):
        by_chart.setdefault(find(ti), []).append(ti)
    non_disk = 0
    for c, ts in by_chart.items():
        V = len({cfind((ti, v)) for ti in ts for v, _ in tris[ti]})
        border = []
        E = 0
        for ti in ts:
            for k in range(3):
                a, b = tris[ti][k][0], tris[ti][(k + 1) % 3][0]
                if (min(a, b), max(a, b)) in joined:
                    E += 0.5
                else:
                    E += 1
                    border.append((cfind((ti, a)), cfind((ti, b))))
        # border loops: each border corner-vertex starts one half-edge
        nxt = {}
        for a, b in border:
            nxt.setdefault(a, []).append(b)
        loops, seen = 0, set()
        for a, b in border:
            if (a, b) in seen:
                continue
            loops += 1
            cur = (a, b)
            while cur not in seen:
                seen.add(cur)
                succ = [x for x in nxt.get(cur[1], []) if (cur[1], x) not in seen]
                if not succ:
                    break
                cur = (cur[1], succ[0])
        if not (V - int(E) + len(ts) == 1 and loops == 1):
            non_disk += 1
    return len(by_chart), non_disk


def check_cut(seamgen, path, tmp):
    """Problems found between what `seamgen cut` writes and what it says."""
    obj, sj, rj = (os.path.join(tmp, n) for n in ("cut.obj", "cut-seams.json", "cut-report.json"))
    r = subprocess.run([seamgen, "cut", path, "-o", obj, "--seams", sj, "--report", rj, "-q", "--threads", "1"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        return [f"seamgen exit {r.returncode}: {r.stderr.strip()}"], 0, 0
    want, amb, (charts, non_disk) = seams_of(obj, charts=True)
    got = {tuple(e) for e in json.load(open(sj))["seam_edges"]} - amb
    rep = json.load(open(rj))
    m = rep["metrics"]
    problems = []
    if got != want:
        problems.append(f"seams JSON {len(got)} edges, written file {len(want)}; only JSON {sorted(got - want)[:5]}, "
                        f"only file {sorted(want - got)[:5]}")
    if not amb:
        if m["charts"] != charts:
            problems.append(f"report {m['charts']} charts, written file {charts}")
        if m["validity"]["non_disk_charts"] != non_disk:
            problems.append(f"report {m['validity']['non_disk_charts']} non-disk charts, written file {non_disk}")
        if m["seam_edges"] != len(want):
            problems.append(f"report {m['seam_edges']} seam edges, written file {len(want)}")
    return problems, len(want), len(amb)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seamgen", required=True)
    ap.add_argument("--dir")
    ap.add_argument("--cut", action="store_true",
                    help="check `seamgen cut` instead: the written OBJ, read here, against the seams JSON "
                         "and the report written with it (seams, charts, non-disk charts)")
    ap.add_argument("files", nargs="*")
    a = ap.parse_args()
    files = list(a.files)
    if a.dir and os.path.isdir(a.dir):
        for root, _, names in os.walk(a.dir):
            files += [os.path.join(root, n) for n in names if n.lower().endswith(".obj")]
    files.sort()
    if not files:
        print("check_seams: no OBJ files to check, skipped")
        return 4
    bad = total = 0
    with tempfile.TemporaryDirectory() as tmp:
        for path in files:
            if a.cut:
                problems, n, n_amb = check_cut(a.seamgen, path, tmp)
                total += n
                if problems:
                    bad += 1
                    print(f"FAIL {path}: " + "; ".join(problems))
                else:
                    print(f"ok   {path}: written file, seams JSON and report agree ({n} seam edges, "
                          f"{n_amb} ambiguous edges left out)")
                continue
            out = os.path.join(tmp, "seams.json")
            r = subprocess.run([a.seamgen, "seams", path, "-o", out, "-q"], capture_output=True, text=True)
            if r.returncode != 0:
                print(f"FAIL {path}: seamgen exit {r.returncode}: {r.stderr.strip()}")
                bad += 1
                continue
            got = {tuple(e) for e in json.load(open(out))["seam_edges"]}
            want, amb = seams_of(path)
            got -= amb
            total += len(want)
            if got != want:
                bad += 1
                print(f"FAIL {path}: seamgen {len(got)} seam edges, checker {len(want)}; "
                      f"only seamgen {sorted(got - want)[:5]}, only checker {sorted(want - got)[:5]}")
            else:
                print(f"ok   {path}: {len(want)} seam edges ({len(amb)} ambiguous edges left out)")
    print(f"check_seams: {len(files) - bad}/{len(files)} files agree, {total} seam edges")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
