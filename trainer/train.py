"""Teacher-forced training of the seamgen model on CPU.

    /usr/bin/python3 -m trainer.train --data data/dataset --out out/train [--resume]

See trainer/README.md for the default configuration and the main-run command.
"""

import os

if __name__ == "__main__":   # thread pools must be sized before torch loads
    import sys as _sys
    _t = "1"
    for _i, _a in enumerate(_sys.argv):
        if _a == "--threads" and _i + 1 < len(_sys.argv):
            _t = _sys.argv[_i + 1]
    os.environ.setdefault("OMP_NUM_THREADS", _t)
    # Spinning OpenMP / OpenBLAS workers collapse throughput when the 2 cores
    # are shared: passive OpenMP waits, single-threaded OpenBLAS.
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import json
import math
import multiprocessing as mp
import sys
import time

import numpy as np
import torch

from trainer.config import ModelConfig, TrainConfig, PRESETS, model_config, dumps
from trainer.dataset import (AugConfig, augment, collate, load_shards, make_batches,
                             sample_surface_numpy, synthetic_set, start_rule_agreement,
                             with_eos_rule)
from trainer.model import SeamModel, count_parameters, nll_loss
from trainer.masks import OFFSET


class Logger:
    def __init__(self, out_dir):
        os.makedirs(out_dir, exist_ok=True)
        self.f = open(os.path.join(out_dir, "train.log"), "a")
        self.m = open(os.path.join(out_dir, "metrics.jsonl"), "a")

    def __call__(self, msg):
        line = time.strftime("%Y-%m-%d %H:%M:%S ") + msg
        print(line, flush=True)
        self.f.write(line + "\n")
        self.f.flush()

    def metrics(self, d):
        self.m.write(json.dumps(d) + "\n")
        self.m.flush()


def lr_at(step, total, tc: TrainConfig):
    if step < tc.warmup_steps:
        return tc.lr * (step + 1) / tc.warmup_steps
    p = min(1.0, (step - tc.warmup_steps) / max(1, total - tc.warmup_steps))
    return tc.lr * (tc.lr_min_ratio + (1 - tc.lr_min_ratio) * 0.5 * (1 + math.cos(math.pi * p)))


def source_probabilities(samples, tc: TrainConfig):
    """Per-sample draw probability: a source's share ~ w_source * n_source**alpha."""
    w = {}
    for kv in filter(None, tc.source_weights.split(",")):
        k, v = kv.split("=")
        w[k.strip()] = float(v)
    counts = {}
    for s in samples:
        counts[s.source] = counts.get(s.source, 0) + 1
    if tc.sampling_weights:
        with open(tc.sampling_weights) as f:
            groups = json.load(f)["groups"]
        def key(s):
            role = s.meta.get("role", "")
            return f"{s.source}/{role}" if role and f"{s.source}/{role}" in groups else s.source
        missing = {key(s) for s in samples} - set(groups)
        if missing:
            raise ValueError(f"{tc.sampling_weights} has no weight for {sorted(missing)}")
        p = np.array([groups[key(s)]["per_sample"] for s in samples])
        return p / p.sum(), counts
    p = np.array([w.get(s.source, 1.0) * counts[s.source] ** (tc.source_alpha - 1.0)
                  for s in samples])
    return p / p.sum(), counts


# ------------------------------------------------------------ batch preparation
_PREP = {}   # per process: samples, aug config, n_points


def _init_worker(samples, aug, n_points, cues=False, vert_cues=False):
    torch.set_num_threads(1)
    _PREP.update(samples=samples, aug=aug, n_points=n_points, cues=cues, vert_cues=vert_cues)


def prepare_batch(job):
    """(sample indices, seed) -> collated batch; deterministic for the seed."""
    idx, seed = job
    rng = np.random.default_rng(seed)
    ss = [augment(_PREP["samples"][k], rng, _PREP["aug"]) for k in idx]
    pts = [sample_surface_numpy(s.positions, s.faces, _PREP["n_points"], rng) for s in ss]
    b = collate(ss, pts, cues=_PREP.get("cues", False), vert_cues=_PREP.get("vert_cues", False))
    b["ids"] = [s.id for s in ss]
    return b


