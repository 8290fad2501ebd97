"""Geometric edge cues for the pointer ("cue bonus"; model config `cues = 1`).

The paper's pointer scores a candidate u only by <q_t, W e_u>. Its vertex
embeddings come from a large pretrained shape encoder; ours are trained from
scratch on ~21k parts, and a first model (val NLL 1.106 after 8 epochs) lost
to a plain dihedral-angle rule (micro F1 0.39 vs 0.62): it had to rediscover
from positions and normals which edge between two vertices is a crease, and
it split its probability over the 1-ring so that [EOC] won too early
(26.5 chains per part vs 5 in the art). The cues hand the pointer what a
technical artist looks at first - how sharp the edge is, whether it is
concave, whether the chain goes straight on, how much sharp work is left -
as 16 scale- and rotation-invariant numbers per candidate, and let the query
decide how much they matter:

    logit_u = <q_t, W_ptr e_u> + <A q_t + a, g(f_u)>,   g = W2 silu(W1 f + b1) + b2

(`cue_q` = A, a: [cue_dim, d]; `cue_mlp1`: [cue_hidden, 16]; `cue_mlp2`:
[cue_dim, cue_hidden]). The engine computes the same features
(engine/src/model/model_session.cc); SAMPLING.md, "Cue features", is the spec and
this file the reference implementation.

Static tables (per mesh, float64), from the model's input positions P and
faces F (the same arrays the encoders see):
  face normal n_f = normalize(cross(P[b]-P[a], P[c]-P[a])) (zero if the cross
    product is shorter than 1e-20);
  for an undirected edge {a, b} with exactly two faces f1 < f2 (face indices)
    and o2 the vertex of f2 not on the edge:
      theta = acos(clamp(n_f1 . n_f2, -1, 1))  (0 if either normal is zero)
      sign  = -1 if n_f1 . (P[o2] - P[a]) > 0 else +1  (concave: -1), where a
              is the smaller vertex id of the edge
      boundary = 0
  an edge with one face: theta = 0, sign = +1, boundary = 1; with three or
    more faces (not in manifold parts): theta = 0, sign = +1, boundary = 0;
  sharp(theta) = clamp((theta - pi/9) / (2 pi / 9), 0, 1)  (0 at 20 deg, 1 at 60 deg);
  per vertex v: maxth(v) = max theta/pi over its ring edges (0 if none),
    sdeg(v) = sum of sharp over its ring edges (in ring order),
    bnd(v) = 1 if any ring edge is a boundary edge,
    ssdeg(v) = sum of sign * sharp over its ring edges (in ring order; only
      in the vertex stream's crease features, vertex_cue_features).
Dynamic state (updated when an edge {c, w} is first emitted, in this order):
  sfree[c] -= sharp, sfree[w] -= sharp, S_free -= sharp (float64; sfree
  starts at sdeg, S_free at S_total = sum of sharp over undirected edges in
  ascending (min id, max id) order); visited(v) = v has an emitted edge.
  g_left = S_free / S_total if S_total > 0 else 0.

Feature vector f (float32, 16) of an allowed candidate:
  [0] start: candidate vertex at a chain start   [1] cont: vertex after a vertex
  [2] [EOC]                                        [3] [EOS]
  cont only (else 0), edge e = {c, w}, c current vertex, p previous (if any):
  [4] theta_e / pi   [5] sign_e * theta_e / pi   [6] boundary_e
  [7] has_prev       [8] turn = unit(P[c]-P[p]) . unit(P[w]-P[c]) (0 if no p
      or a zero-length vector, i.e. norm < 1e-20)   [9] sharp(theta_e)
  vertex block for v = the candidate vertex (start, cont) or the current
  vertex c ([EOC], and [EOS] inside a chain); all 0 for [EOS] at a chain start:
  [10] maxth(v)  [11] sdeg(v) / 4  [12] bnd(v)  [13] visited(v)  [14] sfree(v) / 4
  [15] g_left (every candidate)
"""

import math

import numpy as np

from trainer.masks import EOC, EOS, OFFSET, MaskState, edge_key

N_CUE_FEATURES = 16
_SHARP_LO = math.pi / 9.0
_SHARP_W = 2.0 * math.pi / 9.0


def sharpness(theta):
    return np.clip((np.asarray(theta, dtype=np.float64) - _SHARP_LO) / _SHARP_W, 0.0, 1.0)


def _ordered_sum(xs):
    """Left-to-right float64 sum, the order the engine adds in (so the tables match bit for bit)."""
    acc = 0.0
    for x in xs:
        acc += float(x)
    return acc


