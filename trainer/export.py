"""Export a checkpoint to the seamgen weights format (weights_format/SPEC.md).

    /usr/bin/python3 -m trainer.export out/train/ckpt_best.pt -o out/seamgen.sgw [--bf16 matrices]
    /usr/bin/python3 -m trainer.export --list [--preset d128]     # tensor table only

Tensor names are the PyTorch state-dict names (trainer/README.md lists them
with shapes); weights are [out, in] row-major; self-attention Q/K/V are one
[3d, d] tensor `*.qkv.weight` (rows Q, K, V), cross-attention K/V one
[2d, d] tensor `*.kv.weight` (rows K, V). Fourier matrices `*_fourier.B` are
[F, 6] with 2*pi folded in.
"""

import argparse
import datetime
import os
import subprocess
import sys

import numpy as np
import torch

from trainer.config import ModelConfig, model_config, PRESETS
from trainer.model import SeamModel, count_parameters

_WF = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                   "weights_format", "python")


def weights_module():
    if _WF not in sys.path:
        sys.path.insert(0, _WF)
    import seamgen_weights
    return seamgen_weights


def load_weights_file(path):
    """A SeamModel with the weights of a .sgw file (f32 or bf16 promoted)."""
    sw = weights_module()
    md, tensors = sw.read(path)
    keys = {"d": "model.d", "n_heads": "model.n_heads", "ffn_mult": "model.ffn_mult",
            "ln_eps": "model.ln_eps", "fourier_v": "vertex.fourier_rows", "d_p": "vertex.d_p",
            "sage_widths": "vertex.sage_widths", "n_vx_layers": "fusion.layers",
            "n_points": "shape.n_points", "fourier_p": "shape.fourier_rows",
            "n_latents": "shape.latents", "n_pt_self_layers": "shape.self_layers",
            "n_dec_layers": "decoder.layers", "rope_base": "decoder.rope_theta",
            "chain_pos_max": "decoder.chain_pos_max", "t_max": "decoding.t_max"}
    extra = {}
    if int(md.get("pointer.cues", 0)):
        extra = dict(cues=1, cue_hidden=int(md["pointer.cue_hidden"]), cue_dim=int(md["pointer.cue_dim"]))
    extra.update(vert_cues=int(md.get("vertex.cues", 0)),
                 group_stop=int(md.get("decoding.group_stop", 0)),
                 eoc_bias=float(md.get("decoding.eoc_bias", 0.0)),
                 eos_bias=float(md.get("decoding.eos_bias", 0.0)))
    cfg = ModelConfig(**{k: (list(md[v]) if k == "sage_widths" else md[v]) for k, v in keys.items()},
                      dropout=0.0, **extra)
    m = SeamModel(cfg)
    m.load_state_dict({k: torch.from_numpy(np.asarray(v, dtype=np.float32)) for k, v in tensors.items()})
    return m.eval()