class BatchMaker:
    """Prepares batches (augmentation, point sampling, masks) in `workers`
    spawned processes that live for the whole run (spawn, not fork: forking a
    process whose OpenMP pool is running can hang the child)."""

    def __init__(self, samples, aug, n_points, workers, cues=False, vert_cues=False):
        _PREP.update(samples=samples, aug=aug, n_points=n_points, cues=cues, vert_cues=vert_cues)
        self.pool = None
        if workers > 0:
            self.pool = mp.get_context("spawn").Pool(
                workers, initializer=_init_worker, initargs=(samples, aug, n_points, cues, vert_cues))

    def stream(self, jobs, prefetch=6):
        """Yield the prepared batches in order, at most `prefetch` ahead."""
        if self.pool is None:
            for j in jobs:
                yield prepare_batch(j)
            return
        it = iter(jobs)
        pending = [self.pool.apply_async(prepare_batch, (j,)) for _, j in zip(range(prefetch), it)]
        while pending:
            r = pending.pop(0).get()
            for j in it:
                pending.append(self.pool.apply_async(prepare_batch, (j,)))
                break
            yield r

    def close(self):
        if self.pool is not None:
            self.pool.terminate()
            self.pool.join()
            self.pool = None


def make_optimizer(model, tc):
    decay, no_decay = [], []
    for n, p in model.named_parameters():
        (decay if p.dim() >= 2 and "chain_pos" not in n and "latents" not in n else no_decay).append(p)
    return torch.optim.AdamW([{"params": decay, "weight_decay": tc.weight_decay},
                              {"params": no_decay, "weight_decay": 0.0}],
                             lr=tc.lr, betas=(0.9, 0.98), eps=1e-8)


@torch.no_grad()
def evaluate(model, val, val_points, batch_size):
    """Validation NLL / next-token accuracy overall, per source and at chain starts."""
    model.eval()
    tot = {"nll": 0.0, "n": 0, "correct": 0, "start_n": 0, "start_correct": 0, "start_nll": 0.0}
    per_src = {}
    order = sorted(range(len(val)), key=lambda i: (val[i].n, len(val[i].tokens)))
    for i in range(0, len(order), batch_size):
        idx = order[i:i + batch_size]
        b = collate([val[k] for k in idx], [val_points[k] for k in idx], cues=bool(model.cfg.cues),
                    vert_cues=bool(model.cfg.vert_cues))
        logits = model(b)
        tg = b["targets"]
        valid = tg >= 0
        logp = torch.log_softmax(logits, -1)
        lp = torch.gather(logp, 2, tg.clamp(min=0).unsqueeze(-1)).squeeze(-1)
        correct = (logits.argmax(-1) == tg) & valid
        start = valid & (b["in_ids"] < OFFSET)      # predicting a chain's first vertex (or [EOS])
        for j, k in enumerate(idx):
            src = val[k].source
            d = per_src.setdefault(src, {"nll": 0.0, "n": 0, "correct": 0})
            v = valid[j]
            nll = float(-lp[j][v].sum())
            d["nll"] += nll
            d["n"] += int(v.sum())
            d["correct"] += int(correct[j].sum())
        tot["nll"] += float(-lp[valid].sum())
        tot["n"] += int(valid.sum())
        tot["correct"] += int(correct.sum())
        tot["start_n"] += int(start.sum())
        tot["start_correct"] += int((correct & start).sum())
        tot["start_nll"] += float(-lp[start].sum())
    model.train()
    res = {"val_nll": tot["nll"] / max(tot["n"], 1), "val_acc": tot["correct"] / max(tot["n"], 1),
           "val_start_nll": tot["start_nll"] / max(tot["start_n"], 1),
           "val_start_acc": tot["start_correct"] / max(tot["start_n"], 1),
           "per_source": {k: {"nll": v["nll"] / max(v["n"], 1), "acc": v["correct"] / max(v["n"], 1),
                              "tokens": v["n"]} for k, v in per_src.items()}}
    return res


