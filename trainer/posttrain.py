"""Post-training on a set-level reward: sample, score, update toward the better ones.

    /usr/bin/python3 -m trainer.posttrain --init out/loso_megaglest/ckpt_best.pt \
        --data data/dataset --out out/pt_megaglest_grpo --method grpo \
        --holdout-source megaglest --minutes 25 [--resume]

Pre-training teaches the model one canonical ordering of the artist's seams
by next-token NLL; what is judged is the order-free seam set. Every
iteration here:

1. draws `--parts` training parts (the held-out source excluded; the same
   per-sample weights as pre-training, `--sampling-weights`);
2. exports the current model and lets the C++ engine (`bench/engine_runner
   --samples=K`, the same masks, grouped stop rule and RNG as the shipped
   decoder) decode each part greedily and K times sampled at
   `--temperature`: the engine is ~30x faster than the PyTorch sampler;
3. scores every sequence with the set-level reward
       r = F1(seam edges vs the artist's) - chart_weight * min(1, |charts - artist's| / artist's)
   (charts: faces joined across non-seam edges, trainer/evaluate.py), minus
   `--comb-weight` times the share of charts whose 3D compactness
   4 pi area / boundary^2 is below 0.1 (comb and sliver charts: a label-free
   geometric term);
4. updates the model, by one of
   * `rft`  (rejection-sampling fine-tuning): NLL on the best-scoring of the
     K + 1 sequences of each part, when it beats the group mean;
   * `grpo` (group-relative policy gradient): each sequence's summed token
     log-probability weighted by its advantage (r - group mean) / max(group std, 0.05),
     normalised by the mean sequence length;
   both plus `--anchor` times the NLL of the artist's own sequence, which
   keeps the model near what it learned in pre-training.

Every `--eval-every` iterations the greedy reward and F1 on fixed validation
parts of the *training* sources (never the held-out one) are logged; the best
checkpoint by that validation F1 is `ckpt_best.pt`, in the format of
trainer/train.py (trainer.evaluate and trainer.export read it). `ckpt_last.pt`
has the optimiser state and the iteration: `--resume` continues a stopped run.
"""

import os

if __name__ == "__main__":   # thread pools must be sized before torch loads
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import json
import statistics
import subprocess
import sys
import time

import numpy as np
import torch

from trainer.config import ModelConfig, TrainConfig
from trainer.dataset import Sample, collate, join_chains, load_shards, sample_surface_numpy, with_eos_rule
from trainer.evaluate import chart_labels, count_charts, edge_counts, mesh_edge_faces, prf, seam_edges
from trainer.export import export, load_weights_file
from trainer.masks import check_sequence
from trainer.model import SeamModel, nll_loss
from trainer.train import Logger, make_optimizer, save_checkpoint, source_probabilities


# ---------------------------------------------------------------- reward
def chain_edges(chains):
    """Unique undirected edges of vertex chains."""
    out = set()
    for c in chains:
        for a, b in zip(c[:-1], c[1:]):
            if a != b:
                out.add((min(a, b), max(a, b)))
    return out


class PartTruth:
    """What the reward needs of one part, computed once."""

    def __init__(self, s: Sample):
        self.edge_faces = mesh_edge_faces(s.faces)
        self.gt = seam_edges(s.tokens)
        self.gt_charts = count_charts(s.faces, self.gt, self.edge_faces)
        p = np.asarray(s.positions, dtype=np.float64)
        f = np.asarray(s.faces, dtype=np.int64)
        self.face_area = 0.5 * np.linalg.norm(np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]]), axis=1)
        self.edge_len = {e: float(np.linalg.norm(p[e[0]] - p[e[1]])) for e in self.edge_faces}


