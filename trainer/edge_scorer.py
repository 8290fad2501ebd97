"""A non-autoregressive per-edge seam scorer, measured against the tuned
dihedral rule on leave-one-source-out folds (issue "post-train the model",
item 7: the next design, measured far enough to choose).

    /usr/bin/python3 -m trainer.edge_scorer --folds megaglest,ufoai,supertuxkart \
        [--train-parts 6000] [--out trainer/results/edge-scorer.md]

Per fold SRC: a small MLP scores every interior edge from 48 local,
scale- and rotation-invariant numbers (dihedral angle and its sign, the
edge's length, the two faces, the crease degree of both end vertices, the
edge that goes straight on at each end and how sharp it is, the part's own
angle distribution, and the mean / max of those over the edges that share a
vertex, two rounds). It is trained with binary cross-entropy on the artists'
seam edges of training parts of the other six sources; its probability
threshold, like the rule's angle threshold, is tuned for micro F1 on the
same 500 training parts (`evaluate.select_stratified`, without SRC). Both
are then scored on the parts `trainer.evaluate` uses: 300 parts of SRC
(train + val, "held out") and 300 validation parts of the other six
("in source"). No chaining, no stop decision: the scorer's seams are the
edges above its threshold, like the rule's; so this measures how much a
learned local cue knows beyond the angle, which is what a per-edge cue
handed to the pointer (or a cue-driven seam generator) could add.

Two oracle rows per held-out table (not deployable: the threshold is tuned
for micro F1 on the very parts scored) say how much of a gap is the
threshold's calibration to one studio rather than the ranking of edges.

Columns: micro F1 (pooled edges), mean of per-part F1, chart-count MAE
(union-find over faces, `evaluate.count_charts`), with paired 95 %
bootstrap intervals over parts (2,000 resamples).
"""

import os

if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import math
import statistics
import sys
import time

import numpy as np

from trainer.evaluate import (count_charts, dihedral_angles, dihedral_seams, load_split, mesh_edge_faces,
                              prf, seam_edges, select_stratified, tune_threshold)
from trainer.posttrain_report import boot, chart_mae, micro_f1, part_f1

SOURCES = ["0ad", "megaglest", "nexuiz", "openclonk", "quaternius", "supertuxkart", "ufoai"]


# ---------------------------------------------------------------- features
def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(n > 1e-20, v / np.maximum(n, 1e-30), 0.0)


