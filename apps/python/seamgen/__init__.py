"""seamgen from Python: learned UV seams and an automatic UV atlas for a
triangle mesh given as numpy arrays, through libseamgen's C API (ctypes; no
build step).

    import numpy as np, seamgen
    r = seamgen.cut(positions, triangles)        # (N, 3) floats, (F, 3) ints
    r.corner_uvs                                 # (F, 3, 2) float64 in [0, 1]
    r.seam_edges                                 # (S, 2) uint32 input vertex ids

    with seamgen.Engine() as engine:             # one engine for many meshes
        for pos, tri in meshes:
            r = engine.cut(pos, tri, seed=1)

libseamgen is looked for at first use (not at import): $SEAMGEN_LIBRARY (a
path), then beside this package and in <prefix>/lib/<multiarch> and
<prefix>/lib of an installed layout, then the loader's search path. When it
cannot be loaded, the first call raises SeamgenError (status "library").

Vertex ids everywhere (keep_seams, forbid_seams, seam_edges, ...) are input
vertex ids, rows of `positions`. seamgen welds coincident vertices (within
weld_tolerance) and names a welded vertex by its lowest id.
"""

import os
import threading
from dataclasses import dataclass
from typing import Optional

import numpy as np

from . import _capi
from ._capi import SeamgenError, library_path

__all__ = ["SeamgenError", "Engine", "Result", "cut", "version", "library_path"]


def version():
    """libseamgen's version string (seamgen_version())."""
    return _capi.text(_capi.lib().seamgen_version())


# ------------------------------------------------------------------ results

@dataclass(repr=False)
class Result:
    """One cut, copied out of the library. Arrays are in input order: one row
    per input triangle, vertex ids of the input."""
    corner_uvs: np.ndarray         # (F, 3, 2) float64: UV of corner k of triangle t
    triangle_charts: np.ndarray    # (F,) int32: chart of each triangle, 0 .. chart_count-1
    chart_count: int
    seam_edges: np.ndarray         # (S, 2) uint32: final seams, a < b, sorted
    source_seam_edges: np.ndarray  # (S0, 2) uint32: the seams before the atlas added cuts
    forced_edges: np.ndarray       # (K, 2) uint32: forbidden edges the atlas still had to cut
    corner_edge_seams: np.ndarray  # (F, 3) uint8: 1 where edge k -> (k+1)%3 of triangle t is a seam
    metrics: Optional[dict]        # seamgen_metrics as a dict (valid: bool); None without compute_metrics
    repairs: dict                  # seamgen_repairs as a dict
    components: int                # edge-connected parts of the repaired mesh
    added_edges: int               # cuts the atlas added to the source seams
    seconds: float                 # wall time of the call
    reused_input_uvs: bool = False  # the input UVs were kept (reuse_valid_uvs)

    def __repr__(self):
        valid = "n/a" if self.metrics is None else self.metrics["valid"]
        return "<seamgen.Result: %d triangles, %d charts, %d seam edges, valid=%s, %.3fs>" % (
            len(self.triangle_charts), self.chart_count, len(self.seam_edges), valid, self.seconds)


def _copy(ptr, count, dtype, shape):
    if count == 0 or not ptr:
        return np.zeros(shape, dtype=dtype)
    return np.ctypeslib.as_array(ptr, shape=(count,)).astype(dtype, copy=True).reshape(shape)


def _edges_out(L, fn, r):
    n = _capi.ctypes.c_size_t(0)
    ptr = fn(r, _capi.ctypes.byref(n))
    return _copy(ptr, 2 * n.value, np.uint32, (n.value, 2))