class CueTables:
    """Static per-mesh cue tables."""

    def __init__(self, positions, faces, ring_offsets, ring):
        P = np.asarray(positions, dtype=np.float64)
        Fc = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
        ro = np.asarray(ring_offsets, dtype=np.int64)
        ring = np.asarray(ring, dtype=np.int64)
        n = len(P)
        self.P, self.ro, self.ring, self.n = P, ro, ring, n
        cr = np.cross(P[Fc[:, 1]] - P[Fc[:, 0]], P[Fc[:, 2]] - P[Fc[:, 0]])
        ln = np.linalg.norm(cr, axis=1)
        nf = np.where((ln >= 1e-20)[:, None], cr / np.maximum(ln, 1e-300)[:, None], 0.0)
        # face-edge incidences: (key, face, opposite vertex), faces in ascending order
        a = Fc[:, [0, 1, 2]].reshape(-1)
        b = Fc[:, [1, 2, 0]].reshape(-1)
        o = Fc[:, [2, 0, 1]].reshape(-1)
        fidx = np.repeat(np.arange(len(Fc)), 3)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        key = lo * n + hi
        order = np.lexsort((fidx, key))
        key, fidx, o, lo = key[order], fidx[order], o[order], lo[order]
        ukey, first, count = np.unique(key, return_index=True, return_counts=True)
        theta = np.zeros(len(ukey))
        sign = np.ones(len(ukey))
        bnd = (count == 1).astype(np.float64)
        two = np.nonzero(count == 2)[0]
        f1, f2 = fidx[first[two]], fidx[first[two] + 1]
        o2 = o[first[two] + 1]
        ea = lo[first[two]]
        n1, n2 = nf[f1], nf[f2]
        ok = (np.abs(n1).sum(1) > 0) & (np.abs(n2).sum(1) > 0)
        th = np.arccos(np.clip((n1 * n2).sum(1), -1.0, 1.0))
        theta[two] = np.where(ok, th, 0.0)
        side = (n1 * (P[o2] - P[ea])).sum(1)
        sign[two] = np.where(side > 0, -1.0, 1.0)
        self.edge_keys = ukey
        self.theta, self.sign, self.bnd, self.sharp = theta, sign, bnd, sharpness(theta)
        # per ring entry -> undirected edge id
        src = np.repeat(np.arange(n), ro[1:] - ro[:-1])
        rk = np.minimum(src, ring) * n + np.maximum(src, ring)
        eid = np.searchsorted(ukey, rk)
        eid = np.minimum(eid, max(len(ukey) - 1, 0))
        found = (len(ukey) > 0) & (ukey[eid] == rk) if len(ukey) else np.zeros(len(rk), bool)
        self.ring_eid = np.where(found, eid, -1)
        e_th = np.where(found, theta[eid] if len(ukey) else 0.0, 0.0)
        e_sh = np.where(found, self.sharp[eid] if len(ukey) else 0.0, 0.0)
        e_bd = np.where(found, bnd[eid] if len(ukey) else 0.0, 0.0)
        e_sg = np.where(found, sign[eid] * self.sharp[eid] if len(ukey) else 0.0, 0.0)
        self.maxth = np.zeros(n)
        self.sdeg = np.zeros(n)
        self.vbnd = np.zeros(n)
        self.ssdeg = np.zeros(n)
        for v in range(n):
            s, t = ro[v], ro[v + 1]
            if t > s:
                self.maxth[v] = e_th[s:t].max() / math.pi
                self.sdeg[v] = _ordered_sum(e_sh[s:t])
                self.ssdeg[v] = _ordered_sum(e_sg[s:t])
                self.vbnd[v] = 1.0 if e_bd[s:t].max() > 0 else 0.0
        self.s_total = _ordered_sum(self.sharp)  # ascending key order

    def edge_of(self, c, w):
        """Undirected edge id of ring neighbour w of c (-1 if not an edge)."""
        s, t = self.ro[c], self.ro[c + 1]
        hit = np.nonzero(self.ring[s:t] == w)[0]
        return int(self.ring_eid[s + hit[0]]) if len(hit) else -1


