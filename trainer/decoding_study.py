"""Can decoding alone close the gap to the dihedral baseline? A study.

    /usr/bin/python3 -m trainer.decoding_study --ckpt out/loso_megaglest/ckpt_best.pt \
        --sources megaglest --pool all --n 100 --k 8 --temps 0.1,0.3,0.6 \
        --out trainer/results/decoding-megaglest.md

For each of N parts (selected as trainer/evaluate.py selects them) it draws
K sequences per temperature with the reference sampler (seeds 1..K, the
shipped grouped stop decision), plus the greedy one, and scores ways of
choosing among them against the artist's seams (micro F1 over unique
undirected edges, chart-count MAE; evaluate.py's definitions):

* oracle: the candidate with the best F1 against the artist (an upper bound:
  it needs the answer);
* MBR (minimum Bayes risk): the candidate with the highest mean F1 against
  the other candidates;
* max log p, max log p / length: the model's own sequence score (log-softmax
  of the pointer logits over the allowed candidates, summed over steps);
* agree-dihedral: the candidate closest (F1) to the dihedral baseline's seams;
* prefix oracle: the best truncation of the greedy sequence at a chain
  boundary (would an earlier stop have helped?);
* union: greedy seams plus every edge sharper than theta (hard edges as
  seams, as normal-map baking wants).

The dihedral threshold is tuned as evaluate.py tunes it: micro F1 on
--tune-n training parts, without --tune-exclude (default: --sources).
Nothing here is used at run time; it informs the model work.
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

from trainer.evaluate import (chains_from_tokens, count_charts, dihedral_angles, dihedral_seams,
                              edge_counts, load_split, mesh_edge_faces, prf, seam_edges,
                              select_stratified, tune_threshold)


def f1_sets(a, b):
    return prf(*edge_counts(a, b))[2]


def record(edges, gt, faces, ef, gt_charts, chains=0):
    tp, npred, ngt = edge_counts(edges, gt)
    return {"tp": tp, "n_pred": npred, "n_gt": ngt, "f1": prf(tp, npred, ngt)[2],
            "charts": count_charts(faces, edges, ef), "gt_charts": gt_charts, "chains": chains}


def summarize(recs):
    p, r, f = prf(sum(x["tp"] for x in recs), sum(x["n_pred"] for x in recs), sum(x["n_gt"] for x in recs))
    return {"f1": f, "precision": p, "recall": r,
            "mae": statistics.fmean(abs(x["charts"] - x["gt_charts"]) for x in recs),
            "part_f1": statistics.fmean(x["f1"] for x in recs),
            "charts": statistics.fmean(x["charts"] for x in recs),
            "gt_charts": statistics.fmean(x["gt_charts"] for x in recs)}


def sequence_logp(step_logits, tokens):
    lp = 0.0
    for (allowed, lg), t in zip(step_logits, tokens):
        z = np.asarray(lg, dtype=np.float64)
        z = z - z.max()
        j = int(np.nonzero(allowed == t)[0][0])
        lp += float(z[j] - math.log(np.exp(z).sum()))
    return lp


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ckpt", required=True)
    ap.add_argument("--data", default="data/dataset")
    ap.add_argument("--sources", default="", help="comma list (default: every source)")
    ap.add_argument("--pool", default="val", choices=["val", "all"])
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--min-per-source", type=int, default=5)
    ap.add_argument("--k", type=int, default=8, help="samples per temperature")
    ap.add_argument("--temps", default="0.1,0.3,0.6")
    ap.add_argument("--eos-bias", type=float, default=1.5)
    ap.add_argument("--tune-n", type=int, default=500)
    ap.add_argument("--tune-exclude", default=None)
    ap.add_argument("--out", default="")
    ap.add_argument("--dump", default="", help="also write every candidate (JSON) here")
    a = ap.parse_args(argv)

    import torch
    torch.set_num_threads(1)
    from trainer.dataset import sample_surface_pcg, single_batch
    from trainer.sampler import generate
    from trainer.train import load_model

    log = lambda m: print(time.strftime("%H:%M:%S ") + m, flush=True)
    t_all = time.time()
    model = load_model(a.ckpt)
    model.cfg.group_stop = 1
    model.cfg.eos_bias = a.eos_bias
    train, val = load_split(a.data, t_max=model.cfg.t_max)
    srcs = set(x for x in a.sources.split(",") if x)
    pool = val + train if a.pool == "all" else val
    if srcs:
        pool = [s for s in pool if s.source in srcs]
    excl = srcs if a.tune_exclude is None else set(x for x in a.tune_exclude.split(",") if x)
    tune = select_stratified([s for s in train if s.source not in excl], a.tune_n, 20)
    thr, thr_f1, _ = tune_threshold([(dihedral_angles(s.positions, s.faces), seam_edges(s.tokens)) for s in tune])
    parts = select_stratified(pool, a.n, a.min_per_source)
    temps = [float(x) for x in a.temps.split(",") if x]
    log(f"{len(parts)} parts, dihedral threshold {thr} (train F1 {thr_f1:.3f}), temps {temps}, k {a.k}")

    methods, dump = {}, []
    add = lambda name, rec: methods.setdefault(name, []).append(rec)
    for i, s in enumerate(parts):
        ef = mesh_edge_faces(s.faces)
        gt = seam_edges(s.tokens)
        gtc = count_charts(s.faces, gt, ef)
        ang = dihedral_angles(s.positions, s.faces, ef)
        dih = dihedral_seams(ang, thr)
        add("dihedral", record(dih, gt, s.faces, ef, gtc))
        b = single_batch(s, sample_surface_pcg(s.positions, s.faces, model.cfg.n_points, 1),
                         bool(model.cfg.vert_cues))
        cands = []
        for T in [0.0] + temps:
            for k in range(1 if T == 0 else a.k):
                r = generate(model, b, s.n, s.ring_offsets, s.ring, faces=s.faces, positions=s.positions,
                             seed=1 + k, temperature=max(T, 0.1), greedy=(T == 0), return_logits=True)
                toks = r["tokens"]
                E = seam_edges(toks)
                cands.append({"T": T, "E": E, "tokens": toks, "logp": sequence_logp(r["logits"], toks),
                              "n": len(toks), "chains": len(chains_from_tokens(toks)),
                              "dih": f1_sets(E, dih)})
        rec = lambda c: record(c["E"], gt, s.faces, ef, gtc, c["chains"])
        if a.dump:
            dump.append({"id": s.id, "source": s.source, "gt_charts": gtc, "gt": sorted(gt),
                         "cands": [{k: (sorted(v) if k == "E" else v) for k, v in c.items()} for c in cands]})
        greedy = cands[0]
        add("greedy", rec(greedy))
        groups = [(f"T={T:g}", [c for c in cands if c["T"] == T]) for T in temps]
        groups += [(f"greedy + T={T:g}", [greedy] + [c for c in cands if c["T"] == T]) for T in temps]
        groups.append(("greedy + all samples", cands))
        for g, cs in groups:
            if not g.startswith("greedy"):
                add(f"{g}: first sample", rec(cs[0]))
            add(f"{g}: oracle best of {len(cs)}", rec(max(cs, key=lambda c: f1_sets(c["E"], gt))))
            mbr = lambda c: sum(f1_sets(c["E"], o["E"]) for o in cs if o is not c)
            add(f"{g}: MBR", rec(max(cs, key=mbr)))
            add(f"{g}: max log p", rec(max(cs, key=lambda c: c["logp"])))
            add(f"{g}: max log p / length", rec(max(cs, key=lambda c: c["logp"] / max(c["n"], 1))))
            add(f"{g}: agree-dihedral", rec(max(cs, key=lambda c: c["dih"])))
        # best truncation of the greedy sequence at a chain boundary
        E, best = set(), record(set(), gt, s.faces, ef, gtc)
        for ch in chains_from_tokens(greedy["tokens"]):
            for u, v in zip(ch[:-1], ch[1:]):
                E.add((min(u, v), max(u, v)))
            r = record(set(E), gt, s.faces, ef, gtc)
            if r["f1"] > best["f1"]:
                best = r
        add("greedy: prefix oracle", best)
        for theta in (60, 75, 90):
            add(f"greedy ∪ edges > {theta}°", record(greedy["E"] | dihedral_seams(ang, theta), gt, s.faces, ef, gtc))
        if (i + 1) % 20 == 0:
            log(f"  {i + 1}/{len(parts)}")

    per_src = {}
    for s in parts:
        per_src[s.source] = per_src.get(s.source, 0) + 1
    lines = [
        "# seamgen: decoding-time selection vs the dihedral baseline",
        "",
        f"Generated by `/usr/bin/python3 -m trainer.decoding_study {' '.join(argv if argv is not None else sys.argv[1:])}` "
        f"on {time.strftime('%Y-%m-%d %H:%M')} ({(time.time() - t_all) / 60:.1f} min; `trainer/decoding_study.py` says what each row is).",
        "",
        f"* Checkpoint `{a.ckpt}`, grouped stop, eos bias {a.eos_bias}; {len(parts)} parts ({a.pool} pool): "
        + ", ".join(f"{k} {v}" for k, v in sorted(per_src.items())) + ".",
        f"* Dihedral threshold {thr}° (micro F1 {thr_f1:.3f} on {len(tune)} training parts"
        + (f" without {', '.join(sorted(excl))}" if excl else "") + ").",
        f"* Candidates per part: greedy + {a.k} samples (seeds 1..{a.k}) at each T in {', '.join(f'{t:g}' for t in temps)}.",
        "",
        "| method | micro F1 | P | R | mean part F1 | chart MAE | charts mean (artist) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, recs in methods.items():
        m = summarize(recs)
        bold = "**" if name in ("greedy", "dihedral") else ""
        lines.append(f"| {bold}{name}{bold} | {m['f1']:.3f} | {m['precision']:.3f} | {m['recall']:.3f} | "
                     f"{m['part_f1']:.3f} | {m['mae']:.2f} | {m['charts']:.2f} ({m['gt_charts']:.2f}) |")
    text = "\n".join(lines) + "\n"
    if a.dump:
        import json
        with open(a.dump, "w") as f:
            json.dump(dump, f)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)
        log(f"wrote {a.out}")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
