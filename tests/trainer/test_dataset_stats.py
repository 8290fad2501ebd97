"""dataset_stats.py on the committed fixture dataset (tests/data/fixture_dataset):
table totals, sampling weights, deterministic output; the weighting rule on
made-up counts."""

import collections
import json
import os
import re
import shutil
import sys
import tempfile
import unittest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
if REPO not in sys.path:
    sys.path.insert(0, REPO)

from trainer.data import dataset_stats as ds  # noqa: E402

FIXTURE = os.path.join(REPO, "tests", "data", "fixture_dataset")


def parse_tables(md):
    """{heading: [tables]}; a table is a list of rows (lists of cell strings),
    header first, the separator row left out."""
    out = collections.defaultdict(list)
    heading, cur = "", None
    for line in md.splitlines():
        if line.startswith("#"):
            heading = line.lstrip("#").strip()
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if cur is None:
                cur = []
                out[heading].append(cur)
            if not all(re.fullmatch(r"-+:?", c) for c in cells):
                cur.append(cells)
        else:
            cur = None
    return out


def num(cell):
    """Leading integer of a cell ('12 (5%)' -> 12)."""
    return int(re.match(r"-?\d+", cell).group(0))


class TestDatasetStatsFixture(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="seamgen_stats_")
        rc = ds.main(["--dataset", FIXTURE, "--out", cls.tmp])
        assert rc == 0
        with open(os.path.join(cls.tmp, "STATS.md")) as fh:
            cls.md = fh.read()
        with open(os.path.join(cls.tmp, "sampling_weights.json")) as fh:
            cls.weights_text = fh.read()
        cls.weights = json.loads(cls.weights_text)
        cls.tables = parse_tables(cls.md)
        # Independent count from the shards.
        cls.samples = []
        for f in sorted(os.listdir(FIXTURE)):
            if f.startswith("samples-") and f.endswith(".jsonl"):
                with open(os.path.join(FIXTURE, f)) as fh:
                    cls.samples += [json.loads(l) for l in fh if l.strip()]
        with open(os.path.join(FIXTURE, "stats.json")) as fh:
            cls.stats = json.load(fh)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_fixture_is_what_we_think(self):
        self.assertEqual(len(self.samples), 22)
        self.assertEqual({s["source"] for s in self.samples}, {"fixture"})

    def test_split_table(self):
        (t,) = self.tables["Samples per source and split"][:1]
        header, rows = t[0], t[1:]
        self.assertEqual(header[:4], ["source", "train", "val", "samples"])
        body = {r[0]: r for r in rows}
        ntrain = sum(1 for s in self.samples if s["split"] == "train")
        nval = sum(1 for s in self.samples if s["split"] == "val")
        self.assertEqual([num(c) for c in body["fixture"][1:4]], [ntrain, nval, 22])
        self.assertEqual([num(c) for c in body["**total**"][1:4]], [ntrain, nval, 22])

    def test_histograms_add_up(self):
        titles = ["Triangles per sample", "Vertices per sample", "Tokens per sample",
                  "Chains per sample", "Loops per sample"]
        for title in titles:
            with self.subTest(title=title):
                (t,) = self.tables[title]
                header, rows = t[0], t[1:]
                self.assertEqual(header, ["bin", "fixture", "all"])
                self.assertEqual(rows[-1][0], "**total**")
                for j in (1, 2):
                    self.assertEqual(sum(num(r[j]) for r in rows[:-1]), num(rows[-1][j]))
                    self.assertEqual(num(rows[-1][j]), 22)
        # Bin placement against the shards for one histogram.
        (t,) = self.tables["Triangles per sample"]
        first = t[1]
        lo, hi = map(int, first[0].split("\u2013"))
        self.assertEqual(num(first[1]), sum(1 for s in self.samples if lo <= s["n_triangles"] <= hi))

    def test_loops(self):
        (t,) = self.tables["Loops and open chains"]
        body = {r[0]: r for r in t[1:]}
        chains = sum(s["n_chains"] for s in self.samples)
        loops = sum(s["n_loops"] for s in self.samples)
        r = body["**all**"]
        self.assertEqual((num(r[1]), num(r[2]), num(r[3])), (chains, chains - loops, loops))

    def test_filter_table(self):
        t = self.tables["What the filters removed (parts, from stats.json)"][0]
        header, rows = t[0], t[1:]
        self.assertEqual(header, ["filter", "fixture", "total"])
        body = {r[0]: r for r in rows}
        st = self.stats["sources"]["fixture"]
        for f in self.stats["filters"]:
            self.assertIn(f, body)
            self.assertEqual(num(body[f][1]), st["dropped"][f])
        self.assertIn("too_long", body)
        self.assertIn("dropped, not truncated", self.md)
        self.assertEqual(num(body["duplicates"][1]), st["duplicates"])
        self.assertEqual(num(body["**kept**"][1]), 22)
        removed = sum(num(body[f][1]) for f in self.stats["filters"]) + num(body["duplicates"][1])
        self.assertEqual(removed + num(body["**kept**"][1]), num(body["**parts**"][1]))
        self.assertEqual(num(body["**parts**"][2]), st["parts"])

    def test_medians(self):
        t = self.tables["Median sizes per source"][0]
        body = {r[0]: r for r in t[1:]}
        self.assertEqual(num(body["fixture"][1]), 22)
        tris = sorted(s["n_triangles"] for s in self.samples)
        med = (tris[10] + tris[11]) / 2.0
        got = float(body["fixture"][2].split("/")[0])
        self.assertAlmostEqual(got, med)

    def test_weights_sum_to_one(self):
        w = self.weights
        self.assertAlmostEqual(sum(g["share"] for g in w["groups"].values()), 1.0, places=8)
        self.assertAlmostEqual(sum(s["share"] for s in w["sources"].values()), 1.0, places=8)
        self.assertAlmostEqual(sum(g["per_sample"] * g["samples"] for g in w["groups"].values()), 1.0,
                               places=8)
        ntrain = sum(1 for s in self.samples if s["split"] == "train")
        self.assertEqual(w["train_samples"], ntrain)
        self.assertEqual(sum(g["samples"] for g in w["groups"].values()), ntrain)
        # The share table in STATS.md says the same.
        t = self.tables["Sampling weights (`sampling_weights.json`)"]
        totals = [r for tab in t for r in tab if r[0] == "**total**"]
        self.assertTrue(totals)
        for r in totals:
            self.assertIn("100.0", " ".join(r))

    def test_deterministic(self):
        with tempfile.TemporaryDirectory(prefix="seamgen_stats2_") as tmp2:
            self.assertEqual(ds.main(["--dataset", FIXTURE, "--out", tmp2]), 0)
            for name in ("STATS.md", "sampling_weights.json"):
                with open(os.path.join(self.tmp, name)) as a, open(os.path.join(tmp2, name)) as b:
                    self.assertEqual(a.read(), b.read(), name)
        self.assertEqual(self.weights_text, json.dumps(self.weights, indent=1, sort_keys=True) + "\n")


