"""seamgen model: the PyTorch reference of the C++ engine, op for op.

Architecture (MeshTailor, paper section 3 and supplement C, with a small
jointly trained Perceiver in place of the frozen Michelangelo encoder):

  vertex stream   v_i = (position, normal) in R^6
                  f_i = [sin(v_i B_v^T), cos(v_i B_v^T), v_i]        (B_v: [F_v, 6], 2*pi folded in)
                  p_i = Linear(GELU(Linear(f_i)))                    (d_p)
                  GraphSAGE x L: h <- LN(SiLU(W_self h_i + W_neigh mean_{j in ring(i)} h_j + b))
                  h_i = W_f [h_g_i, p_i] + b_f                       (d)
  shape stream    points (pos, normal) -> Fourier (B_p) -> Linear -> X   (N_p x d)
                  latents L (M x d, learned):
                  L <- L + CrossAttn(LN(L), LN(X)); L <- L + FFN(LN(L))
                  (L <- L + SelfAttn(LN(L)); L <- L + FFN(LN(L))) x n_pt_self_layers
                  Z = LN(L)                                          (M x d)
  fusion          (h <- h + CrossAttn(LN(h), LN(Z)); h <- h + FFN(LN(h))) x n_vx_layers
                  h~_i = LN(h_i)
  candidates      C = [e_EOC, e_EOS, h~_0, ..., h~_{N-1}]             ((N+2) x d)
  decoder input   x_0 = e_start;  x_t = C[tau_t] + P_chain[pi_t]  (pi_t = chain-local position
                  of the input vertex; no position term for [EOC] inputs)
  decoder block   x <- x + SelfAttn_causal_RoPE(LN(x))
                  x <- x + CrossAttn(LN(x), LN(Z))
                  x <- x + FFN(LN(x))
                  q_t = LN(x_t)
  pointer         logit_{t,u} = <q_t, W_ptr C_u>   (bias-free d x d, no 1/sqrt(d))

Conventions (mirrored by the engine; see trainer/README.md):
  * Linear weights are [out, in]; y = x W^T + b.
  * LayerNorm: biased variance, eps = cfg.ln_eps, affine.
  * GELU is the exact erf form; SiLU = x * sigmoid(x).
  * Attention: scores = (q . k) / sqrt(d_head), softmax over keys; heads are
    contiguous column blocks of width d_head in Q, K, V; self-attention Q/K/V
    are one [3d, d] matrix (rows: Q, then K, then V); cross-attention has a
    [d, d] Q and a [2d, d] K/V matrix (rows: K, then V).
  * RoPE rotate-half: pairs (i, i + d_head/2), angle = t * base^(-2i/d_head)
    on the global step index t (start token = 0), computed in float64,
    cos/sin rounded to float32. Applied to Q and K of decoder self-attention.
  * FFN: Linear(d, ffn_mult*d) -> GELU -> Linear(ffn_mult*d, d).
"""

import math

import torch
import torch.nn as nn
import torch.nn.functional as F

from trainer.config import ModelConfig
from trainer.masks import OFFSET


def layer_norm(ln: nn.LayerNorm, x):
    return F.layer_norm(x, ln.normalized_shape, ln.weight, ln.bias, ln.eps)


def rope_tables(n_pos: int, d_head: int, base: float, device=None):
    """cos, sin: [n_pos, d_head/2] float32 (computed in float64)."""
    half = d_head // 2
    i = torch.arange(half, dtype=torch.float64)
    inv_freq = base ** (-2.0 * i / d_head)
    t = torch.arange(n_pos, dtype=torch.float64)
    ang = t[:, None] * inv_freq[None, :]
    return torch.cos(ang).float().to(device), torch.sin(ang).float().to(device)


def apply_rope(x, cos, sin):
    """x: [..., T, d_head]; cos/sin: [T, d_head/2]. Rotate-half pairing."""
    half = x.shape[-1] // 2
    x1, x2 = x[..., :half], x[..., half:]
    return torch.cat([x1 * cos - x2 * sin, x2 * cos + x1 * sin], dim=-1)


