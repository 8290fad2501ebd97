"""The pointer's cue bonus (trainer/cues.py): known answers on hand-made
boxes, the teacher-forced features (sequence_cues, what training sees) equal
the features the sampler computes step by step (CueState.features before
push), the teacher-forced logits of a tinyc model equal the sampler's per-step
logits, and the exporter writes the cue metadata the engine reads."""
import math
import os
import tempfile
import unittest

import numpy as np
import torch

import _common  # noqa: F401
import trainer.cues as cues
from trainer.config import model_config
from trainer.dataset import Sample, collate, sample_surface_pcg, single_batch, synthetic_set
from trainer.export import export, weights_module
from trainer.masks import EOC, EOS, OFFSET, MaskState
from trainer.model import SeamModel
from trainer.sampler import generate


def box(inward=False, open_top=False):
    """[-1, 1]^3, vertex v = x + 2y + 4z (bits), squares split along their
    (0,0)-(1,1) diagonal, outward (or inward) triangles; 1-ring ascending."""
    P = np.array([[1.0 if (v >> k) & 1 else -1.0 for k in range(3)] for v in range(8)])
    F = []
    for axis in range(3):
        for side in range(2):
            if open_top and axis == 2 and side == 1:
                continue
            a1, a2 = (axis + 1) % 3, (axis + 2) % 3
            vert = lambda i, j: (side << axis) | (i << a1) | (j << a2)  # noqa: E731
            for t in ((vert(0, 0), vert(1, 0), vert(1, 1)), (vert(0, 0), vert(1, 1), vert(0, 1))):
                cr = np.cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]])
                out = cr @ P[list(t)].sum(0) > 0
                F.append(t if out != inward else (t[0], t[2], t[1]))
    nb = [set() for _ in range(8)]
    for a, b, c in F:
        for x, y in ((a, b), (b, c), (c, a)):
            nb[x].add(y)
            nb[y].add(x)
    ro = np.cumsum([0] + [len(s) for s in nb])
    ring = np.concatenate([sorted(s) for s in nb])
    return P, np.array(F), ro, ring


class CueTableTests(unittest.TestCase):
    def test_closed_box(self):
        P, F, ro, ring = box()
        tb = cues.CueTables(P, F, ro, ring)
        e01, e03 = tb.edge_of(0, 1), tb.edge_of(0, 3)
        self.assertAlmostEqual(tb.theta[e01], math.pi / 2, places=12)   # box edge, convex
        self.assertEqual(tb.sign[e01], 1.0)
        self.assertEqual(tb.sharp[e01], 1.0)
        self.assertAlmostEqual(tb.theta[e03], 0.0, places=12)           # square diagonal
        self.assertEqual(tb.sharp[e03], 0.0)
        self.assertEqual(tb.bnd.sum(), 0)
        self.assertAlmostEqual(tb.s_total, 12.0, places=12)
        np.testing.assert_allclose(tb.maxth, 0.5)
        np.testing.assert_allclose(tb.sdeg, 3.0)
        ms, cs = MaskState(8, ro, ring), cues.CueState(tb)
        for tok in (OFFSET + 0, OFFSET + 3):                           # 0 -> 3 (diagonal)
            cs.push(ms, tok)
            ms.push(tok)
        al = ms.allowed()
        f = cs.features(ms, al)
        row = dict(zip(al.tolist(), f))
        self.assertEqual(al.tolist(), [EOC, EOS, OFFSET + 1, OFFSET + 2, OFFSET + 7])
        np.testing.assert_allclose(row[OFFSET + 1][[1, 4, 5, 7, 8, 9]],
                                   [1, 0.5, 0.5, 1, -1 / math.sqrt(2), 1], atol=1e-7)
        np.testing.assert_allclose(row[EOC][[2, 13, 14, 15]], [1, 1, 0.75, 1])
        cs.push(ms, OFFSET + 1)                                         # 3 -> 1: a box edge
        ms.push(OFFSET + 1)
        self.assertAlmostEqual(cs.g_left(), 11 / 12)
        self.assertEqual(cs.sfree[1], 2.0)

    def test_inside_out_box_is_concave_and_open_box_has_boundary(self):
        P, F, ro, ring = box(inward=True)
        tb = cues.CueTables(P, F, ro, ring)
        self.assertEqual(tb.sign[tb.edge_of(0, 1)], -1.0)
        P, F, ro, ring = box(open_top=True)
        tb = cues.CueTables(P, F, ro, ring)
        self.assertEqual(tb.bnd[tb.edge_of(4, 5)], 1.0)
        self.assertEqual(tb.theta[tb.edge_of(4, 5)], 0.0)
        self.assertAlmostEqual(tb.s_total, 8.0, places=12)
        self.assertEqual(tb.vbnd[4], 1.0)
        self.assertEqual(tb.vbnd[0], 0.0)
        self.assertAlmostEqual(tb.sdeg[4], 1.0, places=12)


