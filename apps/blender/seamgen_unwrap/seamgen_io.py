# seamgen for Blender: everything that does not need bpy — writing the OBJ
# seamgen reads, running `seamgen cut`, reading its OBJ and seams JSON back
# and lining the output faces up with the mesh's polygons.
#
# Vertex ids: the OBJ's `v` lines are the mesh's vertices in Blender's order,
# so a 0-based id in seamgen's JSON is a Blender vertex index. seamgen welds
# coincident vertices and names a welded vertex by its lowest id; the add-on
# runs seamgen with `--weld-tolerance 0` (exact duplicates only) and
# reproduces that weld here (weld_representatives), so every seam edge maps
# to Blender edges exactly.

import json
import os
import shutil
import signal
import subprocess
import tempfile


class SeamgenError(Exception):
    """A failure to report to the user as one line (never a traceback)."""


# ---------------------------------------------------------------- the binary

def find_binary(configured_path):
    """The seamgen executable: the configured path when set, else PATH."""
    if configured_path:
        path = os.path.abspath(os.path.expanduser(configured_path))
        if not os.path.isfile(path):
            raise SeamgenError("seamgen binary not found: %s (set it in the add-on preferences)" % path)
        if not os.access(path, os.X_OK):
            raise SeamgenError("seamgen binary is not executable: %s" % path)
        return path
    found = shutil.which("seamgen")
    if not found:
        raise SeamgenError("seamgen binary not found on PATH; set its path in the add-on preferences")
    return found


_help_cache = {}


def cut_help(binary, timeout=30.0):
    """The text of `seamgen cut --help` (cached per binary file version)."""
    try:
        st = os.stat(binary)
        key = (binary, st.st_mtime_ns, st.st_size)
    except OSError:
        key = (binary, None, None)
    if key in _help_cache:
        return _help_cache[key]
    try:
        proc = subprocess.run([binary, "cut", "--help"], stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise SeamgenError("seamgen cut --help did not answer within %g s: %s" % (timeout, binary))
    except OSError as e:
        raise SeamgenError("cannot run seamgen (%s): %s" % (binary, e.strerror or e))
    text = proc.stdout.decode("utf-8", "replace")
    _help_cache[key] = text
    return text


def supports(binary, flag, timeout=30.0):
    """Whether `seamgen cut` of this binary has the option `flag`."""
    text = cut_help(binary, timeout)
    return any(tok.split("=")[0].strip(",") == flag for tok in text.replace(",", " ").split())


def _one_line(stderr_bytes, returncode):
    lines = [l.strip() for l in stderr_bytes.decode("utf-8", "replace").splitlines() if l.strip()]
    if not lines:
        return "seamgen exited with code %d" % returncode
    # seamgen's errors are one line; if there is more, the last line says why.
    return lines[-1]


def run_seamgen(args, timeout):
    """Runs seamgen (no shell). Raises SeamgenError with seamgen's stderr line.

    The child runs in its own process group, so a timeout ends it and
    anything it started."""
    posix = hasattr(os, "killpg")
    try:
        proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                start_new_session=posix)
    except OSError as e:
        raise SeamgenError("cannot run seamgen (%s): %s" % (args[0], e.strerror or e))
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        _kill(proc, posix)
        raise SeamgenError("seamgen did not finish within %g s (raise the timeout in the add-on preferences)"
                           % timeout)
    except BaseException:
        _kill(proc, posix)
        raise
    if proc.returncode != 0:
        raise SeamgenError(_one_line(err, proc.returncode))
    return subprocess.CompletedProcess(args, proc.returncode, out, err)


def _kill(proc, posix):
    try:
        if posix:
            os.killpg(proc.pid, signal.SIGKILL)
        else:
            proc.kill()
    except OSError:
        pass
    proc.communicate()


# ------------------------------------------------------------- mesh → OBJ

