import math
import unittest

import numpy as np
import torch

import _common  # noqa: F401
from trainer.config import model_config
from trainer.dataset import (AugConfig, augment, collate, permute_sample, sample_surface_numpy,
                             sample_surface_pcg, single_batch, synthetic_set)
from trainer.masks import OFFSET, input_chain_positions
from trainer.model import SeamModel, apply_rope, nll_loss, rope_tables


def tiny_model(seed=0, **kw):
    torch.manual_seed(seed)
    m = SeamModel(model_config("tiny", **kw))
    m.eval()
    return m


class ModelTests(unittest.TestCase):
    def setUp(self):
        self.samples = synthetic_set(8, seed=5)
        rng = np.random.default_rng(0)
        self.model = tiny_model()
        self.points = [sample_surface_numpy(s.positions, s.faces, self.model.cfg.n_points, rng)
                       for s in self.samples]

    def test_loss_finite(self):
        b = collate(self.samples, self.points)
        for train_mode in (False, True):
            self.model.train(train_mode)
            s, n, c, inf_rows = nll_loss(self.model(b), b["targets"])
            self.assertTrue(torch.isfinite(s))
            self.assertFalse(bool(inf_rows.any()))
            self.assertEqual(int(n), sum(len(x.tokens) for x in self.samples))
            (s / n).backward()
            for name, p in self.model.named_parameters():
                if p.grad is not None:
                    self.assertTrue(torch.isfinite(p.grad).all(), name)

    def test_inf_detected(self):
        b = collate(self.samples[:2], self.points[:2])
        b["allowed"][0, 3, b["targets"][0, 3]] = False      # forbid one ground-truth step
        _, _, _, inf_rows = nll_loss(self.model(b), b["targets"])
        self.assertEqual(inf_rows.tolist(), [True, False])

    def test_kv_cache_step_equals_full_forward(self):
        for s, pts in zip(self.samples[:3], self.points[:3]):
            b = collate([s], [pts])
            with torch.no_grad():
                cand, Z = self.model.encode(b)
                q_full = self.model.decode(cand, Z, b["in_ids"], b["in_pos"])[0]
                logits_full = self.model(b)[0]
            ctx = self.model.prepare(b)
            pos = input_chain_positions(s.tokens)
            for t in range(len(s.tokens)):
                in_id = -1 if t == 0 else int(s.tokens[t - 1])
                q = self.model.step(ctx, torch.tensor([in_id]), torch.tensor([int(pos[t])]))[0]
                self.assertTrue(torch.allclose(q, q_full[t], atol=1e-5), f"step {t}")
                lg = ctx["keys"][0] @ q
                allowed = b["allowed"][0, t]
                self.assertTrue(torch.allclose(lg[allowed], logits_full[t][allowed], atol=1e-4))

    def test_rope_rotate_half(self):
        cos, sin = rope_tables(5, 8, 10000.0)
        x = torch.zeros(1, 1, 5, 8)
        x[..., 0] = 1.0          # pair (0, 4)
        y = apply_rope(x, cos, sin)
        for t in range(5):
            self.assertAlmostEqual(float(y[0, 0, t, 0]), math.cos(t), places=5)
            self.assertAlmostEqual(float(y[0, 0, t, 4]), math.sin(t), places=5)
        # the second pair uses base^(-2/8)
        self.assertAlmostEqual(float(cos[3, 1]), math.cos(3 * 10000 ** (-0.25)), places=6)

    def test_fourier_layout(self):
        f = self.model.vert_fourier
        x = torch.randn(3, 6)
        y = f(x)
        B = f.B
        self.assertTrue(torch.allclose(y[:, :B.shape[0]], torch.sin(x @ B.t())))
        self.assertTrue(torch.allclose(y[:, B.shape[0]:2 * B.shape[0]], torch.cos(x @ B.t())))
        self.assertTrue(torch.equal(y[:, 2 * B.shape[0]:], x))

    def test_permutation_consistency(self):
        rng = np.random.default_rng(9)
        for s, pts in zip(self.samples[:4], self.points[:4]):
            perm = rng.permutation(s.n)
            p = permute_sample(s, perm)
            # geometry, faces and ring map back exactly
            self.assertTrue(np.array_equal(p.positions[perm], s.positions))
            self.assertTrue(np.array_equal(np.sort(p.faces, 1), np.sort(perm[s.faces], 1)))
            for v in range(s.n):
                a = s.ring[s.ring_offsets[v]:s.ring_offsets[v + 1]]
                u = perm[v]
                self.assertEqual(list(perm[a]), list(p.ring[p.ring_offsets[u]:p.ring_offsets[u + 1]]))
            vm = s.tokens >= OFFSET
            self.assertTrue(np.array_equal(p.tokens[vm], perm[s.tokens[vm] - OFFSET] + OFFSET))
            self.assertTrue(np.array_equal(p.tokens[~vm], s.tokens[~vm]))
            # the model is equivariant: same NLL
            with torch.no_grad():
                l1 = nll_loss(self.model(collate([s], [pts])), torch.from_numpy(s.tokens)[None])[0]
                l2 = nll_loss(self.model(collate([p], [pts])), torch.from_numpy(p.tokens)[None])[0]
            self.assertAlmostEqual(float(l1), float(l2), places=3)

    def test_augmentation_keeps_validity_and_unit_box(self):
        rng = np.random.default_rng(4)
        for s in self.samples:
            a = augment(s, rng, AugConfig(jitter=0.0, scale=0.0))
            ext = a.positions.max(0) - a.positions.min(0)
            self.assertAlmostEqual(float(ext.max()), 2.0, places=6)
            self.assertTrue(np.allclose(np.linalg.norm(a.normals, axis=1), 1.0))

    def test_anisotropic_scale_changes_proportions_only(self):
        """aug_aniso: per-axis scale before the unit-box fit; the sample stays
        valid (same tokens up to the start rule, unit box, unit normals)."""
        from trainer.dataset import validate_sample
        rng = np.random.default_rng(7)
        s = self.samples[0]
        cfg = AugConfig(rotate=False, tilt_deg=0.0, jitter=0.0, scale=0.0, permute=False)
        plain = augment(s, rng, cfg)
        cfg.aniso = 0.3
        a = augment(s, np.random.default_rng(7), cfg)
        self.assertIsNone(validate_sample(a))
        ext_p = plain.positions.max(0) - plain.positions.min(0)
        ext_a = a.positions.max(0) - a.positions.min(0)
        self.assertAlmostEqual(float(ext_a.max()), 2.0, places=6)
        self.assertGreater(float(np.abs(ext_a / ext_a.max() - ext_p / ext_p.max()).max()), 1e-3)
        self.assertTrue(np.allclose(np.linalg.norm(a.normals, axis=1), 1.0))

    def test_pcg_point_sampler_deterministic(self):
        s = self.samples[0]
        a = sample_surface_pcg(s.positions, s.faces, 16, seed=3)
        b = sample_surface_pcg(s.positions, s.faces, 16, seed=3)
        c = sample_surface_pcg(s.positions, s.faces, 16, seed=4)
        self.assertTrue(np.array_equal(a, b))
        self.assertFalse(np.array_equal(a, c))
        self.assertTrue(np.allclose(np.linalg.norm(a[:, 3:], axis=1), 1.0, atol=1e-5))


if __name__ == "__main__":
    unittest.main()
