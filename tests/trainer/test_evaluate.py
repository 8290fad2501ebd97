"""Metric functions of trainer/evaluate.py on hand-made cases (no checkpoint)."""
import json
import os
import unittest

import numpy as np

import _common  # noqa: F401
from trainer.dataset import sample_from_json
from trainer.evaluate import (aggregate, aggregate_by_source, count_charts, dihedral_angles,
                              dihedral_seams, edge_counts, evaluate_parts, last_run_lines, mesh_edge_faces,
                              paired_comparison, prf,
                              seam_edges, select_stratified, tokens_from_edges, tune_threshold)
from trainer.masks import EOC, EOS, OFFSET

FIXTURE = os.path.join(_common.ROOT, "tests", "data", "fixture_dataset", "samples-00000.jsonl")

# unit cube, outward-facing triangles (two per side)
CUBE_POS = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=np.float64)
#   vertex id = 4x + 2y + z
CUBE_FACES = np.array([
    [0, 1, 3], [0, 3, 2],      # x = 0
    [4, 6, 7], [4, 7, 5],      # x = 1
    [0, 4, 5], [0, 5, 1],      # y = 0
    [2, 3, 7], [2, 7, 6],      # y = 1
    [0, 2, 6], [0, 6, 4],      # z = 0
    [1, 5, 7], [1, 7, 3],      # z = 1
], dtype=np.int64)
CUBE_EDGES = {(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1}


def tok(*chains):
    out = []
    for i, c in enumerate(chains):
        out += [v + OFFSET for v in c]
        out.append(EOS if i == len(chains) - 1 else EOC)
    return out


class EdgeMetricTests(unittest.TestCase):
    def test_seam_edges_undirected_unique(self):
        self.assertEqual(seam_edges(tok([0, 1, 3], [3, 1])), {(0, 1), (1, 3)})
        self.assertEqual(seam_edges([EOS]), set())
        # tokens after [EOS] and a trailing chain without [EOS] (hit T_max)
        self.assertEqual(seam_edges(tok([0, 1]) + [5 + OFFSET, 6 + OFFSET]), {(0, 1)})
        self.assertEqual(seam_edges([0 + OFFSET, 1 + OFFSET, EOC, 4 + OFFSET, 5 + OFFSET]), {(0, 1), (4, 5)})

    def test_precision_recall(self):
        gt = {(0, 1), (1, 2), (2, 3), (3, 4)}
        pred = {(1, 0), (2, 1), (5, 6)}
        pred = {(min(e), max(e)) for e in pred}
        tp, npred, ngt = edge_counts(pred, gt)
        self.assertEqual((tp, npred, ngt), (2, 3, 4))
        p, r, f = prf(tp, npred, ngt)
        self.assertAlmostEqual(p, 2 / 3)
        self.assertAlmostEqual(r, 0.5)
        self.assertAlmostEqual(f, 2 * p * r / (p + r))
        self.assertEqual(prf(0, 0, 0), (1.0, 1.0, 1.0))
        self.assertEqual(prf(0, 0, 3), (0.0, 0.0, 0.0))
        self.assertEqual(prf(0, 2, 0), (0.0, 0.0, 0.0))

    def test_micro_vs_mean_part_f1(self):
        a = {"tp": 1, "n_pred": 1, "n_gt": 1, "f1": 1.0, "charts": 2, "gt_charts": 2,
             "n_tokens": 3, "gt_tokens": 3, "eos": True, "source": "x"}
        b = {"tp": 0, "n_pred": 9, "n_gt": 9, "f1": 0.0, "charts": 1, "gt_charts": 4,
             "n_tokens": 400, "gt_tokens": 20, "eos": False, "source": "y"}
        s = aggregate([a, b])
        self.assertAlmostEqual(s["f1"], 2 * 1 / 20)
        self.assertAlmostEqual(s["mean_part_f1"], 0.5)
        self.assertAlmostEqual(s["chart_mae"], 1.5)
        self.assertAlmostEqual(s["chart_exact"], 0.5)
        self.assertAlmostEqual(s["eos_share"], 0.5)
        by = aggregate_by_source([a, b])
        self.assertEqual(sorted(by), ["overall", "x", "y"])
        self.assertEqual(by["x"]["f1"], 1.0)


class ChartTests(unittest.TestCase):
    def test_cube_charts(self):
        ef = mesh_edge_faces(CUBE_FACES)
        self.assertEqual(len(ef), 18)
        self.assertTrue(all(len(f) == 2 for f in ef.values()))
        self.assertEqual(count_charts(CUBE_FACES, set()), 1)
        self.assertEqual(count_charts(CUBE_FACES, CUBE_EDGES), 6)
        top = {(2, 3), (3, 7), (6, 7), (2, 6)}          # square around y = 1
        self.assertEqual(count_charts(CUBE_FACES, top), 2)
        band = top | {(0, 1), (1, 5), (4, 5), (0, 4)}   # y = 0 and y = 1 squares
        self.assertEqual(count_charts(CUBE_FACES, band), 3)
        # an unfolding cut (7 edges forming a spanning tree of the vertices) keeps one chart
        cross = {(2, 3), (3, 7), (6, 7), (0, 2), (1, 3), (5, 7), (4, 6)}
        self.assertEqual(count_charts(CUBE_FACES, cross), 1)
        # cutting a diagonal splits nothing by itself
        self.assertEqual(count_charts(CUBE_FACES, {(0, 3)}), 1)
        # all 18 edges: every triangle alone
        self.assertEqual(count_charts(CUBE_FACES, set(ef)), 12)

    def test_open_mesh_and_isolated_faces(self):
        faces = np.array([[0, 1, 2], [2, 1, 3], [4, 5, 6]])
        self.assertEqual(count_charts(faces, set()), 2)
        self.assertEqual(count_charts(faces, {(1, 2)}), 3)

    def test_fixture_matches_stored_islands(self):
        n = 0
        with open(FIXTURE) as f:
            for line in f:
                d = json.loads(line)
                s = sample_from_json(d)
                gt = seam_edges(s.tokens)
                self.assertEqual(len(gt), d["n_seam_edges"], s.id)
                self.assertEqual(count_charts(s.faces, gt), d["n_uv_islands"], s.id)
                n += 1
        self.assertGreaterEqual(n, 20)


class DihedralTests(unittest.TestCase):
    def test_cube_angles(self):
        ang = dihedral_angles(CUBE_POS, CUBE_FACES)
        self.assertEqual(len(ang), 18)
        for e, a in ang.items():
            self.assertAlmostEqual(a, 90.0 if e in CUBE_EDGES else 0.0, places=6)
        self.assertEqual(dihedral_seams(ang, 89.0), CUBE_EDGES)
        self.assertEqual(dihedral_seams(ang, 45.0), CUBE_EDGES)
        self.assertEqual(dihedral_seams(ang, 90.5), set())
        self.assertEqual(len(dihedral_seams(ang, -1.0)), 18)
        self.assertEqual(count_charts(CUBE_FACES, dihedral_seams(ang, 60.0)), 6)

    def test_boundary_and_flat(self):
        pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], dtype=np.float64)
        faces = np.array([[0, 1, 2], [2, 1, 3]])
        ang = dihedral_angles(pos, faces)
        self.assertEqual(list(ang), [(1, 2)])          # boundary edges are left out
        self.assertAlmostEqual(ang[(1, 2)], 0.0)
        pos2 = pos.copy()
        pos2[3] = [0.5, 0.5, 1.0]                      # fold the second triangle up
        self.assertGreater(dihedral_angles(pos2, faces)[(1, 2)], 60.0)

    def test_threshold_tuning(self):
        ang = dihedral_angles(CUBE_POS, CUBE_FACES)
        thr, f1, table = tune_threshold([(ang, CUBE_EDGES)], grid=[0, 10, 45, 89.5, 90, 120])
        self.assertLess(thr, 90)
        self.assertGreaterEqual(thr, 0)
        self.assertAlmostEqual(f1, 1.0)
        by = {t: f for t, _, _, f in table}
        self.assertAlmostEqual(by[90], 0.0)       # strictly above: nothing predicted
        # seams only on the top square: best threshold still below 90, F1 = 2*4/(12+4)
        top = {(2, 3), (3, 7), (6, 7), (2, 6)}
        thr, f1, _ = tune_threshold([(ang, top)])
        self.assertLess(thr, 90)
        self.assertAlmostEqual(f1, 8 / 16)