def comb_share(s: Sample, truth: PartTruth, seams, threshold=0.1):
    """Share of the charts the seams make whose 3D compactness 4 pi A / P^2
    (area over squared boundary length: seams and mesh boundary) is below
    `threshold`: comb-shaped and sliver charts, measured without flattening.
    A chart without boundary (a closed surface) counts as compact."""
    label = chart_labels(s.faces, seams, truth.edge_faces)
    area, perim = {}, {}
    for fi, r in enumerate(label):
        area[r] = area.get(r, 0.0) + truth.face_area[fi]
    for e, fs in truth.edge_faces.items():
        if len(fs) < 2 or e in seams:
            for fi in fs:
                perim[label[fi]] = perim.get(label[fi], 0.0) + truth.edge_len[e]
    combs = sum(1 for r, a in area.items() if perim.get(r, 0.0) > 0 and 4 * np.pi * a / perim[r] ** 2 < threshold)
    return combs / max(len(area), 1)


def reward(s: Sample, truth: PartTruth, edges, chart_weight, comb_weight=0.0):
    """(reward, f1, charts) of a predicted edge set (see the module docstring)."""
    tp, npred, ngt = edge_counts(edges, truth.gt)
    f1 = prf(tp, npred, ngt)[2]
    charts = count_charts(s.faces, edges, truth.edge_faces)
    dev = min(1.0, abs(charts - truth.gt_charts) / max(truth.gt_charts, 1))
    r = f1 - chart_weight * dev
    if comb_weight:
        r -= comb_weight * comb_share(s, truth, edges)
    return r, f1, charts


# --------------------------------------------------------------- sampling
def write_obj(path, s: Sample):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        for p in s.positions:
            f.write(f"v {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n")
        for a, b, c in s.faces:
            f.write(f"f {a + 1} {b + 1} {c + 1}\n")
    os.replace(tmp, path)


class EngineSampler:
    """Greedy + K sampled chain sets per part from the C++ engine."""

    def __init__(self, runner, work_dir):
        self.runner = runner
        self.objs = os.path.join(work_dir, "objs")
        self.policy = os.path.join(work_dir, "policy.sgw")
        os.makedirs(self.objs, exist_ok=True)

    def obj_for(self, idx, s):
        p = os.path.join(self.objs, f"{idx}.obj")
        if not os.path.exists(p):
            write_obj(p, s)
        return p

    def run(self, model, items, k, temperature, seed):
        """items: [(key, sample)]. Returns {key: (greedy_chains, [chains] * k)}."""
        export(model, self.policy)
        paths = [self.obj_for(key, s) for key, s in items]
        cmd = [self.runner, self.policy, "--threads=1", f"--seed={seed}", f"--samples={k}",
               f"--temperature={temperature}"] + paths
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"engine_runner failed: {r.stderr.strip()}")
        by_path = {}
        for line in r.stdout.splitlines():
            d = json.loads(line)
            by_path[d["mesh"]] = (d["greedy"], d["samples"])
        return {key: by_path[p] for (key, _), p in zip(items, paths)}


# ----------------------------------------------------------------- update
def with_tokens(s: Sample, tokens):
    return Sample(s.id, s.source, s.split, s.positions, s.normals, s.faces, s.ring_offsets,
                  s.ring, np.asarray(tokens, dtype=np.int64), s.family, s.meta)


def sequence_logprobs(model, seqs, points):
    """Summed token log-probability and token count of each (sample, tokens) in seqs."""
    b = collate(seqs, points, cues=bool(model.cfg.cues), vert_cues=bool(model.cfg.vert_cues))
    logits = model(b)
    tg = b["targets"]
    valid = tg >= 0
    lp = torch.gather(torch.log_softmax(logits, -1), 2, tg.clamp(min=0).unsqueeze(-1)).squeeze(-1)
    lp = torch.where(valid, lp, torch.zeros_like(lp))
    return lp.sum(1), valid.sum(1)


