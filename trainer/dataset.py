"""Sample shards -> padded training batches, augmentation, synthetic data.

Shard schema (written by `seamgen-dataset`): data/dataset/samples-NNNNN.jsonl,
one JSON object per line with id, source, source_file, family, split,
positions, normals, faces, ring_offsets, ring, tokens, n_chains, n_loops,
n_triangles (see trainer/README.md).
"""

import glob
import json
import math
import os
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np
import torch

from trainer.masks import EOC, EOS, OFFSET, MaskState, check_sequence, input_chain_positions
from trainer.pcg32 import PCG32, STREAM_POINTS


@dataclass
class Sample:
    id: str
    source: str
    split: str
    positions: np.ndarray      # [N,3] float64
    normals: np.ndarray        # [N,3] float64
    faces: np.ndarray          # [F,3] int64
    ring_offsets: np.ndarray   # [N+1] int64
    ring: np.ndarray           # [E2] int64
    tokens: np.ndarray         # [T] int64
    family: str = ""
    source_file: str = ""
    meta: Dict = field(default_factory=dict)

    @property
    def n(self):
        return len(self.positions)


def sample_from_json(d) -> Sample:
    return Sample(
        id=str(d["id"]), source=str(d.get("source", "")), split=str(d.get("split", "train")),
        positions=np.asarray(d["positions"], dtype=np.float64).reshape(-1, 3),
        normals=np.asarray(d["normals"], dtype=np.float64).reshape(-1, 3),
        faces=np.asarray(d["faces"], dtype=np.int64).reshape(-1, 3),
        ring_offsets=np.asarray(d["ring_offsets"], dtype=np.int64),
        ring=np.asarray(d["ring"], dtype=np.int64),
        tokens=np.asarray(d["tokens"], dtype=np.int64),
        family=str(d.get("family", "")), source_file=str(d.get("source_file", "")),
        meta={k: d[k] for k in ("n_chains", "n_loops", "n_triangles", "role") if k in d})


def sample_to_json(s: Sample) -> dict:
    chains = split_chains(s.tokens)
    return {"id": s.id, "source": s.source, "source_file": s.source_file, "family": s.family,
            "split": s.split, "positions": np.round(s.positions, 6).tolist(),
            "normals": np.round(s.normals, 6).tolist(), "faces": s.faces.tolist(),
            "ring_offsets": s.ring_offsets.tolist(), "ring": s.ring.tolist(),
            "tokens": s.tokens.tolist(), "n_chains": len(chains),
            "n_loops": sum(1 for c in chains if len(c) > 2 and c[0] == c[-1]),
            "n_triangles": int(len(s.faces))}


# ------------------------------------------------------------------ loading
def validate_sample(s: Sample, t_max=400) -> Optional[str]:
    """None if usable, else the reason. Ground truth must pass the decoding
    masks: a violation would give infinite loss."""
    n = s.n
    if n < 3 or len(s.faces) == 0:
        return "too small"
    if len(s.ring_offsets) != n + 1 or s.ring_offsets[-1] != len(s.ring):
        return "bad ring CSR"
    if len(s.ring) and (s.ring.min() < 0 or s.ring.max() >= n):
        return "ring index out of range"
    if s.faces.min() < 0 or s.faces.max() >= n:
        return "face index out of range"
    if not (np.isfinite(s.positions).all() and np.isfinite(s.normals).all()):
        return "non-finite geometry"
    if len(s.tokens) and (s.tokens.min() < 0 or s.tokens.max() >= n + OFFSET):
        return "token out of range"
    return check_sequence(s.tokens.tolist(), n, s.ring_offsets, s.ring, t_max)


