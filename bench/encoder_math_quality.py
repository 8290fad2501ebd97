"""Seam quality of the engine's two encoder maths against the artists' seams.

    /usr/bin/python3 bench/encoder_math_quality.py [--build build] [--model models/default.sgw]
                                                   [--data data/dataset] [--n 300] [--seed 1]
                                                   [--methods greedy,sampled] [--json OUT.json]

On the validation parts trainer/evaluate.py scores (the same stratified
selection of --n parts), the engine (bench/engine_runner, one thread) cuts
each part twice: with the f32 encoder (ModelOptions::encoder_math = kF32) and
with bf16 encoder products (kBF16). Both are scored by trainer/evaluate.py's
code (seam-edge micro F1 on unique undirected edges, chart count vs the
artist's) and compared part by part (paired bootstrap over the parts of the
micro-F1 and chart-MAE differences). Also prints how many parts got the
same chains in both.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from bench.vs_pytorch import first_use_order, write_obj  # noqa: E402
from trainer.evaluate import (aggregate, count_charts, load_split, mesh_edge_faces,  # noqa: E402
                              paired_comparison, score_part, seam_edges, select_stratified)
from trainer.masks import EOS, OFFSET  # noqa: E402


def chains_to_tokens(chains):
    """Token list of engine chains (vertex ids): each chain, [EOC] between, [EOS] last."""
    toks = []
    for ch in chains:
        toks += [v + OFFSET for v in ch] + [0]
    if toks:
        toks[-1] = EOS
    else:
        toks = [EOS]
    return toks


def part_objs(parts, prefix):
    """Writes each part (first_use_order) as a plain OBJ in a new temporary
    folder; returns their paths, in order."""
    tmp = tempfile.mkdtemp(prefix=prefix)
    objs = []
    for i, s in enumerate(parts):
        objs.append(os.path.join(tmp, f"part{i}.obj"))
        write_obj(objs[-1], s)
    return objs


def artist_truth(parts):
    """Per part, what score_part compares with: (edge -> faces, the artist's
    seam edges, the artist's chart count)."""
    truth = []
    for s in parts:
        ef = mesh_edge_faces(s.faces)
        gt = seam_edges(s.tokens)
        truth.append((ef, gt, count_charts(s.faces, gt, ef)))
    return truth


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--model", default=os.path.join(ROOT, "models", "default.sgw"))
    ap.add_argument("--data", default=os.path.join(ROOT, "data", "dataset"))
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--min-per-source", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1, help="surface points and sampling seed")
    ap.add_argument("--methods", default="greedy,sampled")
    ap.add_argument("--json", default="", help="also write the per-part records here")
    a = ap.parse_args(argv)
    runner = os.path.join(a.build, "bench", "engine_runner")
    if not os.path.exists(runner):
        sys.exit(f"{runner} not found: cmake --build {a.build} --target engine_runner")
    _, val = load_split(a.data)
    parts = [first_use_order(s) for s in select_stratified(val, a.n, a.min_per_source)]
    objs = part_objs(parts, "seamgen-encoder-math-")
    truth = artist_truth(parts)

    def run(encoder, sampled):
        extra = ["--sampled"] if sampled else []
        out = subprocess.run([runner, a.model, "--reps=1", "--threads=1", f"--seed={a.seed}",
                              f"--encoder={encoder}"] + extra + objs,
                             check=True, capture_output=True, text=True)
        rows = [json.loads(line) for line in out.stdout.splitlines() if line.startswith("{")]
        assert len(rows) == len(parts), (len(rows), len(parts))
        recs = []
        for s, (ef, gt, gtc), r in zip(parts, truth, rows):
            rec = score_part(s, chains_to_tokens(r["chains"]), ef, gt, gtc)
            rec.update(id=s.id, source=s.source, chains_list=r["chains"])
            recs.append(rec)
        return recs

    print(f"model {a.model}; {len(parts)} validation parts of {a.data} (trainer/evaluate.py selection), "
          f"seed {a.seed}; engine {runner}, one thread")
    print(f"{'method':<8} {'encoder':<5} {'micro F1':>8} {'P':>6} {'R':>6} {'chart MAE':>9} "
          f"{'charts mean':>11} {'artist':>7}")
    dump = {}
    for m in a.methods.split(","):
        sampled = m == "sampled"
        r32, r16 = run("f32", sampled), run("bf16", sampled)
        for enc, recs in (("f32", r32), ("bf16", r16)):
            g = aggregate(recs)
            print(f"{m:<8} {enc:<5} {g['f1']:>8.3f} {g['precision']:>6.3f} {g['recall']:>6.3f} "
                  f"{g['chart_mae']:>9.2f} {g['charts_mean']:>11.2f} {g['gt_charts_mean']:>7.2f}")
        c = paired_comparison(r16, r32)
        same = sum(x["chains_list"] == y["chains_list"] for x, y in zip(r16, r32))
        d_f1 = aggregate(r16)["f1"] - aggregate(r32)["f1"]
        d_mae = aggregate(r16)["chart_mae"] - aggregate(r32)["chart_mae"]
        print(f"{m:<8} bf16 - f32: micro F1 {d_f1:+.3f} [{c['f1_diff_ci'][0]:+.3f}, {c['f1_diff_ci'][1]:+.3f}], "
              f"chart MAE {d_mae:+.2f} [{c['mae_diff_ci'][0]:+.2f}, {c['mae_diff_ci'][1]:+.2f}] (95 % bootstrap); "
              f"per-part F1 better/tie/worse {c['wins']}/{c['ties']}/{c['losses']}; "
              f"same chains on {same}/{len(parts)} parts")
        dump[m] = {"f32": r32, "bf16": r16}
    if a.json:
        with open(a.json, "w") as f:
            json.dump(dump, f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
