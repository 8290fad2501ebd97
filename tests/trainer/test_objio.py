"""OBJ writer and reader tests."""

import os
import sys
import tempfile
import unittest

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
if REPO not in sys.path:
    sys.path.insert(0, REPO)

from trainer.data.objio import read_obj, write_obj  # noqa: E402
from trainer.data.readers import Submesh  # noqa: E402


def parse(path):
    v, vt, f, g = [], [], [], []
    with open(path) as fh:
        for line in fh:
            p = line.split()
            if not p or p[0] == "#":
                continue
            if p[0] == "v":
                v.append([float(x) for x in p[1:]])
            elif p[0] == "vt":
                vt.append([float(x) for x in p[1:]])
            elif p[0] == "f":
                f.append([[int(i) for i in c.split("/")] for c in p[1:]])
            elif p[0] == "g":
                g.append(p[1])
            else:
                raise AssertionError("unexpected line %r" % line)
    return np.array(v), np.array(vt), np.array(f), g


class TestObjWriter(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.path = os.path.join(self.tmp.name, "sub", "m.obj")

    def tearDown(self):
        self.tmp.cleanup()

    def test_per_corner_uvs_and_submeshes(self):
        pos = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
        uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], float)
        a = Submesh("a part", pos, uv, [[0, 1, 2], [0, 2, 3]], [[0, 1, 2], [4, 2, 3]])
        b = Submesh("b", pos + 5, uv[:4], [[0, 1, 2]])      # one UV per vertex
        none = Submesh("no_uv", pos, None, [[0, 1, 2]])
        st = write_obj(self.path, [a, none, b], comment="test")
        self.assertEqual((st.faces, st.submeshes, st.dropped_submeshes), (3, 2, 1))
        v, vt, f, g = parse(self.path)
        self.assertEqual(g, ["a_part", "b"])
        self.assertEqual(f.shape, (3, 3, 2))
        # Every corner resolves to the submesh's own position and UV.
        corners = [(pos[i], uv[j]) for fv, ft in ((a.faces_v, a.faces_t),) for r in range(2)
                   for i, j in zip(fv[r], ft[r])]
        corners += [(pos[i] + 5, uv[i]) for i in (0, 1, 2)]
        got = [(v[c[0] - 1], vt[c[1] - 1]) for face in f for c in face]
        for (p0, t0), (p1, t1) in zip(corners, got):
            np.testing.assert_allclose(p1, p0)
            np.testing.assert_allclose(t1, t0)
        # The file's vertex split is kept: nothing is welded.
        self.assertEqual(len(v), 4 + 3)
        self.assertEqual(len(vt), 5 + 3)

    def test_drops_bad_faces_and_writes_nothing_when_empty(self):
        pos = np.array([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0], [0, 1, 0]], float)
        uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
        sm = Submesh("m", pos, uv, [[0, 1, 3], [0, 1, 2], [0, 1, 7]])
        st = write_obj(self.path, [sm])
        self.assertEqual((st.faces, st.dropped_faces), (1, 2))
        v, vt, f, _ = parse(self.path)
        self.assertEqual(f.tolist(), [[[1, 1], [2, 2], [3, 3]]])
        np.testing.assert_allclose(v, pos[[0, 1, 3]])
        other = os.path.join(self.tmp.name, "empty.obj")
        st = write_obj(other, [Submesh("m", pos, None, [[0, 1, 3]])])
        self.assertEqual(st.faces, 0)
        self.assertFalse(os.path.exists(other))

    def test_float_precision_round_trip(self):
        pos = np.array([[0.1234567, -1e-5, 12345.67], [1, 2, 3], [3, 2, 1]], np.float32)
        uv = np.array([[0.333333, 0.9999999], [0, 1], [1, 0]], np.float32)
        write_obj(self.path, [Submesh("p", pos, uv, [[0, 1, 2]])])
        v, vt, _, _ = parse(self.path)
        np.testing.assert_allclose(v, pos, rtol=1e-6)
        np.testing.assert_allclose(vt, uv, rtol=1e-6)


class TestObjReader(unittest.TestCase):
    def test_polygons_negative_indices_and_missing_vt(self):
        text = "\n".join([
            "# comment", "mtllib x.mtl", "o first",
            "v 0 0 0", "v 1 0 0", "v 1 1 0", "v 0 1 0",
            "vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1",
            "vn 0 0 1",
            "f 1/1/1 2/2/1 3/3/1 4/4/1",
            "g second",
            "f -4/-4 -2/-2 -1/-1",
            "f 1//1 2//1 3//1",
        ])
        subs, missing = read_obj(text, is_text=True)
        self.assertEqual([s.name for s in subs], ["first", "second"])
        np.testing.assert_array_equal(subs[0].faces_v, [[0, 1, 2], [0, 2, 3]])
        np.testing.assert_array_equal(subs[0].faces_t, [[0, 1, 2], [0, 2, 3]])
        np.testing.assert_array_equal(subs[1].faces_v, [[0, 2, 3], [0, 1, 2]])
        np.testing.assert_array_equal(subs[1].faces_t, [[0, 2, 3], [-1, -1, -1]])
        self.assertEqual(missing, 3)
        np.testing.assert_array_equal(subs[0].uvs[2], [1, 1])

    def test_round_trip_through_writer(self):
        pos = np.random.RandomState(1).rand(6, 3)
        uv = np.random.RandomState(2).rand(6, 2)
        sm = Submesh("r", pos, uv, [[0, 1, 2], [3, 4, 5], [0, 2, 4]])
        with tempfile.TemporaryDirectory() as tmp:
            p = os.path.join(tmp, "r.obj")
            write_obj(p, [sm])
            (back,), missing = read_obj(p)
        self.assertEqual(missing, 0)
        np.testing.assert_allclose(back.positions[back.faces_v], pos[sm.faces_v], rtol=1e-6)
        np.testing.assert_allclose(back.uvs[back.faces_t], uv[sm.faces_t], rtol=1e-6, atol=1e-7)


if __name__ == "__main__":
    unittest.main()
