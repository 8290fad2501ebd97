# The Python package (apps/python/seamgen) over libseamgen's C API: the
# ctypes structs against seamgen_c.h, a cube cut with the embedded model
# (valid atlas, the same seams, metrics and UVs as `seamgen cut`), input
# dtypes, kept and forbidden seams, errors (SeamgenError from the library,
# ValueError from the wrapper), callbacks, engine reuse, and a missing
# library reported at first use.
#
# Needs SEAMGEN_LIBRARY (libseamgen.so) and SEAMGEN_BINARY (the seamgen
# executable); CTest sets both (tests/api/CMakeLists.txt). Without them the
# run fails: nothing is skipped.

import json
import os
import re
import subprocess
import sys
import tempfile
import unittest

import numpy as np

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir))
HEADER = os.path.join(ROOT, "engine", "include", "seamgen", "seamgen_c.h")
PACKAGE_DIR = os.path.join(ROOT, "apps", "python")
if PACKAGE_DIR not in sys.path:  # after PYTHONPATH: an installed package given there is the one tested
    sys.path.append(PACKAGE_DIR)

import seamgen  # noqa: E402
from seamgen import _capi  # noqa: E402

CUBE_POSITIONS = np.array([
    [0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
    [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1],
], dtype=np.float64)
# Counter-clockwise seen from outside.
CUBE_TRIANGLES = np.array([
    [0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
    [3, 7, 6], [3, 6, 2], [0, 4, 7], [0, 7, 3], [1, 2, 6], [1, 6, 5],
], dtype=np.int64)
CUBE_EDGES = {(0, 1), (1, 2), (2, 3), (0, 3), (4, 5), (5, 6), (6, 7), (4, 7), (0, 4), (1, 5), (2, 6), (3, 7)}


def setUpModule():
    for var in ("SEAMGEN_LIBRARY", "SEAMGEN_BINARY"):
        path = os.environ.get(var)
        if not path:
            raise AssertionError("%s is not set: run through CTest (ctest -R api_python) or set it by hand" % var)
        if not os.path.isfile(path):
            raise AssertionError("%s=%s: no such file" % (var, path))
    errors = layout_errors()  # a mismatch would crash the cuts: fail before any
    if errors:
        raise AssertionError("the package's structs differ from seamgen_c.h:\n  " + "\n  ".join(errors))
    seamgen.library_path()  # loads it: a bad library fails here, for every test


def edge_set(edges):
    return {(int(a), int(b)) for a, b in np.asarray(edges)}


def cut_cube(**kw):
    return seamgen.cut(CUBE_POSITIONS, CUBE_TRIANGLES, **kw)


C_TYPES = {
    "size_t": _capi.ctypes.c_size_t, "int": _capi.ctypes.c_int, "uint64_t": _capi.ctypes.c_uint64,
    "double": _capi.ctypes.c_double, "const void*": _capi.ctypes.c_void_p, "void*": _capi.ctypes.c_void_p,
    "const char*": _capi.ctypes.c_char_p, "const uint32_t*": _capi.ctypes.POINTER(_capi.ctypes.c_uint32),
    "seamgen_progress_fn": _capi.PROGRESS_FN, "seamgen_log_fn": _capi.LOG_FN,
}
STRUCTS = {"mesh": _capi.Mesh, "options": _capi.Options, "engine_options": _capi.EngineOptions,
           "metrics": _capi.Metrics, "repairs": _capi.Repairs}


def header_structs():
    """{name: [(field, C type), ...]} of every `typedef struct seamgen_X {...}` in seamgen_c.h."""
    with open(HEADER) as f:
        text = re.sub(r"/\*.*?\*/", "", f.read(), flags=re.S)
    out = {}
    for name, body in re.findall(r"typedef struct seamgen_(\w+) \{(.*?)\} seamgen_\1;", text, flags=re.S):
        fields = []
        for decl in body.split(";"):
            decl = " ".join(decl.split())
            if decl:
                m = re.fullmatch(r"(.*?[\s*])(\w+)", decl)
                fields.append((m.group(2), m.group(1).replace(" *", "*").strip()))
        out[name] = fields
    return out


def layout_errors():
    """How the package's ctypes structs differ from the header (empty: none)."""
    structs = header_structs()
    errors = []
    if set(structs) != set(STRUCTS):
        errors.append("structs: header %s, package %s" % (sorted(structs), sorted(STRUCTS)))
    for name, fields in structs.items():
        ours = STRUCTS.get(name)
        if ours is None:
            continue
        if [f for f, _ in fields] != [f for f, _ in ours._fields_]:
            errors.append("seamgen_%s: header fields %s, package %s" %
                          (name, [f for f, _ in fields], [f for f, _ in ours._fields_]))
            continue
        for (field, ctype), (_, pytype) in zip(fields, ours._fields_):
            if C_TYPES.get(ctype) is not pytype:
                errors.append("seamgen_%s.%s: %s in the header, %s in the package" % (name, field, ctype, pytype))
    return errors


class HeaderLayout(unittest.TestCase):
    """Every ctypes struct lists the header's fields in order, each with the
    ctypes type of its C type (setUpModule checks it too, before any cut)."""

    def test_structs_match_the_header(self):
        self.assertEqual(set(header_structs()), set(STRUCTS))
        self.assertEqual(layout_errors(), [])

    def test_init_fills_the_documented_defaults(self):
        L = _capi.lib()
        o = _capi.Options()
        L.seamgen_options_init(_capi.ctypes.byref(o))
        self.assertEqual((o.seams, o.seam_edge_count, o.reuse_valid_uvs, o.seed, o.greedy, o.threads), (0, 0, 0, 0, 0, 0))
        self.assertAlmostEqual(o.temperature, 0.1)
        self.assertAlmostEqual(o.weld_tolerance, 1e-6)
        self.assertAlmostEqual(o.area_tolerance, 1e-7)
        self.assertAlmostEqual(o.uv_tolerance, 1e-5)
        self.assertAlmostEqual(o.margin, 0.005)
        self.assertEqual(o.max_stretch, 2)
        self.assertEqual((o.flatten_iterations, o.keep_holes, o.rotate_charts, o.compute_metrics), (20, 1, 1, 1))
        self.assertFalse(o.progress or o.progress_user or o.log or o.log_user)
        self.assertEqual((o.max_patch_tris, o.keep_seam_count, o.forbid_seam_count), (2000, 0, 0))
        self.assertEqual((o.keep_sharp_degrees, o.keep_uv_seams), (0.0, 0))
        self.assertEqual((o.merge_slivers, o.uv_scale, o.candidates, o.pack_splits, o.merge_tiny,
                          o.straighten_strips), (0.0, 0.0, 1, 3, 1, 1))
        m = _capi.Mesh()
        L.seamgen_mesh_init(_capi.ctypes.byref(m))
        self.assertEqual((m.position_type, m.position_stride, m.vertex_count, m.index_type, m.triangle_stride,
                          m.triangle_count, m.uv_type, m.uv_stride, m.uv_layout), (0,) * 9)
        e = _capi.EngineOptions()
        L.seamgen_engine_options_init(_capi.ctypes.byref(e))
        self.assertEqual((e.weights_path, e.bf16_encoder), (None, 1))


class Cube(unittest.TestCase):
    def test_valid_atlas(self):
        r = cut_cube()
        self.assertEqual(r.corner_uvs.shape, (12, 3, 2))
        self.assertEqual(r.corner_uvs.dtype, np.float64)
        self.assertTrue(((r.corner_uvs >= 0) & (r.corner_uvs <= 1)).all())
        self.assertEqual((r.triangle_charts.shape, r.triangle_charts.dtype), ((12,), np.int32))
        self.assertGreaterEqual(r.chart_count, 1)
        self.assertTrue(((r.triangle_charts >= 0) & (r.triangle_charts < r.chart_count)).all())
        self.assertEqual(set(r.triangle_charts.tolist()), set(range(r.chart_count)))
        self.assertEqual(r.seam_edges.dtype, np.uint32)
        self.assertEqual(r.seam_edges.shape[1], 2)
        self.assertTrue((r.seam_edges[:, 0] < r.seam_edges[:, 1]).all())
        self.assertEqual(r.seam_edges.tolist(), sorted(r.seam_edges.tolist()))
        # With the clean-up off the atlas only adds cuts to the source seams.
        plain = cut_cube(merge_tiny=0)
        self.assertTrue(edge_set(plain.source_seam_edges) <= edge_set(plain.seam_edges))
        self.assertEqual(plain.added_edges, len(plain.seam_edges) - len(plain.source_seam_edges))
        # The cube's model seams cut out a lone triangle, which the default joins back.
        self.assertLess(r.chart_count, plain.chart_count)
        removed = edge_set(r.source_seam_edges) - edge_set(r.seam_edges)
        self.assertGreater(len(removed), 0)
        self.assertEqual(r.added_edges, len(r.seam_edges) - len(r.source_seam_edges) + len(removed))
        self.assertEqual(r.forced_edges.shape, (0, 2))
        self.assertEqual((r.corner_edge_seams.shape, r.corner_edge_seams.dtype), ((12, 3), np.uint8))
        m = r.metrics
        self.assertEqual(set(m), {f for f, _ in _capi.Metrics._fields_})
        self.assertIs(m["valid"], True)
        self.assertEqual(m["charts"], r.chart_count)
        self.assertEqual((m["flipped"], m["overlap_pairs"], m["faces_without_uv"], m["zero_area_uv"]), (0, 0, 0, 0))
        self.assertEqual(set(r.repairs), {f for f, _ in _capi.Repairs._fields_})
        self.assertEqual(r.repairs["triangles"], 12)
        self.assertEqual(r.components, 1)
        self.assertGreater(r.seconds, 0)
        self.assertFalse(r.reused_input_uvs)
        self.assertIn("12 triangles", repr(r))

    def test_corner_edge_seams_name_the_seam_edges(self):
        r = cut_cube()
        seams = edge_set(r.seam_edges)
        for t, tri in enumerate(CUBE_TRIANGLES):
            for k in range(3):
                a, b = sorted((int(tri[k]), int(tri[(k + 1) % 3])))
                self.assertEqual(bool(r.corner_edge_seams[t, k]), (a, b) in seams, (t, k))

    def test_the_same_as_the_cli(self):
        """Seams, metrics and UVs of `seamgen cut cube.obj` equal the Python cut's."""
        r = cut_cube()
        with tempfile.TemporaryDirectory() as d:
            obj = os.path.join(d, "cube.obj")
            with open(obj, "w") as f:
                f.writelines("v %g %g %g\n" % tuple(p) for p in CUBE_POSITIONS)
                f.writelines("f %d %d %d\n" % tuple(t + 1) for t in CUBE_TRIANGLES)
            seams, report, out = (os.path.join(d, n) for n in ("s.json", "r.json", "out.obj"))
            run = subprocess.run([os.environ["SEAMGEN_BINARY"], "cut", obj, "-o", out, "--seams", seams,
                                  "--report", report, "-q"], capture_output=True, text=True, timeout=60)
            self.assertEqual(run.returncode, 0, run.stderr)
            with open(seams) as f:
                cli_seams = json.load(f)
            with open(report) as f:
                cli_report = json.load(f)
            with open(out) as f:
                lines = [line.split() for line in f]
        self.assertEqual(r.seam_edges.tolist(), cli_seams["seam_edges"])
        cm = cli_report["metrics"]
        self.assertEqual(r.chart_count, cm["charts"])
        self.assertEqual(r.metrics["valid"], cm["validity"]["valid"])
        for key in ("distortion", "angle_preservation", "compactness", "convexity", "seam_length_per_sqrt_area",
                    "jaggedness", "utilisation"):
            self.assertAlmostEqual(r.metrics[key], cm[key], places=9, msg=key)
        vt = [(float(l[1]), float(l[2])) for l in lines if l and l[0] == "vt"]
        faces = [[int(c.split("/")[1]) - 1 for c in l[1:]] for l in lines if l and l[0] == "f"]
        cli_uvs = np.array([[vt[i] for i in face] for face in faces])
        np.testing.assert_allclose(r.corner_uvs, cli_uvs, atol=1e-6)

    def test_dtypes_agree(self):
        ref = cut_cube()
        variants = [
            (CUBE_POSITIONS.astype(np.float32), CUBE_TRIANGLES),
            (CUBE_POSITIONS, CUBE_TRIANGLES.astype(np.int32)),
            (CUBE_POSITIONS, CUBE_TRIANGLES.astype(np.uint32)),
            (CUBE_POSITIONS, CUBE_TRIANGLES.astype(np.uint16)),
            (CUBE_POSITIONS, CUBE_TRIANGLES.astype(np.uint64)),
            (CUBE_POSITIONS, CUBE_TRIANGLES.astype(np.int8)),
            (CUBE_POSITIONS.astype(np.int64), CUBE_TRIANGLES.astype(">i4")),
            (CUBE_POSITIONS.tolist(), CUBE_TRIANGLES.tolist()),
            (np.hstack([CUBE_POSITIONS, np.ones((8, 2))])[:, :3], np.hstack([CUBE_TRIANGLES, CUBE_TRIANGLES])[:, :3]),
            (np.asfortranarray(CUBE_POSITIONS.astype(np.float32)), np.asfortranarray(CUBE_TRIANGLES)),
        ]
        for pos, tri in variants:
            r = seamgen.cut(pos, tri)
            name = "%s / %s" % (np.asarray(pos).dtype, np.asarray(tri).dtype)
            self.assertEqual(r.seam_edges.tolist(), ref.seam_edges.tolist(), name)
            self.assertEqual(r.triangle_charts.tolist(), ref.triangle_charts.tolist(), name)
            np.testing.assert_allclose(r.corner_uvs, ref.corner_uvs, atol=1e-6, err_msg=name)

    def test_same_seed_same_cut(self):
        a, b = cut_cube(seed=3), cut_cube(seed=3, threads=1)
        self.assertEqual(a.seam_edges.tolist(), b.seam_edges.tolist())
        np.testing.assert_array_equal(a.corner_uvs, b.corner_uvs)
        self.assertTrue(cut_cube(greedy=True).metrics["valid"])

    def test_merge_tiny(self):
        self.assertTrue(cut_cube(merge_tiny=0).metrics["valid"])
        self.assertTrue(cut_cube(merge_tiny=4).metrics["valid"])
        with self.assertRaises(seamgen.SeamgenError):
            cut_cube(merge_tiny=-1)

    def test_straighten_strips(self):
        self.assertTrue(cut_cube(straighten_strips=False).metrics["valid"])
        self.assertTrue(cut_cube(straighten_strips=True).metrics["valid"])

    def test_pack_splits(self):
        self.assertTrue(cut_cube(pack_splits=0).metrics["valid"])
        with self.assertRaises(seamgen.SeamgenError):
            cut_cube(pack_splits=17)

    def test_candidates(self):
        self.assertTrue(cut_cube(seed=3, candidates=4).metrics["valid"])
        with self.assertRaises(seamgen.SeamgenError):
            cut_cube(greedy=True, candidates=4)

    def test_input_uvs(self):
        ref = cut_cube()
        r = cut_cube(uvs=ref.corner_uvs, seams="uvs")
        self.assertEqual(r.seam_edges.tolist(), ref.seam_edges.tolist())
        r = cut_cube(uvs=ref.corner_uvs.astype(np.float32), reuse_valid_uvs=True)
        self.assertTrue(r.reused_input_uvs)
        np.testing.assert_allclose(r.corner_uvs, ref.corner_uvs, atol=1e-6)
        r = cut_cube(uvs=CUBE_POSITIONS[:, :2], seams="uvs")  # per vertex: no UV seams, the atlas cuts the cube
        self.assertEqual(r.source_seam_edges.shape, (0, 2))
        self.assertGreater(r.added_edges, 0)
        self.assertTrue(r.metrics["valid"])
        r = cut_cube(seams=ref.seam_edges)
        self.assertEqual(r.source_seam_edges.tolist(), ref.seam_edges.tolist())

    def test_no_metrics(self):
        r = cut_cube(compute_metrics=False)
        self.assertIsNone(r.metrics)
        self.assertGreaterEqual(r.chart_count, 1)


class Constraints(unittest.TestCase):
    def test_kept_seam_is_a_seam(self):
        free = sorted(CUBE_EDGES - edge_set(cut_cube().seam_edges))
        self.assertTrue(free)
        a, b = free[0]
        r = cut_cube(keep_seams=np.array([[b, a]], dtype=np.int64))
        self.assertIn((a, b), edge_set(r.source_seam_edges))
        self.assertIn((a, b), edge_set(r.seam_edges))
        self.assertTrue(r.metrics["valid"])

    def test_forbidden_seam_is_not_cut(self):
        a, b = sorted(edge_set(cut_cube().seam_edges) & CUBE_EDGES)[0]
        r = cut_cube(forbid_seams=[[a, b]])
        self.assertTrue((a, b) not in edge_set(r.seam_edges) or (a, b) in edge_set(r.forced_edges))
        self.assertTrue(r.metrics["valid"])

    def test_no_edges(self):
        ref = cut_cube().seam_edges.tolist()
        for empty in ([], np.zeros((0, 2), dtype=np.int64), np.zeros((0, 2), dtype=np.float64)):
            r = cut_cube(keep_seams=empty, forbid_seams=empty)
            self.assertEqual(r.seam_edges.tolist(), ref)

    def test_keep_sharp(self):
        r = cut_cube(keep_sharp=30)
        self.assertTrue(CUBE_EDGES <= edge_set(r.seam_edges))
        self.assertEqual(r.chart_count, 6)

    def test_kept_and_forbidden(self):
        with self.assertRaises(seamgen.SeamgenError) as cm:
            cut_cube(keep_seams=[[0, 1]], forbid_seams=[[1, 0]])
        self.assertIn("both kept and forbidden", str(cm.exception))
        self.assertEqual(cm.exception.status, "invalid argument")
        self.assertEqual(cm.exception.code, 1)

    def test_out_of_range_seam_vertex(self):
        for ids in ([[0, 8]], [[0, -1]], [[0, 2 ** 40]]):
            with self.assertRaises(seamgen.SeamgenError) as cm:
                cut_cube(keep_seams=ids)
            self.assertIn("out of range (8 vertices)", cm.exception.message)


class Errors(unittest.TestCase):
    def test_out_of_range_index(self):
        for bad, shown in ((99, "99"), (8, "8"), (-1, "-1")):
            tri = CUBE_TRIANGLES.copy()
            tri[5, 2] = bad
            with self.assertRaises(seamgen.SeamgenError) as cm:
                seamgen.cut(CUBE_POSITIONS, tri)
            self.assertEqual(cm.exception.status, "invalid mesh")
            self.assertIn("triangle 5, corner 2: vertex index %s is out of range (8 vertices)" % shown,
                          str(cm.exception))
        tri = CUBE_TRIANGLES.astype(np.uint64)
        tri[0, 0] = 2 ** 64 - 1
        with self.assertRaises(seamgen.SeamgenError) as cm:
            seamgen.cut(CUBE_POSITIONS, tri)
        self.assertEqual(cm.exception.status, "invalid mesh")

    def test_bad_mesh_from_the_library(self):
        pos = CUBE_POSITIONS.copy()
        pos[3, 1] = np.nan
        with self.assertRaisesRegex(seamgen.SeamgenError, "vertex 3: position .* is not finite"):
            seamgen.cut(pos, CUBE_TRIANGLES)
        with self.assertRaisesRegex(seamgen.SeamgenError, "no triangles"):
            seamgen.cut(CUBE_POSITIONS, np.zeros((0, 3), np.uint32))

    def test_wrong_dtype_or_shape(self):
        cases = [
            dict(positions=CUBE_POSITIONS[:, :2]),
            dict(positions=CUBE_POSITIONS.ravel()),
            dict(positions=CUBE_POSITIONS.astype(np.complex128)),
            dict(positions=CUBE_POSITIONS.astype(bool)),
            dict(positions=CUBE_POSITIONS.astype(str)),
            dict(triangles=CUBE_TRIANGLES.astype(np.float64)),
            dict(triangles=CUBE_TRIANGLES.astype(bool)),
            dict(triangles=CUBE_TRIANGLES.reshape(9, 4)),
            dict(triangles=CUBE_TRIANGLES.ravel()),
            dict(uvs=np.zeros((12, 3))),
            dict(uvs=np.zeros((11, 3, 2))),
            dict(uvs=np.zeros((8, 3))),
            dict(uvs=np.zeros((12, 3, 2), dtype=np.complex64)),
            dict(keep_seams=[0, 1]),
            dict(keep_seams=np.zeros((3, 0), dtype=np.int64)),
            dict(forbid_seams=[[0.0, 1.0]]),
            dict(seams="sharp"),
            dict(seed=-1),
        ]
        for case in cases:
            kw = dict(case)
            pos = kw.pop("positions", CUBE_POSITIONS)
            tri = kw.pop("triangles", CUBE_TRIANGLES)
            with self.assertRaises(ValueError, msg=repr(case)):
                seamgen.cut(pos, tri, **kw)

    def test_library_error_at_first_use(self):
        """A wrong SEAMGEN_LIBRARY: import works, the first call raises SeamgenError."""
        code = ("import seamgen\n"
                "try:\n"
                "    seamgen.version()\n"
                "except seamgen.SeamgenError as e:\n"
                "    print('refused', e.status, e.message)\n")
        env = dict(os.environ, SEAMGEN_LIBRARY=os.path.join(tempfile.gettempdir(), "no-such-libseamgen.so"),
                   PYTHONPATH=PACKAGE_DIR)
        run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
        self.assertEqual(run.returncode, 0, run.stderr)
        self.assertIn("refused library SEAMGEN_LIBRARY=", run.stdout)
        self.assertIn("no such file", run.stdout)


class Callbacks(unittest.TestCase):
    def test_progress_and_log(self):
        seen, lines = [], []
        cut_cube(progress=lambda stage, pct: seen.append((stage, pct)), log=lambda lvl, msg: lines.append((lvl, msg)))
        self.assertEqual(seen[-1], ("done", 100.0))
        self.assertEqual([p for _, p in seen], sorted(p for _, p in seen))
        self.assertTrue(any("seam edges" in msg for _, msg in lines), lines)
        self.assertTrue(all(lvl in ("debug", "info", "warning") for lvl, _ in lines))

    def test_cancel(self):
        with self.assertRaises(seamgen.SeamgenError) as cm:
            cut_cube(progress=lambda stage, pct: stage != "atlas")
        self.assertEqual(cm.exception.status, "cancelled")

    def test_exception_in_a_callback_is_raised(self):
        def fail(stage, pct):
            raise KeyError("from the callback")
        with self.assertRaises(KeyError):
            cut_cube(progress=fail)
        with self.assertRaises(KeyError):
            cut_cube(log=lambda lvl, msg: fail(None, None))


class EngineReuse(unittest.TestCase):
    def test_two_cuts(self):
        ref = cut_cube(seed=1)
        with seamgen.Engine() as engine:
            self.assertIn("embedded", engine.summary)
            self.assertIn("encoder=bf16", engine.summary)
            a = engine.cut(CUBE_POSITIONS, CUBE_TRIANGLES, seed=1)
            b = engine.cut(CUBE_POSITIONS.astype(np.float32), CUBE_TRIANGLES, seed=1)
            c = engine.cut(CUBE_POSITIONS, CUBE_TRIANGLES, seed=2, keep_sharp=30)
        for r in (a, b):
            self.assertEqual(r.seam_edges.tolist(), ref.seam_edges.tolist())
            np.testing.assert_allclose(r.corner_uvs, ref.corner_uvs, atol=1e-6)
        self.assertEqual(c.chart_count, 6)
        self.assertTrue(engine.closed)
        with self.assertRaises(ValueError):
            engine.cut(CUBE_POSITIONS, CUBE_TRIANGLES)
        engine.close()  # twice is fine

    def test_f32_encoder_and_weights_errors(self):
        with seamgen.Engine(bf16_encoder=False) as engine:
            self.assertNotIn("encoder=bf16", engine.summary)  # the bf16 encoder is named, f32 is not
            self.assertTrue(engine.cut(CUBE_POSITIONS, CUBE_TRIANGLES).metrics["valid"])
        with self.assertRaises(seamgen.SeamgenError) as cm:
            seamgen.Engine(weights=os.path.join(tempfile.gettempdir(), "no-such-weights.sgw"))
        self.assertEqual((cm.exception.status, cm.exception.code), ("i/o error", 3))
        self.assertIn("no-such-weights.sgw", cm.exception.message)
        with self.assertRaises(seamgen.SeamgenError):
            cut_cube(weights=os.path.join(tempfile.gettempdir(), "no-such-weights.sgw"))

    def test_version(self):
        v = seamgen.version()
        run = subprocess.run([os.environ["SEAMGEN_BINARY"], "--version"], capture_output=True, text=True, timeout=60)
        self.assertRegex(v, r"^\d+\.\d+\.\d+")
        self.assertIn(v, run.stdout + run.stderr)


if __name__ == "__main__":
    unittest.main()