def save_checkpoint(path, model, opt, state, mc, tc):
    tmp = path + ".tmp"
    torch.save({"model": model.state_dict(), "opt": opt.state_dict() if opt else None,
                "state": state, "model_config": mc.to_dict(), "train_config": tc.to_dict()}, tmp)
    os.replace(tmp, path)


def load_model(path):
    ck = torch.load(path, map_location="cpu")
    model = SeamModel(ModelConfig.from_dict(ck["model_config"]))
    model.load_state_dict(ck["model"])
    model.eval()
    return model


def train(tc: TrainConfig, mc: ModelConfig, train_set, val_set, log, resume=False,
          max_steps=None, init_from=""):
    """Returns the final state dict (with history)."""
    torch.set_num_threads(tc.threads)
    torch.manual_seed(tc.seed)
    os.makedirs(tc.out, exist_ok=True)
    model = SeamModel(mc)
    opt = make_optimizer(model, tc)
    state = {"epoch": 0, "step": 0, "best_val": float("inf"), "bad_epochs": 0, "history": [],
             "inf_samples": [], "elapsed": 0.0}
    last = os.path.join(tc.out, "ckpt_last.pt")
    if resume and os.path.exists(last):
        ck = torch.load(last, map_location="cpu")
        model.load_state_dict(ck["model"])
        opt.load_state_dict(ck["opt"])
        state = ck["state"]
        log(f"resumed from {last} at epoch {state['epoch']} step {state['step']}")
    elif init_from:
        ck = torch.load(init_from, map_location="cpu")
        missing, unexpected = model.load_state_dict(ck["model"], strict=False)
        if unexpected:
            raise SystemExit(f"--init-from {init_from}: tensors not in this model: {unexpected}")
        log(f"initialised from {init_from} (epoch {ck['state'].get('epoch')}); "
            f"new tensors: {missing}")
    log(f"model {mc.arch}: {count_parameters(model):,} parameters; config {json.dumps(mc.to_dict())}")
    log(f"train config {json.dumps(tc.to_dict())}")
    if tc.eos_rule != "chain":
        for s in list(train_set) + list(val_set):
            s.tokens = with_eos_rule(s.tokens, tc.eos_rule)
        train_set = [s for s in train_set if len(s.tokens) <= mc.t_max]
        val_set = [s for s in val_set if len(s.tokens) <= mc.t_max]
        log(f"eos rule {tc.eos_rule}: {len(train_set)} train / {len(val_set)} val within T_max")
    probs, counts = source_probabilities(train_set, tc)
    share = {}
    for s, p in zip(train_set, probs):
        share[s.source] = share.get(s.source, 0) + p
    log("sources (train count -> sampling share): " +
        ", ".join(f"{k} {counts[k]} -> {share[k]:.3f}" for k in sorted(counts)))
    agree = [start_rule_agreement(s) for s in train_set[:2000]]
    log(f"stored chain starts matching the lexicographic start rule: "
        f"{sum(a for a, _ in agree)}/{sum(b for _, b in agree)}")
    aug = AugConfig(tc.aug_rotate, tc.aug_tilt_deg, tc.aug_scale, tc.aug_jitter, tc.aug_permute,
                    tc.start_rule, tc.eos_rule, tc.aug_aniso)
    vrng = np.random.default_rng(12345)
    val_points = [sample_surface_numpy(s.positions, s.faces, mc.n_points, vrng) for s in val_set]
    maker = BatchMaker(train_set, aug, mc.n_points, tc.data_workers, cues=bool(mc.cues),
                       vert_cues=bool(mc.vert_cues))
    steps_per_epoch = math.ceil(len(train_set) / tc.batch_size)
    n_epochs = state.get("planned_epochs") or tc.epochs
    total_steps = steps_per_epoch * n_epochs
    bad_ids = set(state["inf_samples"])
    t_start = time.time() - state["elapsed"]
    model.train()
    while state["epoch"] < n_epochs:
        ep = state["epoch"]
        rng = np.random.default_rng([tc.seed, ep])
        draw = rng.choice(len(train_set), size=len(train_set), replace=True, p=probs)
        draw = [i for i in draw if train_set[i].id not in bad_ids]
        pool = [train_set[i] for i in draw]
        batches = [[draw[k] for k in idx] for idx in make_batches(pool, tc.batch_size, rng)]
        jobs = [(idx, [tc.seed, ep, bi]) for bi, idx in enumerate(batches)]
        t_ep, n_samp, n_tok, run_loss, run_n, t_data = time.time(), 0, 0, 0.0, 0, 0.0
        stream = maker.stream(jobs)
        for bi, idx in enumerate(batches):
            t0 = time.time()
            b = next(stream)
            t_data += time.time() - t0
            lr = lr_at(state["step"], total_steps, tc)
            for g in opt.param_groups:
                g["lr"] = lr
            logits = model(b)
            nll_sum, ntok, _, inf_rows = nll_loss(logits, b["targets"])
            if bool(inf_rows.any()):
                ids = [b["ids"][j] for j in torch.nonzero(inf_rows).flatten().tolist()]
                log(f"WARNING: infinite loss (ground truth outside the mask) for {ids}: "
                    f"excluded from training")
                state["inf_samples"].extend(ids)
                bad_ids.update(ids)
                keep = ~inf_rows
                logp = torch.log_softmax(logits[keep], -1)
                tg = b["targets"][keep]
                lp = torch.gather(logp, 2, tg.clamp(min=0).unsqueeze(-1)).squeeze(-1)
                lp = torch.where(tg >= 0, lp, torch.zeros_like(lp))
                nll_sum, ntok = -lp.sum(), (tg >= 0).sum()
                if int(ntok) == 0:
                    continue
            loss = nll_sum / ntok
            if not torch.isfinite(loss):
                log("WARNING: non-finite loss, batch skipped")
                continue
            opt.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), tc.grad_clip)
            opt.step()
            state["step"] += 1
            n_samp += len(idx)
            n_tok += int(ntok)
            run_loss += float(nll_sum)
            run_n += int(ntok)
            if state["step"] % tc.log_every == 0:
                dt = time.time() - t_ep
                log(f"ep {ep} step {state['step']} loss {run_loss / max(run_n, 1):.4f} lr {lr:.2e} "
                    f"{n_samp / dt:.1f} samples/s {n_tok / dt:.0f} tokens/s (waiting for data {100 * t_data / dt:.0f}%)")
                run_loss, run_n = 0.0, 0
            if max_steps and state["step"] >= max_steps:
                break
        stream.close()
        dt = time.time() - t_ep
        res = evaluate(model, val_set, val_points, 64) if val_set else {}
        state["epoch"] += 1
        state["elapsed"] = time.time() - t_start
        if tc.time_budget_h > 0 and not state.get("planned_epochs"):
            per_epoch = state["elapsed"] / state["epoch"]
            n_epochs = max(1, min(tc.epochs, int(tc.time_budget_h * 3600 / per_epoch)))
            state["planned_epochs"] = n_epochs
            total_steps = steps_per_epoch * n_epochs
            log(f"time budget {tc.time_budget_h} h at {per_epoch:.0f} s/epoch: planning {n_epochs} epochs")
        rec = {"epoch": ep, "step": state["step"], "samples_per_s": n_samp / max(dt, 1e-9),
               "tokens_per_s": n_tok / max(dt, 1e-9), "epoch_s": dt, "lr": lr,
               "elapsed_h": state["elapsed"] / 3600, **res}
        state["history"].append({k: v for k, v in rec.items() if k != "per_source"})
        log(f"epoch {ep} done in {dt:.0f}s: {rec['samples_per_s']:.1f} samples/s; "
            + (f"val nll {res['val_nll']:.4f} acc {res['val_acc']:.3f} "
               f"start nll {res['val_start_nll']:.3f} start acc {res['val_start_acc']:.3f}; "
               + " ".join(f"{k}:{v['nll']:.3f}/{v['acc']:.3f}" for k, v in sorted(res['per_source'].items()))
               if res else "no val set"))
        if hasattr(log, "metrics"):
            log.metrics(rec)
        # Leave-one-source-out: the held-out source's parts are logged but never choose the
        # checkpoint (that would let it steer training); selection uses in-source parts only.
        sel = res.get("val_nll") if res else None
        if res and tc.holdout_source:
            ins = [v for k, v in res["per_source"].items() if k != tc.holdout_source]
            n = sum(v["tokens"] for v in ins)
            sel = sum(v["nll"] * v["tokens"] for v in ins) / max(n, 1)
            log(f"in-source val nll {sel:.4f} (selection; {tc.holdout_source} excluded)")
        if res and sel < state["best_val"]:
            state["best_val"] = sel
            state["bad_epochs"] = 0
            save_checkpoint(os.path.join(tc.out, "ckpt_best.pt"), model, None, state, mc, tc)
            log(f"new best val nll {sel:.4f} -> ckpt_best.pt")
        elif res:
            state["bad_epochs"] += 1
        save_checkpoint(last, model, opt, state, mc, tc)
        if max_steps and state["step"] >= max_steps:
            break
        if res and state["bad_epochs"] >= tc.patience:
            log(f"early stop: no val improvement for {tc.patience} epochs")
            break
        if tc.max_hours and state["elapsed"] > tc.max_hours * 3600:
            log(f"stopping: wall-clock cap {tc.max_hours} h reached")
            break
    maker.close()
    return model, state


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    tcd = TrainConfig()
    for k, v in tcd.to_dict().items():
        if isinstance(v, bool):
            ap.add_argument(f"--{k.replace('_', '-')}", type=lambda s: s.lower() in ("1", "true", "yes"),
                            default=v)
        else:
            ap.add_argument(f"--{k.replace('_', '-')}", type=type(v), default=v)
    ap.add_argument("--preset", default="d128", choices=sorted(PRESETS))
    ap.add_argument("--model", default="", help="JSON dict of ModelConfig overrides")
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--init-from", default="",
                    help="warm start: load the matching tensors of this checkpoint (new ones keep their init)")
    ap.add_argument("--synthetic", type=int, default=0, help="train on N synthetic samples")
    ap.add_argument("--max-steps", type=int, default=0)
    a = ap.parse_args(argv)
    tc = TrainConfig(**{k: getattr(a, k) for k in tcd.to_dict()})
    mc = model_config(a.preset, **(json.loads(a.model) if a.model else {}))
    return a, tc, mc