def load_shards(path, t_max=400, log=print):
    """Load every samples-*.jsonl under `path`; drop (and report) invalid samples.
    Returns (train, val, report)."""
    files = sorted(glob.glob(os.path.join(path, "samples-*.jsonl")))
    train, val, dropped = [], [], {}
    examples = []
    for fn in files:
        with open(fn) as f:
            for line in f:
                line = line.strip()
                if not line:
                    continue
                s = sample_from_json(json.loads(line))
                why = validate_sample(s, t_max)
                if why is not None:
                    key = why.split(":")[0] if why.startswith("step") else why
                    key = "mask violation" if why.startswith("step") else key
                    dropped[key] = dropped.get(key, 0) + 1
                    if len(examples) < 10:
                        examples.append(f"{s.id}: {why}")
                    continue
                (val if s.split == "val" else train).append(s)
    report = {"files": len(files), "train": len(train), "val": len(val), "dropped": dropped,
              "dropped_examples": examples}
    if log:
        log(f"loaded {len(files)} shards: {len(train)} train, {len(val)} val, dropped {dropped}")
        for e in examples:
            log(f"  dropped {e}")
    return train, val, report


# --------------------------------------------------------------- geometry
def vertex_normals(pos, faces):
    """Area-weighted vertex normals: sum of cross(b-a, c-a) over incident faces, normalised."""
    a, b, c = pos[faces[:, 0]], pos[faces[:, 1]], pos[faces[:, 2]]
    fn = np.cross(b - a, c - a)
    vn = np.zeros_like(pos)
    for k in range(3):
        np.add.at(vn, faces[:, k], fn)
    ln = np.linalg.norm(vn, axis=1, keepdims=True)
    return np.where(ln > 1e-20, vn / np.maximum(ln, 1e-20), np.array([0.0, 0.0, 1.0]))


def normalize_unit_box(pos):
    """Centre at the bounding-box centre; scale the longest side to span [-1, 1]."""
    lo, hi = pos.min(0), pos.max(0)
    ext = float((hi - lo).max())
    return (pos - (lo + hi) / 2) * (2.0 / ext if ext > 0 else 1.0)


def face_areas_normals(pos, faces):
    a, b, c = pos[faces[:, 0]], pos[faces[:, 1]], pos[faces[:, 2]]
    cr = np.cross(b - a, c - a)
    ln = np.linalg.norm(cr, axis=1)
    return 0.5 * ln, cr / np.maximum(ln, 1e-30)[:, None]


def sample_surface_numpy(pos, faces, n, rng: np.random.Generator):
    """Area-weighted surface points with face normals: [n, 6] float32 (training)."""
    area, fnrm = face_areas_normals(pos, faces)
    cdf = np.cumsum(area)
    u = rng.random((n, 3))
    f = np.minimum(np.searchsorted(cdf, u[:, 0] * cdf[-1], side="right"), len(faces) - 1)
    s = np.sqrt(u[:, 1:2])
    r2 = u[:, 2:3]
    p = (1 - s) * pos[faces[f, 0]] + s * (1 - r2) * pos[faces[f, 1]] + s * r2 * pos[faces[f, 2]]
    return np.concatenate([p, fnrm[f]], axis=1).astype(np.float32)


def sample_surface_pcg(pos, faces, n, seed):
    """The canonical point sampler, identical to the engine's sample_surface
    (engine/src/mesh/mesh_query.cc); see SAMPLING.md. Per point, three PCG32
    uniforms u1, u2, u3 (53-bit, stream STREAM_POINTS = the engine default):
    face = first f with u1 * A_total < cumA_f (float64, last face if none),
    s = sqrt(u2), p = (1-s) a + s (1-u3) b + s u3 c, normal = unit face normal."""
    area, fnrm = face_areas_normals(pos, faces)
    cdf = np.cumsum(area)
    rng = PCG32(seed, STREAM_POINTS)
    out = np.zeros((n, 6), dtype=np.float64)
    for i in range(n):
        u1, u2, u3 = rng.uniform(), rng.uniform(), rng.uniform()
        f = int(np.searchsorted(cdf, u1 * cdf[-1], side="right"))
        f = min(f, len(faces) - 1)
        s = math.sqrt(u2)
        a, b, c = pos[faces[f, 0]], pos[faces[f, 1]], pos[faces[f, 2]]
        out[i, :3] = (1 - s) * a + s * (1 - u3) * b + s * u3 * c
        out[i, 3:] = fnrm[f]
    return out.astype(np.float32)