class VertexCueTests(unittest.TestCase):
    """vertex_cue_features (model config vert_cues): each box corner meets
    three 90-degree creases and its square diagonals."""

    def test_box_corners(self):
        P, F, ro, ring = box()
        f = cues.vertex_cue_features(P, F, ro, ring)
        self.assertEqual(f.shape, (8, cues.N_VERT_CUES))
        self.assertTrue(np.allclose(f[:, 0], 0.5))          # max theta / pi
        self.assertTrue(np.allclose(f[:, 1], 3 / 4))        # three sharp edges / 4
        self.assertTrue(np.all(f[:, 2] == 0))               # closed
        self.assertTrue(np.allclose(f[:, 3], 3 / 4))        # all convex
        P, F, ro, ring = box(inward=True)
        g = cues.vertex_cue_features(P, F, ro, ring)
        self.assertTrue(np.allclose(g[:, :3], f[:, :3]))
        self.assertTrue(np.allclose(g[:, 3], -3 / 4))       # concave counts negative
        P, F, ro, ring = box(open_top=True)
        h = cues.vertex_cue_features(P, F, ro, ring)
        self.assertEqual(h[4, 2], 1.0)                      # top rim vertex
        self.assertEqual(h[0, 2], 0.0)
        self.assertAlmostEqual(h[4, 1], 1 / 4, places=12)   # one crease left at the rim

    def test_model_reads_the_vertex_cues(self):
        """With vert_cues the vertex stream sees the extra columns; without it
        they are absent from the batch and the model's input width is 6."""
        s = synthetic_set(1, seed=2)[0]
        torch.manual_seed(0)
        m = SeamModel(model_config("tinyc", vert_cues=1)).eval()
        pts = sample_surface_pcg(s.positions, s.faces, m.cfg.n_points, 1)
        b = single_batch(s, pts, vert_cues=True)
        self.assertEqual(tuple(b["vx"].shape), (s.n, 6 + cues.N_VERT_CUES))
        self.assertEqual(tuple(single_batch(s, pts)["vx"].shape), (s.n, 6))
        with torch.no_grad():
            c1, _ = m.encode(b)
            b2 = dict(b)
            b2["vx"] = b["vx"].clone()
            b2["vx"][:, 6:] += 0.5
            c2, _ = m.encode(b2)
        self.assertGreater(float((c1 - c2).abs().max()), 1e-4)


class RecordingCueState(cues.CueState):
    """CueState that records what the sampler asked for at every step."""
    log = []

    def features(self, ms, allowed):
        f = super().features(ms, allowed)
        RecordingCueState.log.append((np.array(allowed).copy(), f.copy()))
        return f


