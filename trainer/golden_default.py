"""Golden sequences of the shipped default model on real validation parts.

    /usr/bin/python3 -m trainer.golden_default --ckpt out/train/ckpt_best.pt \
        --weights models/default.sgw -o tests/data/golden/default_golden.sgw

The model is the weights file exactly as exported (`--weights`, e.g. with
bf16 matrices) loaded back into the PyTorch model, so the reference sampler
and the engine run the same numbers; the checkpoint (`--ckpt`) gives the
configuration and is checked to be where the weights came from (every tensor
equal to the checkpoint's, bf16-rounded where the file stores bf16).

Parts: `--per-source` validation parts (split == "val") of every source in
`--data`, chosen deterministically (sorted by triangle count, then id): one
at the 25th and one at the 75th percentile of the source's sizes, and one at
the median of the source's parts with 200-2000 triangles (the nearest to
that range if it has none); a source with fewer parts gives all of them.

Each part is decoded as the engine decodes a one-part mesh
(engine/src/model/generate.h: component 0 uses `seed` itself) with
the reference sampler (trainer/sampler.py, SAMPLING.md): surface points
sample_surface_pcg(positions, faces, n_points, seed) (PCG32 stream 0x5EED),
greedy decoding, and sampling at `--temperature` with PCG32(seed, 0xDEC0DE).

Writes one weights-format file (weights_format/SPEC.md), tensors per part m{i}:
    m{i}.positions [N,3] f32, m{i}.normals [N,3] f32, m{i}.faces [F,3] i32,
    m{i}.ring_offsets [N+1] i32, m{i}.ring [E2] i32, m{i}.points [Np,6] f32,
    m{i}.greedy.tokens [T] i32, m{i}.sampled.tokens [T'] i32
and metadata golden.* (model file, its CRC-32 and size, checkpoint and its
training state, seed, streams, temperature, T_max, per part id / source /
sizes and the smallest greedy top-2 logit margin and sampled CDF distance,
which say how close a decision came to flipping).
"""

import argparse
import dataclasses
import glob
import json
import math
import os
import sys

import numpy as np
import torch

from trainer.config import ModelConfig
from trainer.dataset import sample_from_json, sample_surface_pcg, single_batch, validate_sample
from trainer.export import weights_module
from trainer.model import SeamModel
from trainer.pcg32 import PCG32, STREAM_DECODE, STREAM_POINTS
from trainer.sampler import generate

SIZE_RANGE = (200, 2000)


def load_val(path, t_max):
    """Validation samples of every shard (lines pre-filtered by their split)."""
    out = []
    for fn in sorted(glob.glob(os.path.join(path, "samples-*.jsonl"))):
        with open(fn) as f:
            for line in f:
                if '"val"' not in line:
                    continue
                d = json.loads(line)
                if d.get("split") != "val":
                    continue
                s = sample_from_json(d)
                if validate_sample(s, t_max) is None:
                    out.append(s)
    return out