def obj_text(positions, polygons):
    """OBJ text: one `v` per position (in order), one `f` per polygon (in order).

    positions: sequence of (x, y, z) floats; polygons: sequence of vertex-index
    sequences (0-based). Coordinates are written with repr(), which round-trips
    exactly, so equal text means equal value for seamgen's exact weld.
    """
    out = ["# mesh for seamgen, written by the seamgen Blender add-on\n"]
    vlines = []
    for p in positions:
        line = "v %r %r %r\n" % (float(p[0]), float(p[1]), float(p[2]))
        vlines.append(line)
    out.extend(vlines)
    for poly in polygons:
        out.append("f " + " ".join(str(i + 1) for i in poly) + "\n")
    return "".join(out), vlines


def weld_representatives(vlines, polygons):
    """Per vertex, the id seamgen names it by after an exact weld (weld
    tolerance 0): the lowest id of a vertex used by a face at the same
    position. Vertices no face uses map to themselves."""
    used = [False] * len(vlines)
    for poly in polygons:
        for i in poly:
            used[i] = True
    first = {}
    rep = list(range(len(vlines)))
    for i, line in enumerate(vlines):
        if not used[i]:
            continue
        rep[i] = first.setdefault(line, i)
    return rep


def edges_json(edges):
    """seams JSON ({"seam_edges": [[a, b], ...]}) for a list of (a, b)."""
    return json.dumps({"seam_edges": [[int(a), int(b)] for a, b in edges]})


# ------------------------------------------------------------- OBJ → UVs

def _index(tok, count):
    i = int(tok)
    if i > 0:
        return i - 1
    if i < 0:
        return count + i
    raise ValueError("index 0")


def parse_obj_uvs(text):
    """(uvs, faces) of an OBJ: uvs a list of (u, v); faces a list of
    (vertex ids, uv ids), 0-based, one per `f` line in file order."""
    uvs = []
    faces = []
    nv = 0
    for lineno, raw in enumerate(text.splitlines(), 1):
        parts = raw.split()
        if not parts:
            continue
        tag = parts[0]
        try:
            if tag == "v":
                nv += 1
            elif tag == "vt":
                uvs.append((float(parts[1]), float(parts[2])))
            elif tag == "f":
                vids, tids = [], []
                for corner in parts[1:]:
                    fields = corner.split("/")
                    vids.append(_index(fields[0], nv))
                    if len(fields) < 2 or not fields[1]:
                        raise ValueError("a corner without a texture coordinate")
                    tids.append(_index(fields[1], len(uvs)))
                faces.append((vids, tids))
        except (ValueError, IndexError) as e:
            raise SeamgenError("seamgen's output OBJ, line %d: cannot read %r (%s)" % (lineno, raw[:60], e))
    for vids, tids in faces:
        for t in tids:
            if not 0 <= t < len(uvs):
                raise SeamgenError("seamgen's output OBJ names texture coordinate %d of %d" % (t + 1, len(uvs)))
    return uvs, faces


def line_up_faces(polygons, out_faces):
    """Maps seamgen's output faces to the input polygons.

    seamgen writes every input face, in order, with the same vertex ids; a
    polygon a seam runs through is written as its triangles, in its place.
    Returns a list, per polygon, of ('poly', uv ids per corner) or
    ('split', [(vertex ids, uv ids) per triangle]). Raises SeamgenError when
    the output does not line up.
    """
    result = []
    j = 0
    n_out = len(out_faces)
    for p, poly in enumerate(polygons):
        poly = list(poly)
        if j >= n_out:
            raise SeamgenError("seamgen's output has %d faces, the mesh %d polygons" % (n_out, len(polygons)))
        vids, tids = out_faces[j]
        if vids == poly:
            result.append(("poly", tids))
            j += 1
            continue
        # A split polygon: its triangles follow, each on the polygon's vertices.
        members = set(poly)
        next_poly = list(polygons[p + 1]) if p + 1 < len(polygons) else None
        tris = []
        while (j < n_out and len(tris) < max(1, len(poly) - 2) and len(out_faces[j][0]) == 3
               and set(out_faces[j][0]) <= members and not (out_faces[j][0] == next_poly and tris)):
            tris.append(out_faces[j])
            j += 1
        if len(poly) <= 3 or not tris:
            raise SeamgenError("seamgen's output face %d does not match polygon %d of the mesh" % (j + 1, p))
        result.append(("split", tris))
    if j != n_out:
        raise SeamgenError("seamgen's output has %d faces, more than the mesh's %d polygons" % (n_out, len(polygons)))
    return result


