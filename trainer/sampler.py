"""Reference sampler: the decoding rules the C++ engine reproduces exactly
(trainer/SAMPLING.md). Uses the model's per-step KV cache.

Per step t (t = 0 is the start token):
  allowed = MaskState.allowed()            (ascending candidate ids)
  logits  = q_t . K_u for u in allowed     (float32, K = W_ptr C)
            + cue bonus <A q_t + a, g(f_u)> when the model has cues (trainer/cues.py)
  greedy: the allowed u with the largest logit (ties: smallest id); no RNG draw
  sampled: one PCG32 uniform u01 per step, categorical over softmax(logits / T)
           in float64 (see draw_categorical)
  push the token; stop at [EOS] or after T_max tokens.
"""

import math
import sys
import time

import numpy as np
import torch

from trainer.masks import EOC, EOS, OFFSET, MaskState
from trainer.pcg32 import PCG32, STREAM_DECODE


def draw_categorical(logits32, temperature, u01):
    """Index into `logits32` (float32 logits of the allowed candidates in
    ascending candidate-id order), drawn by inverse CDF with uniform u01:
        z_i = float64(logit_i) / temperature;  w_i = exp(z_i - max z)
        S = sum w_i (in order);  return the first i with u01 * S < w_0 + ... + w_i
        (the last index if rounding leaves none)."""
    z = [float(x) / temperature for x in logits32]
    m = max(z)
    w = [math.exp(v - m) for v in z]
    S = 0.0
    for v in w:
        S += v
    target = u01 * S
    acc = 0.0
    for i, v in enumerate(w):
        acc += v
        if target < acc:
            return i
    return len(w) - 1


def draw_grouped(allowed, logits32, temperature, u01, greedy, eoc_bias=0.0, eos_bias=0.0):
    """Grouped stop decision ("decoding.group_stop" = 1; SAMPLING.md,
    "Grouped stop decision"). [EOC] and [EOS] are single candidates that
    compete with the whole group of vertex candidates, so the decision to
    stop (end the chain / the sequence) uses the model's probability of
    stopping, not its comparison with the single most likely vertex:
        z_i = float64(l_i), plus eoc_bias for [EOC] and eos_bias for [EOS]
        ("decoding.eoc_bias" / "decoding.eos_bias", log-odds shifts of the
        stop decisions, tuned on training parts; 0 = the model's own odds);
        p_i = exp(z_i - max z) / sum (sums in order); groups in candidate
        order: [EOC] (if allowed), [EOS] (if allowed), V = the allowed
        vertices; mass m_g = sum of p_i over the group (in order).
      greedy:  g* = the group with the largest mass (first maximum); a
               special token if g* is one, else the vertex with the largest
               logit (first maximum).
      sampled: w_g = exp(log(m_g) / T); S = sum w_g (in order); g* = first g
               with u * S < w_0 + ... + w_g (last if none); for g* = V the
               same uniform, rescaled to u' = (u * S - W_before) / w_V
               (clamped to [0, 1)), draws the vertex by draw_categorical
               over V's logits.
    Returns the index into `allowed`."""
    k = len(allowed)
    z = [float(x) for x in logits32]
    for j in range(k):
        if allowed[j] == EOC:
            z[j] += eoc_bias
        elif allowed[j] == EOS:
            z[j] += eos_bias
    mx = max(z)
    e = [math.exp(v - mx) for v in z]
    tot = 0.0
    for v in e:
        tot += v
    groups = []                      # (mass, first index, last index + 1)
    nv = 0
    while nv < k and allowed[nv] < OFFSET:
        groups.append((e[nv] / tot, nv, nv + 1))
        nv += 1
    if nv < k:
        mv = 0.0
        for v in e[nv:]:
            mv += v
        groups.append((mv / tot, nv, k))
    if greedy:
        gi = 0
        for j in range(1, len(groups)):
            if groups[j][0] > groups[gi][0]:
                gi = j
        _, a, b = groups[gi]
        return a + argmax_first(logits32[a:b])
    w = [math.exp(math.log(m) / temperature) if m > 0 else 0.0 for m, _, _ in groups]
    S = 0.0
    for v in w:
        S += v
    target = u01 * S
    acc, gi = 0.0, len(groups) - 1
    for j, v in enumerate(w):
        if target < acc + v:
            gi = j
            break
        acc += v
    _, a, b = groups[gi]
    if b - a == 1:
        return a
    u2 = (target - acc) / w[gi] if w[gi] > 0 else 0.0
    u2 = min(max(u2, 0.0), math.nextafter(1.0, 0.0))
    return a + draw_categorical(logits32[a:b], temperature, u2)