class CueState:
    """Cue features alongside a MaskState (push both with the same tokens)."""

    def __init__(self, tables: CueTables):
        self.tb = tables
        self.sfree = tables.sdeg.copy()
        self.s_free = tables.s_total
        self.visited = np.zeros(tables.n, dtype=bool)

    def g_left(self):
        return self.s_free / self.tb.s_total if self.tb.s_total > 0 else 0.0

    def _vertex_block(self, out, rows, v):
        tb = self.tb
        out[rows, 10] = tb.maxth[v]
        out[rows, 11] = tb.sdeg[v] / 4.0
        out[rows, 12] = tb.vbnd[v]
        out[rows, 13] = self.visited[v]
        out[rows, 14] = self.sfree[v] / 4.0

    def features(self, ms: MaskState, allowed):
        """[len(allowed), 16] float32 features of the allowed candidate ids
        (the MaskState `ms` is the grammar state before the step)."""
        allowed = np.asarray(allowed, dtype=np.int64)
        k = len(allowed)
        f = np.zeros((k, N_CUE_FEATURES), dtype=np.float64)
        if k == 0:
            return f.astype(np.float32)
        f[:, 15] = self.g_left()
        tb = self.tb
        is_v = allowed >= OFFSET
        vi = np.nonzero(is_v)[0]
        verts = allowed[vi] - OFFSET
        if ms.cur < 0:
            f[vi, 0] = 1.0
            self._vertex_block(f, vi, verts)
            f[allowed == EOS, 3] = 1.0
        else:
            c, p = ms.cur, ms.prev
            f[vi, 1] = 1.0
            self._vertex_block(f, vi, verts)
            for r, w in zip(vi, verts):
                e = tb.edge_of(c, int(w))
                if e >= 0:
                    f[r, 4] = tb.theta[e] / math.pi
                    f[r, 5] = tb.sign[e] * tb.theta[e] / math.pi
                    f[r, 6] = tb.bnd[e]
                    f[r, 9] = tb.sharp[e]
            if p >= 0:
                f[vi, 7] = 1.0
                d1 = tb.P[c] - tb.P[p]
                n1 = math.sqrt(float(d1 @ d1))
                for r, w in zip(vi, verts):
                    d2 = tb.P[int(w)] - tb.P[c]
                    n2 = math.sqrt(float(d2 @ d2))
                    if n1 >= 1e-20 and n2 >= 1e-20:
                        f[r, 8] = float(d1 @ d2) / (n1 * n2)
            for tok, col in ((EOC, 2), (EOS, 3)):
                rows = np.nonzero(allowed == tok)[0]
                if len(rows):
                    f[rows, col] = 1.0
                    self._vertex_block(f, rows, c)
        return f.astype(np.float32)

    def push(self, ms: MaskState, token: int):
        """Update with `token` (call before ms.push(token))."""
        if token < OFFSET or ms.cur < 0:
            return
        c, w = ms.cur, token - OFFSET
        if edge_key(c, w) in ms.used:
            return
        e = self.tb.edge_of(c, w)
        s = float(self.tb.sharp[e]) if e >= 0 else 0.0
        self.sfree[c] -= s
        self.sfree[w] -= s
        self.s_free -= s
        self.visited[c] = True
        self.visited[w] = True


N_VERT_CUES = 4


def vertex_cue_features(positions, faces, ring_offsets, ring):
    """[N, 4] float64 per-vertex crease features for the vertex stream (model
    config `vert_cues = 1`): maxth(v), sdeg(v) / 4, bnd(v) and the signed
    sharp degree ssdeg(v) / 4, where ssdeg(v) = sum over v's ring edges of
    sign_e * sharp(theta_e) (concave creases count negative)."""
    tb = CueTables(positions, faces, ring_offsets, ring)
    return np.stack([tb.maxth, tb.sdeg / 4.0, tb.vbnd, tb.ssdeg / 4.0], axis=1)


def sequence_cues(positions, faces, ring_offsets, ring, tokens, n_vertices=None):
    """Teacher-forced cue pairs for one sequence: (t, cand, features) arrays
    over every step t and every allowed candidate at that step."""
    n = n_vertices if n_vertices is not None else len(positions)
    tb = CueTables(positions, faces, ring_offsets, ring)
    ms = MaskState(n, ring_offsets, ring)
    cs = CueState(tb)
    ts, cs_ids, fs = [], [], []
    for t, tok in enumerate(tokens):
        al = ms.allowed()
        fs.append(cs.features(ms, al))
        ts.append(np.full(len(al), t, dtype=np.int64))
        cs_ids.append(al)
        cs.push(ms, int(tok))
        ms.push(int(tok))
    if not ts:
        return (np.zeros(0, np.int64), np.zeros(0, np.int64),
                np.zeros((0, N_CUE_FEATURES), np.float32))
    return np.concatenate(ts), np.concatenate(cs_ids), np.concatenate(fs)
