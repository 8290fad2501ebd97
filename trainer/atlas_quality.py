"""Atlas quality of models through the whole product path, side by side.

    /usr/bin/python3 -m trainer.atlas_quality --weights models/default.sgw out/new.sgw \
        [--data data/dataset] [--count 200] [--seamgen build/seamgen] [--out results.md] \
        [--variants '' '--merge-slivers 0.1']

On --count validation parts (evenly spaced over the split, the parts
bench/export_val_parts.py picks; each written as a plain OBJ) every weights
file is run through `seamgen cut --weights W --threads 1` (the CLI's
defaults: sampled at T = 0.1, seed 0, bf16 encoder products, the full atlas
stage) and the result through `seamgen eval --json --per-chart`. Reported
per model: charts per part (median, mean), the share of charts with
compactness (4 pi area / perimeter^2) below 0.1 ("comb" or sliver charts)
and below 0.2, the mean compactness, convexity and jaggedness, the share of
parts whose every chart is a disk, and any failed runs.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "bench"))

from export_val_parts import evenly_spaced  # noqa: E402


def write_obj(path, d):
    with open(path, "w") as f:
        for x, y, z in d["positions"]:
            f.write(f"v {x!r} {y!r} {z!r}\n")
        for a, b, c in d["faces"]:
            f.write(f"f {a + 1} {b + 1} {c + 1}\n")


def run_model(seamgen, weights, objs, work, extra=()):
    rows, failed = [], 0
    for p in objs:
        out = os.path.join(work, "cut.obj")
        r = subprocess.run([seamgen, "cut", p, "-o", out, "--weights", weights, "--threads", "1", "-q"] + list(extra),
                           capture_output=True, text=True)
        if r.returncode != 0:
            failed += 1
            continue
        e = subprocess.run([seamgen, "eval", out, "--json", "--per-chart"], capture_output=True, text=True)
        if e.returncode != 0:
            failed += 1
            continue
        rows.append(json.loads(e.stdout)["metrics"])
    return rows, failed


def summary(rows, failed):
    charts = [c for r in rows for c in r["per_chart"]]
    comp = [c["compactness"] for c in charts]
    return {"parts": len(rows), "failed": failed,
            "charts_median": statistics.median(r["charts"] for r in rows),
            "charts_mean": statistics.fmean(r["charts"] for r in rows),
            "comb_share_0.1": sum(x < 0.1 for x in comp) / max(len(comp), 1),
            "comb_share_0.2": sum(x < 0.2 for x in comp) / max(len(comp), 1),
            "compactness_mean": statistics.fmean(r["compactness"] for r in rows),
            "convexity_mean": statistics.fmean(r["convexity"] for r in rows),
            "jaggedness_mean": statistics.fmean(r["jaggedness"] for r in rows),
            "all_disks_share": statistics.fmean(float(all(c["disk"] for c in r["per_chart"])) for r in rows),
            "distortion_mean": statistics.fmean(r["distortion"] for r in rows),
            "angle_preservation_mean": statistics.fmean(r["angle_preservation"] for r in rows),
            "utilisation_mean": statistics.fmean(r.get("utilisation", 0.0) for r in rows)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--weights", nargs="+", required=True)
    ap.add_argument("--data", default="data/dataset")
    ap.add_argument("--count", type=int, default=200)
    ap.add_argument("--seamgen", default="build/seamgen")
    ap.add_argument("--out", default="", help="also write a Markdown table here")
    ap.add_argument("--variants", nargs="+", default=[""],
                    help="extra `seamgen cut` arguments, one string per variant (e.g. '' '--merge-slivers 0.1')")
    a = ap.parse_args(argv)
    _, samples = evenly_spaced(a.data, "val", a.count)
    res = {}
    with tempfile.TemporaryDirectory() as work:
        objs = []
        for i, d in enumerate(samples):
            p = os.path.join(work, f"val-{i:04d}.obj")
            write_obj(p, d)
            objs.append(p)
        for w in a.weights:
            for v in a.variants:
                name = f"{w} {v}".strip()
                rows, failed = run_model(a.seamgen, w, objs, work, v.split())
                res[name] = summary(rows, failed)
                print(json.dumps({name: res[name]}), flush=True)
    if a.out:
        keys = ["parts", "failed", "charts_median", "charts_mean", "comb_share_0.1", "comb_share_0.2",
                "compactness_mean", "convexity_mean", "jaggedness_mean", "all_disks_share", "distortion_mean",
                "angle_preservation_mean", "utilisation_mean"]
        with open(a.out, "w") as f:
            f.write("| weights | " + " | ".join(keys) + " |\n|---|" + "---|" * len(keys) + "\n")
            for w, s in res.items():
                f.write(f"| {w} | " + " | ".join(f"{s[k]:.4g}" if isinstance(s[k], float) else str(s[k])
                                                 for k in keys) + " |\n")
    return res


if __name__ == "__main__":
    main()
