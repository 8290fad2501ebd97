"""Side-by-side table of trainer.evaluate runs on the same parts, with paired
bootstrap intervals: post-trained models against their pre-trained start,
the tuned dihedral rule and model-or-rule.

    /usr/bin/python3 -m trainer.posttrain_report --title "megaglest held out" \
        base=out/eval/base_ho.json grpo=out/eval/grpo_ho.json rft=out/eval/rft_ho.json [--out F.md]

Each NAME=FILE is the --json output of `trainer.evaluate ... --methods greedy,union`
on the same parts (same --n, --seed, --sources, --pool). The first one is
the reference model. Rows: the rule (from the first file), then per model
its greedy decoding and its seams united with the rule's. Columns: micro F1
over pooled edges, mean of per-part F1, chart-count MAE. Then the paired
differences with 95 % bootstrap intervals over parts (2,000 resamples):
each model against the rule, against the reference model, and against the
reference model united with the rule.
"""

import argparse
import json
import statistics

import numpy as np


def micro_f1(recs, idx):
    tp = sum(recs[i]["tp"] for i in idx)
    npred = sum(recs[i]["n_pred"] for i in idx)
    ngt = sum(recs[i]["n_gt"] for i in idx)
    p = tp / npred if npred else (1.0 if ngt == 0 else 0.0)
    r = tp / ngt if ngt else 1.0
    return 2 * p * r / (p + r) if p + r > 0 else 0.0


def part_f1(recs, idx):
    return statistics.fmean(recs[i]["f1"] for i in idx)


def chart_mae(recs, idx):
    return statistics.fmean(abs(recs[i]["charts"] - recs[i]["gt_charts"]) for i in idx)


METRICS = [("micro F1", micro_f1), ("mean part F1", part_f1), ("chart MAE", chart_mae)]


def boot(ra, rb, fn, n=2000, seed=0):
    """(difference a - b, low, high) of fn over parts, paired bootstrap."""
    rng = np.random.default_rng(seed)
    m = len(ra)
    full = list(range(m))
    d = fn(ra, full) - fn(rb, full)
    ds = []
    for _ in range(n):
        idx = rng.integers(0, m, m)
        ds.append(fn(ra, idx) - fn(rb, idx))
    lo, hi = np.percentile(ds, [2.5, 97.5])
    return d, lo, hi


def load(path):
    with open(path) as f:
        d = json.load(f)
    return d


def report(title, named, out=None):
    runs = [(n, load(p)) for n, p in named]
    ref_name, ref = runs[0]
    ids = [r["id"] for r in ref["parts"]["dihedral"]]
    rows = [("rule (dihedral > %g deg)" % ref["tuning"]["threshold"], ref["parts"]["dihedral"])]
    for n, d in runs:
        if [r["id"] for r in d["parts"]["greedy"]] != ids:
            raise SystemExit(f"{n}: not the same parts as {ref_name}")
        rows.append((f"{n}: model", d["parts"]["greedy"]))
        if "union" in d["parts"]:
            rows.append((f"{n}: model + rule", d["parts"]["union"]))
    lines = [f"### {title} ({len(ids)} parts)", "",
             "| seams | " + " | ".join(m for m, _ in METRICS) + " |",
             "|---|" + "---:|" * len(METRICS)]
    full = list(range(len(ids)))
    for name, recs in rows:
        lines.append(f"| {name} | " + " | ".join(f"{fn(recs, full):.3f}" for _, fn in METRICS) + " |")
    lines += ["", "Paired differences, 95 % bootstrap interval over parts:", "",
              "| difference | " + " | ".join(m for m, _ in METRICS) + " |",
              "|---|" + "---|" * len(METRICS)]
    rule = ref["parts"]["dihedral"]
    ref_union = ref["parts"].get("union")
    for n, d in runs:
        g = d["parts"]["greedy"]
        pairs = [(f"{n} − rule", g, rule)]
        if n != ref_name:
            pairs.append((f"{n} − {ref_name}", g, ref["parts"]["greedy"]))
            if ref_union is not None:
                pairs.append((f"{n} − ({ref_name} + rule)", g, ref_union))
        elif ref_union is not None:
            pairs.append((f"{n} − ({n} + rule)", g, ref_union))
        for label, a, b in pairs:
            cells = []
            for _, fn in METRICS:
                x, lo, hi = boot(a, b, fn)
                cells.append(f"{x:+.3f} [{lo:+.3f}, {hi:+.3f}]")
            lines.append(f"| {label} | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    if out:
        with open(out, "a") as f:
            f.write(text + "\n")
    print(text)
    return text


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--title", required=True)
    ap.add_argument("--out", default="", help="append the table to this Markdown file")
    ap.add_argument("runs", nargs="+", help="NAME=evaluate.json, the reference first")
    a = ap.parse_args(argv)
    report(a.title, [r.split("=", 1) for r in a.runs], a.out or None)


if __name__ == "__main__":
    main()
