"""Golden vectors for the engine's parity tests.

    /usr/bin/python3 -m trainer.golden [--ckpt CKPT] [-o out/golden] [--steps 300]
        [--preset tiny|tinyc|tinycv] [--prefix NAME_]

Writes two files in the weights format (weights_format/SPEC.md):
  {prefix}model.sgw   the model (f32), as trainer/export.py writes it
  {prefix}golden.sgw  inputs, per-stage activations, logits and sequences for a few
              synthetic meshes (metadata "golden.meshes" = count; tensors
              prefixed "m{i}."):
    m{i}.positions [N,3] f32, m{i}.normals [N,3] f32, m{i}.faces [F,3] i32,
    m{i}.ring_offsets [N+1] i32, m{i}.ring [E2] i32,
    m{i}.points [Np,6] f32 (sample_surface_pcg, seed = metadata golden.point_seed)
    m{i}.vert_fourier [N,2F+6], m{i}.p [N,d_p], m{i}.sage.{l} [N,w_l],
    m{i}.h_fused [N,d], m{i}.point_tokens [Np,d], m{i}.Z [M,d],
    m{i}.vx.{l} [N,d] (after fusion block l), m{i}.cand [N+2,d], m{i}.keys [N+2,d]
    m{i}.greedy.tokens [T] i32            greedy sequence (no RNG draws)
    m{i}.greedy.q [T,d]                    decoder output per step
    m{i}.greedy.dec.{l} [T,d]              residual stream after decoder block l
    m{i}.greedy.logits [T,N+2]             unmasked logits <q_t, K_u> for every candidate
    m{i}.greedy.allowed [T,N+2] u8         the mask at each step
    m{i}.sampled.tokens [T'] i32           sampled at temperature golden.temperature,
                                           PCG32(seed = golden.decode_seed, stream 0xDEC0DE)
  models with cues (pointer.cues = 1, trainer/cues.py), for S in greedy, sampled:
  every allowed candidate of every step of the teacher-forced sequence S, P pairs:
    m{i}.S.cue.t [P] i32, m{i}.S.cue.cand [P] i32   step and candidate id (ascending per step)
    m{i}.S.cue.features [P,16] f32                   cue features (CueState.features)
    m{i}.S.cue.bonus [P] f32                         cue bonus <A q_t + a, g(f)>
    m{i}.S.cue.logits [P] f32                        <q_t, K_u> + bonus, the sampler's logits
  The cue tables use the positions the encoders see (m{i}.positions, float32,
  widened to float64), which is what the engine has.
Without --ckpt a tiny model is trained for --steps steps on synthetic data so
that the logits are peaked (greedy choices are then far from ties).
"""

import argparse
import os
import sys

import numpy as np
import torch

from trainer.config import TrainConfig, model_config
from trainer.dataset import Sample, collate, sample_surface_pcg, single_batch, synthetic_set
from trainer.export import export, weights_module
from trainer.masks import OFFSET, input_chain_positions
from trainer.model import layer_norm, rope_tables
from trainer.sampler import generate
import torch.nn.functional as F


@torch.no_grad()
def activations(model, s, pts):
    """Stage-by-stage encoder outputs (mirrors SeamModel.encode) + checks."""
    vc = bool(model.cfg.vert_cues)
    b = single_batch(s, pts, vc)
    out = {}
    vx = b["vx"]
    f = model.vert_fourier(vx[:, :6])
    if vc:
        f = torch.cat([f, vx[:, 6:]], -1)
    out["vert_fourier"] = f
    p = model.vert_mlp2(F.gelu(model.vert_mlp1(f)))
    out["p"] = p
    h = p
    for l, layer in enumerate(model.sage):
        h = layer(h, b["edge_src"], b["edge_dst"], b["inv_deg"])
        out[f"sage.{l}"] = h
    h = model.fuse(torch.cat([h, p], -1))
    out["h_fused"] = h
    out["point_tokens"] = model.point_in(model.point_fourier(b["points"]))[0]
    Z = model.encode_shape(b["points"])
    out["Z"] = Z[0]
    hp = h.unsqueeze(0)
    for l, blk in enumerate(model.vx):
        hp = blk(hp, Z, model.drop)
        out[f"vx.{l}"] = hp[0]
    cand, Z2 = model.encode(b)
    out["cand"] = cand[0]
    out["keys"] = model.pointer_keys(cand)[0]
    assert torch.allclose(layer_norm(model.vert_ln_out, hp)[0], cand[0, 2:], atol=1e-6)
    return out


