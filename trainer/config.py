"""Model and training hyper-parameters (one dataclass each), with presets."""

import dataclasses
import json
from dataclasses import dataclass, field
from typing import List


@dataclass
class ModelConfig:
    d: int = 128                 # model width (decoder, vertex tokens, shape tokens)
    n_heads: int = 4             # heads in every attention (d_head = d / n_heads)
    n_dec_layers: int = 3        # decoder blocks
    ffn_mult: int = 4            # FFN hidden = ffn_mult * d (all FFNs)
    # vertex stream
    fourier_v: int = 16          # Fourier rows for vertex (pos, normal) features
    fourier_sigma_v: float = 2.0
    d_p: int = 128               # per-vertex feature width p_i
    sage_widths: List[int] = field(default_factory=lambda: [64, 128, 128])
    n_vx_layers: int = 2         # shape -> vertex cross-attention blocks
    # shape stream (Perceiver)
    n_points: int = 256          # surface points per part
    fourier_p: int = 16
    fourier_sigma_p: float = 2.0
    n_latents: int = 16          # shape tokens M
    n_pt_self_layers: int = 1    # self-attention blocks after the point cross-attention
    # decoder
    chain_pos_max: int = 128     # chain-local positions >= this are clamped
    rope_base: float = 10000.0
    dropout: float = 0.1
    ln_eps: float = 1e-5
    t_max: int = 400
    # geometric cue bonus on the pointer logits (trainer/cues.py); 0 = off (the paper's pointer)
    cues: int = 0
    cue_hidden: int = 32
    cue_dim: int = 16
    # per-vertex crease features appended to the vertex stream's raw input
    # (trainer/cues.py vertex_cue_features; 0 = (position, normal) only)
    vert_cues: int = 0
    # decoding: [EOC]/[EOS] compete with the vertex group as a whole (trainer/sampler.py draw_grouped)
    group_stop: int = 0
    eoc_bias: float = 0.0        # with group_stop: log-odds shift of [EOC] / [EOS] (tuned on training parts)
    eos_bias: float = 0.0
    arch: str = "seamgen-meshtailor-v1"

    @property
    def d_head(self):
        return self.d // self.n_heads

    def to_dict(self):
        return dataclasses.asdict(self)

    @staticmethod
    def from_dict(d):
        d = dict(d)
        d.pop("d_head", None)
        return ModelConfig(**d)


@dataclass
class TrainConfig:
    data: str = "data/dataset"
    out: str = "out/train"
    epochs: int = 100
    batch_size: int = 32
    lr: float = 5e-4
    lr_min_ratio: float = 0.05
    warmup_steps: int = 300
    weight_decay: float = 0.05
    grad_clip: float = 1.0
    threads: int = 1              # torch intra-op threads (+ 1 data worker = 2 cores; see README)
    data_workers: int = 1         # forked processes preparing batches (0 = inline)
    seed: int = 1
    source_alpha: float = 0.5     # source share ~ weight * n_source**alpha
    source_weights: str = ""      # "src=w,src=w" multiplicative per-source weights
    sampling_weights: str = ""    # JSON from trainer/data/dataset_stats.py (groups[key].per_sample,
                                  # key = source or source/role); overrides alpha/weights
    start_rule: str = "reapply"   # "reapply" | "keep" (chain start after augmentation)
    eos_rule: str = "chain"       # "chain": the last chain ends with [EOS] (dataset form);
                                  # "start": every chain ends with [EOC], [EOS] is decided at
                                  # a chain start (trainer/dataset.py join_chains)
    aug_rotate: bool = True
    aug_tilt_deg: float = 5.0
    aug_scale: float = 0.1        # uniform scale in [1 - s, 1 + s]
    aug_jitter: float = 0.003     # Gaussian sigma on unit-box positions
    aug_aniso: float = 0.0        # per-axis scale in [1 - a, 1 + a] before the unit-box fit
    aug_permute: bool = True
    patience: int = 8             # epochs without val improvement before stop
    max_hours: float = 0.0        # 0 = no wall-clock cap (hard stop)
    time_budget_h: float = 0.0    # >0: after epoch 0, plan min(epochs, budget / epoch time) epochs
                                  # so that the cosine schedule ends within the budget
    log_every: int = 50
    holdout_source: str = ""      # leave-one-source-out: drop this source from training
                                  # (validation keeps every source; evaluate.py --sources SRC --pool all)

    def to_dict(self):
        return dataclasses.asdict(self)


PRESETS = {
    "tiny": dict(d=32, n_heads=2, n_dec_layers=1, ffn_mult=2, fourier_v=4, fourier_p=4,
                 d_p=32, sage_widths=[16, 32], n_vx_layers=1, n_points=32,
                 n_latents=4, n_pt_self_layers=1, chain_pos_max=32, dropout=0.0),
    "d96": dict(d=96, n_heads=4, n_dec_layers=2, d_p=96, sage_widths=[64, 96, 96]),
    "d128": dict(d=128, n_heads=4, n_dec_layers=3),
    "d128c": dict(d=128, n_heads=4, n_dec_layers=3, cues=1),
    "d128cv": dict(d=128, n_heads=4, n_dec_layers=3, cues=1, vert_cues=1),
    "d96c": dict(d=96, n_heads=4, n_dec_layers=2, d_p=96, sage_widths=[64, 96, 96], cues=1),
    "tinyc": dict(d=32, n_heads=2, n_dec_layers=1, ffn_mult=2, fourier_v=4, fourier_p=4,
                  d_p=32, sage_widths=[16, 32], n_vx_layers=1, n_points=32,
                  n_latents=4, n_pt_self_layers=1, chain_pos_max=32, dropout=0.0, cues=1,
                  cue_hidden=8, cue_dim=4),
    "tinycv": dict(d=32, n_heads=2, n_dec_layers=1, ffn_mult=2, fourier_v=4, fourier_p=4,
                   d_p=32, sage_widths=[16, 32], n_vx_layers=1, n_points=32,
                   n_latents=4, n_pt_self_layers=1, chain_pos_max=32, dropout=0.0, cues=1,
                   cue_hidden=8, cue_dim=4, vert_cues=1),
    "d192": dict(d=192, n_heads=4, n_dec_layers=3, d_p=192, sage_widths=[64, 128, 192]),
    "d256": dict(d=256, n_heads=4, n_dec_layers=4, d_p=256, sage_widths=[64, 128, 256]),
}


def model_config(preset="d128", **overrides):
    kw = dict(PRESETS[preset])
    kw.update({k: v for k, v in overrides.items() if v is not None})
    return ModelConfig(**kw)


def dumps(obj):
    return json.dumps(obj, indent=1, sort_keys=True)
