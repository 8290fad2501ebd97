import unittest

import numpy as np

import _common  # noqa: F401
from trainer.dataset import (AugConfig, augment, build_allowed, load_shards, synthetic_set,
                             validate_sample)
from trainer.masks import EOC, EOS, OFFSET, MaskState, check_sequence


def ring_of(edges, n):
    nb = [set() for _ in range(n)]
    for a, b in edges:
        nb[a].add(b)
        nb[b].add(a)
    ro, ring = [0], []
    for v in range(n):
        ring.extend(sorted(nb[v]))
        ro.append(len(ring))
    return np.array(ro), np.array(ring)


class MaskTests(unittest.TestCase):
    def test_ground_truth_always_allowed(self):
        rng = np.random.default_rng(3)
        for s in synthetic_set(60, seed=7):
            self.assertIsNone(validate_sample(s), s.id)
            for _ in range(3):
                a = augment(s, rng, AugConfig())
                self.assertIsNone(validate_sample(a), a.id)
                m = build_allowed(a, a.n + OFFSET)
                self.assertTrue(m[np.arange(len(a.tokens)), a.tokens].all())

    def test_fixture_loads_and_is_valid(self):
        train, val, rep = load_shards(_common.FIXTURES, log=None)
        self.assertEqual(rep["dropped"], {"mask violation": 1})
        self.assertGreater(len(train), 0)
        self.assertGreater(len(val), 0)

    def test_rules(self):
        # square 0-1-2-3 with diagonal 0-2
        ro, ring = ring_of([(0, 1), (1, 2), (2, 3), (3, 0), (0, 2)], 4)
        st = MaskState(4, ro, ring)
        self.assertEqual(st.allowed().tolist(), [EOS, 2, 3, 4, 5])     # chain start: no EOC
        st.push(0 + OFFSET)
        self.assertEqual(st.allowed().tolist(), [3, 4, 5])             # 1-ring of 0; no edge-less chain
        st.push(1 + OFFSET)
        self.assertEqual(st.allowed().tolist(), [EOC, EOS, 4])         # no backtrack to 0
        st.push(2 + OFFSET)
        st.push(EOC)
        st.push(2 + OFFSET)
        # edges {0,1},{1,2} used: from 2 only 3 and 0 remain
        self.assertEqual(st.allowed().tolist(), [2, 5])                # first vertex again
        st.push(0 + OFFSET)
        self.assertEqual(st.allowed().tolist(), [EOC, EOS, 5])         # {0,1} used, {0,2} just used
        st.push(3 + OFFSET)
        st.push(2 + OFFSET)
        self.assertEqual(st.allowed().tolist(), [EOC, EOS])            # dead end
        st.push(EOC)
        self.assertEqual(st.allowed().tolist(), [EOS])                 # every vertex exhausted
        st.push(EOS)
        self.assertEqual(st.allowed().tolist(), [])

    def test_violations_detected(self):
        ro, ring = ring_of([(0, 1), (1, 2), (2, 0)], 3)
        V = lambda v: v + OFFSET
        self.assertIsNone(check_sequence([V(0), V(1), V(2), V(0), EOS], 3, ro, ring))
        self.assertIn("not allowed", check_sequence([V(0), V(1), V(0), EOS], 3, ro, ring))   # A-B-A
        self.assertIn("not allowed", check_sequence([V(0), V(1), EOC, V(1), V(0), EOS], 3, ro, ring))
        self.assertIn("not allowed", check_sequence([EOC, V(0), V(1), EOS], 3, ro, ring))
        self.assertIn("not allowed", check_sequence([V(0), EOC, V(1), V(2), EOS], 3, ro, ring))
        self.assertIsNotNone(check_sequence([V(0), V(1)], 3, ro, ring))
        self.assertIsNotNone(check_sequence([V(0), V(1), EOS], 3, ro, ring, t_max=2))


if __name__ == "__main__":
    unittest.main()