class CueSamplerTests(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        torch.manual_seed(3)
        cls.model = SeamModel(model_config("tinyc"))
        # cue_q starts at zero (the plain pointer); give the bonus some weight
        with torch.no_grad():
            torch.nn.init.normal_(cls.model.cue_q.weight, std=0.5)
            torch.nn.init.normal_(cls.model.cue_q.bias, std=0.5)
        cls.model.eval()
        cls.samples = synthetic_set(3, seed=5, around=(6, 9), rings=(3, 5), extra_loops=1)

    def sample_run(self, s, seed, **kw):
        pts = sample_surface_pcg(s.positions, s.faces, self.model.cfg.n_points, seed)
        RecordingCueState.log = []
        saved = cues.CueState
        cues.CueState = RecordingCueState
        try:
            r = generate(self.model, single_batch(s, pts), s.n, s.ring_offsets, s.ring, seed=seed,
                         faces=s.faces, positions=s.positions, return_logits=True, **kw)
        finally:
            cues.CueState = saved
        return pts, r, list(RecordingCueState.log)

    def test_sequence_cues_equal_the_samplers_step_features(self):
        steps, seen = 0, []
        for i, s in [(i, s) for i, s in enumerate(self.samples) for _ in range(4)]:
            _, r, log = self.sample_run(s, seed=i + 100 * steps, temperature=1.0)
            self.assertEqual(len(log), len(r["tokens"]))
            t, c, f = cues.sequence_cues(s.positions, s.faces, s.ring_offsets, s.ring, r["tokens"], s.n)
            at = 0
            for step, (al, fs) in enumerate(log):
                k = len(al)
                np.testing.assert_array_equal(t[at:at + k], step)
                np.testing.assert_array_equal(c[at:at + k], al)
                np.testing.assert_array_equal(f[at:at + k], fs)
                at += k
            self.assertEqual(at, len(t))
            steps += len(log)
            seen.append(f)
        # the sampled sequences visit chain starts, continuations, turns and [EOC]
        seen = np.concatenate(seen)
        for col in (0, 1, 2, 7):
            self.assertTrue((seen[:, col] == 1).any(), col)
        self.assertGreater(steps, 40)

    def test_teacher_forced_logits_equal_the_samplers(self):
        worst, bonus_seen = 0.0, 0.0
        for i, s in enumerate(self.samples):
            pts, r, _ = self.sample_run(s, seed=10 + i, temperature=1.0)
            seq = Sample(s.id, s.source, s.split, s.positions, s.normals, s.faces, s.ring_offsets,
                         s.ring, np.asarray(r["tokens"], dtype=np.int64), s.family)
            b = collate([seq], [pts], cues=True)
            with torch.no_grad():
                lg = self.model(b)[0]
                plain = lg.clone()
                self.model.cfg.cues = 0
                try:
                    plain = self.model(b)[0]
                finally:
                    self.model.cfg.cues = 1
            for step, (al, ref) in enumerate(r["logits"]):
                got = lg[step, torch.from_numpy(al)].numpy()
                worst = max(worst, float(np.abs(got - ref).max()))
                bonus_seen = max(bonus_seen, float(np.abs(got - plain[step, torch.from_numpy(al)].numpy()).max()))
                # not allowed: -inf in the teacher-forced logits
                self.assertEqual(int(torch.isfinite(lg[step]).sum()), len(al))
        self.assertLess(worst, 1e-5)
        self.assertGreater(bonus_seen, 0.1)  # the bonus is really in both

    def test_export_writes_the_cue_metadata(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "m.sgw")
            export(self.model, path)
            md, t = weights_module().read(path)
        self.assertEqual(md["pointer.cues"], 1)
        self.assertEqual(md["pointer.cue_features"], 16)
        self.assertEqual(md["pointer.cue_hidden"], 8)
        self.assertEqual(md["pointer.cue_dim"], 4)
        self.assertEqual(t["cue_mlp1.weight"].shape, (8, 16))
        self.assertEqual(t["cue_mlp2.weight"].shape, (4, 8))
        self.assertEqual(t["cue_q.weight"].shape, (4, self.model.cfg.d))
        self.assertEqual(t["cue_q.bias"].shape, (4,))


if __name__ == "__main__":
    unittest.main()
