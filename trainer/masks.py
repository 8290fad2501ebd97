"""Decoding grammar and candidate masks, shared by training (teacher forcing),
the reference sampler and dataset validation. The C++ engine mirrors these
rules exactly (trainer/SAMPLING.md, "Masks").

Candidate ids: [EOC] = 0, [EOS] = 1, vertex v -> v + 2.

State after the tokens emitted so far:
  * chain start (nothing emitted yet, or the last token was [EOC]):
      allowed = [EOS] + every vertex that still has at least one unused
      incident edge.  [EOC] is not allowed.
  * after a vertex c (previous vertex p inside the same chain, if any):
      allowed = [EOC] + [EOS] + every 1-ring neighbour w of c such that
      w != p and the undirected edge {c, w} has not been emitted yet in this
      sequence (in any chain); [EOC] and [EOS] are left out when c is the
      chain's first vertex (a chain has at least one edge; the start rule
      guarantees c still has an unused edge, so the list is never empty).
  * after [EOS]: generation has ended, nothing is allowed.
The "w != p" rule (no immediate backtrack, from the paper) is implied by the
used-edge rule whenever p exists, because {p, c} was just emitted; both are
kept for clarity. The used-edge rule, the "exhausted start vertex" rule and
the "no edge-less chain" rule never fire on valid ground truth (each seam
edge is emitted once; every chain has an edge).
Allowed lists are always returned in ascending candidate-id order.
"""

import numpy as np

EOC = 0
EOS = 1
OFFSET = 2


def edge_key(a: int, b: int) -> int:
    return (a << 32) | b if a < b else (b << 32) | a


class MaskState:
    """Incremental grammar state for one sequence on one mesh."""

    def __init__(self, n_vertices: int, ring_offsets, ring):
        self.n = int(n_vertices)
        self.ro = np.asarray(ring_offsets, dtype=np.int64)
        self.ring = np.asarray(ring, dtype=np.int64)
        # number of unused incident edges per vertex
        self.free_deg = (self.ro[1:] - self.ro[:-1]).astype(np.int64).copy()
        self.used = set()
        self.cur = -1        # current vertex, -1 at a chain start
        self.prev = -1       # previous vertex in the current chain, -1 if none
        self.chain_pos = -1  # chain-local position of `cur` (0 = first vertex)
        self.ended = False
        self.step = 0        # number of tokens pushed

    def at_chain_start(self) -> bool:
        return self.cur < 0

    def allowed(self) -> np.ndarray:
        """Allowed candidate ids (ascending int64 array)."""
        if self.ended:
            return np.zeros(0, dtype=np.int64)
        if self.cur < 0:
            verts = np.nonzero(self.free_deg > 0)[0]
            return np.concatenate([[EOS], verts + OFFSET]).astype(np.int64)
        c = self.cur
        nb = self.ring[self.ro[c]:self.ro[c + 1]]
        keep = [int(w) for w in nb
                if w != self.prev and edge_key(c, int(w)) not in self.used]
        keep.sort()
        head = [] if self.chain_pos == 0 else [EOC, EOS]
        return np.array(head + [w + OFFSET for w in keep], dtype=np.int64)

    def is_allowed(self, token: int) -> bool:
        if self.ended:
            return False
        if self.cur < 0:
            if token == EOS:
                return True
            if token < OFFSET or token - OFFSET >= self.n:
                return False
            return self.free_deg[token - OFFSET] > 0
        if token in (EOC, EOS):
            return self.chain_pos > 0
        w = token - OFFSET
        if w < 0 or w >= self.n or w == self.prev:
            return False
        c = self.cur
        nb = self.ring[self.ro[c]:self.ro[c + 1]]
        return bool(np.any(nb == w)) and edge_key(c, w) not in self.used

    def push(self, token: int):
        """Advance the state by one emitted token (no validity check)."""
        self.step += 1
        if token == EOS:
            self.ended = True
            self.cur = self.prev = -1
            self.chain_pos = -1
            return
        if token == EOC:
            self.cur = self.prev = -1
            self.chain_pos = -1
            return
        v = token - OFFSET
        if self.cur >= 0:
            k = edge_key(self.cur, v)
            if k not in self.used:
                self.used.add(k)
                self.free_deg[self.cur] -= 1
                self.free_deg[v] -= 1
        self.prev = self.cur
        self.cur = v
        self.chain_pos += 1


def input_chain_positions(tokens):
    """Chain-local position for each decoder *input* token.

    Decoder input at step t is the start token (t = 0) or tokens[t-1].
    Returns an int array of len(tokens): -1 for the start token and [EOC]
    inputs (no position embedding added), k for the k-th vertex of its chain
    (0 = first vertex after the start token / [EOC])."""
    out = np.full(len(tokens), -1, dtype=np.int64)
    k = -1
    for t in range(1, len(tokens)):
        tok = tokens[t - 1]
        if tok < OFFSET:
            k = -1
        else:
            k += 1
            out[t] = k
    return out


def check_sequence(tokens, n_vertices, ring_offsets, ring, t_max=400):
    """Validate a ground-truth token list against grammar and masks.

    Returns None if valid, else a short reason string (first violation)."""
    if len(tokens) == 0:
        return "empty sequence"
    if len(tokens) > t_max:
        return f"length {len(tokens)} > T_max {t_max}"
    if tokens[-1] != EOS:
        return "does not end with [EOS]"
    st = MaskState(n_vertices, ring_offsets, ring)
    for t, tok in enumerate(tokens):
        if not st.is_allowed(int(tok)):
            kind = "start" if st.at_chain_start() else "walk"
            return f"step {t}: token {int(tok)} not allowed ({kind})"
        st.push(int(tok))
    return None
