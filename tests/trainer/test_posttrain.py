"""trainer/posttrain.py: the set-level reward, the two update rules, and a
few iterations end to end with the C++ engine as the sampler (tiny model,
synthetic parts)."""
import json
import os
import tempfile
import unittest

import numpy as np
import torch

import _common  # noqa: F401
from trainer.config import TrainConfig, model_config
from trainer.dataset import join_chains, split_chains, synthetic_set, write_jsonl
from trainer.model import SeamModel
from trainer.dataset import Sample
from trainer.posttrain import PartTruth, build_losses, chain_edges, comb_share, main, reward
from trainer.train import load_model, make_optimizer, save_checkpoint

RUNNER = os.environ.get("SEAMGEN_ENGINE_RUNNER", os.path.join(_common.ROOT, "build", "bench", "engine_runner"))


class RewardTests(unittest.TestCase):
    def setUp(self):
        self.s = synthetic_set(1, seed=5)[0]
        self.truth = PartTruth(self.s)

    def test_artist_seams_score_one(self):
        r, f1, charts = reward(self.s, self.truth, chain_edges(split_chains(self.s.tokens)), 0.25)
        self.assertEqual(f1, 1.0)
        self.assertEqual(r, 1.0)
        self.assertEqual(charts, self.truth.gt_charts)

    def test_missing_and_extra_seams_cost(self):
        gt = sorted(chain_edges(split_chains(self.s.tokens)))
        half = set(gt[: len(gt) // 2])
        r_half, f1_half, _ = reward(self.s, self.truth, half, 0.25)
        self.assertLess(f1_half, 1.0)
        self.assertGreater(f1_half, 0.0)
        r_none, f1_none, charts = reward(self.s, self.truth, set(), 0.25)
        self.assertEqual(f1_none, 0.0)
        self.assertEqual(charts, 1)
        self.assertLess(r_none, r_half)


class CombTests(unittest.TestCase):
    def strip(self, rows, cols):
        pos = np.array([[x, y, 0.0] for y in range(rows + 1) for x in range(cols + 1)], dtype=np.float64)
        vid = lambda x, y: y * (cols + 1) + x
        faces = []
        for y in range(rows):
            for x in range(cols):
                faces += [[vid(x, y), vid(x + 1, y), vid(x + 1, y + 1)], [vid(x, y), vid(x + 1, y + 1), vid(x, y + 1)]]
        faces = np.array(faces, dtype=np.int64)
        s = Sample("grid", "test", "train", pos, np.zeros_like(pos), faces, np.zeros(len(pos) + 1, np.int64),
                   np.zeros(0, np.int64), np.array([1], np.int64))
        return s, vid

    def test_thin_strips_are_combs(self):
        s, vid = self.strip(2, 40)
        tr = PartTruth(s)
        self.assertEqual(comb_share(s, tr, set()), 0.0)        # one 2 x 40 chart: 4 pi 80 / 84^2 = 0.14
        middle = {(vid(x, 1), vid(x + 1, 1)) for x in range(40)}
        self.assertEqual(comb_share(s, tr, middle), 1.0)       # two 1 x 40 strips: 0.075 each
        r0 = reward(s, tr, set(), 0.0, comb_weight=0.5)[0]
        r1 = reward(s, tr, middle, 0.0, comb_weight=0.5)[0]
        self.assertGreater(r0, r1 - 1e-12)


class LossTests(unittest.TestCase):
    def group(self, rewards):
        s = synthetic_set(1, seed=2)[0]
        return [(s, s.tokens, None)] + [(s, s.tokens, r) for r in rewards]

    def test_grpo_advantages_are_centred(self):
        terms = build_losses("grpo", [self.group([0.2, 0.5, 0.9, 0.4])], anchor=0.5)
        pol = [w for _, w, k in terms if k == "policy"]
        self.assertEqual(len(pol), 4)
        self.assertAlmostEqual(sum(pol), 0.0, places=9)
        self.assertGreater(pol[2], 0)
        self.assertLess(pol[0], 0)
        self.assertEqual([w for _, w, k in terms if k == "anchor"], [0.5])

    def test_grpo_skips_a_group_without_spread(self):
        terms = build_losses("grpo", [self.group([0.7, 0.7, 0.7])], anchor=0.0)
        self.assertEqual(terms, [])

    def test_rft_keeps_the_best_only_when_it_beats_the_mean(self):
        terms = build_losses("rft", [self.group([0.1, 0.8, 0.3])], anchor=0.0)
        self.assertEqual(len(terms), 1)
        self.assertEqual(build_losses("rft", [self.group([0.4, 0.4])], anchor=0.0), [])


@unittest.skipUnless(os.path.exists(RUNNER), f"engine_runner not built ({RUNNER})")
class EndToEndTests(unittest.TestCase):
    def test_iterations_update_the_model_and_resume(self):
        data = synthetic_set(24, seed=11, val_frac=0.3)
        with tempfile.TemporaryDirectory() as d:
            write_jsonl(os.path.join(d, "data", "samples-000.jsonl"), data)
            torch.manual_seed(0)
            mc = model_config("tinyc", dropout=0.0)
            model = SeamModel(mc)
            tc = TrainConfig(out=d)
            init = os.path.join(d, "init.pt")
            save_checkpoint(init, model, make_optimizer(model, tc), {"epoch": 0}, mc, tc)
            out = os.path.join(d, "pt")
            args = ["--init", init, "--data", os.path.join(d, "data"), "--out", out, "--method", "grpo",
                    "--sampling-weights", "", "--engine-runner", RUNNER, "--parts", "4", "--k", "3",
                    "--temperature", "1.0", "--lr", "1e-3", "--warmup", "1", "--eval-every", "2",
                    "--eval-parts", "4", "--holdout-source", "synthetic_b"]
            st = main(args + ["--max-iters", "3"])
            self.assertEqual(st["iter"], 3)
            rows = [json.loads(l) for l in open(os.path.join(out, "metrics.jsonl"))]
            self.assertEqual(len(rows), 3)
            self.assertTrue(all(r["invalid_sequences"] == 0 for r in rows))
            self.assertTrue(any(r["terms"] > 0 for r in rows))
            after = load_model(os.path.join(out, "ckpt_last.pt"))
            moved = sum(float((a - b).abs().sum()) for a, b in
                        zip(after.state_dict().values(), model.state_dict().values()))
            self.assertGreater(moved, 0.0)
            # resume continues the count
            st2 = main(args + ["--max-iters", "4", "--resume"])
            self.assertEqual(st2["iter"], 4)
            self.assertTrue(os.path.exists(os.path.join(out, "ckpt_best.pt")))
            log = open(os.path.join(out, "train.log")).read()
            self.assertIn("resumed at iteration 3", log)
            # the held-out source is never drawn
            self.assertNotIn("synthetic_b ", log.split("training parts (")[1].split(")")[0])


if __name__ == "__main__":
    unittest.main()