def main(argv=None):
    a, tc, mc = parse_args(argv)
    torch.set_num_threads(tc.threads)
    log = Logger(tc.out)
    log(f"torch {torch.__version__}, {torch.get_num_threads()} threads; "
        f"BLAS: libblas.so.3 -> {os.path.realpath('/lib/x86_64-linux-gnu/libblas.so.3')}")
    if a.synthetic:
        data = synthetic_set(a.synthetic, seed=tc.seed, val_frac=0.1)
        train_set = [s for s in data if s.split == "train"]
        val_set = [s for s in data if s.split == "val"]
    else:
        train_set, val_set, report = load_shards(tc.data, t_max=mc.t_max, log=log)
        with open(os.path.join(tc.out, "data_report.json"), "w") as f:
            f.write(dumps(report))
        if tc.holdout_source:
            before = len(train_set)
            train_set = [s for s in train_set if s.source != tc.holdout_source]
            log(f"leave-one-source-out: {tc.holdout_source} held out "
                f"({before - len(train_set)} training samples dropped)")
        if not train_set:
            log(f"no training samples under {tc.data}")
            return 1
    train(tc, mc, train_set, val_set, log, resume=a.resume, max_steps=a.max_steps or None,
          init_from=a.init_from)
    return 0


if __name__ == "__main__":
    sys.exit(main())
