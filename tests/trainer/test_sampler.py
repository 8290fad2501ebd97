import unittest

import numpy as np
import torch

import _common  # noqa: F401
from trainer.config import model_config
from trainer.dataset import collate, sample_surface_pcg, single_batch, synthetic_set, Sample
from trainer.masks import EOS, MaskState, check_sequence, input_chain_positions
from trainer.model import SeamModel
from trainer.pcg32 import PCG32
from trainer.sampler import draw_categorical, generate


class SamplerTests(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        torch.manual_seed(1)
        cls.model = SeamModel(model_config("tiny"))
        cls.model.eval()
        cls.samples = synthetic_set(4, seed=2)

    def run_one(self, s, seed, **kw):
        pts = sample_surface_pcg(s.positions, s.faces, self.model.cfg.n_points, seed)
        return generate(self.model, single_batch(s, pts), s.n, s.ring_offsets, s.ring, seed=seed, faces=s.faces, positions=s.positions, **kw)

    def test_pcg32_reference_vector(self):
        # PCG reference implementation: pcg32_srandom_r(&rng, 42, 54)
        r = PCG32(42, 54)
        self.assertEqual([r.next_u32() for _ in range(6)],
                         [0xa15c02b7, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e])
        r = PCG32(42, 54)
        self.assertEqual(r.uniform(), ((0xa15c02b7 >> 5) * 2 ** 26 + (0x7b47f409 >> 6)) / 2 ** 53)

    def test_categorical(self):
        lg = np.array([0.0, 0.0, 0.0, 0.0], dtype=np.float32)
        self.assertEqual([draw_categorical(lg, 1.0, u) for u in (0.0, 0.24, 0.26, 0.74, 0.76, 0.9999)],
                         [0, 0, 1, 2, 3, 3])
        lg = np.array([1.0, 3.0], dtype=np.float32)
        self.assertEqual(draw_categorical(lg, 0.1, 0.999), 1)
        self.assertEqual(draw_categorical(lg, 0.1, 1e-10), 0)

    def test_determinism_and_validity(self):
        for s in self.samples:
            a = self.run_one(s, 7, t_max=60, temperature=1.0)
            b = self.run_one(s, 7, t_max=60, temperature=1.0)
            self.assertEqual(a["tokens"], b["tokens"])
            # every emitted token obeys the masks
            st = MaskState(s.n, s.ring_offsets, s.ring)
            for t in a["tokens"]:
                self.assertTrue(st.is_allowed(t))
                st.push(t)
            self.assertTrue(a["tokens"][-1] == EOS or len(a["tokens"]) == 60)
            self.assertEqual(a["hit_t_max"], a["tokens"][-1] != EOS)
        seqs = {tuple(self.run_one(self.samples[0], sd, t_max=60, temperature=1.0)["tokens"])
                for sd in range(6)}
        self.assertGreater(len(seqs), 1)

    def test_greedy_matches_full_forward(self):
        s = self.samples[1]
        r = self.run_one(s, 0, greedy=True, t_max=30, return_logits=True)
        toks = r["tokens"]
        # re-score the generated sequence with the full (uncached) forward
        seq = Sample(s.id, s.source, s.split, s.positions, s.normals, s.faces, s.ring_offsets,
                     s.ring, np.array(toks), s.family)
        pts = sample_surface_pcg(s.positions, s.faces, self.model.cfg.n_points, 0)
        b = collate([seq], [pts])
        with torch.no_grad():
            logits = self.model(b)[0]
        for t, (allowed, lg) in enumerate(r["logits"]):
            self.assertTrue(np.allclose(logits[t, allowed].numpy(), lg, atol=1e-4))
            self.assertEqual(int(allowed[int(np.argmax(lg))]), toks[t])


if __name__ == "__main__":
    unittest.main()