class TestWeightRule(unittest.TestCase):
    def rows(self, counts):
        out = []
        for (source, role), n in counts.items():
            out += [{"source": source, "role": role, "split": "train"} for _ in range(n)]
        out.append({"source": "0ad", "role": "", "split": "val"})   # val is not weighted
        return out

    def test_sqrt_cap_and_track_factor(self):
        counts = {("0ad", ""): 10000, ("megaglest", ""): 400, ("ufoai", ""): 100,
                  ("supertuxkart", "track"): 3000, ("supertuxkart", "kart"): 100}
        w = ds.compute_weights(self.rows(counts))
        src, grp = w["sources"], w["groups"]
        self.assertAlmostEqual(sum(s["share"] for s in src.values()), 1.0, places=8)
        self.assertAlmostEqual(sum(g["share"] for g in grp.values()), 1.0, places=8)
        self.assertAlmostEqual(src["0ad"]["share"], 0.30, places=8)            # capped
        # The others keep their square-root proportions.
        self.assertAlmostEqual(src["megaglest"]["share"] / src["ufoai"]["share"], 2.0, places=6)
        self.assertAlmostEqual(src["supertuxkart"]["effective_samples"], 0.3 * 3000 + 100)
        self.assertAlmostEqual(src["supertuxkart"]["share"] / src["ufoai"]["share"],
                               (1000.0 / 100) ** 0.5, places=6)
        # A track sample is drawn 0.3 times as often as a kart sample.
        self.assertAlmostEqual(grp["supertuxkart/track"]["per_sample"] / grp["supertuxkart/kart"]["per_sample"],
                               0.3, places=6)
        self.assertEqual(w["train_samples"], sum(counts.values()))

    def test_cap_inactive_when_small(self):
        w = ds.compute_weights(self.rows({("0ad", ""): 100, ("megaglest", ""): 100, ("nexuiz", ""): 100,
                                          ("ufoai", ""): 100}))
        for s in w["sources"].values():
            self.assertAlmostEqual(s["share"], 0.25, places=8)

    def test_capped_shares_only_source(self):
        self.assertEqual(ds.capped_shares({"0ad": 5.0}, {"0ad": 0.3}), {"0ad": 1.0})


if __name__ == "__main__":
    unittest.main()
