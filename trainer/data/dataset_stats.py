#!/usr/bin/python3
"""seamgen dataset statistics and per-source sampling weights.

Reads the output of `seamgen-dataset` (samples-*.jsonl and stats.json) and
writes

  STATS.md               samples per source / split (SuperTuxKart by role),
                         size histograms, loops vs open chains, what each
                         filter removed, median sizes, the sampling weights
  sampling_weights.json  per-group sampling weights for the trainer

Both files depend only on the dataset (no timestamps, sorted keys), so a
rerun on the same data gives the same bytes.

Usage: /usr/bin/python3 trainer/data/dataset_stats.py [--dataset data/dataset]
       [--out trainer/data]
"""

import argparse
import collections
import glob
import json
import math
import os
import sys

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# Sources in the order of DATA.md; any other source follows, sorted.
SOURCE_ORDER = ["0ad", "megaglest", "supertuxkart", "ufoai", "nexuiz", "openclonk", "quaternius"]

# The weighting rule (documented in STATS.md and in the JSON).
EXPONENT = 0.5                                  # share ∝ effective_samples ** EXPONENT
ROLE_FACTOR = {("supertuxkart", "track"): 0.3}  # per-sample factor inside a source
MAX_SHARE = {"0ad": 0.30}                       # cap on a source's share of draws
WEIGHT_SPLIT = "train"                          # the weights are for drawing training samples

# DATA.md's survey (50..2000 triangles, unique usable parts):
# median triangles / seam edges / UV islands.
SURVEY_MEDIANS = {
    "0ad": (80, 24, 3), "megaglest": (80, 16, 2), "supertuxkart": (96, 24, 3),
    "ufoai": (100, 33, 4), "nexuiz": (114, 19, 3), "openclonk": (103, 26, 3),
}

DASH = "\u2013"   # en dash in bin labels

# Histogram bins: (label, lo, hi) inclusive; None = open end.
def triangle_bins(lo, hi):
    edges = [50, 100, 200, 500, 1000]
    lo = min(lo, edges[0] - 1)
    out, a = [], lo
    for e in edges:
        out.append((a, e - 1))
        a = e
    out.append((a, max(hi, a)))
    return [("%d%s%d" % (a, DASH, b), a, b) for a, b in out]


VERTEX_BINS = [("<25", 0, 24), ("25%s49" % DASH, 25, 49), ("50%s99" % DASH, 50, 99),
               ("100%s199" % DASH, 100, 199), ("200%s499" % DASH, 200, 499), ("\u2265500", 500, None)]
CHAIN_BINS = [("1", 1, 1), ("2", 2, 2), ("3%s4" % DASH, 3, 4), ("5%s9" % DASH, 5, 9),
              ("10%s19" % DASH, 10, 19), ("\u226520", 20, None)]
LOOP_BINS = [("0", 0, 0), ("1", 1, 1), ("2", 2, 2), ("3%s4" % DASH, 3, 4), ("\u22655", 5, None)]


def token_bins(max_tokens):
    edges = [25, 50, 100, 200, 300]
    out, a = [], 1
    for e in edges:
        out.append(("%d%s%d" % (a, DASH, e - 1), a, e - 1))
        a = e
    out.append(("%d%s%d" % (a, DASH, max(max_tokens, a)), a, None))
    return out


# --- reading ------------------------------------------------------------------

def read_dataset(path):
    """(list of per-sample dicts with the scalar fields, stats.json)."""
    with open(os.path.join(path, "stats.json")) as fh:
        stats = json.load(fh)
    rows = []
    for shard in sorted(glob.glob(os.path.join(path, "samples-*.jsonl"))):
        with open(shard) as fh:
            for line in fh:
                if not line.strip():
                    continue
                d = json.loads(line)
                rows.append({
                    "id": d["id"], "source": d["source"], "split": d.get("split", "train"),
                    "role": d.get("role") or "", "triangles": int(d["n_triangles"]),
                    "vertices": len(d["positions"]), "tokens": len(d["tokens"]),
                    "chains": int(d["n_chains"]), "loops": int(d["n_loops"]),
                    "seam_edges": int(d["n_seam_edges"]), "islands": int(d["n_uv_islands"]),
                })
    rows.sort(key=lambda r: r["id"])
    return rows, stats