def metadata_for(cfg: ModelConfig, train_state=None, train_cfg=None):
    md = {
        "general.architecture": cfg.arch,
        "general.name": "seamgen MeshTailor-style pointer seam model",
        "model.d": cfg.d,
        "model.n_heads": cfg.n_heads,
        "model.d_head": cfg.d_head,
        "model.ffn_mult": cfg.ffn_mult,
        "model.ln_eps": float(cfg.ln_eps),
        "vertex.fourier_rows": cfg.fourier_v,
        "vertex.fourier_sigma": float(cfg.fourier_sigma_v),
        "vertex.d_p": cfg.d_p,
        "vertex.sage_widths": [int(w) for w in cfg.sage_widths],
        "vertex.sage_layers": len(cfg.sage_widths),
        "fusion.layers": cfg.n_vx_layers,
        "shape.n_points": cfg.n_points,
        "shape.fourier_rows": cfg.fourier_p,
        "shape.fourier_sigma": float(cfg.fourier_sigma_p),
        "shape.latents": cfg.n_latents,
        "shape.self_layers": cfg.n_pt_self_layers,
        "decoder.layers": cfg.n_dec_layers,
        "decoder.rope_theta": float(cfg.rope_base),
        "decoder.rope_layout": "rotate_half",
        "decoder.rope_position": "global_step",
        "decoder.chain_pos_max": cfg.chain_pos_max,
        "tokens.eoc": 0,
        "tokens.eos": 1,
        "tokens.vertex_offset": 2,
        "decoding.temperature": 0.1,
        "decoding.t_max": cfg.t_max,
        "decoding.mask_used_edges": True,
        "decoding.mask_no_backtrack": True,
        "decoding.rng": "pcg32-xsh-rr",
        "conventions.linear": "y = x W^T + b, W [out, in]",
        "conventions.fourier": "[sin(x B^T), cos(x B^T), x], x = (pos, normal), B [F,6] includes 2pi",
        "conventions.activations": "ffn/mlp gelu_erf; sage silu",
        "conventions.attention": "scores = q.k / sqrt(d_head); heads contiguous blocks; qkv rows Q,K,V; kv rows K,V",
        "conventions.pointer": "logit_u = q . (W_ptr e_u), no scale; e = [special[0]=EOC, special[1]=EOS, vertices]",
        "pointer.cues": int(cfg.cues),
        "decoding.group_stop": int(cfg.group_stop),
        "decoding.eoc_bias": float(cfg.eoc_bias),
        "decoding.eos_bias": float(cfg.eos_bias),
    }
    if cfg.vert_cues:   # written only when used: exports of other models stay byte-identical
        from trainer.cues import N_VERT_CUES
        md["vertex.cues"] = int(cfg.vert_cues)
        md["vertex.cue_features"] = N_VERT_CUES
        md["conventions.vertex_cues"] = ("vert_mlp1 input = [fourier(pos, normal), maxth, sdeg/4, bnd, ssdeg/4] "
                                         "(trainer/cues.py vertex_cue_features)")
    if cfg.cues:
        from trainer.cues import N_CUE_FEATURES
        md["pointer.cue_features"] = N_CUE_FEATURES
        md["pointer.cue_hidden"] = int(cfg.cue_hidden)
        md["pointer.cue_dim"] = int(cfg.cue_dim)
        md["conventions.cues"] = ("logit_u += (cue_q.weight q + cue_q.bias) . (cue_mlp2(silu(cue_mlp1(f_u)))), "
                                  "f_u = 16 features of trainer/cues.py (SAMPLING.md, Cue features)")
    if train_state:
        md["training.steps"] = int(train_state.get("step", 0))
        md["training.epochs"] = int(train_state.get("epoch", 0))
        if np.isfinite(train_state.get("best_val", np.inf)):
            md["training.best_val_nll"] = float(train_state["best_val"])
    if train_cfg:
        md["training.seed"] = int(train_cfg.get("seed", 0))
        md["training.dataset"] = str(train_cfg.get("data", ""))
        md["training.lr"] = float(train_cfg.get("lr", 0))
        md["training.batch_size"] = int(train_cfg.get("batch_size", 0))
        md["training.start_rule"] = str(train_cfg.get("start_rule", ""))
        md["training.eos_rule"] = str(train_cfg.get("eos_rule", "chain"))
    md["training.date"] = datetime.datetime.utcnow().strftime("%Y-%m-%dT%H:%M:%SZ")
    try:
        md["training.commit"] = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True,
                                               text=True, cwd=os.path.dirname(_WF)).stdout.strip()
    except Exception:
        pass
    return md


def tensors_for(model: SeamModel):
    return {k: v.detach().cpu().float().contiguous().numpy() for k, v in model.state_dict().items()}


def matrix_names(tensors):
    """Linear weight matrices (the tensors worth storing as bf16)."""
    return {n for n, a in tensors.items() if a.ndim == 2 and n.endswith(".weight")}


def export(model, path, train_state=None, train_cfg=None, bf16="none"):
    sw = weights_module()
    tensors = tensors_for(model)
    md = metadata_for(model.cfg, train_state, train_cfg)
    md["model.parameters"] = count_parameters(model)
    names = {"none": set(), "matrices": matrix_names(tensors), "all": set(tensors)}[bf16]
    md["export.bf16"] = bf16
    sw.write(path, md, tensors, bf16=names)
    return md, tensors


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ckpt", nargs="?")
    ap.add_argument("-o", "--out", default="out/seamgen.sgw")
    ap.add_argument("--bf16", default="none", choices=["none", "matrices", "all"])
    ap.add_argument("--list", action="store_true", help="print the tensor table and exit")
    ap.add_argument("--group-stop", type=int, default=None, help="decoding.group_stop (0/1) to ship")
    ap.add_argument("--eos-bias", type=float, default=None, help="decoding.eos_bias to ship")
    ap.add_argument("--eoc-bias", type=float, default=None, help="decoding.eoc_bias to ship")
    ap.add_argument("--preset", default="d128", choices=sorted(PRESETS))
    a = ap.parse_args(argv)
    if a.list or not a.ckpt:
        model = SeamModel(model_config(a.preset)) if not a.ckpt else None
        if a.ckpt:
            from trainer.train import load_model
            model = load_model(a.ckpt)
        for k, v in tensors_for(model).items():
            print(f"| `{k}` | {list(v.shape)} |")
        print(f"parameters: {count_parameters(model):,}")
        return 0
    ck = torch.load(a.ckpt, map_location="cpu")
    model = SeamModel(ModelConfig.from_dict(ck["model_config"]))
    model.load_state_dict(ck["model"])
    for k in ("group_stop", "eos_bias", "eoc_bias"):
        if getattr(a, k) is not None:
            setattr(model.cfg, k, getattr(a, k))
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    md, t = export(model, a.out, ck.get("state"), ck.get("train_config"), a.bf16)
    print(f"wrote {a.out}: {len(t)} tensors, {md['model.parameters']:,} parameters, bf16={a.bf16}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