def edge_features(positions, faces):
    """(edges [E, 2] int (min, max), interior mask [E], features [E, F] float32)."""
    P = np.asarray(positions, dtype=np.float64)
    F = np.asarray(faces, dtype=np.int64)
    nv, nf = len(P), len(F)
    a, b = F[:, [0, 1, 2]].reshape(-1), F[:, [1, 2, 0]].reshape(-1)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    key = lo * nv + hi
    uk, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    E = np.stack([uk // nv, uk % nv], 1)
    ne = len(E)
    face_of = np.repeat(np.arange(nf), 3)
    # the first two faces of each edge (in face order)
    order = np.lexsort((face_of, inv))
    first = np.zeros(ne, dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(cnt)[:-1]])
    first = face_of[order[starts]]
    second = np.where(cnt >= 2, face_of[order[np.minimum(starts + 1, len(order) - 1)]], -1)
    cr = np.cross(P[F[:, 1]] - P[F[:, 0]], P[F[:, 2]] - P[F[:, 0]])
    area2 = np.linalg.norm(cr, axis=1)
    n = _unit(cr)
    interior = cnt == 2
    f1, f2 = first, np.where(second >= 0, second, first)
    d = np.clip(np.sum(n[f1] * n[f2], 1), -1, 1)
    theta = np.where(interior, np.arccos(d), 0.0)
    okn = (area2[f1] > 1e-20) & (area2[f2] > 1e-20)
    theta = np.where(okn, theta, 0.0)
    # concave when the far vertex of f2 lies in front of f1
    Ff2 = F[f2]
    far = np.where((Ff2 != E[:, :1]) & (Ff2 != E[:, 1:2]), Ff2, -1).max(1)
    far = np.where(far < 0, E[:, 0], far)
    sign = np.where(np.sum(n[f1] * (P[far] - P[E[:, 0]]), 1) > 0, -1.0, 1.0)
    boundary = (cnt == 1).astype(np.float64)
    sharp = np.clip((theta - math.pi / 9) / (2 * math.pi / 9), 0, 1)
    vec = P[E[:, 1]] - P[E[:, 0]]
    length = np.linalg.norm(vec, axis=1)
    med_len = max(float(np.median(length)), 1e-12)
    med_area = max(float(np.median(area2)), 1e-24)
    # face shape: smallest angle of each face
    def min_angle(fi):
        q = P[F[fi]]
        angs = []
        for i in range(3):
            u = _unit(q[:, (i + 1) % 3] - q[:, i])
            w = _unit(q[:, (i + 2) % 3] - q[:, i])
            angs.append(np.arccos(np.clip(np.sum(u * w, 1), -1, 1)))
        return np.min(np.stack(angs, 1), 1)
    ma1, ma2 = min_angle(f1), min_angle(f2)
    la1 = np.log(np.maximum(area2[f1], 1e-30) / med_area)
    la2 = np.log(np.maximum(area2[f2], 1e-30) / med_area)

    # vertex-edge incidence
    inc_v = np.concatenate([E[:, 0], E[:, 1]])
    inc_e = np.concatenate([np.arange(ne), np.arange(ne)])
    inc_o = np.concatenate([E[:, 1], E[:, 0]])
    deg = np.bincount(inc_v, minlength=nv).astype(np.float64)
    sdeg = np.bincount(inc_v, weights=sharp[inc_e], minlength=nv)
    n45 = np.bincount(inc_v, weights=(theta[inc_e] > math.pi / 4).astype(float), minlength=nv)
    bnd_v = np.bincount(inc_v, weights=boundary[inc_e], minlength=nv) > 0
    # pairs of distinct edges at one vertex
    o = np.argsort(inc_v, kind="stable")
    iv, ie, io = inc_v[o], inc_e[o], inc_o[o]
    gstart = np.concatenate([[0], np.cumsum(np.bincount(iv, minlength=nv))[:-1]])
    dv = deg[iv].astype(np.int64)
    rep = np.repeat(np.arange(len(iv)), dv)
    offs = np.arange(len(rep)) - np.repeat(np.cumsum(dv) - dv, dv)
    partner = gstart[iv[rep]] + offs
    keep = partner != rep
    pa, pb = rep[keep], partner[keep]          # incidence rows at the same vertex
    v = iv[pa]
    ea, eb = ie[pa], ie[pb]
    ua = _unit(P[io[pa]] - P[v])
    ub = _unit(P[io[pb]] - P[v])
    align = -np.sum(ua * ub, 1)                # 1: eb goes straight on from ea through v
    # per incidence row pa: the best straight-on partner and the sharpest
    best_align = np.full(len(iv), -1.0)
    np.maximum.at(best_align, pa, align)
    is_best = align >= best_align[pa] - 1e-12
    th_straight = np.zeros(len(iv))
    np.maximum.at(th_straight, pa[is_best], theta[eb[is_best]])
    max_other = np.zeros(len(iv))
    np.maximum.at(max_other, pa, theta[eb])
    aligned_sharp = np.zeros(len(iv))
    np.maximum.at(aligned_sharp, pa, np.maximum(align, 0) * sharp[eb])
    # back to (edge, end 0 / end 1)
    row_of = np.empty(len(iv), dtype=np.int64)
    row_of[o] = np.arange(len(iv))
    r0, r1 = row_of[:ne], row_of[ne:]

    def sym(x_rows):
        x0, x1 = x_rows[r0], x_rows[r1]
        return np.minimum(x0, x1), np.maximum(x0, x1)

    def symv(xv):
        x0, x1 = xv[E[:, 0]], xv[E[:, 1]]
        return np.minimum(x0, x1), np.maximum(x0, x1)

    th_int = theta[interior]
    if len(th_int):
        srt = np.sort(th_int)
        rank = np.searchsorted(srt, theta, side="right") / len(srt)
        q50, q90, q99 = np.percentile(th_int, [50, 90, 99])
        share45 = float(np.mean(th_int > math.pi / 4))
        share20 = float(np.mean(th_int > math.pi / 9))
    else:
        rank = np.zeros(ne)
        q50 = q90 = q99 = share45 = share20 = 0.0
    cols = [theta / math.pi, sign * theta / math.pi, sharp, np.log(np.maximum(length, 1e-30) / med_len),
            np.minimum(la1, la2), np.maximum(la1, la2), np.minimum(ma1, ma2), np.maximum(ma1, ma2), rank,
            theta / math.pi - q90 / math.pi,
            *symv(np.log(deg)), *symv(sdeg / 4), *symv(n45 / 4), *symv(bnd_v.astype(float)),
            *sym(best_align), *sym(th_straight / math.pi), *sym(max_other / math.pi), *sym(aligned_sharp)]
    base = np.stack(cols, 1)
    glob = np.array([math.log(nf), q50 / math.pi, q90 / math.pi, q99 / math.pi, share45, share20])
    # two rounds of mean / max over the edges sharing a vertex, of a few columns
    agg_cols = [0, 1, 2, 8]
    x = base[:, agg_cols]
    rounds = []
    for _ in range(2):
        s = np.zeros((ne, x.shape[1]))
        c = np.zeros(ne)
        mx = np.full((ne, x.shape[1]), -1e9)
        np.add.at(s, ea, x[eb])
        np.add.at(c, ea, 1)
        np.maximum.at(mx, ea, x[eb])
        mean = s / np.maximum(c, 1)[:, None]
        mx = np.where(c[:, None] > 0, mx, 0)
        rounds += [mean, mx]
        x = mean
    feats = np.concatenate([base, np.broadcast_to(glob, (ne, len(glob))), *rounds], 1)
    return E, interior, feats.astype(np.float32)


def part_table(s):
    E, interior, X = edge_features(s.positions, s.faces)
    gt = seam_edges(s.tokens)
    y = np.array([(int(a), int(b)) in gt for a, b in E], dtype=np.float32)
    return E[interior], X[interior], y[interior]


# ------------------------------------------------------------------ model
def train_mlp(X, y, w, epochs=6, hidden=128, lr=2e-3, seed=0, log=print):
    import torch
    torch.manual_seed(seed)
    mu, sd = X.mean(0), X.std(0) + 1e-6
    Xt = torch.from_numpy((X - mu) / sd)
    yt = torch.from_numpy(y)
    wt = torch.from_numpy(w.astype(np.float32))
    net = torch.nn.Sequential(torch.nn.Linear(X.shape[1], hidden), torch.nn.SiLU(),
                              torch.nn.Linear(hidden, hidden), torch.nn.SiLU(), torch.nn.Linear(hidden, 1))
    opt = torch.optim.AdamW(net.parameters(), lr=lr, weight_decay=1e-4)
    n = len(Xt)
    bs = 2048
    steps = epochs * ((n + bs - 1) // bs)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=lr, total_steps=steps)
    g = torch.Generator().manual_seed(seed)
    for ep in range(epochs):
        perm = torch.randperm(n, generator=g)
        tot = 0.0
        for i in range(0, n, bs):
            idx = perm[i:i + bs]
            logit = net(Xt[idx]).squeeze(1)
            loss = (torch.nn.functional.binary_cross_entropy_with_logits(logit, yt[idx], reduction="none")
                    * wt[idx]).sum() / wt[idx].sum()
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            tot += float(loss) * len(idx)
        log(f"    epoch {ep} loss {tot / n:.4f}")
    net.eval()

    def predict(Xq):
        with torch.no_grad():
            return torch.sigmoid(net(torch.from_numpy((Xq - mu) / sd)).squeeze(1)).numpy()
    return predict


def tune_prob_threshold(probs, labels, n_gt):
    p = np.concatenate(probs)
    l = np.concatenate(labels).astype(bool)
    o = np.argsort(-p)
    tp = np.cumsum(l[o])
    k = np.arange(1, len(p) + 1)
    f = 2 * tp / (k + n_gt)
    i = int(np.argmax(f))
    return float(p[o][i]) - 1e-9, float(f[i])


def record(s, pred, gt, ef, gtc):
    tp = len(pred & gt)
    return {"id": s.id, "source": s.source, "tp": tp, "n_pred": len(pred), "n_gt": len(gt),
            "f1": prf(tp, len(pred), len(gt))[2], "charts": count_charts(s.faces, pred, ef), "gt_charts": gtc}


def run_fold(src, train, val, a, log, fit_sources=None):
    t0 = time.time()
    others = [x for x in SOURCES if x != src]
    tr = [s for s in train if s.source != src]
    if fit_sources is not None:   # learning curve: the scorer sees only these sources
        fit_pool = [s for s in tr if s.source in fit_sources]
    else:
        fit_pool = tr
    fit_parts = select_stratified(fit_pool, a.train_parts, a.min_per_source)
    tune_parts = select_stratified(tr, 500, 20)               # what trainer.evaluate tunes the rule on
    tune_ids = {s.id for s in tune_parts}
    fit_parts = [s for s in fit_parts if s.id not in tune_ids] or fit_parts
    ho = select_stratified([s for s in val + train if s.source == src], a.n, 20)
    ins = select_stratified([s for s in val if s.source in others], a.n, 20)
    log(f"{src}: {len(fit_parts)} fit parts, {len(tune_parts)} tune, {len(ho)} held out, {len(ins)} in source")
    Xs, ys, ws = [], [], []
    for s in fit_parts:
        _, X, y = part_table(s)
        if len(X) == 0:
            continue
        Xs.append(X)
        ys.append(y)
        ws.append(np.full(len(y), 1.0, dtype=np.float32))
    X, y, w = np.concatenate(Xs), np.concatenate(ys), np.concatenate(ws)
    log(f"  {len(X)} edges, {y.mean():.3f} seams, {X.shape[1]} features ({time.time() - t0:.0f} s)")
    predict = train_mlp(X, y, w, epochs=a.epochs, seed=a.seed, log=log)
    # thresholds on the tuning parts
    probs, labels, n_gt, rule_in = [], [], 0, []
    for s in tune_parts:
        E, Xp, yp = part_table(s)
        gt = seam_edges(s.tokens)
        n_gt += len(gt)
        probs.append(predict(Xp) if len(Xp) else np.zeros(0))
        labels.append(yp)
        rule_in.append((dihedral_angles(s.positions, s.faces), gt))
    thr_p, f_p = tune_prob_threshold(probs, labels, n_gt)
    thr_r, f_r, _ = tune_threshold(rule_in)
    log(f"  tuned: scorer p > {thr_p:.3f} (train micro F1 {f_p:.3f}), rule > {thr_r} deg ({f_r:.3f})")
    out = {}
    for name, parts in (("held out", ho), ("in source", ins)):
        recs = {"rule": [], "scorer": [], "scorer + rule": []}
        cache = []
        for s in parts:
            ef = mesh_edge_faces(s.faces)
            gt = seam_edges(s.tokens)
            gtc = count_charts(s.faces, gt, ef)
            E, Xp, yp = part_table(s)
            pr = predict(Xp) if len(Xp) else np.zeros(0)
            ang = dihedral_angles(s.positions, s.faces)
            cache.append((s, ef, gt, gtc, E, pr, yp, ang))
            sc = {(int(a_), int(b_)) for (a_, b_), p in zip(E, pr) if p > thr_p}
            ru = dihedral_seams(ang, thr_r)
            recs["rule"].append(record(s, ru, gt, ef, gtc))
            recs["scorer"].append(record(s, sc, gt, ef, gtc))
            recs["scorer + rule"].append(record(s, sc | ru, gt, ef, gtc))
        if name == "held out":     # oracles: thresholds tuned on these very parts
            o_r, _, _ = tune_threshold([(c[7], c[2]) for c in cache])
            o_p, _ = tune_prob_threshold([c[5] for c in cache], [c[6] for c in cache], sum(len(c[2]) for c in cache))
            recs[f"oracle: rule > {o_r:g} deg"] = [record(s, dihedral_seams(ang, o_r), gt, ef, gtc)
                                                   for s, ef, gt, gtc, E, pr, yp, ang in cache]
            recs[f"oracle: scorer p > {o_p:.3f}"] = [
                record(s, {(int(a_), int(b_)) for (a_, b_), p in zip(E, pr) if p > o_p}, gt, ef, gtc)
                for s, ef, gt, gtc, E, pr, yp, ang in cache]
        out[name] = recs
    log(f"  fold done in {time.time() - t0:.0f} s")
    return {"thr_p": thr_p, "thr_r": thr_r, "f_p": f_p, "f_r": f_r, "n_fit": len(fit_parts),
            "n_edges": len(X), "res": out}


METRICS = [("micro F1", micro_f1), ("mean part F1", part_f1), ("chart MAE", chart_mae)]


def fold_markdown(src, fr):
    lines = [f"### {src} held out", "",
             f"Scorer trained on {fr['n_edges']:,} interior edges of {fr['n_fit']} training parts of the other "
             f"six sources; thresholds tuned on 500 of their training parts: scorer p > {fr['thr_p']:.3f} "
             f"(micro F1 there {fr['f_p']:.3f}), rule > {fr['thr_r']:g} deg ({fr['f_r']:.3f}).", "",
             "| parts | seams | micro F1 | mean part F1 | chart MAE |", "|---|---|---:|---:|---:|"]
    for name, recs in fr["res"].items():
        full = list(range(len(recs["rule"])))
        for m, rr in recs.items():
            lines.append(f"| {name} ({len(full)}) | {m} | " +
                         " | ".join(f"{fn(rr, full):.3f}" for _, fn in METRICS) + " |")
    lines += ["", "| parts | difference | micro F1 | mean part F1 | chart MAE |", "|---|---|---|---|---|"]
    for name, recs in fr["res"].items():
        for label, x, y_ in (("scorer − rule", "scorer", "rule"), ("(scorer + rule) − rule", "scorer + rule", "rule")):
            cells = []
            for _, fn in METRICS:
                d, lo, hi = boot(recs[x], recs[y_], fn)
                cells.append(f"{d:+.3f} [{lo:+.3f}, {hi:+.3f}]")
            lines.append(f"| {name} | {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def learning_curve(train, val, a, log, text):
    import random
    ks = [int(x) for x in a.curve.split(",")]
    folds = [x for x in a.folds.split(",") if x]
    rows = {}
    for src in folds:
        others = [x for x in SOURCES if x != src]
        for k in ks:
            draws = [others] if k >= len(others) else \
                [random.Random(f"{src}-{k}-{d}").sample(others, k) for d in range(a.curve_draws)]
            for fs in draws:
                fr = run_fold(src, train, val, a, log, fit_sources=set(fs))
                ho = fr["res"]["held out"]
                full = list(range(len(ho["rule"])))
                d = micro_f1(ho["scorer"], full) - micro_f1(ho["rule"], full)
                dp = part_f1(ho["scorer"], full) - part_f1(ho["rule"], full)
                ins = fr["res"]["in source"]
                di = micro_f1(ins["scorer"], full) - micro_f1(ins["rule"], full)
                rows.setdefault(k, []).append((src, sorted(fs), d, dp, di))
                log(f"  curve {src} K={k} {sorted(fs)}: held-out micro {d:+.3f}, part {dp:+.3f}, in source {di:+.3f}")
                lines = ["| K sources fitted | fits | held-out micro F1, scorer − rule (mean; per fit) | "
                         "held-out part F1, scorer − rule (mean) | in-source micro F1, scorer − rule (mean) |",
                         "|---:|---:|---|---:|---:|"]
                for kk in sorted(rows):
                    r = rows[kk]
                    lines.append(f"| {kk} | {len(r)} | {statistics.fmean(x[2] for x in r):+.3f}; " +
                                 ", ".join(f"{x[0]} {x[2]:+.3f}" for x in r) +
                                 f" | {statistics.fmean(x[3] for x in r):+.3f} | {statistics.fmean(x[4] for x in r):+.3f} |")
                if a.out:
                    with open(a.out, "w") as f:
                        f.write("\n".join(text + ["### Learning curve over the number of training sources", ""] + lines) + "\n")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default="data/dataset")
    ap.add_argument("--folds", default="megaglest,ufoai,supertuxkart", help="held-out sources (comma list)")
    ap.add_argument("--train-parts", type=int, default=6000)
    ap.add_argument("--min-per-source", type=int, default=200)
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--epochs", type=int, default=6)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="")
    ap.add_argument("--curve", default="",
                    help="learning curve instead: comma list of K; per fold, the scorer is fitted on --curve-draws "
                         "random sets of K of the other six sources (the rule and the thresholds stay tuned on "
                         "all six), and the held-out scorer − rule micro F1 is tabled against K")
    ap.add_argument("--curve-draws", type=int, default=2)
    a = ap.parse_args(argv)
    import torch
    torch.set_num_threads(1)
    log = lambda m: print(time.strftime("%H:%M:%S ") + m, flush=True)
    train, val = load_split(a.data)
    log(f"loaded {len(train)} train / {len(val)} val parts")
    cmd = "/usr/bin/python3 -m trainer.edge_scorer " + " ".join(argv if argv is not None else sys.argv[1:])
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    text = [f"# Per-edge seam scorer against the rule, leave one source out", "",
            f"Made by `{cmd}` on {time.strftime('%Y-%m-%d')}, {cpu}, one torch thread.", ""]
    if a.curve:
        return learning_curve(train, val, a, log, text)
    for src in [x for x in a.folds.split(",") if x]:
        fr = run_fold(src, train, val, a, log)
        md = fold_markdown(src, fr)
        print(md, flush=True)
        text.append(md)
        if a.out:
            with open(a.out, "w") as f:
                f.write("\n".join(text))
    return 0


if __name__ == "__main__":
    sys.exit(main())