def ordered_sources(names):
    names = set(names)
    return [s for s in SOURCE_ORDER if s in names] + sorted(names - set(SOURCE_ORDER))


def group_key(source, role):
    return "%s/%s" % (source, role) if role else source


# --- weights ------------------------------------------------------------------

def capped_shares(raw, caps):
    """Normalise raw (dict) to shares summing to 1 such that no source
    exceeds its cap; the mass above a cap goes to the others in proportion
    to their raw values (water filling).  A cap that cannot hold (every
    source capped) is dropped."""
    fixed = {}
    while True:
        free = {k: v for k, v in raw.items() if k not in fixed}
        mass = 1.0 - sum(fixed.values())
        tot = sum(free.values())
        if not free or tot <= 0:
            if fixed and abs(mass) > 1e-12:
                return {k: v / sum(raw.values()) for k, v in raw.items()}   # caps cannot hold
            return dict(fixed)
        shares = {k: mass * v / tot for k, v in free.items()}
        over = [k for k in sorted(shares) if k in caps and shares[k] > caps[k]]
        if not over:
            shares.update(fixed)
            return shares
        for k in over:
            fixed[k] = caps[k]
        if len(fixed) == len(raw):
            return {k: v / sum(raw.values()) for k, v in raw.items()}


def compute_weights(rows):
    train = [r for r in rows if r["split"] == WEIGHT_SPLIT]
    by_group = collections.Counter((r["source"], r["role"]) for r in train)
    sources = ordered_sources({s for s, _ in by_group})
    eff = {s: sum(n * ROLE_FACTOR.get((s, role), 1.0) for (s2, role), n in by_group.items() if s2 == s)
           for s in sources}
    raw = {s: eff[s] ** EXPONENT for s in sources}
    uncapped = {s: raw[s] / sum(raw.values()) for s in sources}
    share = capped_shares(raw, {s: c for s, c in MAX_SHARE.items() if s in raw})
    total = len(train)
    out_sources, out_groups = {}, {}
    for s in sources:
        n = sum(n for (s2, _), n in by_group.items() if s2 == s)
        out_sources[s] = {"samples": n, "effective_samples": round(eff[s], 6),
                          "uncapped_share": round(uncapped[s], 10), "share": round(share[s], 10),
                          "uniform_share": round(n / total, 10)}
        for (s2, role), n_g in sorted(by_group.items()):
            if s2 != s:
                continue
            f = ROLE_FACTOR.get((s, role), 1.0)
            g_share = share[s] * n_g * f / eff[s]
            out_groups[group_key(s, role)] = {
                "source": s, "role": role, "samples": n_g, "role_factor": f,
                "share": round(g_share, 10), "per_sample": float("%.10g" % (g_share / n_g)),
                "vs_uniform": round(g_share / (n_g / total), 6)}
    return {
        "about": "seamgen training sampling weights, written by trainer/data/dataset_stats.py "
                 "(see trainer/data/STATS.md). Draw a training sample with probability "
                 "groups[key].per_sample, key = source, or source/role where the sample has a role "
                 "(supertuxkart). groups[key].share = that group's expected share of draws; "
                 "the shares sum to 1.",
        "split": WEIGHT_SPLIT,
        "rule": {
            "exponent": EXPONENT,
            "source_share": "proportional to effective_samples ** exponent, then capped by max_share",
            "effective_samples": "sum over the source's samples of role_factor (1 unless listed)",
            "role_factor": {group_key(s, r): f for (s, r), f in sorted(ROLE_FACTOR.items())},
            "max_share": dict(sorted(MAX_SHARE.items())),
        },
        "train_samples": total,
        "sources": out_sources,
        "groups": out_groups,
    }


# --- markdown -----------------------------------------------------------------

def table(header, rows, align=None):
    align = align or (["l"] + ["r"] * (len(header) - 1))
    sep = ["---:" if a == "r" else "---" for a in align]
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(sep) + " |"]
    for r in rows:
        lines.append("| " + " | ".join(str(c) for c in r) + " |")
    return "\n".join(lines)


def pct(a, b, digits=1):
    return ("%.*f%%" % (digits, 100.0 * a / b)) if b else "\u2013"


def fmt_median(v):
    if not len(v):
        return "\u2013"
    m = float(np.median(np.asarray(v)))
    return ("%d" % m) if m == int(m) else ("%.1f" % m)


