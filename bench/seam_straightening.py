"""What straightening seams would do to their agreement with the artists'.

    /usr/bin/python3 bench/seam_straightening.py [SEAMGEN] [RATIO]

On the 300 evaluation parts, the final seams of `SEAMGEN cut` are split into
open segments between seam junctions, seam ends and boundary vertices; a
segment is replaced by the cheapest path between its ends (edge cost: length
times the atlas's cut-weight factor, so sharp and concave edges are cheap;
the path may not touch other seams or the boundary) when that path costs
less than RATIO (default 0.9) times the segment. Prints how many segments
were replaced and the micro F1 before and after (paired bootstrap). An
estimate on the seams alone: no atlas is rebuilt.
"""
import json, os, subprocess, sys, heapq
import numpy as np
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
from bench.encoder_math_quality import artist_truth, part_objs
from bench.vs_pytorch import first_use_order
from trainer.evaluate import load_split, select_stratified, score_part, tokens_from_edges, aggregate, paired_comparison
exe = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, 'build', 'seamgen')
ratio = float(sys.argv[2]) if len(sys.argv) > 2 else 0.9
train, val = load_split(os.path.join(ROOT, 'data', 'dataset'))
parts = [first_use_order(s) for s in select_stratified(val, 300, 20)]
objs = part_objs(parts, "seamgen-straight-")
truth = artist_truth(parts)
out = os.path.join(os.path.dirname(objs[0]), "seams.json")
base, new = [], []
nrep = 0; nseg = 0
for s, obj, (ef, gt, gtc) in zip(parts, objs, truth):
    subprocess.run([exe, "cut", obj, "--seams", out, "--threads", "1", "-q"], check=True)
    E = {(min(a, b), max(a, b)) for a, b in json.load(open(out))["seam_edges"]}
    P = s.positions; F = s.faces
    fn = np.cross(P[F[:, 1]] - P[F[:, 0]], P[F[:, 2]] - P[F[:, 0]]); fn /= np.maximum(np.linalg.norm(fn, axis=1, keepdims=True), 1e-30)
    w = {}
    bverts = set()
    for e, fs in ef.items():
        a, b = e; L = float(np.linalg.norm(P[a] - P[b]))
        if len(fs) == 2:
            t0, t1 = fs
            sharp = min(max((1 - float(fn[t0] @ fn[t1])) / 2, 0), 1)
            far = [v for v in F[t1] if v != a and v != b][0]
            concave = float(fn[t0] @ (P[far] - P[a])) > 1e-12 * (L + 1e-300)
            f = 1 / (1 + 8 * sharp) * (0.7 if concave else 1)
        else:
            f = 1; bverts.update(e)
        w[e] = max(L, 1e-12) * f
    adj = {}
    for (a, b), c in w.items():
        adj.setdefault(a, []).append((b, c)); adj.setdefault(b, []).append((a, c))
    sdeg = {}
    for a, b in E: sdeg[a] = sdeg.get(a, 0) + 1; sdeg[b] = sdeg.get(b, 0) + 1
    node = lambda v: sdeg.get(v, 0) != 2 or v in bverts
    # segments between nodes
    seen = set(); segs = []
    for v in list(sdeg):
        if not node(v): continue
        for u in [x for x in sdeg if (min(v, x), max(v, x)) in E]:
            e = (min(v, u), max(v, u))
            if e in seen: continue
            path = [v, u]; seen.add(e); prev, cur = v, u
            while not node(cur):
                nxt = [x for x, _ in adj[cur] if (min(cur, x), max(cur, x)) in E and (min(cur, x), max(cur, x)) not in seen]
                if not nxt: break
                e2 = (min(cur, nxt[0]), max(cur, nxt[0])); seen.add(e2); prev, cur = cur, nxt[0]; path.append(cur)
            segs.append(path)
    E2 = set(E)
    for path in segs:
        if len(path) < 3 or path[0] == path[-1]: continue
        nseg += 1
        cost = sum(w[(min(x, y), max(x, y))] for x, y in zip(path, path[1:]))
        src, dst = path[0], path[-1]
        others = {v for e in E2 for v in e} - set(path)
        dist = {src: 0}; prevd = {}; pq = [(0, src)]
        while pq:
            d, x = heapq.heappop(pq)
            if x == dst: break
            if d > dist[x]: continue
            for y, c in adj[x]:
                if y != dst and (y in others or y in bverts): continue
                nd = d + c
                if nd < dist.get(y, 1e300): dist[y] = nd; prevd[y] = x; heapq.heappush(pq, (nd, y))
        if dst in dist and dist[dst] < ratio * cost:
            np_ = [dst]
            while np_[-1] != src: np_.append(prevd[np_[-1]])
            for x, y in zip(path, path[1:]): E2.discard((min(x, y), max(x, y)))
            for x, y in zip(np_, np_[1:]): E2.add((min(x, y), max(x, y)))
            nrep += 1
    r1 = score_part(s, tokens_from_edges(E), ef, gt, gtc); r1.update(id=s.id, source=s.source); base.append(r1)
    r2 = score_part(s, tokens_from_edges(E2), ef, gt, gtc); r2.update(id=s.id, source=s.source); new.append(r2)
c = paired_comparison(new, base)
print(f"ratio {ratio}: {nseg} open segments, {nrep} replaced; F1 {aggregate(base)['f1']:.3f} -> {aggregate(new)['f1']:.3f} [{c['f1_diff_ci'][0]:+.3f}, {c['f1_diff_ci'][1]:+.3f}] charts {aggregate(base)['charts_mean']:.2f} -> {aggregate(new)['charts_mean']:.2f}")