@torch.no_grad()
def decoder_trace(model, s, pts, tokens):
    seq = Sample(s.id, s.source, s.split, s.positions, s.normals, s.faces, s.ring_offsets,
                 s.ring, np.asarray(tokens, dtype=np.int64), s.family)
    b = collate([seq], [pts], vert_cues=bool(model.cfg.vert_cues))
    cand, Z = model.encode(b)
    x = model.embed_inputs(cand, b["in_ids"], b["in_pos"])
    T = x.shape[1]
    rope = rope_tables(T, model.cfg.d_head, model.cfg.rope_base)
    causal = torch.ones(T, T, dtype=torch.bool).tril()
    per_layer = []
    for blk in model.dec:
        x = x + blk.self_attn(layer_norm(blk.ln_self, x), mask=causal, rope=rope)
        x = x + blk.cross_attn(layer_norm(blk.ln_cross_q, x), layer_norm(blk.ln_cross_z, Z))
        x = x + blk.ffn(layer_norm(blk.ln_ffn, x))
        per_layer.append(x[0].clone())
    q = layer_norm(model.dec_ln_out, x)[0]
    logits = q @ model.pointer_keys(cand)[0].t()
    return {"input_embedding": model.embed_inputs(cand, b["in_ids"], b["in_pos"])[0], "q": q,
            "logits": logits, "allowed": b["allowed"][0], "dec": per_layer}


@torch.no_grad()
def cue_trace(model, s, pts, tokens, positions):
    """Teacher-forced cue pairs of `tokens`: (t, cand, features, bonus, logits)."""
    from trainer.cues import sequence_cues
    t, c, f = sequence_cues(positions, s.faces, s.ring_offsets, s.ring, tokens, s.n)
    tr = decoder_trace(model, s, pts, tokens)
    q = tr["q"]
    ft = torch.from_numpy(f)
    bonus = model.cue_bonus(q[torch.from_numpy(t)], ft)
    logits = tr["logits"][torch.from_numpy(t), torch.from_numpy(c)] + bonus
    return t, c, f, bonus.numpy(), logits.numpy()