def _read_result(L, r, with_metrics):
    nt = L.seamgen_result_triangle_count(r)
    m = _capi.filled(_capi.Metrics, lambda p: L.seamgen_result_metrics(r, p))
    metrics = None
    if with_metrics:
        metrics = {name: getattr(m, name) for name, _ in _capi.Metrics._fields_}
        metrics["valid"] = bool(metrics["valid"])
    rep = _capi.filled(_capi.Repairs, lambda p: L.seamgen_result_repairs(r, p))
    return Result(
        corner_uvs=_copy(L.seamgen_result_corner_uvs(r), 6 * nt, np.float64, (nt, 3, 2)),
        triangle_charts=_copy(L.seamgen_result_triangle_charts(r), nt, np.int32, (nt,)),
        chart_count=int(L.seamgen_result_chart_count(r)),
        seam_edges=_edges_out(L, L.seamgen_result_seam_edges, r),
        source_seam_edges=_edges_out(L, L.seamgen_result_source_seam_edges, r),
        forced_edges=_edges_out(L, L.seamgen_result_forced_edges, r),
        corner_edge_seams=_copy(L.seamgen_result_corner_edge_seams(r), 3 * nt, np.uint8, (nt, 3)),
        metrics=metrics,
        repairs={name: int(getattr(rep, name)) for name, _ in _capi.Repairs._fields_},
        components=int(L.seamgen_result_components(r)),
        added_edges=int(L.seamgen_result_added_edges(r)),
        seconds=float(L.seamgen_result_seconds(r)),
        reused_input_uvs=bool(L.seamgen_result_reused_input_uvs(r)),
    )


# ------------------------------------------------------------------- inputs

def _real_array(name, a, cols, shape_text):
    a = np.asarray(a)
    if a.ndim != 2 or a.shape[1] != cols:
        raise ValueError("%s must be an %s array, got shape %s" % (name, shape_text, a.shape))
    if a.dtype.kind == "f":
        target = np.dtype(np.float32) if a.dtype.itemsize <= 4 else np.dtype(np.float64)
    elif a.dtype.kind in "iu":
        target = np.dtype(np.float64)
    else:
        raise ValueError("%s must be float32 or float64 (or integers), got dtype %s" % (name, a.dtype))
    if a.dtype != target:
        a = a.astype(target)
    return _rows(a, cols)


def _rows(a, cols):
    """(array, stride in bytes) for rows of `cols` packed elements: a strided
    view is passed as is (the C API takes a row stride), anything else is
    made contiguous."""
    item = a.dtype.itemsize
    if a.shape[0] > 1 and a.strides[1] == item and a.strides[0] >= cols * item:
        stride = a.strides[0]
    else:
        a = np.ascontiguousarray(a)
        stride = cols * item
    return a, (0 if stride == cols * item else stride)


_INDEX_TYPES = {
    np.dtype(np.uint32): _capi.UINT32,
    np.dtype(np.int32): _capi.INT32,
    np.dtype(np.uint16): _capi.UINT16,
    np.dtype(np.int64): _capi.INT64,
}