class PipelineTests(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with open(FIXTURE) as f:
            cls.samples = [sample_from_json(json.loads(l)) for l in f if l.strip()]

    def test_ground_truth_scores_perfectly(self):
        recs = evaluate_parts(self.samples, {"oracle": lambda s: list(s.tokens),
                                             "empty": lambda s: [EOS]})
        o = aggregate(recs["oracle"])
        self.assertEqual((o["precision"], o["recall"], o["f1"], o["mean_part_f1"]), (1.0, 1.0, 1.0, 1.0))
        self.assertEqual((o["chart_mae"], o["chart_exact"], o["eos_share"]), (0.0, 1.0, 1.0))
        self.assertAlmostEqual(o["tokens_mean"], o["gt_tokens_mean"])
        e = aggregate(recs["empty"])
        self.assertEqual((e["recall"], e["f1"]), (0.0, 0.0))
        self.assertEqual(e["charts_mean"], 1.0)
        # the baseline's edge -> token conversion is lossless
        for s in self.samples:
            gt = seam_edges(s.tokens)
            self.assertEqual(seam_edges(tokens_from_edges(gt)), gt)

    def test_paired_comparison(self):
        recs = evaluate_parts(self.samples, {"oracle": lambda s: list(s.tokens),
                                             "empty": lambda s: [EOS]})
        c = paired_comparison(recs["oracle"], recs["empty"], n_boot=200)
        self.assertEqual(c["wins"] + c["ties"] + c["losses"], len(self.samples))
        self.assertEqual(c["losses"], 0)
        self.assertGreater(c["f1_diff_ci"][0], 0.5)      # oracle F1 1 vs empty 0
        self.assertLess(c["mae_diff_ci"][1], 0.0)
        same = paired_comparison(recs["oracle"], recs["oracle"], n_boot=50)
        self.assertEqual((same["ties"], same["f1_diff_ci"]), (len(self.samples), (0.0, 0.0)))

    def test_stratified_selection(self):
        class S:
            def __init__(self, i, src):
                self.id, self.source = f"{src}:{i:04d}", src
        pool = [S(i, "big") for i in range(1000)] + [S(i, "mid") for i in range(100)] + \
               [S(i, "tiny") for i in range(3)]
        sel = select_stratified(pool, 200, min_per_source=20)
        self.assertEqual(len(sel), 200)
        cnt = {}
        for s in sel:
            cnt[s.source] = cnt.get(s.source, 0) + 1
        self.assertEqual(cnt["tiny"], 3)
        self.assertGreaterEqual(cnt["mid"], 20)
        self.assertEqual(len({s.id for s in sel}), 200)
        self.assertEqual([s.id for s in sel], [s.id for s in select_stratified(list(reversed(pool)), 200, 20)])
        self.assertEqual(len(select_stratified(pool, 5000)), len(pool))
        small = select_stratified(pool, 10, min_per_source=20)
        self.assertEqual(len(small), 10)
        self.assertEqual({s.source for s in small}, {"big", "mid", "tiny"})


class TrainingLogTests(unittest.TestCase):
    START = "2026-01-01 00:00:0{} torch 1.13.0a0, 1 threads; BLAS: libblas.so.3"

    def step(self, ep, step):
        return f"2026-01-01 00:01:00 ep {ep} step {step} loss 1.0 lr 1e-04 50.0 samples/s 1000 tokens/s"

    def test_last_run_and_its_resumes(self):
        first = [self.START.format(0), "2026-01-01 00:00:01 time budget 1 h at 400 s/epoch: planning 9 epochs",
                 self.step(0, 50), "2026-01-01 00:02:00 epoch 0 done in 60s", self.step(1, 100)]
        # a separate, earlier run in the same directory is not part of the last one
        old = [self.START.format(9), self.step(0, 50)]
        second = [self.START.format(2), "2026-01-01 00:03:00 resumed from x/ckpt_last.pt at epoch 1 step 80",
                  self.step(1, 100), "2026-01-01 00:04:00 epoch 1 done in 60s"]
        third = [self.START.format(3), "2026-01-01 00:05:00 resumed from x/ckpt_last.pt at epoch 2 step 160",
                 self.step(2, 200)]
        run = last_run_lines(old + first + second + third)
        # from the first start of the chain; the step of epoch 1 logged before the resume is dropped
        self.assertEqual(run[0], first[0])
        self.assertIn(first[1], run)
        self.assertEqual(sum(1 for l in run if " ep 1 step " in l), 1)
        self.assertEqual(len(run), len(first) - 1 + len(second) + len(third))
        self.assertNotIn(old[0], run)
        # without resumes: the last start only; without any start: everything
        self.assertEqual(last_run_lines(old + first), first)
        self.assertEqual(last_run_lines(first[1:]), first[1:])


if __name__ == "__main__":
    unittest.main()