def choose_parts(samples, per_source):
    """Deterministic spread over sources and sizes (see the module docstring)."""
    by_src = {}
    for s in samples:
        by_src.setdefault(s.source, []).append(s)
    chosen = []
    for src in sorted(by_src):
        v = sorted(by_src[src], key=lambda s: (len(s.faces), s.id))
        if len(v) <= per_source:
            chosen += v
            continue
        lo, hi = SIZE_RANGE
        big = [s for s in v if lo <= len(s.faces) <= hi]
        if not big:  # nearest to the range
            big = [min(v, key=lambda s: (max(lo - len(s.faces), len(s.faces) - hi), s.id))]
        picks = [big[(len(big) - 1) // 2]]
        for q in (0.25, 0.75, 0.5, 0.1, 0.9):
            if len(picks) >= per_source:
                break
            k = int(round(q * (len(v) - 1)))
            while any(p is v[k] for p in picks) and k + 1 < len(v):
                k += 1
            if not any(p is v[k] for p in picks):
                picks.append(v[k])
        chosen += sorted(picks, key=lambda s: (len(s.faces), s.id))
    return chosen


def model_from_weights(ckpt_path, weights_path):
    """SeamModel with the weights file's numbers; checks they are the checkpoint's."""
    sw = weights_module()
    ck = torch.load(ckpt_path, map_location="cpu")
    cfg = ModelConfig.from_dict(ck["model_config"])
    model = SeamModel(cfg)
    md, tensors = sw.read(weights_path)
    if md.get("general.architecture") != cfg.arch:
        raise SystemExit(f"{weights_path}: architecture {md.get('general.architecture')!r}, "
                         f"checkpoint {cfg.arch!r}")
    sd = ck["model"]
    if set(sd) != set(tensors):
        raise SystemExit(f"{weights_path}: tensors differ from the checkpoint's: "
                         f"{sorted(set(sd) ^ set(tensors))[:5]}")
    n_bf16 = 0
    for name, ref in sd.items():
        ref = ref.detach().float().numpy()
        got = tensors[name]
        if got.shape != ref.shape:
            raise SystemExit(f"{name}: shape {got.shape}, checkpoint {ref.shape}")
        if not np.array_equal(got, ref):
            rounded = sw.bf16_bits_to_f32(sw.f32_to_bf16_bits(ref)).reshape(ref.shape)
            if not np.array_equal(got, rounded):
                raise SystemExit(f"{name}: the weights file is not this checkpoint "
                                 f"(max diff {np.abs(got - ref).max():.3g})")
            n_bf16 += 1
    model.load_state_dict({k: torch.from_numpy(np.ascontiguousarray(v)) for k, v in tensors.items()})
    model.eval()
    # decoding settings travel in the weights file (export --group-stop/--eos-bias/--eoc-bias)
    cfg.group_stop = int(md.get("decoding.group_stop", 0))
    cfg.eoc_bias = float(md.get("decoding.eoc_bias", 0.0))
    cfg.eos_bias = float(md.get("decoding.eos_bias", 0.0))
    with open(weights_path, "rb") as f:
        head = f.read(28)
    crc = int.from_bytes(head[24:28], "little")
    return model, md, ck, crc, n_bf16


def greedy_margin(step_logits):
    """Smallest gap between the best and second-best allowed logit over the steps."""
    m = math.inf
    for _, lg in step_logits:
        if len(lg) > 1:
            top = np.sort(lg.astype(np.float64))[-2:]
            m = min(m, float(top[1] - top[0]))
    return m


def sampled_boundary(step_logits, seed, temperature):
    """Smallest distance, over the steps, of the draw u from a CDF boundary
    (in units of probability): how far the draws were from flipping."""
    rng = PCG32(seed, STREAM_DECODE)
    m = math.inf
    for _, lg in step_logits:
        u = rng.uniform()
        z = lg.astype(np.float64) / temperature
        w = np.exp(z - z.max())
        cdf = np.cumsum(w) / w.sum()
        if len(lg) > 1:
            m = min(m, float(np.abs(cdf[:-1] - u).min()))
    return m


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ckpt", default="out/train/ckpt_best.pt")
    ap.add_argument("--weights", default="models/default.sgw")
    ap.add_argument("--data", default="data/dataset")
    ap.add_argument("-o", "--out", default="tests/data/golden/default_golden.sgw")
    ap.add_argument("--per-source", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0, help="point and decode seed (one-part mesh: seed_0 = seed)")
    ap.add_argument("--temperature", type=float, default=0.1)
    a = ap.parse_args(argv)
    torch.set_num_threads(1)
    sw = weights_module()

    model, wmd, ck, crc, n_bf16 = model_from_weights(a.ckpt, a.weights)
    cfg = model.cfg
    print(f"model {a.weights}: crc32 0x{crc:08x}, {n_bf16} tensors bf16-rounded, "
          f"export.bf16={wmd.get('export.bf16')}")
    parts = choose_parts(load_val(a.data, cfg.t_max), a.per_source)
    state = ck.get("state", {})
    md = {"general.architecture": "seamgen-golden-v1",
          "golden.kind": "default-model sequences on validation parts",
          "golden.model": os.path.relpath(os.path.abspath(a.weights)),
          "golden.model_checksum": crc,
          "golden.model_size": os.path.getsize(a.weights),
          "golden.model_bf16": str(wmd.get("export.bf16", "none")),
          "golden.checkpoint": os.path.relpath(os.path.abspath(a.ckpt)),
          "golden.checkpoint_step": int(state.get("step", 0)),
          "golden.checkpoint_epochs": int(state.get("epoch", 0)),
          "golden.dataset": a.data,
          "golden.split": "val",
          "golden.meshes": len(parts),
          "golden.seed": a.seed,
          "golden.point_seed": a.seed,
          "golden.decode_seed": a.seed,
          "golden.point_stream": STREAM_POINTS,
          "golden.decode_stream": STREAM_DECODE,
          "golden.temperature": float(a.temperature),
          "golden.t_max": cfg.t_max,
          "golden.n_points": cfg.n_points,
          "golden.cues": int(cfg.cues)}
    if "best_val" in state and np.isfinite(state["best_val"]):
        md["golden.checkpoint_val_nll"] = float(state["best_val"])
    tensors = {}
    for i, s in enumerate(parts):
        # A model with cues: its tables (and crease features) from the positions
        # the encoders see and the engine gets (m{i}.positions, float32), widened
        # to float64.
        pos = s.positions.astype(np.float32).astype(np.float64)
        if cfg.vert_cues:
            s = dataclasses.replace(s, positions=pos)
        pts = sample_surface_pcg(s.positions, s.faces, cfg.n_points, a.seed)
        pre = f"m{i}."
        tensors[pre + "positions"] = s.positions.astype(np.float32)
        tensors[pre + "normals"] = s.normals.astype(np.float32)
        tensors[pre + "faces"] = s.faces.astype(np.int32)
        tensors[pre + "ring_offsets"] = s.ring_offsets.astype(np.int32)
        tensors[pre + "ring"] = s.ring.astype(np.int32)
        tensors[pre + "points"] = pts
        batch = single_batch(s, pts, vert_cues=bool(cfg.vert_cues))  # generate only reads it
        g = generate(model, batch, s.n, s.ring_offsets, s.ring, faces=s.faces, positions=pos, greedy=True,
                     return_logits=True)
        r = generate(model, batch, s.n, s.ring_offsets, s.ring, faces=s.faces, positions=pos, seed=a.seed,
                     temperature=a.temperature, return_logits=True)
        tensors[pre + "greedy.tokens"] = np.array(g["tokens"], dtype=np.int32)
        tensors[pre + "sampled.tokens"] = np.array(r["tokens"], dtype=np.int32)
        gm = greedy_margin(g["logits"])
        sb = sampled_boundary(r["logits"], a.seed, a.temperature)
        key = f"golden.part.{i}."
        md.update({key + "id": s.id, key + "source": s.source, key + "n_vertices": s.n,
                   key + "n_triangles": int(len(s.faces)), key + "gt_tokens": int(len(s.tokens)),
                   key + "greedy_hit_t_max": bool(g["hit_t_max"]),
                   key + "sampled_hit_t_max": bool(r["hit_t_max"]),
                   key + "greedy_min_margin": gm if np.isfinite(gm) else -1.0,
                   key + "sampled_min_cdf_distance": sb if np.isfinite(sb) else -1.0})
        print(f"m{i:<2} {s.source:<12} N={s.n:<4} F={len(s.faces):<4} greedy {len(g['tokens']):>3} tokens"
              f"{' (T_max)' if g['hit_t_max'] else ''} margin {gm:.2e}; sampled {len(r['tokens']):>3} tokens"
              f"{' (T_max)' if r['hit_t_max'] else ''} cdf distance {sb:.2e}  {s.id[:70]}", flush=True)
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    sw.write(a.out, md, tensors)
    print(f"wrote {a.out}: {len(parts)} parts, {os.path.getsize(a.out):,} bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