def build_losses(method, groups, anchor):
    """groups: per part [(sample, tokens, reward)] with the artist's sequence first
    (reward None). Returns [(seq sample, weight)]: the loss is
    -sum(weight * summed log-prob) / normaliser."""
    terms = []
    for g in groups:
        gt_s = g[0][0]
        cands = g[1:]
        rs = [r for _, _, r in cands]
        mean = statistics.fmean(rs)
        if anchor > 0:
            terms.append((gt_s, anchor, "anchor"))
        if method == "rft":
            best = max(range(len(cands)), key=lambda i: rs[i])
            if rs[best] > mean + 1e-9:
                terms.append((cands[best][0], 1.0, "policy"))
        elif method == "grpo":
            sd = statistics.pstdev(rs)
            if sd < 1e-9:
                continue
            for (s, _, r) in cands:
                terms.append((s, (r - mean) / max(sd, 0.05), "policy"))
        else:
            raise ValueError(method)
    return terms


def update(model, opt, terms, points_of, n_parts, micro, grad_clip):
    """One optimiser step over all terms (micro-batched): the loss is
    -sum(weight * summed log-prob) / (mean sequence length * parts).
    Dropout stays off (the model is in eval mode), so the log-probabilities
    are those of the policy that sampled. Returns loss stats."""
    if not terms:
        return {"terms": 0}
    opt.zero_grad(set_to_none=True)
    lens = [len(s.tokens) for s, _, _ in terms]
    norm = float(statistics.fmean(lens)) * max(n_parts, 1)
    stats = {"terms": len(terms), "anchor_nll": 0.0, "anchor_tokens": 0, "policy_lp": 0.0}
    order = sorted(range(len(terms)), key=lambda i: (terms[i][0].n, lens[i]))
    for i in range(0, len(order), micro):
        idx = order[i:i + micro]
        seqs = [terms[j][0] for j in idx]
        lp, nt = sequence_logprobs(model, seqs, [points_of[s.id] for s in seqs])
        w = torch.tensor([terms[j][1] for j in idx], dtype=torch.float32)
        loss = -(w * lp).sum() / norm
        loss.backward()
        for j, l, n in zip(idx, lp.detach(), nt):
            if terms[j][2] == "anchor":
                stats["anchor_nll"] += float(-l)
                stats["anchor_tokens"] += int(n)
            else:
                stats["policy_lp"] += float(l)
    gn = torch.nn.utils.clip_grad_norm_(model.parameters(), grad_clip)
    opt.step()
    stats["grad_norm"] = float(gn)
    stats["anchor_nll"] = stats["anchor_nll"] / max(stats["anchor_tokens"], 1)
    return stats


# ------------------------------------------------------------------- main
def load_init(path):
    """(model, train-config dict) from a checkpoint (.pt) or a weights file (.sgw;
    its training.eos_rule, when it has one, stands for the train config)."""
    if path.endswith(".sgw"):
        from trainer.export import weights_module
        md, _ = weights_module().read(path)
        tc = {"eos_rule": md["training.eos_rule"]} if "training.eos_rule" in md else {}
        return load_weights_file(path), tc
    ck = torch.load(path, map_location="cpu")
    model = SeamModel(ModelConfig.from_dict(ck["model_config"]))
    model.load_state_dict(ck["model"])
    return model, ck.get("train_config", {})


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--init", required=True, help="pre-trained checkpoint (.pt) or weights file (.sgw)")
    ap.add_argument("--data", default="data/dataset")
    ap.add_argument("--out", required=True)
    ap.add_argument("--method", choices=["rft", "grpo"], required=True)
    ap.add_argument("--holdout-source", default="")
    ap.add_argument("--sampling-weights", default="trainer/data/sampling_weights.json")
    ap.add_argument("--engine-runner", default="build/bench/engine_runner")
    ap.add_argument("--parts", type=int, default=16, help="parts per iteration")
    ap.add_argument("--k", type=int, default=8, help="sampled sequences per part (plus greedy)")
    ap.add_argument("--temperature", type=float, default=0.6)
    ap.add_argument("--chart-weight", type=float, default=0.25)
    ap.add_argument("--comb-weight", type=float, default=0.0,
                    help="weight of the share of charts with 3D compactness < 0.1")
    ap.add_argument("--anchor", type=float, default=0.5, help="weight of the artist sequence's NLL")
    ap.add_argument("--lr", type=float, default=3e-5)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--grad-clip", type=float, default=1.0)
    ap.add_argument("--micro", type=int, default=48, help="sequences per forward pass")
    ap.add_argument("--group-stop", type=int, default=1)
    ap.add_argument("--eos-bias", type=float, default=1.5)
    ap.add_argument("--eoc-bias", type=float, default=0.0)
    ap.add_argument("--eos-rule", default="", help="default: the checkpoint's (start for the shipped model)")
    ap.add_argument("--minutes", type=float, default=25.0, help="wall-clock budget of this invocation")
    ap.add_argument("--max-iters", type=int, default=0)
    ap.add_argument("--eval-every", type=int, default=25)
    ap.add_argument("--eval-parts", type=int, default=150)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--resume", action="store_true")
    return ap.parse_args(argv)