def in_bin(x, lo, hi):
    return x >= lo and (hi is None or x <= hi)


def histogram_table(rows, key, bins, sources):
    cols = sources + ["all"]
    per = {s: [r[key] for r in rows if r["source"] == s] for s in sources}
    per["all"] = [r[key] for r in rows]
    body = []
    for label, lo, hi in bins:
        cells = [label]
        for c in cols:
            n = sum(1 for x in per[c] if in_bin(x, lo, hi))
            cells.append("%d (%s)" % (n, pct(n, len(per[c]), 0)))
        body.append(cells)
    body.append(["**total**"] + ["%d" % len(per[c]) for c in cols])
    return table(["bin"] + cols, body)


def render(rows, stats, weights, dataset_label):
    src_stats = stats.get("sources", {})
    sources = ordered_sources({r["source"] for r in rows} | set(src_stats))
    opts = stats.get("options", {})
    n = len(rows)
    out = []
    w = out.append
    w("# seamgen dataset statistics")
    w("")
    w("Written by `trainer/data/dataset_stats.py` from `%s` (the output of "
      "`seamgen-dataset`); rerun it after rebuilding the dataset. "
      "Options of that build: %s." % (dataset_label, ", ".join(
          "`%s`=%s" % (k, json.dumps(v)) for k, v in sorted(opts.items()))))
    w("")
    w("%d samples (one per kept part), %d shards." % (n, stats.get("shards", 0)))
    w("")

    # samples per source and split
    w("## Samples per source and split")
    w("")
    body = []
    tt = tv = 0
    for s in sources:
        t = sum(1 for r in rows if r["source"] == s and r["split"] == "train")
        v = sum(1 for r in rows if r["source"] == s and r["split"] == "val")
        tt += t
        tv += v
        body.append([s, t, v, t + v, pct(v, t + v), pct(t + v, n)])
    body.append(["**total**", tt, tv, tt + tv, pct(tv, tt + tv), pct(tt + tv, n)])
    w(table(["source", "train", "val", "samples", "val share", "share of samples"], body))
    w("")
    roles = sorted({(r["source"], r["role"]) for r in rows if r["role"]})
    if roles:
        w("By role (SuperTuxKart: `track` = tiling track scenery, `kart`, `prop` = library and "
          "model props):")
        w("")
        body = []
        for s, role in roles:
            t = sum(1 for r in rows if r["source"] == s and r["role"] == role and r["split"] == "train")
            v = sum(1 for r in rows if r["source"] == s and r["role"] == role and r["split"] == "val")
            ns = sum(1 for r in rows if r["source"] == s)
            body.append([s, role, t, v, t + v, pct(t + v, ns)])
        w(table(["source", "role", "train", "val", "samples", "share of source"], body,
                ["l", "l", "r", "r", "r", "r"]))
        w("")

    # histograms
    tri_lo = min([opts.get("min_triangles", 20)] + [r["triangles"] for r in rows])
    tri_hi = max([opts.get("max_triangles", 2000)] + [r["triangles"] for r in rows])
    max_tok = max([opts.get("max_tokens", 400)] + [r["tokens"] for r in rows])
    w("## Size histograms")
    w("")
    w("Counts per sample, with the share of that column in brackets. Vertices are welded "
      "vertices of the part; tokens are the whole sequence including the `[EOC]`s and the final "
      "`[EOS]`; chains count every seam chain, closed loops included.")
    w("")
    for title, key, bins in (("Triangles", "triangles", triangle_bins(tri_lo, tri_hi)),
                             ("Vertices", "vertices", VERTEX_BINS),
                             ("Tokens", "tokens", token_bins(max_tok)),
                             ("Chains", "chains", CHAIN_BINS),
                             ("Loops", "loops", LOOP_BINS)):
        w("### %s per sample" % title)
        w("")
        w(histogram_table(rows, key, bins, sources))
        w("")

    # loops vs open chains
    w("## Loops and open chains")
    w("")
    w("A loop is a chain that ends where it started (a closed seam); every other chain is open.")
    w("")
    body = []
    for s in sources + ["all"]:
        rs = rows if s == "all" else [r for r in rows if r["source"] == s]
        ch = sum(r["chains"] for r in rs)
        lo = sum(r["loops"] for r in rs)
        with_loop = sum(1 for r in rs if r["loops"])
        only = sum(1 for r in rs if r["loops"] and r["loops"] == r["chains"])
        body.append(["**all**" if s == "all" else s, ch, ch - lo, lo, pct(lo, ch), pct(ch - lo, ch),
                     pct(with_loop, len(rs)), pct(only, len(rs))])
    w(table(["source", "chains", "open", "loops", "loop share", "open share",
             "samples with a loop", "samples with only loops"], body))
    w("")

    # filters
    w("## What the filters removed (parts, from stats.json)")
    w("")
    w("`parts` are the edge-connected components of the welded meshes; each is dropped by the "
      "first filter it fails (in this order), or is a geometry duplicate of an earlier part, or "
      "is kept. `too_long` parts (token sequence over `max_tokens` = %s) are **dropped, not "
      "truncated**, so no sample has a cut-off seam set." % opts.get("max_tokens", 400))
    w("")
    filters = list(stats.get("filters", []))
    for s in sources:
        for f in sorted(src_stats.get(s, {}).get("dropped", {})):
            if f not in filters:
                filters.append(f)
    cols = [s for s in sources if s in src_stats]

    def row(label, get):
        vals = [get(src_stats[s]) for s in cols]
        return [label] + vals + [sum(vals)]
    body = [row("meshes", lambda x: x.get("meshes", 0)),
            row("unreadable meshes", lambda x: x.get("unreadable", 0)),
            row("**parts**", lambda x: x.get("parts", 0))]
    for f in filters:
        body.append(row(f, lambda x, f=f: x.get("dropped", {}).get(f, 0)))
    body.append(row("duplicates", lambda x: x.get("duplicates", 0)))
    body.append(row("**kept**", lambda x: x.get("kept", 0)))
    body.append(["kept share of parts"] + [pct(src_stats[s].get("kept", 0), src_stats[s].get("parts", 0))
                                           for s in cols]
                + [pct(sum(src_stats[s].get("kept", 0) for s in cols),
                       sum(src_stats[s].get("parts", 0) for s in cols))])
    w(table(["filter"] + cols + ["total"], body))
    w("")
    w("Without `too_small` (the bulk: tiny components under `min_triangles`):")
    w("")
    body = []
    for s in cols:
        x = src_stats[s]
        big = x.get("parts", 0) - x.get("dropped", {}).get("too_small", 0)
        body.append([s, big, x.get("kept", 0), pct(x.get("kept", 0), big),
                     pct(x.get("duplicates", 0), big)])
    w(table(["source", "parts \u2265 min_triangles", "kept", "kept share", "duplicate share"], body))
    w("")

    # medians
    w("## Median sizes per source")
    w("")
    w("Median triangles / seam edges / UV islands per sample; the second column restricts to "
      "samples of 50 triangles or more, the range of DATA.md's survey (its numbers in the last "
      "column, measured before the UV-quality filters and the token limit).")
    w("")
    body = []
    for s in sources + ["all"]:
        rs = rows if s == "all" else [r for r in rows if r["source"] == s]
        big = [r for r in rs if r["triangles"] >= 50]

        def trio(x):
            return " / ".join(fmt_median([r[k] for r in x]) for k in ("triangles", "seam_edges", "islands"))
        sv = SURVEY_MEDIANS.get(s)
        body.append(["**all**" if s == "all" else s, len(rs), trio(rs), len(big), trio(big),
                     " / ".join(map(str, sv)) if sv else "\u2013"])
    w(table(["source", "samples", "median tris / seams / islands", "samples \u2265 50 tris",
             "median (\u2265 50 tris)", "DATA.md survey"], body))
    w("")
    body = []
    for s in sources + ["all"]:
        rs = rows if s == "all" else [r for r in rows if r["source"] == s]
        body.append(["**all**" if s == "all" else s, fmt_median([r["vertices"] for r in rs]),
                     fmt_median([r["tokens"] for r in rs]), fmt_median([r["chains"] for r in rs]),
                     max([r["tokens"] for r in rs] or [0]),
                     "%.3f" % (sum(r["seam_edges"] for r in rs) / max(1, sum(r["triangles"] for r in rs)))])
    w(table(["source", "median vertices", "median tokens", "median chains", "max tokens",
             "seam edges per triangle"], body))
    w("")

    # weights
    rule = weights["rule"]
    w("## Sampling weights (`sampling_weights.json`)")
    w("")
    w("The trainer draws **%s** samples with these weights, so that no studio's seam style "
      "dominates (DATA.md: balance the sources). Validation is not weighted: report it per "
      "source." % weights["split"])
    w("")
    w("Rule:")
    w("")
    w("1. Effective samples of a source = its %s samples, each counted with its role factor "
      "(%s; 1 for every other sample)." % (
          weights["split"], ", ".join("`%s` \u00d7%g" % (k, v) for k, v in rule["role_factor"].items())
          or "none"))
    w("2. A source's share of draws is proportional to effective samples ^ %g (the square root: "
      "big sources still count more, but far less than in proportion)." % rule["exponent"])
    w("3. Caps: %s; the mass above a cap goes to the other sources in proportion to their "
      "step-2 values." % (", ".join("`%s` \u2264 %g%%" % (k, 100 * v) for k, v in rule["max_share"].items())
                          or "none"))
    w("4. Inside a source the share is spread over its samples in proportion to their role "
      "factor: `per_sample` = group share / group samples. The trainer draws sample *i* with "
      "probability `groups[key].per_sample`, key = `source` or `source/role`.")
    w("")
    w("Expected share of draws per source:")
    w("")
    body = []
    for s, x in weights["sources"].items():
        body.append([s, x["samples"], "%g" % x["effective_samples"], pct(x["uniform_share"], 1),
                     pct(x["uncapped_share"], 1), "**%s**" % pct(x["share"], 1),
                     "%.2f" % (x["share"] / x["uniform_share"]) if x["uniform_share"] else "\u2013"])
    body.append(["**total**", weights["train_samples"],
                 "%g" % round(sum(x["effective_samples"] for x in weights["sources"].values()), 6),
                 pct(sum(x["uniform_share"] for x in weights["sources"].values()), 1),
                 pct(sum(x["uncapped_share"] for x in weights["sources"].values()), 1),
                 pct(sum(x["share"] for x in weights["sources"].values()), 1), ""])
    w(table(["source", "train samples", "effective", "uniform share", "\u221a share (uncapped)",
             "share of draws", "\u00d7 vs uniform"], body))
    w("")
    w("Per group (what the trainer looks up):")
    w("")
    body = []
    for k, g in weights["groups"].items():
        body.append(["`%s`" % k, g["samples"], "%g" % g["role_factor"], pct(g["share"], 1, 2),
                     "%.4g" % g["per_sample"], "%.2f" % g["vs_uniform"]])
    body.append(["**total**", sum(g["samples"] for g in weights["groups"].values()), "",
                 pct(sum(g["share"] for g in weights["groups"].values()), 1, 2), "", ""])
    w(table(["group", "train samples", "role factor", "share of draws", "per sample",
             "\u00d7 vs uniform"], body))
    w("")
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dataset", default=os.path.join(REPO, "data", "dataset"),
                    help="output folder of `seamgen-dataset` (default REPO/data/dataset)")
    ap.add_argument("--out", default=os.path.join(REPO, "trainer", "data"),
                    help="folder for STATS.md and sampling_weights.json (default REPO/trainer/data)")
    args = ap.parse_args(argv)
    rows, stats = read_dataset(args.dataset)
    if not rows:
        sys.stderr.write("dataset_stats: no samples in %s\n" % args.dataset)
        return 1
    weights = compute_weights(rows)
    ds = os.path.abspath(args.dataset)
    label = os.path.relpath(ds, REPO) if ds.startswith(REPO + os.sep) else os.path.basename(ds)
    md = render(rows, stats, weights, label)
    os.makedirs(args.out, exist_ok=True)
    for name, text in (("STATS.md", md + "\n"),
                       ("sampling_weights.json", json.dumps(weights, indent=1, sort_keys=True) + "\n")):
        p = os.path.join(args.out, name)
        with open(p + ".tmp", "w") as fh:
            fh.write(text)
        os.replace(p + ".tmp", p)
    sys.stderr.write("dataset_stats: %d samples -> %s/STATS.md, sampling_weights.json\n"
                     % (len(rows), args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
