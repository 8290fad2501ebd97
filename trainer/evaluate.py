"""Seam-quality evaluation of a trained checkpoint against the artists' seams.

    /usr/bin/python3 -m trainer.evaluate --ckpt out/train/ckpt_best.pt \
        [--n 300] [--seed 1] [--out trainer/RESULTS.md | results.json] [--json parts.json]

On N validation parts (deterministic, stratified by source: every source gets
min(count, --min-per-source) parts, the rest of N is shared in proportion to
the source's validation count; inside a source the parts are taken evenly
spaced in id order) it generates seams with the reference sampler
(`trainer/sampler.py`: greedy, and sampled at temperature 0.1 with a fixed
seed; one torch thread) and compares them with the ground-truth token chains:

* seam-edge precision / recall / F1 on unique undirected edges, micro over all
  parts and the mean of per-part F1 (a part where both sets are empty has
  F1 = 1), overall and per source;
* chart count (triangles joined across non-seam edges, union-find over
  faces), generated vs artist: median, mean, mean absolute error, exact share;
* share of generations ending with [EOS] before T_max, mean sequence length
  (tokens, [EOS] included) vs the artist's;
* a non-learned baseline: seams = interior edges whose dihedral angle (angle
  between the two face normals, degrees; max over face pairs at a
  non-manifold edge) is above a threshold tuned for micro F1 on training parts;
* seconds per part of the reference sampler (surface points + encode +
  decode), wall clock and process CPU time.

The Markdown output also lists the training facts read from the run
directory (`--run-dir`, default: the checkpoint's directory). A block between
`<!-- discussion:begin -->` and `<!-- discussion:end -->` in an existing
output file is kept when the file is rewritten.
"""

import os

if __name__ == "__main__":   # thread pools must be sized before torch loads
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import glob
import json
import math
import re
import statistics
import sys
import time

import numpy as np

from trainer.masks import EOS, OFFSET

DISC_BEGIN = "<!-- discussion:begin -->"
DISC_END = "<!-- discussion:end -->"


# ------------------------------------------------------------------ edges
def chains_from_tokens(tokens):
    """Vertex chains of a token sequence (stops at [EOS]; edge-less chains dropped)."""
    chains, cur = [], []
    for t in tokens:
        t = int(t)
        if t < OFFSET:
            if len(cur) >= 2:
                chains.append(cur)
            cur = []
            if t == EOS:
                break
        else:
            cur.append(t - OFFSET)
    if len(cur) >= 2:
        chains.append(cur)
    return chains


def seam_edges(tokens):
    """Unique undirected seam edges {(min, max)} of a token sequence."""
    out = set()
    for c in chains_from_tokens(tokens):
        for a, b in zip(c, c[1:]):
            if a != b:
                out.add((a, b) if a < b else (b, a))
    return out


def edge_counts(pred, gt):
    """(true positives, |pred|, |gt|) of two edge sets."""
    pred, gt = set(pred), set(gt)
    return len(pred & gt), len(pred), len(gt)


def prf(tp, n_pred, n_gt):
    """Precision, recall, F1 from counts; empty-vs-empty is a perfect 1, 1, 1."""
    if n_pred == 0 and n_gt == 0:
        return 1.0, 1.0, 1.0
    p = tp / n_pred if n_pred else 0.0
    r = tp / n_gt if n_gt else 0.0
    f = 2 * tp / (n_pred + n_gt)
    return p, r, f


def mesh_edge_faces(faces):
    """{(min, max): [face indices]} over the triangle edges of `faces`."""
    ef = {}
    for fi, (a, b, c) in enumerate(np.asarray(faces, dtype=np.int64).tolist()):
        for u, v in ((a, b), (b, c), (c, a)):
            if u == v:
                continue
            ef.setdefault((u, v) if u < v else (v, u), []).append(fi)
    return ef


def chart_labels(faces, seams, edge_faces=None):
    """Chart root per face: faces joined across every edge that is not a
    seam (union-find over faces). Boundary edges join nothing; isolated
    faces are charts of their own."""
    nf = len(faces)
    ef = edge_faces if edge_faces is not None else mesh_edge_faces(faces)
    parent = list(range(nf))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for e, fs in ef.items():
        if e in seams or len(fs) < 2:
            continue
        r0 = find(fs[0])
        for g in fs[1:]:
            rg = find(g)
            if rg != r0:
                parent[rg] = r0
    return [find(f) for f in range(nf)]


def count_charts(faces, seams, edge_faces=None):
    """Number of charts (chart_labels)."""
    return len(set(chart_labels(faces, seams, edge_faces)))


