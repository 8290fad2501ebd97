"""Seam F1 of what `seamgen cut` finally writes, against the artists' seams.

    /usr/bin/python3 bench/final_seam_quality.py [--seamgen build/seamgen] [--data data/dataset]
                                                 [--n 300] [--sources SRC,...] [--pool val|all]
                                                 [--variants '' '--merge-slivers 0.1']

trainer/evaluate.py scores the model's own seams; this scores the final
seams of the whole product path (the model's seams plus the atlas's cuts,
after any seam clean-up), i.e. the edges a user gets as seams. On the parts
trainer/evaluate.py selects (--n, stratified by source; --sources with
--pool all for a held-out studio), each part is cut once per variant (extra
`seamgen cut` arguments) with `--threads 1`, and scored with
trainer/evaluate.py's code (micro F1 on unique undirected edges, mean part
F1, chart-count error against the artist's charts). Paired bootstrap of
each variant against the first. A variant "bin=PATH ARGS" runs another
seamgen binary (an earlier build) with ARGS. A second table gives the atlas metrics of
the same cuts (`--report`: means over the parts) and the median wall time
of one `seamgen cut` process.
"""

import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from bench.encoder_math_quality import artist_truth, part_objs  # noqa: E402
from bench.vs_pytorch import first_use_order  # noqa: E402
from trainer.evaluate import (aggregate, load_split, paired_comparison, score_part,  # noqa: E402
                              select_stratified, tokens_from_edges)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seamgen", default=os.path.join(ROOT, "build", "seamgen"))
    ap.add_argument("--data", default=os.path.join(ROOT, "data", "dataset"))
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--min-per-source", type=int, default=20)
    ap.add_argument("--sources", default="", help="only these sources (comma-separated)")
    ap.add_argument("--pool", default="val", choices=["val", "all"])
    ap.add_argument("--variants", nargs="+", default=["", "--merge-slivers 0.1"])
    a = ap.parse_args(argv)
    train, val = load_split(a.data)
    pool = val + train if a.pool == "all" else val
    srcs = set(x for x in a.sources.split(",") if x)
    if srcs:
        pool = [s for s in pool if s.source in srcs]
    parts = [first_use_order(s) for s in select_stratified(pool, a.n, a.min_per_source)]
    objs = part_objs(parts, "seamgen-final-seams-")
    truth = artist_truth(parts)
    out = os.path.join(os.path.dirname(objs[0]), "seams.json") if objs else ""
    rep = os.path.join(os.path.dirname(objs[0]), "report.json") if objs else ""
    recs, atl = {}, {}
    for v in a.variants:
        rs, ms = [], []
        for s, obj, (ef, gt, gtc) in zip(parts, objs, truth):
            t0 = time.perf_counter()
            args = v.split()
            exe = a.seamgen
            if args and args[0].startswith("bin="):  # another seamgen binary, e.g. an earlier build
                exe, args = args[0][4:], args[1:]
            subprocess.run([exe, "cut", obj, "--seams", out, "--report", rep, "--threads", "1", "-q"] + args,
                           check=True)
            wall = time.perf_counter() - t0
            with open(out) as f:
                edges = {(min(x, y), max(x, y)) for x, y in json.load(f)["seam_edges"]}
            with open(rep) as f:
                r = json.load(f)
            m = r["metrics"]
            ms.append(dict(m, wall=wall, split_charts=r["atlas"]["split_charts"],
                           added_stretch_edges=r["atlas"]["added_stretch_edges"]))
            rec = score_part(s, tokens_from_edges(edges), ef, gt, gtc)
            rec.update(id=s.id, source=s.source)
            rs.append(rec)
        recs[v], atl[v] = rs, ms
    print(f"{len(parts)} parts ({a.pool}{', ' + a.sources if a.sources else ''}); final seams of {a.seamgen}")
    print("| `seamgen cut` | micro F1 | P | R | mean part F1 | chart MAE | charts mean (artist) |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for v, rs in recs.items():
        g = aggregate(rs)
        print(f"| {v or 'default'} | {g['f1']:.3f} | {g['precision']:.3f} | {g['recall']:.3f} | "
              f"{g['mean_part_f1']:.3f} | {g['chart_mae']:.2f} | {g['charts_mean']:.2f} ({g['gt_charts_mean']:.2f}) |")
    print()
    print("| `seamgen cut` | charts | distortion | angle preservation | compactness | seam length / sqrt(area) "
          "| jaggedness | utilisation | stretch splits (parts) | valid | median wall s |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for v, ms in atl.items():
        mean = lambda k: sum(m[k] for m in ms) / len(ms)
        wall = sorted(m["wall"] for m in ms)[len(ms) // 2]
        print(f"| {v or 'default'} | {mean('charts'):.2f} | {mean('distortion'):.4f} | "
              f"{mean('angle_preservation'):.4f} | {mean('compactness'):.3f} | {mean('seam_length_per_sqrt_area'):.2f} | "
              f"{mean('jaggedness'):.4f} | {mean('utilisation'):.3f} | "
              f"{sum(m['split_charts'] for m in ms)} ({sum(m['split_charts'] > 0 for m in ms)}) | "
              f"{sum(m['validity']['valid'] for m in ms)}/{len(ms)} | {wall:.3f} |")
    base = a.variants[0]
    for v in a.variants[1:]:
        c = paired_comparison(recs[v], recs[base])
        d = aggregate(recs[v])["f1"] - aggregate(recs[base])["f1"]
        print(f"{v} - {base or 'default'}: micro F1 {d:+.3f} [{c['f1_diff_ci'][0]:+.3f}, {c['f1_diff_ci'][1]:+.3f}], "
              f"per-part F1 better/tie/worse {c['wins']}/{c['ties']}/{c['losses']}, chart MAE "
              f"[{c['mae_diff_ci'][0]:+.2f}, {c['mae_diff_ci'][1]:+.2f}]")
    return 0


if __name__ == "__main__":
    sys.exit(main())