# ------------------------------------------------------------ chain rules
def split_chains(tokens):
    """Token list -> list of vertex lists (drops [EOC]/[EOS])."""
    chains, cur = [], []
    for t in tokens:
        t = int(t)
        if t < OFFSET:
            if cur:
                chains.append(cur)
            cur = []
            if t == EOS:
                break
        else:
            cur.append(t - OFFSET)
    if cur:
        chains.append(cur)
    return chains


def join_chains(chains, eos_rule="chain"):
    """Chains -> tokens. eos_rule "chain": the last chain ends with [EOS]
    (v.. [EOC] v.. [EOS], the dataset's form); "start": every chain ends with
    [EOC] and [EOS] follows at a chain start (v.. [EOC] v.. [EOC] [EOS])."""
    toks = []
    for i, c in enumerate(chains):
        toks.extend(v + OFFSET for v in c)
        last = i == len(chains) - 1
        toks.append(EOS if last and eos_rule == "chain" else EOC)
    if eos_rule == "start" or not chains:
        toks.append(EOS)
    return np.asarray(toks, dtype=np.int64)


def with_eos_rule(tokens, eos_rule):
    """Rewrite a token list to `eos_rule` (see join_chains); same chains."""
    return join_chains(split_chains(tokens), eos_rule)


def _lex_less(pos, a, b):
    pa, pb = tuple(pos[a]), tuple(pos[b])
    return pa < pb or (pa == pb and a < b)


def canonical_start(chain, pos):
    """Chain start / direction rule on positions `pos` (lexicographic x, y, z):
    open chain: start at the lexicographically smaller endpoint;
    loop (first == last): start at its lexicographically smallest vertex and
    walk first towards the smaller of that vertex's two loop neighbours."""
    if len(chain) >= 3 and chain[0] == chain[-1]:
        cyc = chain[:-1]
        m = min(range(len(cyc)), key=lambda i: tuple(pos[cyc[i]]) + (cyc[i],))
        cyc = cyc[m:] + cyc[:m]
        if len(cyc) > 2 and _lex_less(pos, cyc[-1], cyc[1]):
            cyc = [cyc[0]] + cyc[1:][::-1]
        return cyc + [cyc[0]]
    if _lex_less(pos, chain[-1], chain[0]):
        return chain[::-1]
    return list(chain)


def start_rule_agreement(s: Sample):
    """Fraction of chains whose stored start/direction matches canonical_start."""
    ch = split_chains(s.tokens)
    ok = sum(1 for c in ch if canonical_start(c, s.positions) == c)
    return ok, len(ch)


