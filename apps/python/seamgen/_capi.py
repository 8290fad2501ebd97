# seamgen's C API (seamgen/seamgen_c.h) through ctypes: the structs field
# for field as the header declares them, the function prototypes, and the
# search for libseamgen, done once at first use.

import ctypes
import ctypes.util
import glob
import os
import sysconfig
import threading


class SeamgenError(RuntimeError):
    """A seamgen failure. `status` names it as seamgen_status_string() does
    ("invalid argument", "invalid mesh", "i/o error", "format error",
    "cancelled", "internal error"), or is "library" when libseamgen cannot be
    loaded; `message` says what went wrong (seamgen_last_error()); `code` is
    the seamgen_status value (None for "library")."""

    def __init__(self, status, message, code=None):
        super().__init__(status, message)
        self.status = status
        self.message = message
        self.code = code

    def __str__(self):
        return "%s: %s" % (self.status, self.message)


# seamgen_status
OK = 0
ERROR_CANCELLED = 5
# seamgen_real_type
FLOAT32, FLOAT64 = 0, 1
# seamgen_index_type
UINT32, INT32, UINT16, INT64 = 0, 1, 2, 3
# seamgen_uv_layout
UV_NONE, UV_PER_VERTEX, UV_PER_CORNER = 0, 1, 2
# seamgen_seam_source
SEAMS_MODEL, SEAMS_INPUT_UVS, SEAMS_EDGES = 0, 1, 2

STAGES = {0: "prepare", 1: "seams", 2: "atlas", 3: "metrics", 4: "done"}
LOG_LEVELS = {0: "debug", 1: "info", 2: "warning"}

# typedef int (*seamgen_progress_fn)(void* user, seamgen_stage stage, double percent);
PROGRESS_FN = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_int, ctypes.c_double)
# typedef void (*seamgen_log_fn)(void* user, seamgen_log_level level, const char* message);
LOG_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p)

_u32p = ctypes.POINTER(ctypes.c_uint32)


class Mesh(ctypes.Structure):
    _fields_ = [
        ("positions", ctypes.c_void_p),
        ("position_type", ctypes.c_int),
        ("position_stride", ctypes.c_size_t),
        ("vertex_count", ctypes.c_size_t),
        ("indices", ctypes.c_void_p),
        ("index_type", ctypes.c_int),
        ("triangle_stride", ctypes.c_size_t),
        ("triangle_count", ctypes.c_size_t),
        ("uvs", ctypes.c_void_p),
        ("uv_type", ctypes.c_int),
        ("uv_stride", ctypes.c_size_t),
        ("uv_layout", ctypes.c_int),
    ]


class Options(ctypes.Structure):
    _fields_ = [
        ("seams", ctypes.c_int),
        ("seam_edges", _u32p),
        ("seam_edge_count", ctypes.c_size_t),
        ("reuse_valid_uvs", ctypes.c_int),
        ("seed", ctypes.c_uint64),
        ("temperature", ctypes.c_double),
        ("greedy", ctypes.c_int),
        ("threads", ctypes.c_int),
        ("weld_tolerance", ctypes.c_double),
        ("area_tolerance", ctypes.c_double),
        ("uv_tolerance", ctypes.c_double),
        ("margin", ctypes.c_double),
        ("max_stretch", ctypes.c_double),
        ("flatten_iterations", ctypes.c_int),
        ("keep_holes", ctypes.c_int),
        ("rotate_charts", ctypes.c_int),
        ("compute_metrics", ctypes.c_int),
        ("progress", PROGRESS_FN),
        ("progress_user", ctypes.c_void_p),
        ("log", LOG_FN),
        ("log_user", ctypes.c_void_p),
        ("max_patch_tris", ctypes.c_int),
        ("keep_seams", _u32p),
        ("keep_seam_count", ctypes.c_size_t),
        ("forbid_seams", _u32p),
        ("forbid_seam_count", ctypes.c_size_t),
        ("keep_sharp_degrees", ctypes.c_double),
        ("keep_uv_seams", ctypes.c_int),
        ("merge_slivers", ctypes.c_double),
        ("uv_scale", ctypes.c_double),
        ("candidates", ctypes.c_int),
        ("pack_splits", ctypes.c_int),
        ("merge_tiny", ctypes.c_int),
        ("straighten_strips", ctypes.c_int),
    ]


class EngineOptions(ctypes.Structure):
    _fields_ = [
        ("weights_path", ctypes.c_char_p),
        ("bf16_encoder", ctypes.c_int),
    ]