# -------------------------------------------------------------- baseline
def face_normals(positions, faces):
    pos = np.asarray(positions, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    cr = np.cross(pos[f[:, 1]] - pos[f[:, 0]], pos[f[:, 2]] - pos[f[:, 0]])
    ln = np.linalg.norm(cr, axis=1)
    ok = ln > 1e-20
    n = np.zeros_like(cr)
    n[ok] = cr[ok] / ln[ok, None]
    return n, ok


def dihedral_angles(positions, faces, edge_faces=None):
    """{edge: angle in degrees between the normals of its faces} for interior
    edges (0 = flat, 90 = cube edge, 180 = folded back); the largest pairwise
    angle at a non-manifold edge; 0 when a face is degenerate. Boundary edges
    are left out (they are never seams in the data)."""
    n, ok = face_normals(positions, faces)
    ef = edge_faces if edge_faces is not None else mesh_edge_faces(faces)
    out = {}
    for e, fs in ef.items():
        if len(fs) < 2:
            continue
        best = 0.0
        for i in range(len(fs)):
            for j in range(i + 1, len(fs)):
                a, b = fs[i], fs[j]
                if not (ok[a] and ok[b]):
                    continue
                d = float(np.clip(np.dot(n[a], n[b]), -1.0, 1.0))
                best = max(best, math.degrees(math.acos(d)))
        out[e] = best
    return out


def dihedral_seams(angles, threshold_deg):
    """Edges whose dihedral angle is strictly above the threshold."""
    return {e for e, a in angles.items() if a > threshold_deg}


def tune_threshold(parts, grid=None):
    """parts: iterable of (angles dict, gt edge set). Returns (best threshold,
    its micro F1, [(threshold, micro P, micro R, micro F1)])."""
    grid = list(grid) if grid is not None else [0.5 * k for k in range(0, 361)]
    ang, lab, n_gt = [], [], 0
    for angles, gt in parts:
        n_gt += len(gt)
        for e, a in angles.items():
            ang.append(a)
            lab.append(e in gt)
    ang, lab = np.asarray(ang, dtype=np.float64), np.asarray(lab, dtype=bool)
    order = np.argsort(ang)
    a_sorted, l_sorted = ang[order], lab[order]
    # for threshold t: predicted = angles > t
    tp_suffix = np.concatenate([np.cumsum(l_sorted[::-1])[::-1], [0]])
    table, best = [], (None, -1.0)
    for t in grid:
        k = int(np.searchsorted(a_sorted, t, side="right"))
        n_pred = len(a_sorted) - k
        tp = int(tp_suffix[k])
        p, r, f = prf(tp, n_pred, n_gt)
        table.append((t, p, r, f))
        if f > best[1]:
            best = (t, f)
    return best[0], best[1], table


# -------------------------------------------------------------- selection
def select_stratified(samples, n, min_per_source=20):
    """Deterministic stratified selection: every source gets min(count, min_per_source)
    parts, the rest of n in proportion to the source's count (largest remainders),
    each source's parts evenly spaced in id order. Returns the parts in id order."""
    by_src = {}
    for s in samples:
        by_src.setdefault(s.source, []).append(s)
    for v in by_src.values():
        v.sort(key=lambda s: s.id)
    n = min(n, len(samples))
    quota = {k: min(len(v), min_per_source) for k, v in by_src.items()}
    while sum(quota.values()) > n:           # n smaller than the minimums: trim the largest
        k = max(quota, key=lambda k: (quota[k], k))
        quota[k] -= 1
    rest = n - sum(quota.values())
    while rest > 0:
        room = {k: len(by_src[k]) - quota[k] for k in by_src if len(by_src[k]) > quota[k]}
        if not room:
            break
        tot = sum(len(by_src[k]) for k in room)
        share = {k: rest * len(by_src[k]) / tot for k in room}
        add = {k: min(room[k], int(math.floor(share[k]))) for k in room}
        left = rest - sum(add.values())
        for k in sorted(room, key=lambda k: (-(share[k] - math.floor(share[k])), k)):
            if left <= 0:
                break
            if add[k] < room[k]:
                add[k] += 1
                left -= 1
        if sum(add.values()) == 0:
            break
        for k in add:
            quota[k] += add[k]
        rest = n - sum(quota.values())
    out = []
    for k, v in by_src.items():
        q = quota[k]
        if q <= 0:
            continue
        step = len(v) / q
        out.extend(v[int(math.floor(i * step + step / 2))] for i in range(q))
    out.sort(key=lambda s: s.id)
    return out


def load_split(path, t_max=400):
    """(train, val) samples of every samples-*.jsonl under path, like
    dataset.load_shards (invalid samples dropped), with the stored
    n_uv_islands / n_seam_edges kept in Sample.meta."""
    from trainer.dataset import sample_from_json, validate_sample
    train, val = [], []
    for fn in sorted(glob.glob(os.path.join(path, "samples-*.jsonl"))):
        with open(fn) as f:
            for line in f:
                if not line.strip():
                    continue
                d = json.loads(line)
                s = sample_from_json(d)
                if validate_sample(s, t_max) is not None:
                    continue
                for k in ("n_uv_islands", "n_seam_edges"):
                    if k in d:
                        s.meta[k] = d[k]
                (val if s.split == "val" else train).append(s)
    return train, val


# ---------------------------------------------------------------- scoring
def score_part(s, tokens, edge_faces=None, gt_edges=None, gt_charts=None):
    """Per-part record of one prediction (token list) against the sample's ground truth."""
    ef = edge_faces if edge_faces is not None else mesh_edge_faces(s.faces)
    gt = gt_edges if gt_edges is not None else seam_edges(s.tokens)
    pred = seam_edges(tokens)
    tp, npred, ngt = edge_counts(pred, gt)
    charts = count_charts(s.faces, pred, ef)
    gtc = gt_charts if gt_charts is not None else count_charts(s.faces, gt, ef)
    return {"tp": tp, "n_pred": npred, "n_gt": ngt, "f1": prf(tp, npred, ngt)[2],
            "chains": len(chains_from_tokens(tokens)), "gt_chains": len(chains_from_tokens(s.tokens)),
            "charts": charts, "gt_charts": gtc, "n_tokens": len(tokens),
            "gt_tokens": int(len(s.tokens)), "eos": bool(len(tokens) and tokens[-1] == EOS)}


def tokens_from_edges(edges):
    """A token list for an edge set (one 2-vertex chain per edge, then [EOS]);
    used for the baseline, so that it is scored by the same code."""
    toks = []
    for a, b in sorted(edges):
        toks += [a + OFFSET, b + OFFSET, 0]
    if toks:
        toks[-1] = EOS
    else:
        toks = [EOS]
    return toks


def aggregate(records):
    """Summary of a list of per-part records (score_part output + 'source')."""
    if not records:
        return {}
    tp = sum(r["tp"] for r in records)
    npred = sum(r["n_pred"] for r in records)
    ngt = sum(r["n_gt"] for r in records)
    p, r_, f = prf(tp, npred, ngt)
    ch = [r["charts"] for r in records]
    gch = [r["gt_charts"] for r in records]
    out = {"parts": len(records), "precision": p, "recall": r_, "f1": f,
           "mean_part_f1": statistics.fmean(x["f1"] for x in records),
           "charts_median": statistics.median(ch), "charts_mean": statistics.fmean(ch),
           "gt_charts_median": statistics.median(gch), "gt_charts_mean": statistics.fmean(gch),
           "chart_mae": statistics.fmean(abs(a - b) for a, b in zip(ch, gch)),
           "chart_ae_median": statistics.median(abs(a - b) for a, b in zip(ch, gch)),
           "chart_exact": statistics.fmean(float(a == b) for a, b in zip(ch, gch)),
           "eos_share": statistics.fmean(float(x["eos"]) for x in records),
           "tokens_mean": statistics.fmean(x["n_tokens"] for x in records),
           "gt_tokens_mean": statistics.fmean(x["gt_tokens"] for x in records),
           "pred_edges_mean": npred / len(records), "gt_edges_mean": ngt / len(records)}
    if "chains" in records[0]:
        out["chains_mean"] = statistics.fmean(x["chains"] for x in records)
        out["gt_chains_mean"] = statistics.fmean(x["gt_chains"] for x in records)
    if "wall_s" in records[0]:
        out["wall_s_mean"] = statistics.fmean(x["wall_s"] for x in records)
        out["cpu_s_mean"] = statistics.fmean(x["cpu_s"] for x in records)
        out["wall_s_median"] = statistics.median(x["wall_s"] for x in records)
        steps = sum(x["n_tokens"] for x in records)
        out["ms_per_step"] = 1000 * sum(x["wall_s"] for x in records) / max(steps, 1)
    return out


def aggregate_by_source(records):
    by = {}
    for r in records:
        by.setdefault(r["source"], []).append(r)
    return {"overall": aggregate(records), **{k: aggregate(v) for k, v in sorted(by.items())}}


def evaluate_parts(samples, methods, log=None):
    """methods: {name: fn(sample) -> token list}. Returns {name: [per-part records]};
    each record also has source, id, wall_s and cpu_s of the call."""
    res = {m: [] for m in methods}
    for i, s in enumerate(samples):
        ef = mesh_edge_faces(s.faces)
        gt = seam_edges(s.tokens)
        gtc = count_charts(s.faces, gt, ef)
        for m, fn in methods.items():
            w0, c0 = time.perf_counter(), time.process_time()
            toks = fn(s)
            w1, c1 = time.perf_counter(), time.process_time()
            rec = score_part(s, toks, ef, gt, gtc)
            rec.update(id=s.id, source=s.source, n_vertices=int(s.n), n_faces=int(len(s.faces)),
                       wall_s=w1 - w0, cpu_s=c1 - c0)
            res[m].append(rec)
        if log and (i + 1) % 25 == 0:
            log(f"  {i + 1}/{len(samples)} parts")
    return res


# -------------------------------------------------------- training facts
def last_run_lines(lines):
    """The log lines of the last training run in a train.log: from its last start, or, when that
    start resumed an earlier one (train.py --resume: "resumed from ... at epoch E"), from the
    first start of that chain of resumes. Step lines that a resume redid (epoch E and later,
    logged before the stop) are left out."""
    starts = [i for i, l in enumerate(lines) if " threads; BLAS" in l]
    if not starts:
        return lines
    segs = [lines[a:b] for a, b in zip(starts, starts[1:] + [len(lines)])]
    chain = [segs[-1]]
    k = len(segs) - 1
    while k > 0:
        found = [re.search(r"resumed from .* at epoch (\d+)", l) for l in segs[k] if "resumed from" in l]
        if not found or not found[0]:
            break
        redo = int(found[0].group(1))
        k -= 1
        chain.insert(0, [l for l in segs[k]
                         if not ((m := re.search(r" ep (\d+) step ", l)) and int(m.group(1)) >= redo)])
    return [l for seg in chain for l in seg]


def training_facts(run_dir):
    """Facts of the training run in run_dir (train.log, metrics.jsonl)."""
    facts = {"run_dir": run_dir}
    mpath = os.path.join(run_dir, "metrics.jsonl")
    recs = []
    if os.path.exists(mpath):
        with open(mpath) as f:
            recs = [json.loads(l) for l in f if l.strip()]
    facts["epochs"] = recs
    lpath = os.path.join(run_dir, "train.log")
    step_loss = {}          # epoch -> [running step losses]
    step_sps = []
    lines = []
    if os.path.exists(lpath):
        with open(lpath) as f:
            lines = f.read().splitlines()
    run = last_run_lines(lines)
    for l in run:
        m = re.search(r" ep (\d+) step (\d+) loss ([0-9.]+) .* ([0-9.]+) samples/s", l)
        if m:
            step_loss.setdefault(int(m.group(1)), []).append(float(m.group(3)))
            step_sps.append(float(m.group(4)))
        if "planning" in l and "epochs" in l:
            facts["plan"] = l[20:]
        if l[20:].startswith(("early stop", "stopping:")):
            facts["stop"] = l[20:]
        if "sources (train count" in l:
            facts["sources"] = l[20:]
        if " train config {" in l:
            try:
                facts["train_config"] = json.loads(l[l.index("{"):])
            except ValueError:
                pass
        if " model seamgen" in l and "parameters" in l:
            facts["model_line"] = l[20:l.index("parameters") + len("parameters")]
    if run:
        facts["log_first"] = run[0][:19]
        facts["log_last"] = run[-1][:19]
    facts["step_samples_per_s"] = step_sps
    facts["train_loss_last_window"] = {k: v[-1] for k, v in step_loss.items()}
    facts["train_loss_epoch_mean"] = {k: statistics.fmean(v) for k, v in step_loss.items()}
    return facts


# ------------------------------------------------------------------ output
def fmt(x, d=3):
    return "—" if x is None else (f"{x:.{d}f}" if isinstance(x, float) else str(x))


def metric_table(summary, methods, sources):
    rows = ["| source | parts | method | P | R | F1 (micro) | mean part F1 | charts median (artist) "
            "| charts mean (artist) | chart MAE | chart abs. err. median | chart exact |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for src in sources:
        for m in methods:
            a = summary[m].get(src)
            if not a:
                continue
            name = "**all**" if src == "overall" else src
            rows.append(f"| {name} | {a['parts']} | {m} | {a['precision']:.3f} | {a['recall']:.3f} | "
                        f"**{a['f1']:.3f}** | {a['mean_part_f1']:.3f} | "
                        f"{fmt(a['charts_median'], 1)} ({fmt(a['gt_charts_median'], 1)}) | "
                        f"{a['charts_mean']:.2f} ({a['gt_charts_mean']:.2f}) | "
                        f"**{a['chart_mae']:.2f}** | {fmt(a['chart_ae_median'], 1)} | {a['chart_exact']:.2f} |")
    return "\n".join(rows)


def paired_comparison(ra, rb, n_boot=2000, seed=0):
    """Method a vs method b on the same parts (record lists in the same order):
    per-part F1 wins / ties / losses, and bootstrap (over parts) 95 % intervals
    of the micro-F1 difference a - b and of the chart-MAE difference a - b."""
    assert [x["id"] for x in ra] == [x["id"] for x in rb]
    fa = np.array([x["f1"] for x in ra])
    fb = np.array([x["f1"] for x in rb])
    A = np.array([[x["tp"], x["n_pred"], x["n_gt"], abs(x["charts"] - x["gt_charts"])] for x in ra], float)
    B = np.array([[x["tp"], x["n_pred"], x["n_gt"], abs(x["charts"] - x["gt_charts"])] for x in rb], float)
    rng = np.random.default_rng(seed)
    n = len(ra)
    idx = rng.integers(0, n, size=(n_boot, n))

    def micro(M):
        s = M[idx].sum(axis=1)
        den = s[:, 1] + s[:, 2]
        return np.where(den > 0, 2 * s[:, 0] / np.maximum(den, 1e-12), 1.0), s[:, 3] / n

    f_a, c_a = micro(A)
    f_b, c_b = micro(B)
    df, dc = f_a - f_b, c_a - c_b
    return {"wins": int((fa > fb + 1e-12).sum()), "ties": int((np.abs(fa - fb) <= 1e-12).sum()),
            "losses": int((fa < fb - 1e-12).sum()),
            "f1_diff_ci": (float(np.percentile(df, 2.5)), float(np.percentile(df, 97.5))),
            "mae_diff_ci": (float(np.percentile(dc, 2.5)), float(np.percentile(dc, 97.5)))}


def comparison_table(recs, model_methods, base):
    rows = ["| source | method | micro F1 − baseline [95 % CI] | chart MAE − baseline [95 % CI] "
            "| per-part F1 better / tie / worse |", "|---|---|---|---|---|"]
    srcs = ["overall"] + sorted({r["source"] for r in recs[base]})
    for src in srcs:
        for m in model_methods:
            ra = [r for r in recs[m] if src == "overall" or r["source"] == src]
            rb = [r for r in recs[base] if src == "overall" or r["source"] == src]
            c = paired_comparison(ra, rb)
            fa, fb = aggregate(ra), aggregate(rb)
            rows.append(f"| {'**all**' if src == 'overall' else src} | {m} | "
                        f"{fa['f1'] - fb['f1']:+.3f} [{c['f1_diff_ci'][0]:+.3f}, {c['f1_diff_ci'][1]:+.3f}] | "
                        f"{fa['chart_mae'] - fb['chart_mae']:+.2f} [{c['mae_diff_ci'][0]:+.2f}, "
                        f"{c['mae_diff_ci'][1]:+.2f}] | {c['wins']} / {c['ties']} / {c['losses']} |")
    return "\n".join(rows)


SIZE_BINS = ((0, 40, "≤ 40 vertices"), (41, 100, "41–100 vertices"), (101, 10 ** 9, "> 100 vertices"))


def size_table(recs, methods):
    """Micro F1 / chart MAE by part size, and on the parts whose generation ended with [EOS]."""
    rows = ["| parts | n | " + " | ".join(f"{m} F1 / chart MAE" for m in methods) + " |",
            "|---|---|" + "---|" * len(methods)]
    groups = [(name, lambda r, lo=lo, hi=hi: lo <= r["n_vertices"] <= hi) for lo, hi, name in SIZE_BINS]
    first = [m for m in methods if m != "dihedral"][:1]
    if first:
        eos_ids = {r["id"] for r in recs[first[0]] if r["eos"]}
        groups.append((f"{first[0]} ended with [EOS]", lambda r: r["id"] in eos_ids))
        groups.append((f"{first[0]} hit T_max", lambda r: r["id"] not in eos_ids))
    for name, keep in groups:
        cells, n = [], 0
        for m in methods:
            sel = [r for r in recs[m] if keep(r)]
            n = len(sel)
            a = aggregate(sel)
            cells.append(f"{a['f1']:.3f} / {a['chart_mae']:.2f}" if a else "—")
        rows.append(f"| {name} | {n} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def auto_findings(summary, model_methods, base):
    """Plain statements derived from the numbers (model vs baseline)."""
    out = []
    b = summary[base]
    for m in model_methods:
        a = summary[m]
        o, bo = a["overall"], b["overall"]
        out.append(f"* **{m}** vs baseline, all parts: micro F1 {o['f1']:.3f} vs {bo['f1']:.3f} "
                   f"({'better' if o['f1'] > bo['f1'] else 'worse'}), mean part F1 "
                   f"{o['mean_part_f1']:.3f} vs {bo['mean_part_f1']:.3f}, chart-count MAE "
                   f"{o['chart_mae']:.2f} vs {bo['chart_mae']:.2f} "
                   f"({'better' if o['chart_mae'] < bo['chart_mae'] else 'worse'}), median chart-count "
                   f"error {o['chart_ae_median']:g} vs {bo['chart_ae_median']:g}, [EOS] share "
                   f"{o['eos_share']:.3f}.")
        srcs = [k for k in a if k != "overall"]
        f_win = [k for k in srcs if a[k]["f1"] > b[k]["f1"]]
        c_win = [k for k in srcs if a[k]["chart_mae"] < b[k]["chart_mae"]]
        out.append(f"  * F1 higher than the baseline on {len(f_win)}/{len(srcs)} sources"
                   f"{(' (' + ', '.join(f_win) + ')') if f_win else ''}; "
                   f"lower chart-count MAE on {len(c_win)}/{len(srcs)}"
                   f"{(' (' + ', '.join(c_win) + ')') if c_win else ''}.")
    return "\n".join(out)


def write_markdown(path, res, facts, args, ckpt_info, tuning, nll):
    summary = res["summary"]
    methods = list(summary)
    model_methods = [m for m in methods if m != "dihedral"]
    sources = ["overall"] + sorted(k for k in summary[methods[0]] if k != "overall")
    L = []
    L.append("# seamgen: seam quality of the trained model vs a dihedral-angle baseline\n")
    L.append(f"Generated by `{res['command']}` on {res['date']} "
             f"(`trainer/evaluate.py`; {res['wall_total_s'] / 60:.1f} min).\n")
    L.append(f"* Checkpoint: `{args.ckpt}` — end of epoch {ckpt_info.get('epoch')} "
             f"(index from 0; {ckpt_info.get('params', 0):,} parameters, preset d={ckpt_info.get('d')}, "
             f"{ckpt_info.get('n_dec_layers')} decoder layers), best validation NLL "
             f"{fmt(ckpt_info.get('best_val'), 4)}.")
    sel = res["selection"]
    L.append(f"* Parts: {sel['n']} validation parts of {sel['val_total']}, stratified by source "
             f"(min {args.min_per_source} per source, rest proportional, evenly spaced in id order): "
             + ", ".join(f"{k} {v}" for k, v in sorted(sel["per_source"].items())) + ".")
    L.append(f"* Methods: **greedy** and **sampled** (T = {args.temperature}, seed {args.seed}) are the "
             f"reference sampler (`trainer/sampler.generate`, KV cache, T_max = {res['t_max']}, "
             f"surface points PCG32 seed {args.seed}); **dihedral** = interior edges with dihedral angle "
             f"> {tuning['threshold']}° (tuned for micro F1 on {tuning['parts']} training parts, "
             f"micro F1 there {tuning['f1']:.3f}; grid 0–180° in 0.5° steps).")
    L.append("* Seam edges: unique undirected edges of the chains. Charts: faces joined across "
             "every non-seam edge (union-find); on the data, the artist's chart count computed this "
             "way equals the stored `n_uv_islands`"
             f" ({res['gt_islands_agree']}/{sel['n']} parts here).\n")
    L.append("## Seam edges and charts (validation)\n")
    L.append("P / R / F1 micro = pooled over all parts' edges; mean part F1 = average of per-part F1 "
             "(empty vs empty counts as 1). Chart MAE = mean |charts − artist charts|; "
             "chart exact = share of parts with exactly the artist's chart count.\n")
    L.append(metric_table(summary, methods, sources))
    L.append("\nModel minus baseline on the same parts (bootstrap over parts, 2,000 resamples; "
             "positive F1 difference = model better, negative MAE difference = model better):\n")
    L.append(comparison_table(res["records"], model_methods, "dihedral"))
    L.append("\nBy part size (vertices) and by how the greedy generation ended (micro F1 / chart MAE):\n")
    L.append(size_table(res["records"], methods))
    L.append("\n## Sequences and speed\n")
    L.append("| method | ended with [EOS] | hit T_max | mean tokens (artist) | mean seam edges (artist) "
             "| mean chains (artist) | s/part wall (median) | s/part CPU | ms/step |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for m in methods:
        o = summary[m]["overall"]
        seq = (f"{o['eos_share']:.3f} | {1 - o['eos_share']:.3f} | {o['tokens_mean']:.1f} "
               f"({o['gt_tokens_mean']:.1f})") if m != "dihedral" else f"— | — | — ({o['gt_tokens_mean']:.1f})"
        chains = (f"{o['chains_mean']:.1f} ({o['gt_chains_mean']:.1f})" if m != "dihedral"
                  else f"— ({o['gt_chains_mean']:.1f})")
        L.append(f"| {m} | {seq} | {o['pred_edges_mean']:.1f} ({o['gt_edges_mean']:.1f}) | {chains} | "
                 f"{o['wall_s_mean']:.4f} ({o['wall_s_median']:.4f}) | {o['cpu_s_mean']:.4f} | "
                 + (f"{o['ms_per_step']:.2f} |" if m != "dihedral" else "— |"))
    L.append("")
    L.append(f"Timing: one torch thread, {res['machine']}; per part = PCG32 surface points "
             f"({res['n_points']}) + encode + KV-cached decode (the dihedral baseline: angles + "
             f"threshold). {res['load_note']} This is the baseline for the C++ engine.\n")
    L.append("Per-source sequence statistics:\n")
    L.append("| source | method | [EOS] share | mean tokens (artist) | mean seam edges (artist) "
             "| mean chains (artist) |")
    L.append("|---|---|---|---|---|---|")
    for src in sources[1:]:
        for m in model_methods:
            a = summary[m][src]
            L.append(f"| {src} | {m} | {a['eos_share']:.3f} | {a['tokens_mean']:.1f} "
                     f"({a['gt_tokens_mean']:.1f}) | {a['pred_edges_mean']:.1f} ({a['gt_edges_mean']:.1f}) | "
                     f"{a['chains_mean']:.1f} ({a['gt_chains_mean']:.1f}) |")
    L.append("")
    L.append("## Dihedral threshold (training parts)\n")
    L.append("| threshold ° | P | R | micro F1 |")
    L.append("|---|---|---|---|")
    for t, p, r, f in tuning["table"]:
        if t % 10 == 0 or t == tuning["threshold"]:
            mark = " **(chosen)**" if t == tuning["threshold"] else ""
            L.append(f"| {t:g}{mark} | {p:.3f} | {r:.3f} | {f:.3f} |")
    L.append("")
    L.append("## Training run\n")
    L.append(training_section(facts, ckpt_info, nll))
    L.append("\n## Findings (computed from the tables above)\n")
    L.append(auto_findings(summary, model_methods, "dihedral"))
    L.append("")
    disc = ("## Discussion\n\n(not written yet)\n")
    if os.path.exists(path):
        with open(path) as f:
            old = f.read()
        i, j = old.find(DISC_BEGIN), old.find(DISC_END)
        if i >= 0 and j > i:
            disc = old[i + len(DISC_BEGIN):j].strip("\n") + "\n"
    L.append(DISC_BEGIN)
    L.append(disc)
    L.append(DISC_END)
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")


def training_section(facts, ckpt_info, nll):
    ep = [r for r in facts.get("epochs", []) if "samples_per_s" in r]   # pre-training epochs only
    L = []
    if not ep:
        return "(no pre-training epochs in " + facts["run_dir"] + "/metrics.jsonl; a post-training run " \
               "logs its iterations in train.log)"
    last = ep[-1]
    best = min(ep, key=lambda r: r.get("val_nll", float("inf")))
    sps = [r["samples_per_s"] for r in ep]
    L.append(f"* Run directory `{facts['run_dir']}`: log from {facts.get('log_first')} to "
             f"{facts.get('log_last')}; {len(ep)} epochs logged, training time "
             f"{last['elapsed_h']:.2f} h (incl. validation), {last['step']} optimizer steps.")
    tc = facts.get("train_config")
    if tc:
        L.append(f"* {facts.get('model_line', 'model')}; batch {tc.get('batch_size')}, lr {tc.get('lr')}, "
                 f"--time-budget-h {tc.get('time_budget_h')}, --max-hours {tc.get('max_hours')}, "
                 f"patience {tc.get('patience')}, sampling weights `{tc.get('sampling_weights') or '-'}`.")
    if facts.get("sources"):
        L.append(f"* {facts['sources']}.")
    if facts.get("plan"):
        L.append(f"* {facts['plan']}.")
    L.append(f"* {facts['stop']}." if facts.get("stop") else
             "* No early-stop / wall-clock-cap line in the log (the run finished its planned epochs, "
             "or was still running when this was written).")
    if facts.get("step_samples_per_s"):
        s = facts["step_samples_per_s"]
        L.append(f"* Throughput: {statistics.fmean(sps):.1f} samples/s per epoch on average "
                 f"(range {min(sps):.1f}–{max(sps):.1f}; step-log readings {min(s):.1f}–{max(s):.1f}), "
                 f"{statistics.fmean(r['tokens_per_s'] for r in ep):.0f} tokens/s.")
    L.append(f"* Best epoch {best['epoch']}: validation NLL {best['val_nll']:.4f}, next-token accuracy "
             f"{best['val_acc']:.3f} (chain start: NLL {best['val_start_nll']:.3f}, accuracy "
             f"{best['val_start_acc']:.3f}); the evaluated checkpoint is epoch {ckpt_info.get('epoch')}.")
    if nll:
        L.append(f"* Teacher-forced, eval mode (no dropout, no augmentation) with this checkpoint: "
                 f"train NLL {nll['train']['val_nll']:.4f} / accuracy {nll['train']['val_acc']:.3f} "
                 f"on the {nll['train_parts']} tuning training parts; validation NLL "
                 f"{nll['val']['val_nll']:.4f} / accuracy {nll['val']['val_acc']:.3f} on the "
                 f"{nll['val_parts']} evaluated parts.")
    L.append("")
    L.append("| epoch | train NLL (epoch mean of the 50-step log windows; dropout + aug.) | last window "
             "| val NLL | val acc | val start NLL | val start acc | samples/s | lr | elapsed h |")
    L.append("|---|---|---|---|---|---|---|---|---|---|")
    tl = facts.get("train_loss_last_window", {})
    tm = facts.get("train_loss_epoch_mean", {})
    for r in ep:
        b = " **(best)**" if r["epoch"] == best["epoch"] else ""
        L.append(f"| {r['epoch']}{b} | {fmt(tm.get(r['epoch']), 4)} | {fmt(tl.get(r['epoch']), 4)} | "
                 f"{r['val_nll']:.4f} | {r['val_acc']:.3f} | "
                 f"{r['val_start_nll']:.3f} | {r['val_start_acc']:.3f} | {r['samples_per_s']:.1f} | "
                 f"{r['lr']:.2e} | {r['elapsed_h']:.2f} |")
    ps = best.get("per_source")
    if ps:
        L.append("")
        L.append("Validation NLL / accuracy per source at the best epoch (full validation split): "
                 + ", ".join(f"{k} {v['nll']:.3f} / {v['acc']:.3f}" for k, v in sorted(ps.items())) + ".")
    return "\n".join(L)


# -------------------------------------------------------------------- main
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ckpt", required=True)
    ap.add_argument("--data", default="data/dataset")
    ap.add_argument("--n", type=int, default=300, help="validation parts")
    ap.add_argument("--min-per-source", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1, help="decode + surface-point seed")
    ap.add_argument("--temperature", type=float, default=0.1)
    ap.add_argument("--tune-n", type=int, default=500, help="training parts for the dihedral threshold")
    ap.add_argument("--run-dir", default="", help="training run directory (default: the checkpoint's)")
    ap.add_argument("--out", default="trainer/RESULTS.md", help=".md (tables) or .json (summary)")
    ap.add_argument("--json", default="", help="also write the summary + per-part records here")
    ap.add_argument("--no-nll", action="store_true", help="skip the teacher-forced NLL check")
    ap.add_argument("--methods", default="greedy,sampled")
    ap.add_argument("--group-stop", type=int, default=-1,
                    help="override the model's grouped stop decision (0/1; default: the checkpoint's)")
    ap.add_argument("--eos-bias", type=float, default=None, help="override decoding.eos_bias")
    ap.add_argument("--eoc-bias", type=float, default=None, help="override decoding.eoc_bias")
    ap.add_argument("--tune-pool", action="store_true",
                    help="evaluate on the training parts used to tune the baseline (for choosing decoding settings)")
    ap.add_argument("--sources", default="", help="evaluate only these sources (comma list)")
    ap.add_argument("--pool", default="val", choices=["val", "all"],
                    help="parts to evaluate: the validation split, or train+val of --sources "
                         "(for a model trained with --holdout-source)")
    ap.add_argument("--tune-exclude", default=None,
                    help="sources left out of the baseline's threshold tuning (comma list; default: "
                         "--sources). For a model trained with --holdout-source SRC evaluated on the "
                         "other sources, pass SRC so the baseline sees what the model saw")
    a = ap.parse_args(argv)

    import torch
    torch.set_num_threads(1)
    from trainer.dataset import sample_surface_pcg, sample_surface_numpy, single_batch
    from trainer.sampler import generate
    from trainer.train import load_model, evaluate as teacher_forced

    t_all = time.time()
    log = lambda m: print(time.strftime("%H:%M:%S ") + m, flush=True)
    ck = torch.load(a.ckpt, map_location="cpu")
    model = load_model(a.ckpt)
    if a.group_stop >= 0:
        model.cfg.group_stop = a.group_stop
    if a.eos_bias is not None:
        model.cfg.eos_bias = a.eos_bias
    if a.eoc_bias is not None:
        model.cfg.eoc_bias = a.eoc_bias
    st = ck.get("state", {})
    ck_train_cfg = ck.get("train_config")
    ckpt_info = {"epoch": st.get("epoch", 0) - 1, "best_val": st.get("best_val"),
                 "params": sum(p.numel() for p in model.parameters()),
                 "d": model.cfg.d, "n_dec_layers": model.cfg.n_dec_layers}
    del ck
    log(f"checkpoint {a.ckpt}: epoch {ckpt_info['epoch']}, best val {ckpt_info['best_val']}")
    train, val = load_split(a.data, t_max=model.cfg.t_max)
    log(f"loaded {len(train)} train / {len(val)} val samples")
    srcs = set(x for x in a.sources.split(",") if x)
    pool = val + train if a.pool == "all" else val
    if srcs:
        pool = [s for s in pool if s.source in srcs]
    tune_excl = srcs if a.tune_exclude is None else set(x for x in a.tune_exclude.split(",") if x)
    if tune_excl:
        train = [s for s in train if s.source not in tune_excl]   # the baseline is tuned without them
        log(f"baseline tuned without {sorted(tune_excl)}")
    parts = select_stratified(pool, a.n, a.min_per_source)
    tune_parts = select_stratified(train, a.tune_n, a.min_per_source)
    if a.tune_pool:
        parts = tune_parts[::max(1, len(tune_parts) // a.n)][:a.n]
    per_src = {}
    for s in parts:
        per_src[s.source] = per_src.get(s.source, 0) + 1
    log(f"selected {len(parts)} val parts: {per_src}")

    # dihedral threshold on training parts
    tp_in = []
    for s in tune_parts:
        tp_in.append((dihedral_angles(s.positions, s.faces), seam_edges(s.tokens)))
    thr, thr_f1, table = tune_threshold(tp_in)
    log(f"dihedral threshold {thr} deg (train micro F1 {thr_f1:.3f})")
    del tp_in

    n_points = model.cfg.n_points

    greedy_cache = {}

    def run_model(greedy):
        def fn(s):
            if greedy and s.id in greedy_cache:
                return greedy_cache[s.id]
            pts = sample_surface_pcg(s.positions, s.faces, n_points, a.seed)
            r = generate(model, single_batch(s, pts, bool(model.cfg.vert_cues)), s.n, s.ring_offsets, s.ring, faces=s.faces, positions=s.positions, seed=a.seed,
                         temperature=a.temperature, greedy=greedy)
            if greedy:
                greedy_cache[s.id] = r["tokens"]
            return r["tokens"]
        return fn

    def run_dihedral(s):
        return tokens_from_edges(dihedral_seams(dihedral_angles(s.positions, s.faces), thr))

    def run_union(s):   # the greedy model's seams united with the tuned rule's
        g = seam_edges(run_model(True)(s))
        return tokens_from_edges(g | dihedral_seams(dihedral_angles(s.positions, s.faces), thr))

    methods = {}
    for m in a.methods.split(","):
        methods[m] = run_union if m == "union" else run_model(m == "greedy")
    methods["dihedral"] = run_dihedral
    load_before = os.getloadavg()
    t0 = time.time()
    recs = evaluate_parts(parts, methods, log=log)
    load_after = os.getloadavg()
    log(f"generation done in {time.time() - t0:.0f}s")
    # the baseline's token list is synthetic: its length/EOS columns are not meaningful
    for r in recs["dihedral"]:
        r["n_tokens"], r["eos"] = 0, True
    summary = {m: aggregate_by_source(v) for m, v in recs.items()}
    gt_agree = sum(1 for s, r in zip(parts, recs["dihedral"])
                   if s.meta.get("n_uv_islands", r["gt_charts"]) == r["gt_charts"])

    nll = None
    if not a.no_nll:
        rng = np.random.default_rng(12345)
        eos_rule = (ck_train_cfg or {}).get("eos_rule", "chain")
        if eos_rule != "chain":                  # teacher forcing in the form the model was trained on
            from trainer.dataset import Sample, with_eos_rule
            conv = lambda ps: [Sample(s.id, s.source, s.split, s.positions, s.normals, s.faces,
                                      s.ring_offsets, s.ring, with_eos_rule(s.tokens, eos_rule),
                                      s.family, s.source_file, s.meta) for s in ps]
            parts_tf, tune_tf = conv(parts), conv(tune_parts)
        else:
            parts_tf, tune_tf = parts, tune_parts
        vp = [sample_surface_numpy(s.positions, s.faces, n_points, rng) for s in parts]
        tp = [sample_surface_numpy(s.positions, s.faces, n_points, rng) for s in tune_parts]
        nll = {"val": teacher_forced(model, parts_tf, vp, 32), "train": teacher_forced(model, tune_tf, tp, 32),
               "val_parts": len(parts), "train_parts": len(tune_parts)}
        model.eval()
        log(f"teacher-forced NLL: train {nll['train']['val_nll']:.4f} val {nll['val']['val_nll']:.4f}")

    cmd = "/usr/bin/python3 -m trainer.evaluate " + " ".join(argv if argv is not None else sys.argv[1:])
    try:
        cpu = [l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")][0]
    except Exception:  # pragma: no cover
        cpu = "unknown CPU"
    res = {"command": cmd, "date": time.strftime("%Y-%m-%d %H:%M"),
           "ckpt": a.ckpt, "ckpt_info": ckpt_info, "t_max": model.cfg.t_max, "n_points": n_points,
           "selection": {"n": len(parts), "val_total": len(val), "per_source": per_src},
           "tuning": {"threshold": thr, "f1": thr_f1, "parts": len(tune_parts)},
           "summary": summary, "gt_islands_agree": gt_agree,
           "machine": f"{cpu}, {os.cpu_count()} cores",
           "load_note": (f"Load average {load_before[0]:.1f} before / {load_after[0]:.1f} after "
                         f"the generation loop" +
                         (" (another job — e.g. training — was using the cores; wall times are inflated, "
                          "CPU times less so)." if max(load_before[0], load_after[0]) > 1.5 else ".")),
           "nll": None if nll is None else {k: ({kk: vv for kk, vv in v.items() if kk != "per_source"}
                                                if isinstance(v, dict) else v) for k, v in nll.items()}}
    res["wall_total_s"] = time.time() - t_all
    run_dir = a.run_dir or os.path.relpath(os.path.dirname(os.path.abspath(a.ckpt)))
    facts = training_facts(run_dir)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({**res, "parts": recs, "tuning_table": table}, f, indent=1)
    if a.out.endswith(".json"):
        with open(a.out, "w") as f:
            json.dump({**res, "training": {k: v for k, v in facts.items() if k != "step_samples_per_s"}},
                      f, indent=1)
    else:
        write_markdown(a.out, {**res, "records": recs}, facts, a, ckpt_info,
                       {"threshold": thr, "f1": thr_f1, "parts": len(tune_parts), "table": table}, nll)
    log(f"wrote {a.out}")
    for m in recs:
        o = summary[m]["overall"]
        log(f"{m:8s} P {o['precision']:.3f} R {o['recall']:.3f} F1 {o['f1']:.3f} part-F1 "
            f"{o['mean_part_f1']:.3f} charts {o['charts_mean']:.2f}/{o['gt_charts_mean']:.2f} "
            f"MAE {o['chart_mae']:.2f} EOS {o['eos_share']:.3f} {o['wall_s_mean']:.3f} s/part")
    return 0


if __name__ == "__main__":
    sys.exit(main())