def main(argv=None):
    a = parse_args(argv)
    torch.set_num_threads(1)
    os.makedirs(a.out, exist_ok=True)
    log = Logger(a.out)
    log(f"posttrain: {' '.join(sys.argv[1:]) if argv is None else ' '.join(argv)}")
    model, init_tc = load_init(a.init)
    model.cfg.group_stop, model.cfg.eos_bias, model.cfg.eoc_bias = a.group_stop, a.eos_bias, a.eoc_bias
    eos_rule = a.eos_rule or init_tc.get("eos_rule", "")
    if not eos_rule:
        raise SystemExit(f"{a.init}: does not say which [EOS] rule it was trained with; pass --eos-rule "
                         "(start for the shipped models/default.sgw)")
    tc = TrainConfig(out=a.out, lr=a.lr, weight_decay=0.0, sampling_weights=a.sampling_weights,
                     eos_rule=eos_rule, holdout_source=a.holdout_source, seed=a.seed)
    opt = make_optimizer(model, tc)
    state = {"iter": 0, "best_val_f1": -1.0, "history": [], "elapsed": 0.0, "method": a.method,
             "init": a.init}
    last = os.path.join(a.out, "ckpt_last.pt")
    if a.resume and os.path.exists(last):
        ck = torch.load(last, map_location="cpu")
        model.load_state_dict(ck["model"])
        opt.load_state_dict(ck["opt"])
        state = ck["state"]
        log(f"resumed at iteration {state['iter']}")
    train, val, _ = load_shards(a.data, model.cfg.t_max, log=log)
    for s in train + val:
        s.tokens = with_eos_rule(s.tokens, eos_rule)
    train = [s for s in train if s.source != a.holdout_source and len(s.tokens) <= model.cfg.t_max]
    val = [s for s in val if s.source != a.holdout_source and len(s.tokens) <= model.cfg.t_max]
    step = max(1, len(val) // a.eval_parts)
    val = val[::step][:a.eval_parts]
    probs, counts = source_probabilities(train, tc)
    log(f"{len(train)} training parts ({', '.join(f'{k} {v}' for k, v in sorted(counts.items()))}), "
        f"{len(val)} validation parts (training sources only); method {a.method}, eos rule {eos_rule}")
    sampler = EngineSampler(a.engine_runner, a.out)
    truths = {}

    def truth(key, s):
        if key not in truths:
            truths[key] = PartTruth(s)
        return truths[key]

    def validate():
        items = [(f"v{i}", s) for i, s in enumerate(val)]
        got = sampler.run(model, items, 0, a.temperature, 0)
        rs, f1s, combs, tp, npd, ngt = [], [], [], 0, 0, 0
        for key, s in items:
            tr = truth(key, s)
            e = chain_edges(got[key][0])
            r, f1, _ = reward(s, tr, e, a.chart_weight, a.comb_weight)
            rs.append(r)
            f1s.append(f1)
            combs.append(comb_share(s, tr, e))
            x = edge_counts(e, tr.gt)
            tp, npd, ngt = tp + x[0], npd + x[1], ngt + x[2]
        return {"val_reward": statistics.fmean(rs), "val_part_f1": statistics.fmean(f1s),
                "val_comb_share": statistics.fmean(combs),
                "val_micro_f1": prf(tp, npd, ngt)[2]}

    def save(path):
        save_checkpoint(path, model, opt, state, model.cfg, tc)

    if state["iter"] == 0 and not state["history"]:
        save(os.path.join(a.out, "ckpt_init.pt"))   # the start, with the decoding settings, for trainer.evaluate
        v = validate()
        state["best_val_f1"] = v["val_part_f1"]
        state["history"].append({"iter": 0, **v})
        log(f"iter 0 (initial): {json.dumps(v)}")
        save(os.path.join(a.out, "ckpt_best.pt"))
    rng = np.random.default_rng(a.seed * 1000003 + state["iter"])
    t0 = time.time()
    model.eval()
    while True:
        if time.time() - t0 > a.minutes * 60 or (a.max_iters and state["iter"] >= a.max_iters):
            break
        it = state["iter"]
        lr = a.lr * min(1.0, (it + 1) / a.warmup)
        for g in opt.param_groups:
            g["lr"] = lr
        ti = time.time()
        idx = rng.choice(len(train), size=a.parts, replace=False, p=probs)
        items = [(f"t{int(i)}", train[int(i)]) for i in idx]
        got = sampler.run(model, items, a.k, a.temperature, seed=a.seed * 7919 + it * 131)
        ts = time.time() - ti
        groups, points_of, rs_all, f1_greedy, f1_best, bad = [], {}, [], [], [], 0
        for key, s in items:
            tr = truth(key, s)
            points_of[s.id] = sample_surface_numpy(s.positions, s.faces, model.cfg.n_points, rng)
            g = [(s, s.tokens, None)]
            f1s = []
            greedy, drawn = got[key]
            for j, chains in enumerate([greedy] + drawn):
                toks = join_chains(chains, eos_rule)
                if len(toks) > model.cfg.t_max or check_sequence(toks, s.n, s.ring_offsets, s.ring,
                                                                 model.cfg.t_max) is not None:
                    bad += 1
                    continue
                r, f1, _ = reward(s, tr, chain_edges(chains), a.chart_weight, a.comb_weight)
                g.append((with_tokens(s, toks), toks, r))
                f1s.append(f1)
                if j == 0:
                    f1_greedy.append(f1)
                rs_all.append(r)
            if len(g) > 1:
                f1_best.append(max(f1s))
                groups.append(g)
        terms = build_losses(a.method, groups, a.anchor)
        st = update(model, opt, terms, points_of, len(groups), a.micro, a.grad_clip)
        state["iter"] = it + 1
        rec = {"iter": it + 1, "lr": lr, "reward_mean": statistics.fmean(rs_all) if rs_all else 0.0,
               "greedy_f1": statistics.fmean(f1_greedy) if f1_greedy else 0.0,
               "best_of_k_f1": statistics.fmean(f1_best) if f1_best else 0.0,
               "invalid_sequences": bad, "sample_s": ts, "iter_s": time.time() - ti, **st}
        log.metrics(rec)
        if (it + 1) % 5 == 0:
            log(f"iter {it + 1}: reward {rec['reward_mean']:.3f} greedy F1 {rec['greedy_f1']:.3f} "
                f"best-of-K F1 {rec['best_of_k_f1']:.3f} anchor NLL {st.get('anchor_nll', 0):.3f} "
                f"terms {st['terms']} grad {st.get('grad_norm', 0):.2f} "
                f"({rec['sample_s']:.1f} s sampling, {rec['iter_s']:.1f} s in all)")
        if (it + 1) % a.eval_every == 0:
            v = validate()
            state["history"].append({"iter": it + 1, **v})
            log(f"iter {it + 1} validation: {json.dumps(v)}")
            if v["val_part_f1"] > state["best_val_f1"]:
                state["best_val_f1"] = v["val_part_f1"]
                save(os.path.join(a.out, "ckpt_best.pt"))
                log(f"  new best validation part F1 {v['val_part_f1']:.4f}")
            save(last)
    state["elapsed"] += time.time() - t0
    save(last)
    log(f"stopped at iteration {state['iter']}; best validation part F1 {state['best_val_f1']:.4f}")
    return state


if __name__ == "__main__":
    main()