def attend(q, k, v, mask=None):
    """q: [B,H,Tq,dh], k/v: [B,H,Tk,dh], mask: bool broadcastable to [B,H,Tq,Tk] (True = keep)."""
    s = torch.matmul(q, k.transpose(-1, -2)) * (1.0 / math.sqrt(q.shape[-1]))
    if mask is not None:
        s = s.masked_fill(~mask, float("-inf"))
    p = torch.softmax(s, dim=-1)
    return torch.matmul(p, v)


def split_heads(x, h):
    b, t, d = x.shape
    return x.view(b, t, h, d // h).transpose(1, 2)


def merge_heads(x):
    b, h, t, dh = x.shape
    return x.transpose(1, 2).reshape(b, t, h * dh)


class SelfAttention(nn.Module):
    def __init__(self, d, n_heads):
        super().__init__()
        self.h = n_heads
        self.qkv = nn.Linear(d, 3 * d)
        self.out = nn.Linear(d, d)

    def qkv_heads(self, x):
        q, k, v = self.qkv(x).chunk(3, dim=-1)
        return split_heads(q, self.h), split_heads(k, self.h), split_heads(v, self.h)

    def forward(self, x, mask=None, rope=None):
        q, k, v = self.qkv_heads(x)
        if rope is not None:
            q, k = apply_rope(q, *rope), apply_rope(k, *rope)
        return self.out(merge_heads(attend(q, k, v, mask)))


class CrossAttention(nn.Module):
    def __init__(self, d, n_heads):
        super().__init__()
        self.h = n_heads
        self.q = nn.Linear(d, d)
        self.kv = nn.Linear(d, 2 * d)
        self.out = nn.Linear(d, d)

    def kv_heads(self, mem):
        k, v = self.kv(mem).chunk(2, dim=-1)
        return split_heads(k, self.h), split_heads(v, self.h)

    def forward(self, x, mem=None, kv=None, mask=None):
        if kv is None:
            kv = self.kv_heads(mem)
        q = split_heads(self.q(x), self.h)
        return self.out(merge_heads(attend(q, kv[0], kv[1], mask)))


class FFN(nn.Module):
    def __init__(self, d, mult):
        super().__init__()
        self.fc1 = nn.Linear(d, mult * d)
        self.fc2 = nn.Linear(mult * d, d)

    def forward(self, x):
        return self.fc2(F.gelu(self.fc1(x)))


class CrossBlock(nn.Module):
    """x <- x + CrossAttn(LN(x), LN(mem)); x <- x + FFN(LN(x))."""

    def __init__(self, d, n_heads, mult, eps):
        super().__init__()
        self.ln_q = nn.LayerNorm(d, eps=eps)
        self.ln_kv = nn.LayerNorm(d, eps=eps)
        self.attn = CrossAttention(d, n_heads)
        self.ln_ffn = nn.LayerNorm(d, eps=eps)
        self.ffn = FFN(d, mult)

    def forward(self, x, mem, drop):
        x = x + drop(self.attn(layer_norm(self.ln_q, x), layer_norm(self.ln_kv, mem)))
        return x + drop(self.ffn(layer_norm(self.ln_ffn, x)))


class SelfBlock(nn.Module):
    """x <- x + SelfAttn(LN(x)); x <- x + FFN(LN(x)) (no mask, no RoPE)."""

    def __init__(self, d, n_heads, mult, eps):
        super().__init__()
        self.ln_attn = nn.LayerNorm(d, eps=eps)
        self.attn = SelfAttention(d, n_heads)
        self.ln_ffn = nn.LayerNorm(d, eps=eps)
        self.ffn = FFN(d, mult)

    def forward(self, x, drop):
        x = x + drop(self.attn(layer_norm(self.ln_attn, x)))
        return x + drop(self.ffn(layer_norm(self.ln_ffn, x)))


class DecoderBlock(nn.Module):
    def __init__(self, d, n_heads, mult, eps):
        super().__init__()
        self.ln_self = nn.LayerNorm(d, eps=eps)
        self.self_attn = SelfAttention(d, n_heads)
        self.ln_cross_q = nn.LayerNorm(d, eps=eps)
        self.ln_cross_z = nn.LayerNorm(d, eps=eps)
        self.cross_attn = CrossAttention(d, n_heads)
        self.ln_ffn = nn.LayerNorm(d, eps=eps)
        self.ffn = FFN(d, mult)


class Fourier(nn.Module):
    """[sin(x B^T), cos(x B^T), x] with B = 2*pi * N(0, sigma^2), shape [F, 6]."""

    def __init__(self, n_freq, sigma, seed):
        super().__init__()
        g = torch.Generator().manual_seed(seed)
        B = torch.randn(n_freq, 6, generator=g, dtype=torch.float64) * sigma * 2.0 * math.pi
        self.register_buffer("B", B.float())

    @property
    def out_dim(self):
        return 2 * self.B.shape[0] + 6

    def forward(self, x):
        proj = torch.matmul(x, self.B.t())
        return torch.cat([torch.sin(proj), torch.cos(proj), x], dim=-1)


class SAGELayer(nn.Module):
    """PyG SAGEConv (mean aggregation) + SiLU + LayerNorm."""

    def __init__(self, d_in, d_out, eps):
        super().__init__()
        self.w_self = nn.Linear(d_in, d_out, bias=True)     # carries the layer's bias b
        self.w_neigh = nn.Linear(d_in, d_out, bias=False)
        self.ln = nn.LayerNorm(d_out, eps=eps)

    def forward(self, h, edge_src, edge_dst, inv_deg):
        agg = torch.zeros_like(h).index_add_(0, edge_dst, h[edge_src]) * inv_deg[:, None]
        y = self.w_self(h) + self.w_neigh(agg)
        return layer_norm(self.ln, F.silu(y))


class SeamModel(nn.Module):
    def __init__(self, cfg: ModelConfig, fourier_seed: int = 1234):
        super().__init__()
        self.cfg = cfg
        d, H, m, eps = cfg.d, cfg.n_heads, cfg.ffn_mult, cfg.ln_eps
        assert d % H == 0 and (d // H) % 2 == 0
        # vertex stream
        self.vert_fourier = Fourier(cfg.fourier_v, cfg.fourier_sigma_v, fourier_seed)
        n_extra = 0
        if cfg.vert_cues:
            from trainer.cues import N_VERT_CUES
            n_extra = N_VERT_CUES
        self.vert_mlp1 = nn.Linear(self.vert_fourier.out_dim + n_extra, cfg.d_p)
        self.vert_mlp2 = nn.Linear(cfg.d_p, cfg.d_p)
        widths = [cfg.d_p] + list(cfg.sage_widths)
        self.sage = nn.ModuleList([SAGELayer(widths[i], widths[i + 1], eps)
                                   for i in range(len(cfg.sage_widths))])
        self.fuse = nn.Linear(widths[-1] + cfg.d_p, d)
        # shape stream
        self.point_fourier = Fourier(cfg.fourier_p, cfg.fourier_sigma_p, fourier_seed + 1)
        self.point_in = nn.Linear(self.point_fourier.out_dim, d)
        self.latents = nn.Parameter(torch.randn(cfg.n_latents, d) * 0.02)
        self.pt_cross = CrossBlock(d, H, m, eps)
        self.pt_self = nn.ModuleList([SelfBlock(d, H, m, eps) for _ in range(cfg.n_pt_self_layers)])
        self.pt_ln_out = nn.LayerNorm(d, eps=eps)
        # shape -> vertex fusion
        self.vx = nn.ModuleList([CrossBlock(d, H, m, eps) for _ in range(cfg.n_vx_layers)])
        self.vert_ln_out = nn.LayerNorm(d, eps=eps)
        # decoder
        self.special = nn.Parameter(torch.randn(2, d))       # rows: e_EOC, e_EOS
        self.start = nn.Parameter(torch.randn(d))
        self.chain_pos = nn.Parameter(torch.randn(cfg.chain_pos_max, d) * 0.02)
        self.dec = nn.ModuleList([DecoderBlock(d, H, m, eps) for _ in range(cfg.n_dec_layers)])
        self.dec_ln_out = nn.LayerNorm(d, eps=eps)
        self.pointer = nn.Linear(d, d, bias=False)
        nn.init.normal_(self.pointer.weight, std=1.0 / d)
        if cfg.cues:
            from trainer.cues import N_CUE_FEATURES
            self.cue_mlp1 = nn.Linear(N_CUE_FEATURES, cfg.cue_hidden)
            self.cue_mlp2 = nn.Linear(cfg.cue_hidden, cfg.cue_dim)
            self.cue_q = nn.Linear(d, cfg.cue_dim)
            nn.init.zeros_(self.cue_q.weight)    # starts as the plain pointer
            nn.init.zeros_(self.cue_q.bias)
        self.drop = nn.Dropout(cfg.dropout)

    # ----------------------------------------------------------------- encoders
    def encode_vertices(self, vx, edge_src, edge_dst, inv_deg):
        """vx: [V, 6 (+ N_VERT_CUES with cfg.vert_cues)] (all vertices of the batch,
        flattened) -> h: [V, d] (before fusion)."""
        f = self.vert_fourier(vx[:, :6])
        if self.cfg.vert_cues:
            f = torch.cat([f, vx[:, 6:]], dim=-1)
        p = self.vert_mlp2(F.gelu(self.vert_mlp1(f)))
        h = p
        for layer in self.sage:
            h = layer(h, edge_src, edge_dst, inv_deg)
        return self.fuse(torch.cat([h, p], dim=-1))

    def encode_shape(self, points):
        """points: [B, Np, 6] -> Z: [B, M, d]."""
        x = self.point_in(self.point_fourier(points))
        lat = self.latents.unsqueeze(0).expand(points.shape[0], -1, -1)
        lat = self.pt_cross(lat, x, self.drop)
        for blk in self.pt_self:
            lat = blk(lat, self.drop)
        return layer_norm(self.pt_ln_out, lat)

    def encode(self, batch):
        """Returns cand [B, Nmax+2, d] and Z [B, M, d]."""
        h = self.encode_vertices(batch["vx"], batch["edge_src"], batch["edge_dst"], batch["inv_deg"])
        B, nmax = batch["points"].shape[0], batch["nmax"]
        hp = h.new_zeros(B, nmax, h.shape[-1])
        hp = hp.index_put((batch["vbatch"], batch["vlocal"]), h)
        Z = self.encode_shape(batch["points"])
        for blk in self.vx:
            hp = blk(hp, Z, self.drop)
        ht = layer_norm(self.vert_ln_out, hp)
        cand = torch.cat([self.special.unsqueeze(0).expand(B, -1, -1), ht], dim=1)
        return cand, Z

    # ----------------------------------------------------------------- decoder
    def embed_inputs(self, cand, in_ids, in_pos):
        """in_ids: [B,T] candidate ids (-1 = start token); in_pos: [B,T] chain position (-1 = none)."""
        B, T = in_ids.shape
        idx = in_ids.clamp(min=0)
        x = torch.gather(cand, 1, idx.unsqueeze(-1).expand(B, T, cand.shape[-1]))
        x = torch.where((in_ids < 0).unsqueeze(-1), self.start.view(1, 1, -1).expand_as(x), x)
        pe = self.chain_pos[in_pos.clamp(min=0, max=self.cfg.chain_pos_max - 1)]
        return x + pe * (in_pos >= 0).unsqueeze(-1).to(x.dtype)

    def decode(self, cand, Z, in_ids, in_pos):
        """Teacher-forced full forward -> q: [B, T, d]."""
        T = in_ids.shape[1]
        x = self.drop(self.embed_inputs(cand, in_ids, in_pos))
        rope = rope_tables(T, self.cfg.d_head, self.cfg.rope_base, x.device)
        causal = torch.ones(T, T, dtype=torch.bool, device=x.device).tril()
        for blk in self.dec:
            x = x + self.drop(blk.self_attn(layer_norm(blk.ln_self, x), mask=causal, rope=rope))
            x = x + self.drop(blk.cross_attn(layer_norm(blk.ln_cross_q, x), layer_norm(blk.ln_cross_z, Z)))
            x = x + self.drop(blk.ffn(layer_norm(blk.ln_ffn, x)))
        return layer_norm(self.dec_ln_out, x)

    def pointer_keys(self, cand):
        return self.pointer(cand)          # [B, C, d] = W_ptr e_u

    def cue_bonus(self, q, feats):
        """q: [P, d] queries, feats: [P, 16] cue features -> [P] logit bonus
        <A q + a, W2 silu(W1 f + b1) + b2> (trainer/cues.py)."""
        g = self.cue_mlp2(F.silu(self.cue_mlp1(feats)))
        return (self.cue_q(q) * g).sum(-1)

    def forward(self, batch):
        """Returns masked logits [B, T, C] (-inf where not allowed)."""
        cand, Z = self.encode(batch)
        q = self.decode(cand, Z, batch["in_ids"], batch["in_pos"])
        logits = torch.matmul(q, self.pointer_keys(cand).transpose(1, 2))
        if self.cfg.cues:
            b, t, c = batch["cue_b"], batch["cue_t"], batch["cue_c"]
            bonus = self.cue_bonus(q[b, t], batch["cue_f"])
            logits = logits.index_put((b, t, c), bonus, accumulate=True)
        return logits.masked_fill(~batch["allowed"], float("-inf"))

    # ------------------------------------------------------- cached decoding
    @torch.no_grad()
    def prepare(self, batch):
        """Per-mesh work done once: candidates, pointer keys, shape tokens and
        every decoder layer's cross-attention K/V."""
        cand, Z = self.encode(batch)
        cross_kv = [blk.cross_attn.kv_heads(layer_norm(blk.ln_cross_z, Z)) for blk in self.dec]
        return {"cand": cand, "keys": self.pointer_keys(cand), "Z": Z, "cross_kv": cross_kv,
                "cache": [None] * len(self.dec), "t": 0}

    @torch.no_grad()
    def step(self, ctx, in_id, in_pos):
        """One decoder step with a KV cache. in_id/in_pos: [B] long tensors
        (candidate id of the input token, -1 = start; chain position, -1 = none).
        Returns q_t: [B, d]."""
        t = ctx["t"]
        x = self.embed_inputs(ctx["cand"], in_id.view(-1, 1), in_pos.view(-1, 1))
        cos, sin = rope_tables(t + 1, self.cfg.d_head, self.cfg.rope_base, x.device)
        rope = (cos[t:t + 1], sin[t:t + 1])
        for li, blk in enumerate(self.dec):
            q, k, v = blk.self_attn.qkv_heads(layer_norm(blk.ln_self, x))
            q, k = apply_rope(q, *rope), apply_rope(k, *rope)
            if ctx["cache"][li] is not None:
                k = torch.cat([ctx["cache"][li][0], k], dim=2)
                v = torch.cat([ctx["cache"][li][1], v], dim=2)
            ctx["cache"][li] = (k, v)
            x = x + blk.self_attn.out(merge_heads(attend(q, k, v)))
            x = x + blk.cross_attn(layer_norm(blk.ln_cross_q, x), kv=ctx["cross_kv"][li])
            x = x + blk.ffn(layer_norm(blk.ln_ffn, x))
        ctx["t"] = t + 1
        return layer_norm(self.dec_ln_out, x)[:, 0]


def nll_loss(logits, targets):
    """Sum and count of next-token NLL over non-padding steps (targets -100 = pad).
    Returns (sum_nll, n_tokens, n_correct, per_sample_inf_mask)."""
    B, T, C = logits.shape
    valid = targets >= 0
    logp = torch.log_softmax(logits, dim=-1)
    tgt = targets.clamp(min=0)
    lp = torch.gather(logp, 2, tgt.unsqueeze(-1)).squeeze(-1)
    lp = torch.where(valid, lp, torch.zeros_like(lp))
    inf_rows = torch.isinf(lp).any(dim=1)
    pred = logits.argmax(dim=-1)
    correct = ((pred == tgt) & valid).sum()
    return -lp.sum(), valid.sum(), correct, inf_rows


def count_parameters(model):
    return sum(p.numel() for p in model.parameters())