def quick_model(steps, seed=0, preset="tiny"):
    from trainer.train import train
    import tempfile
    data = synthetic_set(96, seed=seed)
    with tempfile.TemporaryDirectory() as out:
        tc = TrainConfig(out=out, epochs=1000, batch_size=16, lr=3e-3, warmup_steps=20, threads=1,
                         data_workers=0, patience=10 ** 6, log_every=10 ** 6, aug_jitter=0.0)
        mc = (model_config("tiny", n_dec_layers=2, dropout=0.0) if preset == "tiny"
              else model_config(preset, dropout=0.0))
        model, _ = train(tc, mc, data, data[:8], lambda m: None, max_steps=steps)
    model.eval()
    return model


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ckpt", default="")
    ap.add_argument("-o", "--out", default="out/golden")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--meshes", type=int, default=3)
    ap.add_argument("--point-seed", type=int, default=7)
    ap.add_argument("--decode-seed", type=int, default=11)
    ap.add_argument("--temperature", type=float, default=0.1)
    ap.add_argument("--preset", default="tiny", help="model preset of the quick model (tiny, tinyc, tinycv)")
    ap.add_argument("--prefix", default="", help="file name prefix: PREFIXmodel.sgw, PREFIXgolden.sgw")
    a = ap.parse_args(argv)
    torch.set_num_threads(1)
    if a.ckpt:
        from trainer.train import load_model
        model = load_model(a.ckpt)
    else:
        model = quick_model(a.steps, preset=a.preset)
    os.makedirs(a.out, exist_ok=True)
    model_name = a.prefix + "model.sgw"
    export(model, os.path.join(a.out, model_name))
    sw = weights_module()
    meshes = synthetic_set(a.meshes, seed=99, around=(6, 9), rings=(3, 5), extra_loops=1)
    tensors = {}
    for i, s in enumerate(meshes):
        if model.cfg.vert_cues:
            # the crease features from the float32 positions the engine sees
            s = Sample(s.id, s.source, s.split, s.positions.astype(np.float32).astype(np.float64),
                       s.normals, s.faces, s.ring_offsets, s.ring, s.tokens, s.family)
        pts = sample_surface_pcg(s.positions, s.faces, model.cfg.n_points, a.point_seed)
        pre = f"m{i}."
        tensors[pre + "positions"] = s.positions.astype(np.float32)
        tensors[pre + "normals"] = s.normals.astype(np.float32)
        tensors[pre + "faces"] = s.faces.astype(np.int32)
        tensors[pre + "ring_offsets"] = s.ring_offsets.astype(np.int32)
        tensors[pre + "ring"] = s.ring.astype(np.int32)
        tensors[pre + "points"] = pts
        for k, v in activations(model, s, pts).items():
            tensors[pre + k] = v.numpy().astype(np.float32)
        # cue tables from the positions the encoders (and the engine) see: float32
        pos = s.positions.astype(np.float32).astype(np.float64)
        g = generate(model, single_batch(s, pts, bool(model.cfg.vert_cues)), s.n, s.ring_offsets, s.ring, faces=s.faces, positions=pos,
                     greedy=True, return_logits=True)
        tr = decoder_trace(model, s, pts, g["tokens"])
        tensors[pre + "greedy.tokens"] = np.array(g["tokens"], dtype=np.int32)
        tensors[pre + "greedy.input_embedding"] = tr["input_embedding"].numpy()
        tensors[pre + "greedy.q"] = tr["q"].numpy()
        tensors[pre + "greedy.logits"] = tr["logits"].numpy()
        tensors[pre + "greedy.allowed"] = tr["allowed"].numpy().astype(np.uint8)
        for l, x in enumerate(tr["dec"]):
            tensors[pre + f"greedy.dec.{l}"] = x.numpy()
        r = generate(model, single_batch(s, pts, bool(model.cfg.vert_cues)), s.n, s.ring_offsets, s.ring, faces=s.faces, positions=pos,
                     seed=a.decode_seed, temperature=a.temperature, return_logits=True)
        tensors[pre + "sampled.tokens"] = np.array(r["tokens"], dtype=np.int32)
        if model.cfg.cues:
            for name, res in (("greedy", g), ("sampled", r)):
                t, c, f, bonus, logits = cue_trace(model, s, pts, res["tokens"], pos)
                # the sampler's step-by-step logits are the teacher-forced ones
                ref = np.concatenate([lg for _, lg in res["logits"]])
                assert np.array_equal(np.concatenate([al for al, _ in res["logits"]]), c)
                err = float(np.abs(ref - logits).max())
                assert err < 1e-4, f"mesh {i} {name}: sampler vs teacher-forced logits differ by {err}"
                tensors[pre + name + ".cue.t"] = t.astype(np.int32)
                tensors[pre + name + ".cue.cand"] = c.astype(np.int32)
                tensors[pre + name + ".cue.features"] = f.astype(np.float32)
                tensors[pre + name + ".cue.bonus"] = bonus.astype(np.float32)
                tensors[pre + name + ".cue.logits"] = logits.astype(np.float32)
                print(f"mesh {i} {name}: {len(t)} cue pairs, |bonus| max {np.abs(bonus).max():.3f} "
                      f"mean {np.abs(bonus).mean():.3f}, sampler vs teacher-forced logits {err:.1e}")
        print(f"mesh {i}: N={s.n} greedy {len(g['tokens'])} tokens, sampled {len(r['tokens'])} tokens")
    md = {"general.architecture": "seamgen-golden-v1", "golden.model": model_name,
          "golden.meshes": len(meshes), "golden.point_seed": a.point_seed,
          "golden.decode_seed": a.decode_seed, "golden.decode_stream": 0xDEC0DE,
          "golden.point_stream": 0x5EED, "golden.temperature": float(a.temperature),
          "golden.t_max": model.cfg.t_max}
    if model.cfg.cues:
        md["golden.cues"] = 1
    if model.cfg.vert_cues:
        md["golden.vertex_cues"] = 1
    golden_name = a.prefix + "golden.sgw"
    sw.write(os.path.join(a.out, golden_name), md, tensors)
    print(f"wrote {a.out}/{model_name} and {a.out}/{golden_name} ({len(tensors)} tensors)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