def _triangles(a, vertex_count):
    a = np.asarray(a)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError("triangles must be an (F, 3) array, got shape %s" % (a.shape,))
    if a.dtype.kind not in "iu":
        raise ValueError("triangles must be an integer array, got dtype %s" % a.dtype)
    if a.dtype.newbyteorder("=") != a.dtype:  # not native: the same type, native order
        a = a.astype(a.dtype.newbyteorder("="))
    if a.dtype not in _INDEX_TYPES:
        if a.dtype == np.uint64:  # read by the library as int64: refuse what would wrap
            big = np.flatnonzero(a.ravel() > np.iinfo(np.int64).max)
            if big.size:
                i = int(big[0])
                raise SeamgenError("invalid mesh", "triangle %d, corner %d: vertex index %d is out of range "
                                   "(%d vertices)" % (i // 3, i % 3, int(a.ravel()[i]), vertex_count), 2)
            a = a.astype(np.int64)
        else:  # int8, int16, uint8
            a = a.astype(np.int32)
    a, stride = _rows(a, 3)
    return a, _INDEX_TYPES[a.dtype], stride


def _edge_ids(name, what, a, vertex_count):
    """(uint32 array, count) of an (K, 2) integer array of vertex id pairs."""
    if a is None:
        return None, 0
    a = np.asarray(a)
    if a.shape == (0,):  # [] for no edges
        return None, 0
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError("%s must be a (K, 2) array of vertex ids, got shape %s" % (name, a.shape))
    if a.shape[0] == 0:  # np.zeros((0, 2)) is float64: no edges all the same
        return None, 0
    if a.dtype.kind not in "iu":
        raise ValueError("%s must be an integer array, got dtype %s" % (name, a.dtype))
    bad = np.flatnonzero(((a < 0) | (a > 0xFFFFFFFF)).ravel())
    if bad.size:  # ids a uint32 cannot hold: refused as the library refuses any out-of-range id
        i = int(bad[0])
        raise SeamgenError("invalid argument", "%s %d: vertex %d is out of range (%d vertices)" %
                           (what, i // 2, int(a.ravel()[i]), vertex_count), 1)
    return np.ascontiguousarray(a, dtype=np.uint32), a.shape[0]


def _u32ptr(a):
    return None if a is None else a.ctypes.data_as(_capi.ctypes.POINTER(_capi.ctypes.c_uint32))


class _Callbacks:
    """progress / log callables as C function pointers; an exception raised
    in one is kept (progress then cancels) and raised after the call."""

    def __init__(self, progress, log):
        self.error = None
        self.progress = _capi.PROGRESS_FN(self._progress) if progress is not None else None
        self.log = _capi.LOG_FN(self._log) if log is not None else None
        self._progress_fn, self._log_fn = progress, log

    def _progress(self, user, stage, percent):
        if self.error is not None:
            return 0
        try:
            return 0 if self._progress_fn(_capi.STAGES.get(stage, str(stage)), percent) is False else 1
        except BaseException as e:  # noqa: B036 -- raised again after seamgen_cut returns
            self.error = e
            return 0

    def _log(self, user, level, message):
        if self.error is not None:
            return
        try:
            self._log_fn(_capi.LOG_LEVELS.get(level, str(level)), _capi.text(message))
        except BaseException as e:  # noqa: B036
            self.error = e


# ------------------------------------------------------------------- engine

class Engine:
    """A seamgen engine (a loaded model), reusable for any number of cuts and
    safe to share between threads. weights: a .sgw path, or None for the
    embedded default model; bf16_encoder=False gives the f32 reference
    numerics. Close it with close() or use it as a context manager."""

    def __init__(self, weights=None, bf16_encoder=True):
        self._handle = None
        self._users = 0
        self._closed = False
        self._lock = threading.Lock()
        L = _capi.lib()
        opts = _capi.filled(_capi.EngineOptions, L.seamgen_engine_options_init)
        path = None if weights is None else os.fsencode(weights)
        opts.weights_path = path
        opts.bf16_encoder = 1 if bf16_encoder else 0
        handle = _capi.ctypes.c_void_p()
        _capi.check(L.seamgen_engine_create_with(_capi.ctypes.byref(opts), _capi.ctypes.byref(handle)))
        self._handle = handle.value
        self._lib = L

    @property
    def summary(self):
        """One line: the model source and architecture."""
        h = self._acquire()
        try:
            return _capi.text(self._lib.seamgen_engine_summary(h))
        finally:
            self._release()

    @property
    def closed(self):
        return self._closed

    def close(self):
        """Destroys the engine (after any cut still running on it ends)."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            if self._users == 0:
                self._destroy()

    def _destroy(self):
        h, self._handle = self._handle, None
        if h:
            self._lib.seamgen_engine_destroy(h)

    def _acquire(self):
        with self._lock:
            if self._closed or not self._handle:
                raise ValueError("the seamgen engine is closed")
            self._users += 1
            return self._handle

    def _release(self):
        with self._lock:
            self._users -= 1
            if self._closed and self._users == 0:
                self._destroy()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            if getattr(self, "_handle", None):
                self._closed = True
                self._destroy()
        except Exception:
            pass

    def __repr__(self):
        if self._closed:
            return "<seamgen.Engine (closed)>"
        return "<seamgen.Engine %s>" % self.summary

    def cut(self, positions, triangles, *, uvs=None, seed=0, temperature=0.1, greedy=False, threads=0,
            keep_seams=None, forbid_seams=None, keep_sharp=0.0, keep_uv_seams=False, margin=0.005,
            max_patch_tris=2000, compute_metrics=True, seams=None, reuse_valid_uvs=False,
            weld_tolerance=None, area_tolerance=None, uv_tolerance=None, max_stretch=None,
            flatten_iterations=None, keep_holes=None, rotate_charts=None, merge_slivers=None, uv_scale=None,
            candidates=1, pack_splits=None, merge_tiny=None, straighten_strips=None, progress=None, log=None):
        """Cuts seams and builds a UV atlas; returns a Result.

        positions: (N, 3) float32/float64; triangles: (F, 3) integers (vertex
        ids, rows of positions); uvs: the mesh's own UVs, (F, 3, 2) per corner
        or (N, 2) per vertex (used by seams="uvs", keep_uv_seams and
        reuse_valid_uvs).
        seams: None or "model" (the model's seams, sampled with seed /
        temperature, or greedy), "uvs" (the seams of `uvs`), or a (K, 2) array
        of vertex id pairs (these seams; the atlas adds cuts where needed).
        keep_seams / forbid_seams: (K, 2) vertex id pairs always cut / never
        cut unless the atlas must (then listed in forced_edges).
        keep_sharp: degrees; edges sharper than this are kept seams (0 = off).
        keep_uv_seams: the seams of `uvs` are kept seams.
        candidates: best of K sampled seam sets per part (1 = off).
        threads: 0 = all cores. max_patch_tris: bigger parts are decoded in
        patches (0 = never divide).
        progress(stage, percent) -> False cancels (SeamgenError "cancelled");
        log(level, message) receives the library's log lines. Both may be
        called from the library's threads.
        The remaining keywords (None = the library's default) are the
        seamgen_options fields of the same name.

        Raises ValueError for arrays of the wrong shape or dtype, SeamgenError
        for what the library refuses (status and message)."""
        L = self._lib
        pos, pos_stride = _real_array("positions", positions, 3, "(N, 3)")
        nv = pos.shape[0]
        tri, index_type, tri_stride = _triangles(triangles, nv)
        nt = tri.shape[0]

        mesh = _capi.filled(_capi.Mesh, L.seamgen_mesh_init)
        mesh.positions = pos.ctypes.data
        mesh.position_type = _capi.FLOAT32 if pos.dtype == np.float32 else _capi.FLOAT64
        mesh.position_stride = pos_stride
        mesh.vertex_count = nv
        mesh.indices = tri.ctypes.data
        mesh.index_type = index_type
        mesh.triangle_stride = tri_stride
        mesh.triangle_count = nt
        uv = None
        if uvs is not None:
            u = np.asarray(uvs)
            if u.ndim == 3:
                if u.shape != (nt, 3, 2):
                    raise ValueError("per-corner uvs must be an (F, 3, 2) array with F = %d, got shape %s" %
                                     (nt, u.shape))
                uv, uv_stride = _real_array("uvs", u.reshape(3 * nt, 2), 2, "(F, 3, 2)")
                mesh.uv_layout = _capi.UV_PER_CORNER
            elif u.ndim == 2:
                if u.shape != (nv, 2):
                    raise ValueError("per-vertex uvs must be an (N, 2) array with N = %d, got shape %s" %
                                     (nv, u.shape))
                uv, uv_stride = _real_array("uvs", u, 2, "(N, 2)")
                mesh.uv_layout = _capi.UV_PER_VERTEX
            else:
                raise ValueError("uvs must be (F, 3, 2) per corner or (N, 2) per vertex, got shape %s" % (u.shape,))
            mesh.uvs = uv.ctypes.data
            mesh.uv_type = _capi.FLOAT32 if uv.dtype == np.float32 else _capi.FLOAT64
            mesh.uv_stride = uv_stride

        o = _capi.filled(_capi.Options, L.seamgen_options_init)
        seam_ids = None
        if seams is None or (isinstance(seams, str) and seams == "model"):
            o.seams = _capi.SEAMS_MODEL
        elif isinstance(seams, str):
            if seams != "uvs":
                raise ValueError('seams must be None, "model", "uvs" or a (K, 2) array, got %r' % seams)
            o.seams = _capi.SEAMS_INPUT_UVS
        else:
            seam_ids, n = _edge_ids("seams", "seam edge", seams, nv)
            o.seams = _capi.SEAMS_EDGES
            o.seam_edges, o.seam_edge_count = _u32ptr(seam_ids), n
        keep, n_keep = _edge_ids("keep_seams", "kept seam edge", keep_seams, nv)
        forbid, n_forbid = _edge_ids("forbid_seams", "forbidden seam edge", forbid_seams, nv)
        o.keep_seams, o.keep_seam_count = _u32ptr(keep), n_keep
        o.forbid_seams, o.forbid_seam_count = _u32ptr(forbid), n_forbid
        seed = int(seed)
        if not 0 <= seed < 2 ** 64:
            raise ValueError("seed must be in [0, 2**64), got %d" % seed)
        o.seed = seed
        o.temperature = float(temperature)
        o.greedy = 1 if greedy else 0
        o.threads = int(threads)
        o.keep_sharp_degrees = float(keep_sharp)
        o.keep_uv_seams = 1 if keep_uv_seams else 0
        o.margin = float(margin)
        o.max_patch_tris = int(max_patch_tris)
        o.candidates = int(candidates)
        o.compute_metrics = 1 if compute_metrics else 0
        o.reuse_valid_uvs = 1 if reuse_valid_uvs else 0
        for name, v in (("weld_tolerance", weld_tolerance), ("area_tolerance", area_tolerance),
                        ("uv_tolerance", uv_tolerance), ("max_stretch", max_stretch),
                        ("merge_slivers", merge_slivers), ("uv_scale", uv_scale)):
            if v is not None:
                setattr(o, name, float(v))
        for name, v in (("flatten_iterations", flatten_iterations), ("pack_splits", pack_splits),
                        ("merge_tiny", merge_tiny)):
            if v is not None:
                setattr(o, name, int(v))
        for name, v in (("keep_holes", keep_holes), ("rotate_charts", rotate_charts),
                        ("straighten_strips", straighten_strips)):
            if v is not None:
                setattr(o, name, 1 if v else 0)
        callbacks = _Callbacks(progress, log)
        if callbacks.progress is not None:
            o.progress = callbacks.progress
        if callbacks.log is not None:
            o.log = callbacks.log

        h = self._acquire()
        r = _capi.ctypes.c_void_p()
        try:
            status = L.seamgen_cut(h, _capi.ctypes.byref(mesh), _capi.ctypes.byref(o), _capi.ctypes.byref(r))
            if status != _capi.OK:
                err = SeamgenError(_capi.text(L.seamgen_status_string(status)) or "status %d" % status,
                                   _capi.text(L.seamgen_last_error()), status)
                if callbacks.error is not None:
                    raise callbacks.error from err
                raise err
        finally:
            self._release()
        try:
            if callbacks.error is not None:
                raise callbacks.error
            return _read_result(L, r.value, compute_metrics)
        finally:
            L.seamgen_result_destroy(r.value)


# --------------------------------------------------------------- module cut

_default_lock = threading.Lock()
_default_engine = None


def _shared_engine():
    global _default_engine
    with _default_lock:
        if _default_engine is None or _default_engine.closed:
            _default_engine = Engine()
        return _default_engine


def cut(positions, triangles, *, uvs=None, seed=0, temperature=0.1, greedy=False, threads=0, keep_seams=None,
        forbid_seams=None, keep_sharp=0.0, keep_uv_seams=False, margin=0.005, max_patch_tris=2000, weights=None,
        compute_metrics=True, **more):
    """Engine.cut with a shared engine of the embedded model (created once),
    or, with weights (a .sgw path), an engine of those weights made for this
    call. See Engine.cut for the arguments."""
    kw = dict(uvs=uvs, seed=seed, temperature=temperature, greedy=greedy, threads=threads, keep_seams=keep_seams,
              forbid_seams=forbid_seams, keep_sharp=keep_sharp, keep_uv_seams=keep_uv_seams, margin=margin,
              max_patch_tris=max_patch_tris, compute_metrics=compute_metrics, **more)
    if weights is None:
        return _shared_engine().cut(positions, triangles, **kw)
    with Engine(weights) as engine:
        return engine.cut(positions, triangles, **kw)