# ------------------------------------------------------------- one cut

class CutResult:
    def __init__(self, uvs, faces, seam_edges, report):
        self.uvs = uvs                # [(u, v)]
        self.faces = faces            # line_up_faces() result, per polygon
        self.seam_edges = seam_edges  # set of (a, b), a < b, seamgen's (welded) ids
        self.report = report          # seamgen's --report JSON (dict), or {}


def cut(binary, positions, polygons, keep_edges=None, forbid_edges=None, keep_sharp_deg=0.0, seed=0,
        timeout=120.0, workdir=None, merge_slivers=0.0, merge_tiny=1, candidates=1, straighten_strips=True):
    """Runs `seamgen cut` on one mesh and reads its results back.

    keep_edges / forbid_edges: lists of (a, b) vertex ids or None; a flag is
    passed only when its list is non-empty (keep_sharp_deg and merge_slivers only when > 0,
    merge_tiny only when not seamgen's default 1, candidates only when > 1,
    straighten_strips only when off),
    after checking that the binary has it.
    """
    text, vlines = obj_text(positions, polygons)
    tmp = tempfile.mkdtemp(prefix="seamgen_blender_", dir=workdir)
    try:
        src = os.path.join(tmp, "mesh.obj")
        out = os.path.join(tmp, "mesh_uv.obj")
        seams = os.path.join(tmp, "seams.json")
        report = os.path.join(tmp, "report.json")
        with open(src, "w", encoding="ascii") as f:
            f.write(text)
        args = [binary, "cut", src, "-o", out, "--seams", seams, "--report", report,
                "--seed", str(int(seed)), "--weld-tolerance", "0", "-q"]
        wanted = []
        if keep_edges:
            path = os.path.join(tmp, "keep.json")
            with open(path, "w", encoding="ascii") as f:
                f.write(edges_json(keep_edges))
            wanted.append(("--keep-seams", path, "Keep Seams / Cut Sharp Edges"))
        if forbid_edges:
            path = os.path.join(tmp, "forbid.json")
            with open(path, "w", encoding="ascii") as f:
                f.write(edges_json(forbid_edges))
            wanted.append(("--forbid-seams", path, "Forbid Cuts (seamgen_forbid)"))
        if keep_sharp_deg and keep_sharp_deg > 0:
            wanted.append(("--keep-sharp", "%.6g" % keep_sharp_deg, "Keep Sharp Angle"))
        if merge_slivers and merge_slivers > 0:
            wanted.append(("--merge-slivers", "%.6g" % merge_slivers, "Merge Slivers"))
        if merge_tiny is not None and int(merge_tiny) != 1:
            wanted.append(("--merge-tiny", str(int(merge_tiny)), "Merge Tiny"))
        if candidates and int(candidates) > 1:
            wanted.append(("--candidates", str(int(candidates)), "Candidates"))
        if not straighten_strips:
            wanted.append(("--straighten-strips", "0", "Straighten Strips"))
        for flag, value, option in wanted:
            if not supports(binary, flag, timeout):
                raise SeamgenError("this seamgen (%s) has no %s option: update seamgen or turn off '%s'"
                                   % (binary, flag, option))
            args += [flag, value]
        run_seamgen(args, timeout)
        try:
            with open(out, encoding="utf-8") as f:
                uvs, out_faces = parse_obj_uvs(f.read())
            with open(seams, encoding="utf-8") as f:
                seam_json = json.load(f)
            rep_json = {}
            if os.path.exists(report):
                with open(report, encoding="utf-8") as f:
                    rep_json = json.load(f)
        except (OSError, ValueError) as e:
            raise SeamgenError("cannot read seamgen's output: %s" % e)
        nv = len(positions)
        seam_edges = set()
        for e in seam_json.get("seam_edges", []):
            a, b = int(e[0]), int(e[1])
            if not (0 <= a < nv and 0 <= b < nv):
                raise SeamgenError("seamgen's seams name vertex %d of %d" % (max(a, b), nv))
            seam_edges.add((min(a, b), max(a, b)))
        faces = line_up_faces(polygons, out_faces)
        return CutResult(uvs, faces, seam_edges, rep_json), weld_representatives(vlines, polygons)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