class Metrics(ctypes.Structure):
    _fields_ = [
        ("charts", ctypes.c_int),
        ("distortion", ctypes.c_double),
        ("angle_preservation", ctypes.c_double),
        ("compactness", ctypes.c_double),
        ("convexity", ctypes.c_double),
        ("seam_length_per_sqrt_area", ctypes.c_double),
        ("jaggedness", ctypes.c_double),
        ("utilisation", ctypes.c_double),
        ("faces_without_uv", ctypes.c_int),
        ("zero_area_uv", ctypes.c_int),
        ("flipped", ctypes.c_int),
        ("overlap_pairs", ctypes.c_int),
        ("non_disk_charts", ctypes.c_int),
        ("valid", ctypes.c_int),
    ]


class Repairs(ctypes.Structure):
    _fields_ = [
        ("unreferenced_vertices", ctypes.c_size_t),
        ("welded_vertices", ctypes.c_size_t),
        ("degenerate_triangles", ctypes.c_size_t),
        ("duplicate_triangles", ctypes.c_size_t),
        ("double_sided_triangles", ctypes.c_size_t),
        ("flipped_triangles", ctypes.c_size_t),
        ("nonmanifold_edges", ctypes.c_size_t),
        ("split_vertices", ctypes.c_size_t),
        ("triangles", ctypes.c_size_t),
    ]


_engine_p = ctypes.c_void_p  # seamgen_engine* (opaque)
_result_p = ctypes.c_void_p  # seamgen_result* (opaque)
_sizep = ctypes.POINTER(ctypes.c_size_t)

# name: (restype, argtypes)
_PROTOTYPES = {
    "seamgen_version": (ctypes.c_char_p, []),
    "seamgen_status_string": (ctypes.c_char_p, [ctypes.c_int]),
    "seamgen_stage_string": (ctypes.c_char_p, [ctypes.c_int]),
    "seamgen_last_error": (ctypes.c_char_p, []),
    "seamgen_mesh_init": (None, [ctypes.POINTER(Mesh)]),
    "seamgen_options_init": (None, [ctypes.POINTER(Options)]),
    "seamgen_engine_options_init": (None, [ctypes.POINTER(EngineOptions)]),
    "seamgen_engine_create": (ctypes.c_int, [ctypes.c_char_p, ctypes.POINTER(_engine_p)]),
    "seamgen_engine_create_with": (ctypes.c_int, [ctypes.POINTER(EngineOptions), ctypes.POINTER(_engine_p)]),
    "seamgen_engine_summary": (ctypes.c_char_p, [_engine_p]),
    "seamgen_engine_destroy": (None, [_engine_p]),
    "seamgen_cut": (ctypes.c_int, [_engine_p, ctypes.POINTER(Mesh), ctypes.POINTER(Options),
                                   ctypes.POINTER(_result_p)]),
    "seamgen_result_destroy": (None, [_result_p]),
    "seamgen_result_triangle_count": (ctypes.c_size_t, [_result_p]),
    "seamgen_result_corner_uvs": (ctypes.POINTER(ctypes.c_double), [_result_p]),
    "seamgen_result_triangle_charts": (ctypes.POINTER(ctypes.c_int32), [_result_p]),
    "seamgen_result_chart_count": (ctypes.c_int, [_result_p]),
    "seamgen_result_seam_edges": (_u32p, [_result_p, _sizep]),
    "seamgen_result_corner_edge_seams": (ctypes.POINTER(ctypes.c_uint8), [_result_p]),
    "seamgen_result_source_seam_edges": (_u32p, [_result_p, _sizep]),
    "seamgen_result_reused_input_uvs": (ctypes.c_int, [_result_p]),
    "seamgen_result_metrics": (None, [_result_p, ctypes.POINTER(Metrics)]),
    "seamgen_result_repairs": (None, [_result_p, ctypes.POINTER(Repairs)]),
    "seamgen_result_components": (ctypes.c_int, [_result_p]),
    "seamgen_result_added_edges": (ctypes.c_int, [_result_p]),
    "seamgen_result_forced_edges": (_u32p, [_result_p, _sizep]),
    "seamgen_result_seconds": (ctypes.c_double, [_result_p]),
}

_NAMES = ("libseamgen.so.0", "libseamgen.so")