def argmax_first(logits32):
    best, bi = None, 0
    for i, v in enumerate(logits32):
        if best is None or v > best:
            best, bi = v, i
    return bi


@torch.no_grad()
def generate(model, batch, n_vertices, ring_offsets, ring, seed=0, temperature=0.1,
             greedy=False, t_max=None, return_logits=False, faces=None, positions=None):
    """Generate one token sequence for one mesh (`batch` = dataset.single_batch()).
    A model with cues needs `faces` (and uses `positions`, default: the
    batch's float32 vertex positions - pass the float64 ones for parity).
    Returns dict(tokens=[...], hit_t_max=bool, logits=[per-step allowed logits] optional)."""
    model.eval()
    t_max = t_max or model.cfg.t_max
    ctx = model.prepare(batch)
    keys = ctx["keys"][0]                       # [C, d]
    rng = PCG32(seed, STREAM_DECODE)
    st = MaskState(n_vertices, ring_offsets, ring)
    cue = None
    if model.cfg.cues:
        from trainer.cues import CueState, CueTables
        pos = batch["vx"][:, :3].double().numpy() if positions is None else positions
        cue = CueState(CueTables(pos, faces, ring_offsets, ring))
    tokens, step_logits = [], []
    in_id, in_pos = -1, -1
    while len(tokens) < t_max:
        q = model.step(ctx, torch.tensor([in_id]), torch.tensor([in_pos]))[0]
        allowed = st.allowed()
        lg = torch.mv(keys[torch.from_numpy(allowed)], q)               # float32
        if cue is not None:
            f = torch.from_numpy(cue.features(st, allowed))
            lg = lg + model.cue_bonus(q.unsqueeze(0).expand(len(allowed), -1), f)
        lg = lg.numpy()
        if return_logits:
            step_logits.append((allowed.copy(), lg.copy()))
        if getattr(model.cfg, "group_stop", 0):
            u = 0.0 if greedy else rng.uniform()
            i = draw_grouped(allowed, lg, temperature, u, greedy,
                             float(getattr(model.cfg, "eoc_bias", 0.0)),
                             float(getattr(model.cfg, "eos_bias", 0.0)))
        elif greedy:
            i = argmax_first(lg)
        else:
            i = draw_categorical(lg, temperature, rng.uniform())
        tok = int(allowed[i])
        tokens.append(tok)
        if cue is not None:
            cue.push(st, tok)
        st.push(tok)
        if tok == EOS:
            break
        in_id, in_pos = tok, (st.chain_pos if tok >= OFFSET else -1)
    out = {"tokens": tokens, "hit_t_max": len(tokens) >= t_max and tokens[-1] != EOS}
    if return_logits:
        out["logits"] = step_logits
    return out


def tokens_to_chains(tokens):
    """Chains (vertex lists) from generated tokens; chains with no edge are dropped."""
    chains, cur = [], []
    for t in tokens:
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


def main(argv=None):
    import argparse
    from trainer.dataset import load_shards, sample_surface_pcg, single_batch
    from trainer.train import load_model
    ap = argparse.ArgumentParser(description="Reference sampler over validation samples")
    ap.add_argument("--ckpt", required=True)
    ap.add_argument("--data", default="data/dataset")
    ap.add_argument("--n", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--temperature", type=float, default=0.1)
    ap.add_argument("--greedy", action="store_true")
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args(argv)
    torch.set_num_threads(a.threads)
    model = load_model(a.ckpt)
    _, val, _ = load_shards(a.data, log=None)
    n_steps, t0 = 0, time.time()
    for s in val[:a.n]:
        pts = sample_surface_pcg(s.positions, s.faces, model.cfg.n_points, a.seed)
        r = generate(model, single_batch(s, pts, bool(model.cfg.vert_cues)), s.n, s.ring_offsets, s.ring, faces=s.faces, positions=s.positions, seed=a.seed,
                     temperature=a.temperature, greedy=a.greedy)
        n_steps += len(r["tokens"])
        gt = set(frozenset(e) for c in tokens_to_chains(s.tokens.tolist()) for e in zip(c, c[1:]))
        pr = set(frozenset(e) for c in tokens_to_chains(r["tokens"]) for e in zip(c, c[1:]))
        tp = len(gt & pr)
        print(f"{s.id}: {len(r['tokens'])} tokens, edges pred {len(pr)} gt {len(gt)} "
              f"P {tp / max(len(pr), 1):.2f} R {tp / max(len(gt), 1):.2f}"
              f"{' HIT_T_MAX' if r['hit_t_max'] else ''}")
    dt = time.time() - t0
    print(f"{n_steps} steps in {dt:.2f}s ({1000 * dt / max(n_steps, 1):.2f} ms/step incl. encode)")


if __name__ == "__main__":
    sys.exit(main())
