"""Dangling seam spurs in what `seamgen cut` writes, against the artists' seams.

    /usr/bin/python3 bench/seam_spurs.py SEAMGEN

On the 300 evaluation parts (trainer/evaluate.py's selection from the
validation split of data/dataset), the final seams of `SEAMGEN cut`: a spur is
a seam path from a seam end inside the surface (a vertex with one seam edge,
not on the mesh boundary) to the first junction or boundary vertex. Prints
their count, the precision of their edges and of the other seam edges against
the artists' seams, and the micro F1 with and without them.
"""
import json, os, subprocess, sys
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
from bench.encoder_math_quality import artist_truth, part_objs
from bench.vs_pytorch import first_use_order
from trainer.evaluate import load_split, select_stratified, score_part, tokens_from_edges, aggregate
exe = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, 'build', 'seamgen')
train, val = load_split(os.path.join(ROOT, 'data', 'dataset'))
parts = [first_use_order(s) for s in select_stratified(val, 300, 20)]
objs = part_objs(parts, "seamgen-spurs-")
truth = artist_truth(parts)
out = os.path.join(os.path.dirname(objs[0]), "seams.json")
tot = dict(parts_with=0, spur_edges=0, spur_tp=0, other_edges=0, other_tp=0, spurs=0)
full, pruned = [], []
for s, obj, (ef, gt, gtc) in zip(parts, objs, truth):
    subprocess.run([exe, "cut", obj, "--seams", out, "--threads", "1", "-q"], check=True)
    E = {(min(a, b), max(a, b)) for a, b in json.load(open(out))["seam_edges"]}
    bvert = set()
    for e, fs in ef.items():
        if len(fs) == 1: bvert.update(e)
    adj = {}
    for a, b in E:
        adj.setdefault(a, []).append(b); adj.setdefault(b, []).append(a)
    spur = set()
    for v, nb in adj.items():
        if len(nb) != 1 or v in bvert: continue
        tot['spurs'] += 1
        prev, cur = v, nb[0]
        spur.add((min(prev, cur), max(prev, cur)))
        while len(adj[cur]) == 2 and cur not in bvert:
            nxt = adj[cur][0] if adj[cur][0] != prev else adj[cur][1]
            prev, cur = cur, nxt
            e = (min(prev, cur), max(prev, cur))
            if e in spur: break
            spur.add(e)
    gts = {(min(a, b), max(a, b)) for a, b in gt}
    tot['parts_with'] += bool(spur)
    tot['spur_edges'] += len(spur); tot['spur_tp'] += len(spur & gts)
    tot['other_edges'] += len(E - spur); tot['other_tp'] += len((E - spur) & gts)
    full.append(score_part(s, tokens_from_edges(E), ef, gt, gtc))
    pruned.append(score_part(s, tokens_from_edges(E - spur), ef, gt, gtc))
print(tot)
print("spur precision %.3f, other precision %.3f" % (tot['spur_tp'] / max(1, tot['spur_edges']), tot['other_tp'] / max(1, tot['other_edges'])))
print("F1 all %.3f, F1 without spurs %.3f" % (aggregate(full)['f1'], aggregate(pruned)['f1']))