# ------------------------------------------------------------ augmentation
def rotation_y(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rotation_axis(axis, angle):
    axis = axis / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def permute_sample(s: Sample, perm):
    """Relabel vertex v as perm[v] everywhere (positions, normals, faces, ring, tokens)."""
    n = s.n
    inv = np.empty(n, dtype=np.int64)
    inv[perm] = np.arange(n)
    pos = s.positions[inv]
    nrm = s.normals[inv]
    faces = perm[s.faces]
    deg = s.ring_offsets[1:] - s.ring_offsets[:-1]
    new_deg = deg[inv]
    ro = np.concatenate([[0], np.cumsum(new_deg)]).astype(np.int64)
    ring = np.empty_like(s.ring)
    for u in range(n):
        v = inv[u]
        ring[ro[u]:ro[u + 1]] = perm[s.ring[s.ring_offsets[v]:s.ring_offsets[v + 1]]]
    tok = s.tokens.copy()
    vm = tok >= OFFSET
    tok[vm] = perm[tok[vm] - OFFSET] + OFFSET
    return Sample(s.id, s.source, s.split, pos, nrm, faces, ro, ring, tok, s.family,
                  s.source_file, s.meta)


@dataclass
class AugConfig:
    rotate: bool = True
    tilt_deg: float = 5.0
    scale: float = 0.1
    jitter: float = 0.003
    permute: bool = True
    start_rule: str = "reapply"    # "reapply" | "keep"
    eos_rule: str = "chain"        # "chain" | "start" (see join_chains)
    aniso: float = 0.0             # per-axis scale in [1 - a, 1 + a] (before the unit-box fit)


def augment(s: Sample, rng: np.random.Generator, cfg: AugConfig) -> Sample:
    pos = s.positions
    R = np.eye(3)
    if cfg.rotate:
        R = rotation_y(rng.uniform(0, 2 * math.pi))
    if cfg.tilt_deg > 0:
        phi = rng.uniform(0, 2 * math.pi)          # horizontal tilt axis
        ax = np.array([math.cos(phi), 0.0, math.sin(phi)])
        tilt = min(abs(rng.normal(0, cfg.tilt_deg)), 3 * cfg.tilt_deg)
        R = rotation_axis(ax, math.radians(tilt)) @ R
    pos = pos @ R.T
    if cfg.aniso > 0:
        pos = pos * rng.uniform(1 - cfg.aniso, 1 + cfg.aniso, size=3)
    pos = normalize_unit_box(pos)
    if cfg.scale > 0:
        pos = pos * rng.uniform(1 - cfg.scale, 1 + cfg.scale)
    tokens = s.tokens
    if cfg.start_rule == "reapply":
        tokens = join_chains([canonical_start(c, pos) for c in split_chains(tokens)], cfg.eos_rule)
    if cfg.jitter > 0:
        pos = pos + rng.normal(0, cfg.jitter, pos.shape)
    out = Sample(s.id, s.source, s.split, pos, vertex_normals(pos, s.faces), s.faces,
                 s.ring_offsets, s.ring, tokens, s.family, s.source_file, s.meta)
    if cfg.permute:
        out = permute_sample(out, rng.permutation(s.n))
    return out


# ------------------------------------------------------------ batching
def build_allowed(s: Sample, cmax: int):
    """Dense mask [T, cmax] of candidates allowed at each teacher-forced step
    (the same MaskState rules as the sampler)."""
    T = len(s.tokens)
    m = np.zeros((T, cmax), dtype=bool)
    st = MaskState(s.n, s.ring_offsets, s.ring)
    for t in range(T):
        m[t, st.allowed()] = True
        st.push(int(s.tokens[t]))
    return m


def collate(samples: List[Sample], points: List[np.ndarray], cues: bool = False,
            vert_cues: bool = False):
    """List of samples (+ their [Np, 6] point clouds) -> dict of tensors.
    With `vert_cues`, "vx" has the crease features of trainer/cues.py
    vertex_cue_features after (position, normal): [V, 6 + N_VERT_CUES].
    With `cues`, also the teacher-forced cue pairs (trainer/cues.py):
    cue_b, cue_t, cue_c [P] and cue_f [P, 16] for every allowed candidate."""
    B = len(samples)
    nmax = max(s.n for s in samples)
    tmax = max(len(s.tokens) for s in samples)
    C = nmax + OFFSET
    vx, vb, vl, es, ed, deg = [], [], [], [], [], []
    off = 0
    if vert_cues:
        from trainer.cues import vertex_cue_features
    for b, s in enumerate(samples):
        cols = [s.positions, s.normals]
        if vert_cues:
            cols.append(vertex_cue_features(s.positions, s.faces, s.ring_offsets, s.ring))
        vx.append(np.concatenate(cols, axis=1))
        vb.append(np.full(s.n, b))
        vl.append(np.arange(s.n))
        d = s.ring_offsets[1:] - s.ring_offsets[:-1]
        ed.append(np.repeat(np.arange(s.n), d) + off)
        es.append(s.ring + off)
        deg.append(d)
        off += s.n
    in_ids = np.zeros((B, tmax), dtype=np.int64)
    in_pos = np.full((B, tmax), -1, dtype=np.int64)
    targets = np.full((B, tmax), -100, dtype=np.int64)
    allowed = np.zeros((B, tmax, C), dtype=bool)
    allowed[:, :, 0] = True   # padding rows: keep one finite logit (no NaN)
    for b, s in enumerate(samples):
        T = len(s.tokens)
        in_ids[b, 0] = -1
        in_ids[b, 1:T] = s.tokens[:T - 1]
        in_pos[b, :T] = input_chain_positions(s.tokens)
        targets[b, :T] = s.tokens
        allowed[b, :T] = build_allowed(s, C)
    cue = {}
    if cues:
        from trainer.cues import sequence_cues
        cb, ct, cc, cf = [], [], [], []
        for b, s in enumerate(samples):
            t, c, f = sequence_cues(s.positions, s.faces, s.ring_offsets, s.ring, s.tokens, s.n)
            cb.append(np.full(len(t), b, dtype=np.int64))
            ct.append(t)
            cc.append(c)
            cf.append(f)
        cue = {"cue_b": torch.from_numpy(np.concatenate(cb)),
               "cue_t": torch.from_numpy(np.concatenate(ct)),
               "cue_c": torch.from_numpy(np.concatenate(cc)),
               "cue_f": torch.from_numpy(np.concatenate(cf))}
    deg = np.concatenate(deg).astype(np.float32)
    return {**cue,
        "vx": torch.from_numpy(np.concatenate(vx).astype(np.float32)),
        "vbatch": torch.from_numpy(np.concatenate(vb)),
        "vlocal": torch.from_numpy(np.concatenate(vl)),
        "edge_src": torch.from_numpy(np.concatenate(es)),
        "edge_dst": torch.from_numpy(np.concatenate(ed)),
        "inv_deg": torch.from_numpy(1.0 / np.maximum(deg, 1.0)),
        "points": torch.from_numpy(np.stack(points).astype(np.float32)),
        "nmax": nmax,
        "in_ids": torch.from_numpy(in_ids),
        "in_pos": torch.from_numpy(in_pos),
        "targets": torch.from_numpy(targets),
        "allowed": torch.from_numpy(allowed),
        "n_tokens": int(sum(len(s.tokens) for s in samples)),
    }


def single_batch(s: Sample, points: np.ndarray, vert_cues: bool = False):
    """Encoder inputs for one mesh (no targets needed), for the sampler
    (the sampler computes the pointer's cue features itself, step by step)."""
    b = collate([Sample(s.id, s.source, s.split, s.positions, s.normals, s.faces,
                        s.ring_offsets, s.ring, np.array([EOS]), s.family)], [points],
                vert_cues=vert_cues)
    return b


def make_batches(samples: List[Sample], batch_size: int, rng: np.random.Generator,
                 chunk: int = 32):
    """Shuffle, then sort chunks of chunk*batch_size samples by size so that a
    batch pads little; return the batches in random order."""
    idx = rng.permutation(len(samples))
    batches = []
    step = chunk * batch_size
    for i in range(0, len(idx), step):
        part = sorted(idx[i:i + step], key=lambda k: (samples[k].n, len(samples[k].tokens)))
        batches.extend(part[j:j + batch_size] for j in range(0, len(part), batch_size))
    order = rng.permutation(len(batches))
    return [batches[o] for o in order]


# ------------------------------------------------------------ synthetic data
def _fan_ring(n, faces):
    """1-ring CSR in fan order (for closed manifold meshes; sorted fallback)."""
    nxt = [dict() for _ in range(n)]  # around vertex v: for face (v,a,b) map a -> b
    for a, b, c in faces:
        nxt[a][b] = c
        nxt[b][c] = a
        nxt[c][a] = b
    ro, ring = [0], []
    for v in range(n):
        m = nxt[v]
        if not m:
            ro.append(len(ring))
            continue
        start = min(m.keys())
        fan, w = [start], m[start]
        while w != start and w in m and len(fan) <= len(m):
            fan.append(w)
            w = m[w]
        if len(fan) != len(set(m.keys()) | set(m.values())):
            fan = sorted(set(m.keys()) | set(m.values()))
        ring.extend(fan)
        ro.append(len(ring))
    return np.array(ro, dtype=np.int64), np.array(ring, dtype=np.int64)


def synthetic_sample(rng: np.random.Generator, idx: int = 0, split: str = "train",
                     around=(5, 10), rings=(3, 7), extra_loops=0) -> Sample:
    """A capped, deformed cylinder (closed manifold) with artist-like seams:
    one loop around a ring of vertices (plus `extra_loops` more on other
    rings) and one open chain from the bottom cap centre up a meridian to the
    top cap centre. Chains start by the canonical lexicographic rule."""
    na = int(rng.integers(*around))   # vertices around
    nr = int(rng.integers(*rings))    # rings
    height = rng.uniform(0.6, 2.5)
    radius = rng.uniform(0.3, 1.0)
    pos = []
    for r in range(nr):
        y = height * (r / (nr - 1) - 0.5)
        rad = radius * (1 + 0.3 * math.sin(r * 1.3 + rng.uniform(0, 1)))
        for a in range(na):
            th = 2 * math.pi * a / na + 0.1 * r
            pos.append([rad * math.cos(th), y, rad * math.sin(th)])
    bot, top = nr * na, nr * na + 1
    pos.append([0, -height / 2 - 0.2 * radius, 0])
    pos.append([0, height / 2 + 0.2 * radius, 0])
    pos = np.array(pos) + rng.normal(0, 0.01, (len(pos), 3))
    faces = []
    vid = lambda r, a: r * na + (a % na)
    for r in range(nr - 1):
        for a in range(na):
            faces.append([vid(r, a), vid(r + 1, a), vid(r, a + 1)])
            faces.append([vid(r, a + 1), vid(r + 1, a), vid(r + 1, a + 1)])
    for a in range(na):
        faces.append([bot, vid(0, a), vid(0, a + 1)])
        faces.append([top, vid(nr - 1, a + 1), vid(nr - 1, a)])
    faces = np.array(faces, dtype=np.int64)
    pos = normalize_unit_box(pos)
    ro, ring = _fan_ring(len(pos), faces)
    loop_r = int(rng.integers(0, nr))
    loop = [vid(loop_r, a) for a in range(na)] + [vid(loop_r, 0)]
    mer = int(rng.integers(0, na))
    chain = [bot] + [vid(r, mer) for r in range(nr)] + [top]
    chains = [canonical_start(loop, pos)]
    for r in rng.choice([r for r in range(nr) if r != loop_r], size=min(extra_loops, nr - 1),
                        replace=False):
        chains.append(canonical_start([vid(int(r), a) for a in range(na)] + [vid(int(r), 0)], pos))
    chains.append(canonical_start(chain, pos))
    if rng.random() < 0.3:  # sometimes a second open chain on another meridian
        mer2 = (mer + na // 2) % na
        if nr >= 3:
            chains.append(canonical_start([vid(r, mer2) for r in range(0, nr)], pos))
    tokens = join_chains(chains)
    return Sample(f"syn-{idx:05d}", "synthetic" if idx % 2 == 0 else "synthetic_b", split, pos,
                  vertex_normals(pos, faces), faces, ro, ring, tokens, family=f"syn{idx}")


def synthetic_set(n, seed=0, val_frac=0.0, **kw):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        split = "val" if rng.random() < val_frac else "train"
        out.append(synthetic_sample(rng, i, split, **kw))
    return out


def write_jsonl(path, samples):
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    with open(path, "w") as f:
        for s in samples:
            f.write(json.dumps(sample_to_json(s)) + "\n")
