import os
import tempfile
import unittest

import numpy as np
import torch

import _common  # noqa: F401
from trainer.config import TrainConfig, model_config
from trainer.dataset import synthetic_set
from trainer.export import export, weights_module
from trainer.model import count_parameters
from trainer.train import evaluate, train, load_model
from trainer.dataset import sample_surface_numpy


class TrainTests(unittest.TestCase):
    def test_training_lowers_loss_and_resumes(self):
        data = synthetic_set(48, seed=3)
        with tempfile.TemporaryDirectory() as out:
            tc = TrainConfig(out=out, epochs=80, batch_size=16, lr=3e-3, warmup_steps=10,
                             threads=1, patience=100, log_every=1000, aug_tilt_deg=0.0,
                             aug_jitter=0.0, aug_scale=0.0, aug_rotate=False)
            mc = model_config("tiny", dropout=0.0)
            logs = []
            model, state = train(tc, mc, data, data[:16], logs.append, max_steps=200)
            hist = state["history"]
            self.assertGreaterEqual(state["step"], 200)
            first, last = hist[0]["val_nll"], hist[-1]["val_nll"]
            self.assertLess(last, first * 0.8, f"val nll {first:.3f} -> {last:.3f}")
            self.assertTrue(any("samples/s" in l for l in logs))
            # resume continues from the saved epoch
            tc.epochs = state["epoch"] + 1
            _, st2 = train(tc, mc, data, data[:16], logs.append, resume=True)
            self.assertEqual(st2["epoch"], state["epoch"] + 1)
            self.assertTrue(os.path.exists(os.path.join(out, "ckpt_best.pt")))
            m = load_model(os.path.join(out, "ckpt_last.pt"))
            self.assertEqual(count_parameters(m), count_parameters(model))

    def test_export_roundtrip(self):
        try:
            sw = weights_module()
        except ImportError:
            self.skipTest("weights_format/python/seamgen_weights.py not present")
        torch.manual_seed(0)
        from trainer.model import SeamModel
        m = SeamModel(model_config("tiny"))
        with tempfile.TemporaryDirectory() as out:
            p = os.path.join(out, "m.sgw")
            md, tensors = export(m, p)
            md2, t2 = sw.read(p)
            self.assertEqual(md2["general.architecture"], "seamgen-meshtailor-v1")
            self.assertEqual(md2["decoder.layers"], m.cfg.n_dec_layers)
            self.assertEqual(set(t2), set(m.state_dict()))
            for k, v in m.state_dict().items():
                self.assertTrue(np.array_equal(t2[k], v.numpy()), k)
            self.assertEqual(list(t2["dec.0.self_attn.qkv.weight"].shape), [3 * m.cfg.d, m.cfg.d])
            export(m, p, bf16="matrices")
            _, t3 = sw.read(p)
            w = m.state_dict()["pointer.weight"].numpy()
            self.assertTrue(np.allclose(t3["pointer.weight"], w, rtol=1e-2, atol=1e-6))


if __name__ == "__main__":
    unittest.main()
