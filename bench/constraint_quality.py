"""Seam quality of the sharp-edge rule decoded as kept seams, held out.

    /usr/bin/python3 bench/constraint_quality.py --model FOLD.sgw --source SRC --threshold DEG
                                                  [--build build] [--data data/dataset] [--n 300]
                                                  [--seed 1] [--json OUT.json]

On the parts of one held-out studio (trainer/evaluate.py's held-out
selection: --sources SRC --pool all, --n parts, stratified), the engine
(bench/engine_runner, one thread, greedy, f32 encoder) cuts each part with a
fold model that never saw SRC, four ways, all scored by trainer/evaluate.py's
code against the artists' seams (micro F1 on unique undirected edges, mean
part F1, chart-count error):
  rule     interior edges with dihedral angle > DEG (the rule's threshold,
           tuned on the other studios: trainer/evaluate.py prints it)
  model    the model alone
  union    the model's seams united with the rule's
  prefix   the rule's edges decoded first as kept seams (seamgen cut
           --keep-sharp DEG): the model reads them and adds what it wants
and with --forbid-flat F also
  forbid         the model with every interior edge at most F degrees sharp
                 forbidden (seamgen cut --forbid-seams)
  prefix+forbid  both
Paired bootstrap intervals (over parts) of each method against the rule.
"""

import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from bench.encoder_math_quality import artist_truth, chains_to_tokens, part_objs  # noqa: E402
from bench.vs_pytorch import first_use_order  # noqa: E402
from trainer.evaluate import (aggregate, dihedral_angles, dihedral_seams, load_split,  # noqa: E402
                              paired_comparison, score_part, seam_edges, select_stratified, tokens_from_edges)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", required=True)
    ap.add_argument("--source", required=True, help="the held-out studio")
    ap.add_argument("--threshold", type=float, required=True, help="the rule's dihedral threshold, degrees")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--data", default=os.path.join(ROOT, "data", "dataset"))
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--min-per-source", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1, help="surface points seed")
    ap.add_argument("--json", default="", help="also write the per-part records here")
    ap.add_argument("--forbid-flat", type=float, default=None,
                    help="also: the model with interior edges at most this many degrees sharp forbidden "
                         "(alone and with the rule as kept seams)")
    a = ap.parse_args(argv)
    runner = os.path.join(a.build, "bench", "engine_runner")
    if not os.path.exists(runner):
        sys.exit(f"{runner} not found: cmake --build {a.build} --target engine_runner")
    train, val = load_split(a.data)
    pool = [s for s in val + train if s.source == a.source]
    parts = [first_use_order(s) for s in select_stratified(pool, a.n, a.min_per_source)]
    objs = part_objs(parts, "seamgen-constraints-")
    truth = artist_truth(parts)

    def engine(extra):
        out = subprocess.run([runner, a.model, "--reps=1", "--threads=1", f"--seed={a.seed}", "--encoder=f32"]
                             + extra + objs, check=True, capture_output=True, text=True)
        rows = [json.loads(line) for line in out.stdout.splitlines() if line.startswith("{")]
        assert len(rows) == len(parts), (len(rows), len(parts))
        return [chains_to_tokens(r["chains"]) for r in rows]

    rule = [tokens_from_edges(dihedral_seams(dihedral_angles(s.positions, s.faces), a.threshold)) for s in parts]
    model = engine([])
    prefix = engine([f"--keep-sharp={a.threshold}"])
    union = [tokens_from_edges(seam_edges(m) | seam_edges(r)) for m, r in zip(model, rule)]
    methods = {"rule": rule, "model": model, "union": union, "prefix": prefix}
    if a.forbid_flat is not None:
        methods["forbid"] = engine([f"--forbid-flat={a.forbid_flat}"])
        methods["prefix+forbid"] = engine([f"--keep-sharp={a.threshold}", f"--forbid-flat={a.forbid_flat}"])
    recs = {}
    for name, toks in methods.items():
        rs = []
        for s, (ef, gt, gtc), t in zip(parts, truth, toks):
            rec = score_part(s, t, ef, gt, gtc)
            rec.update(id=s.id, source=s.source)
            rs.append(rec)
        recs[name] = rs
    print(f"{a.source} held out: {len(parts)} parts; model {a.model}; rule threshold {a.threshold} deg; "
          f"engine {runner}, greedy, one thread")
    print("| seams | micro F1 | P | R | mean part F1 | chart MAE | charts mean (artist) |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for name, rs in recs.items():
        g = aggregate(rs)
        print(f"| {name} | {g['f1']:.3f} | {g['precision']:.3f} | {g['recall']:.3f} | {g['mean_part_f1']:.3f} | "
              f"{g['chart_mae']:.2f} | {g['charts_mean']:.2f} ({g['gt_charts_mean']:.2f}) |")
    print()
    print("| difference | micro F1 (95 % bootstrap) | per-part F1 better/tie/worse | chart MAE |")
    print("|---|---|---|---|")
    for name in [m for m in methods if m != "rule"]:
        c = paired_comparison(recs[name], recs["rule"])
        d = aggregate(recs[name])["f1"] - aggregate(recs["rule"])["f1"]
        dm = aggregate(recs[name])["chart_mae"] - aggregate(recs["rule"])["chart_mae"]
        print(f"| {name} - rule | {d:+.3f} [{c['f1_diff_ci'][0]:+.3f}, {c['f1_diff_ci'][1]:+.3f}] | "
              f"{c['wins']}/{c['ties']}/{c['losses']} | {dm:+.2f} [{c['mae_diff_ci'][0]:+.2f}, "
              f"{c['mae_diff_ci'][1]:+.2f}] |")
    c = paired_comparison(recs["prefix"], recs["union"])
    d = aggregate(recs["prefix"])["f1"] - aggregate(recs["union"])["f1"]
    print(f"| prefix - union | {d:+.3f} [{c['f1_diff_ci'][0]:+.3f}, {c['f1_diff_ci'][1]:+.3f}] | "
          f"{c['wins']}/{c['ties']}/{c['losses']} | |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(recs, f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
