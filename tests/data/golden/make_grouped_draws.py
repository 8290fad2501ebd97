# Regenerates tests/data/golden/grouped_draws.json (run from the repo root):
#   PYTHONPATH=. /usr/bin/python3 tests/data/golden/make_grouped_draws.py
import json, numpy as np
from trainer.sampler import draw_grouped
rng = np.random.default_rng(7)
cases = []
for c in range(300):
    start = rng.random() < 0.4
    nv = int(rng.integers(1, 40 if start else 7))
    verts = sorted(rng.choice(1000, size=nv, replace=False) + 2)
    ids = ([1] if start else ([0, 1] if rng.random() < 0.9 else [])) + [int(v) for v in verts]
    if not start and len(ids) == nv and nv == 0: continue
    lg = (rng.normal(0, 3, len(ids))).astype(np.float32)
    greedy = bool(rng.random() < 0.3)
    T = float(rng.choice([0.1, 0.5, 1.0]))
    u = float(rng.random())
    eoc, eos = float(rng.choice([0, 0.5, -1])), float(rng.choice([0, 1, 2.5]))
    i = draw_grouped(ids, lg, T, u, greedy, eoc, eos)
    cases.append({"ids": ids, "logits": [float(x) for x in lg], "T": T, "u": u, "greedy": greedy,
                  "eoc_bias": eoc, "eos_bias": eos, "index": i})
json.dump({"generator": "trainer/sampler.py draw_grouped (tests/data/golden/grouped_draws.json)", "cases": cases},
          open("tests/data/golden/grouped_draws.json", "w"))
print(len(cases), "cases; index histogram of specials:", sum(1 for c in cases if c["ids"][c["index"]] < 2))