def _candidates():
    """Library paths to try, in order, after SEAMGEN_LIBRARY: beside the
    package, then <prefix>/lib/<multiarch> and <prefix>/lib of an installed
    layout (<prefix>/lib/python3/dist-packages/seamgen/)."""
    here = os.path.dirname(os.path.abspath(__file__))
    libdir = os.path.normpath(os.path.join(here, os.pardir, os.pardir, os.pardir))
    dirs = [here]
    if os.path.basename(libdir).startswith("lib"):  # <prefix>/lib[64]/python3*/{dist,site}-packages/seamgen
        multiarch = sysconfig.get_config_var("MULTIARCH")
        if multiarch:
            dirs.append(os.path.join(libdir, multiarch))
        dirs.append(libdir)
        dirs.extend(sorted(glob.glob(os.path.join(libdir, "*-linux-*"))))
    seen, out = set(), []
    for d in dirs:
        if d in seen:
            continue
        seen.add(d)
        names = [os.path.join(d, n) for n in _NAMES]
        names += sorted(glob.glob(os.path.join(d, "libseamgen.so.*")), reverse=True)
        out.extend(p for p in names if os.path.isfile(p))
    return out


def _open(path):
    lib = ctypes.CDLL(path)
    for name, (restype, argtypes) in _PROTOTYPES.items():
        try:
            fn = getattr(lib, name)
        except AttributeError:
            raise SeamgenError("library", "%s has no %s: not a matching libseamgen" % (path, name))
        fn.restype = restype
        fn.argtypes = argtypes
    _check_layout(lib, path)
    return lib


def _check_layout(lib, path):
    """The *_init functions run on a pattern-filled buffer must write every
    field declared here and nothing past the struct (see filled)."""
    for struct, init in ((Mesh, lib.seamgen_mesh_init), (Options, lib.seamgen_options_init),
                         (EngineOptions, lib.seamgen_engine_options_init)):
        filled(struct, init, path)


_PATTERN = 0xA5


def filled(struct, call, where="libseamgen"):
    """A `struct` that call(pointer) fills, checked against this module's
    layout: call gets a buffer twice the struct's size filled with a pattern;
    a field left all pattern, or a byte past the struct written, means the
    library's struct differs from the one declared here (SeamgenError)."""
    size = ctypes.sizeof(struct)
    buf = (ctypes.c_ubyte * (2 * size))()
    ctypes.memset(buf, _PATTERN, 2 * size)
    call(ctypes.cast(buf, ctypes.POINTER(struct)))
    raw = bytes(buf)
    name = "seamgen_" + _C_NAMES[struct]
    if raw[size:] != bytes([_PATTERN]) * size:
        raise SeamgenError("library", "%s writes past the end of %s as this package declares it: the library and "
                           "the package do not match" % (where, name))
    for field, _ in struct._fields_:
        d = getattr(struct, field)
        if raw[d.offset:d.offset + d.size] == bytes([_PATTERN]) * d.size:
            raise SeamgenError("library", "%s does not fill %s.%s as this package declares it: the library and "
                               "the package do not match" % (where, name, field))
    return struct.from_buffer_copy(raw[:size])


_C_NAMES = {Mesh: "mesh", Options: "options", EngineOptions: "engine_options", Metrics: "metrics",
            Repairs: "repairs"}


_lock = threading.Lock()
_lib = None
_lib_path = None


def lib():
    """The loaded libseamgen (loaded on the first call)."""
    global _lib, _lib_path
    if _lib is not None:
        return _lib
    with _lock:
        if _lib is not None:
            return _lib
        env = os.environ.get("SEAMGEN_LIBRARY")
        tried = []
        if env:
            if not os.path.isfile(env):
                raise SeamgenError("library", "SEAMGEN_LIBRARY=%s: no such file" % env)
            try:
                loaded = _open(env)
            except OSError as e:
                raise SeamgenError("library", "SEAMGEN_LIBRARY=%s cannot be loaded: %s" % (env, e))
            _lib, _lib_path = loaded, env
            return _lib
        paths = _candidates()
        found = ctypes.util.find_library("seamgen")
        if found:
            paths.append(found)
        paths.append("libseamgen.so.0")
        for p in paths:
            try:
                loaded = _open(p)
            except (OSError, SeamgenError) as e:
                tried.append("%s (%s)" % (p, e))
                continue
            _lib, _lib_path = loaded, p
            return _lib
        raise SeamgenError("library", "libseamgen not found: set SEAMGEN_LIBRARY to the path of libseamgen.so, "
                           "or install it beside this package or on the loader's path; tried " +
                           "; ".join(tried))


def library_path():
    """The path (or name) of the libseamgen that was loaded; loads it."""
    lib()
    return _lib_path


def text(b):
    return b.decode("utf-8", "replace") if b else ""


def check(status):
    """Raises SeamgenError for a non-zero seamgen_status, with the calling
    thread's seamgen_last_error()."""
    if status != OK:
        L = lib()
        raise SeamgenError(text(L.seamgen_status_string(status)) or "status %d" % status,
                           text(L.seamgen_last_error()), status)
