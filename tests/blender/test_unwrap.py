# The seamgen Blender add-on (apps/blender/seamgen_unwrap), run by Blender
# headless:
#
#   blender -b --factory-startup -noaudio --python tests/blender/test_unwrap.py \
#       -- --seamgen build/seamgen --addon-dir apps/blender
#
# Loads the add-on from the repository, makes meshes (cube, cylinder, UV
# sphere, torus; the bundled capsule and the polygon test prop through
# Blender's OBJ importer when it has one) and unwraps them, in Object Mode
# and in Edit Mode. Checks: every face corner has a UV in [0,1]; use_seam is
# exactly the seam_edges of the seams JSON seamgen wrote; the UVs Blender
# holds, exported to OBJ, are a valid atlas by `seamgen eval` and have
# exactly those seams by `seamgen seams`; errors (bad binary path, a failing
# binary, a timeout, nothing selected) are operator reports, not tracebacks;
# and, checked last, the seamgen cut options the add-on passes on
# (--keep-seams: marked seams stay seams, sharp edges become seams;
# --forbid-seams; --keep-sharp): a binary without them fails this test.
#
# Exit status 0 when every check passes, 1 otherwise.

import argparse
import json
import math
import os
import shutil
import stat
import subprocess
import sys
import tempfile
import time
import traceback

import bpy

FAILURES = []
WORK = tempfile.mkdtemp(prefix="seamgen_blender_test_")


def check(cond, what):
    if cond:
        print("  ok   %s" % what)
    else:
        print("  FAIL %s" % what)
        FAILURES.append(what)
    return cond


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="test_unwrap.py")
    ap.add_argument("--seamgen", required=True, help="the seamgen binary")
    ap.add_argument("--addon-dir", required=True, help="folder holding seamgen_unwrap/")
    return ap.parse_args(argv)


# ------------------------------------------------------------------ set-up

def load_addon(addon_dir):
    import addon_utils
    sys.path.insert(0, os.path.abspath(addon_dir))
    mod = addon_utils.enable("seamgen_unwrap", default_set=True, handle_error=None)
    if mod is None or "seamgen_unwrap" not in bpy.context.preferences.addons:
        raise RuntimeError("the add-on seamgen_unwrap did not enable from %s" % addon_dir)
    if not hasattr(bpy.ops.seamgen, "unwrap"):
        raise RuntimeError("bpy.ops.seamgen.unwrap is not registered")
    return mod


def prefs():
    return bpy.context.preferences.addons["seamgen_unwrap"].preferences


REPORTS = {}  # seamgen's --report JSON per run (by its argument list)


def runs_report(args):
    return REPORTS.get(tuple(args), {})


class SeamsCapture:
    """Keeps a copy of every seams JSON and report seamgen writes (the add-on
    deletes its temporary files), wrapping the add-on's subprocess call."""

    def __init__(self):
        from seamgen_unwrap import seamgen_io
        self.io = seamgen_io
        self.orig = seamgen_io.run_seamgen
        self.runs = []  # (args, seams JSON dict)
        seamgen_io.run_seamgen = self._run

    def _run(self, args, timeout):
        proc = self.orig(args, timeout)
        seams = None
        if "--seams" in args:
            with open(args[args.index("--seams") + 1], encoding="utf-8") as f:
                seams = json.load(f)
        if "--report" in args:
            with open(args[args.index("--report") + 1], encoding="utf-8") as f:
                REPORTS[tuple(args)] = json.load(f)
        self.runs.append((list(args), seams))
        return proc

    def take(self):
        runs, self.runs = self.runs, []
        return runs


def clear_scene():
    if bpy.context.object is not None and bpy.context.object.mode != 'OBJECT':
        bpy.ops.object.mode_set(mode='OBJECT')
    bpy.ops.object.select_all(action='SELECT')
    bpy.ops.object.delete()


def select_only(objs):
    bpy.ops.object.select_all(action='DESELECT')
    for o in objs:
        o.select_set(True)
    bpy.context.view_layer.objects.active = objs[0] if objs else None


def import_obj(path):
    """The OBJ through Blender's importer (3.4: wm.obj_import or the
    io_scene_obj add-on), or None when neither is there."""
    before = set(bpy.data.objects)
    try:
        if hasattr(bpy.ops.wm, "obj_import"):
            bpy.ops.wm.obj_import(filepath=path)
        else:
            bpy.ops.import_scene.obj(filepath=path)
    except (AttributeError, RuntimeError) as e:
        print("  (no OBJ importer: %s)" % e)
        return None
    new = [o for o in bpy.data.objects if o not in before and o.type == 'MESH']
    return new[0] if new else None


def make_meshes():
    objs = []
    bpy.ops.mesh.primitive_cube_add(location=(0, 0, 0))
    objs.append(bpy.context.object)
    bpy.ops.mesh.primitive_cylinder_add(location=(3, 0, 0))
    objs.append(bpy.context.object)
    bpy.ops.mesh.primitive_uv_sphere_add(location=(6, 0, 0))
    objs.append(bpy.context.object)
    bpy.ops.mesh.primitive_torus_add(location=(9, 0, 0))
    objs.append(bpy.context.object)
    # A non-uniform scale: the add-on writes the scaled shape.
    objs[1].scale = (1.0, 1.0, 2.5)
    root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
    for rel in ("apps/examples/capsule.obj", "tests/data/polygons/polygons.obj"):
        o = import_obj(os.path.join(root, rel))
        if check(o is not None, "imported %s" % rel):
            objs.append(o)
    return objs


# ------------------------------------------------------------------ checks

def weld_reps(me):
    """seamgen's exact weld (the add-on runs --weld-tolerance 0): per vertex
    the lowest id of a face-used vertex at the same position."""
    used = set(i for p in me.polygons for i in p.vertices)
    first, rep = {}, list(range(len(me.vertices)))
    for v in me.vertices:
        if v.index in used:
            rep[v.index] = first.setdefault(tuple(v.co), v.index)
    return rep


def seam_keys(me):
    rep = weld_reps(me)
    face_edges = set(k for p in me.polygons for k in p.edge_keys)
    out = set()
    for e in me.edges:
        if e.use_seam and e.key in face_edges:
            a, b = rep[e.vertices[0]], rep[e.vertices[1]]
            out.add((min(a, b), max(a, b)))
    return out


def json_keys(seams):
    return set((min(a, b), max(a, b)) for a, b in seams["seam_edges"])


def write_uv_obj(obj, path):
    """The object's active UVs, one `vt` per face corner, as OBJ (local
    coordinates, Blender's vertex and face order)."""
    me = obj.data
    uv = me.uv_layers.active.data
    lines = ["v %r %r %r\n" % tuple(v.co) for v in me.vertices]
    lines += ["vt %r %r\n" % tuple(uv[i].uv) for i in range(len(me.loops))]
    for p in me.polygons:
        lines.append("f " + " ".join("%d/%d" % (me.loops[i].vertex_index + 1, i + 1) for i in p.loop_indices) + "\n")
    with open(path, "w") as f:
        f.write("".join(lines))


def export_with_blender(obj, path):
    """Blender's own OBJ exporter on this object alone (UVs only), or False."""
    select_only([obj])
    try:
        if hasattr(bpy.ops.wm, "obj_export"):
            bpy.ops.wm.obj_export(filepath=path, export_selected_objects=True, export_uv=True,
                                  export_normals=False, export_materials=False, apply_modifiers=False)
        else:
            bpy.ops.export_scene.obj(filepath=path, use_selection=True, use_uvs=True, use_normals=False,
                                     use_materials=False, use_mesh_modifiers=False)
    except (AttributeError, RuntimeError) as e:
        print("  (no OBJ exporter: %s)" % e)
        return False
    return os.path.exists(path)


def run(seamgen, *args):
    return subprocess.run([seamgen] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          universal_newlines=True, timeout=300)


def check_eval(seamgen, path, label):
    r = run(seamgen, "eval", path, "--json")
    if not check(r.returncode == 0, "%s: seamgen eval exits 0 (%s)" % (label, r.stderr.strip())):
        return
    ev = json.loads(r.stdout)
    val = ev["metrics"]["validity"]
    check(val["valid"] and ev["input_faces_without_uv"] == 0,
          "%s: seamgen eval says valid atlas (%s)" % (label, json.dumps(val, sort_keys=True)))


def check_object(seamgen, obj, seams_json, label):
    me = obj.data
    uvl = me.uv_layers.active
    bad = [i for i, d in enumerate(uvl.data)
           if not (math.isfinite(d.uv[0]) and math.isfinite(d.uv[1])
                   and 0.0 <= d.uv[0] <= 1.0 and 0.0 <= d.uv[1] <= 1.0)]
    check(len(uvl.data) == len(me.loops) and not bad,
          "%s: all %d face corners have a UV in [0,1] (%d outside)" % (label, len(me.loops), len(bad)))
    marked, wanted = seam_keys(me), json_keys(seams_json)
    check(marked == wanted, "%s: use_seam marks = seams JSON (%d marked, %d in JSON, %d only marked, %d only JSON)"
          % (label, len(marked), len(wanted), len(marked - wanted), len(wanted - marked)))
    # The UVs Blender holds, written by us: a valid atlas whose seams are the marks.
    own = os.path.join(WORK, "%s_own.obj" % label)
    write_uv_obj(obj, own)
    check_eval(seamgen, own, label + " (own OBJ)")
    r = run(seamgen, "seams", own, "--weld-tolerance", "0")
    if check(r.returncode == 0, "%s: seamgen seams exits 0 (%s)" % (label, r.stderr.strip())):
        uv_seams = json_keys(json.loads(r.stdout))
        check(uv_seams == marked, "%s: seams of the UVs = use_seam marks (%d vs %d)"
              % (label, len(uv_seams), len(marked)))
    # ... and by Blender's exporter.
    exp = os.path.join(WORK, "%s_blender.obj" % label)
    if export_with_blender(obj, exp):
        check_eval(seamgen, exp, label + " (Blender's OBJ export)")


def expect_report(substring, label, **op_args):
    """Runs the operator expecting an error report containing substring."""
    try:
        result = bpy.ops.seamgen.unwrap(**op_args)
    except RuntimeError as e:
        msg = str(e)
        check("Traceback" not in msg and substring in msg,
              "%s: an error report mentioning %r, no traceback (%r)" % (label, substring, msg.strip()))
        return
    check(False, "%s: expected an error report, got %s" % (label, result))


def fake_binary(name, body):
    path = os.path.join(WORK, name)
    with open(path, "w") as f:
        f.write("#!/bin/sh\n" + body + "\n")
    os.chmod(path, os.stat(path).st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
    return path


# ------------------------------------------------------------------ cases

def case_object_mode(seamgen, cap):
    print("Object Mode, one object at a time")
    clear_scene()
    objs = make_meshes()
    for o in objs:
        select_only([o])
        t = time.time()
        res = bpy.ops.seamgen.unwrap(seed=1)
        runs = cap.take()
        if not check(res == {'FINISHED'} and len(runs) == 1, "%s: unwrap finished (%.2f s)" % (o.name, time.time() - t)):
            continue
        args, seams = runs[0]
        check("--keep-seams" not in args and "--forbid-seams" not in args and "--keep-sharp" not in args,
              "%s: no keep/forbid flags when nothing asks for them" % o.name)
        check_object(seamgen, o, seams, o.name)

    print("Object Mode, all objects at once")
    select_only(objs)
    res = bpy.ops.seamgen.unwrap(seed=2, keep_seams=False, uv_map="seamgen_all")
    runs = cap.take()
    check(res == {'FINISHED'} and len(runs) == len(objs), "all %d objects unwrapped in one call" % len(objs))
    for o in objs:
        check(o.data.uv_layers.active.name == "seamgen_all", "%s: new UV map 'seamgen_all' is active" % o.name)


def case_edit_mode(seamgen, cap):
    print("Edit Mode")
    clear_scene()
    bpy.ops.mesh.primitive_cube_add()
    cube = bpy.context.object
    bpy.ops.mesh.primitive_uv_sphere_add(location=(3, 0, 0), segments=16, ring_count=8)
    sphere = bpy.context.object
    select_only([cube, sphere])
    bpy.ops.object.mode_set(mode='EDIT')
    res = bpy.ops.seamgen.unwrap(uv_map="seamgen")
    runs = cap.take()
    check(res == {'FINISHED'} and len(runs) == 2, "Edit Mode unwrap of two objects finished")
    check(bpy.context.mode == 'EDIT_MESH', "still in Edit Mode afterwards (%s)" % bpy.context.mode)
    bpy.ops.object.mode_set(mode='OBJECT')
    for o, (args, seams) in zip([cube, sphere], runs):
        check("seamgen" in o.data.uv_layers and o.data.uv_layers.active.name == "seamgen",
              "%s: UV map 'seamgen' created and active" % o.name)
        check_object(seamgen, o, seams, o.name + "_edit")


def select_edges(me, indices):
    """Object Mode: exactly these edges (and their vertices) selected."""
    for v in me.vertices:
        v.select = False
    for e in me.edges:
        e.select = False
    for p in me.polygons:
        p.select = False
    for i in indices:
        me.edges[i].select = True
        for v in me.edges[i].vertices:
            me.vertices[v].select = True


def forbid_values(me):
    attr = me.attributes.get("seamgen_forbid")
    if attr is None:
        return None
    return [d.value for d in attr.data]


def case_menus_and_forbid_marks(seamgen, cap):
    print("Menus; Forbid / Allow seamgen Cuts")
    import seamgen_unwrap
    uv_draw = bpy.types.VIEW3D_MT_uv_map._dyn_ui_initialize()
    obj_draw = bpy.types.VIEW3D_MT_object._dyn_ui_initialize()
    check(seamgen_unwrap._menu_uv in uv_draw, "Unwrap (seamgen) is in the Edit Mode UV menu (VIEW3D_MT_uv_map)")
    check(seamgen_unwrap._menu_object in obj_draw, "Unwrap (seamgen) is in the Object menu (VIEW3D_MT_object)")
    clear_scene()
    bpy.ops.mesh.primitive_cube_add()
    cube = bpy.context.object
    me = cube.data
    # Two edges whose four vertices span no third edge (Edit Mode would
    # select that one too).
    a = me.edges[0]
    b = next(e for e in me.edges
             if not set(e.vertices) & set(a.vertices)
             and sum(set(x.vertices) <= set(a.vertices) | set(e.vertices) for x in me.edges) == 2)
    pair = sorted([a.index, b.index])
    select_edges(me, pair)
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_mode(type='EDGE')
    res = bpy.ops.seamgen.mark_forbid()
    check(res == {'FINISHED'} and bpy.context.mode == 'EDIT_MESH', "Forbid seamgen Cuts ran, still in Edit Mode")
    bpy.ops.object.mode_set(mode='OBJECT')
    vals = forbid_values(me)
    check(vals is not None and [i for i, v in enumerate(vals) if v] == pair,
          "seamgen_forbid set on exactly the selected edges (%s)" % (vals,))
    select_edges(me, pair[1:])
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.seamgen.mark_forbid(clear=True)
    bpy.ops.object.mode_set(mode='OBJECT')
    vals = forbid_values(me)
    check(vals is not None and [i for i, v in enumerate(vals) if v] == pair[:1],
          "Allow seamgen Cuts clears it on the selected edge only (%s)" % (vals,))
    cap.take()


def case_errors(seamgen, cap):
    print("Errors are reports")
    clear_scene()
    bpy.ops.mesh.primitive_cube_add()
    cube = bpy.context.object
    select_only([cube])
    p = prefs()
    p.seamgen_path = os.path.join(WORK, "no_such_dir", "seamgen")
    expect_report("seamgen binary not found", "bad binary path")
    before = [tuple(d.uv) for d in cube.data.uv_layers.active.data]
    p.seamgen_path = fake_binary("failing", 'echo "seamgen: error: mesh.obj: a failure for the test" >&2; exit 1')
    expect_report("a failure for the test", "seamgen exits 1")
    check([tuple(d.uv) for d in cube.data.uv_layers.active.data] == before and len(cube.data.uv_layers) == 1
          and not any(e.use_seam for e in cube.data.edges), "a failed unwrap leaves the mesh as it was")
    # A child that outlives the shell would hold the pipes open: the add-on
    # ends the whole process group.
    p.seamgen_path = fake_binary("hanging", "sleep 30 &\nwait")
    p.timeout = 1.0
    t = time.time()
    expect_report("did not finish", "seamgen hangs past the timeout")
    check(time.time() - t < 15, "the timeout ends the run (%.1f s)" % (time.time() - t))
    p.timeout = 120.0
    p.seamgen_path = seamgen
    bpy.ops.object.select_all(action='DESELECT')
    expect_report("no mesh object selected", "nothing selected")
    cap.take()


def cut_help(seamgen):
    return run(seamgen, "cut", "--help").stdout


def edge_index(me, key):
    for e in me.edges:
        if e.key == key:
            return e.index
    raise KeyError(key)


def case_new_flags(seamgen, cap):
    """seamgen cut --keep-seams / --forbid-seams / --keep-sharp through the add-on."""
    print("Kept seams, forbidden cuts, sharp edges (seamgen cut --keep-seams, --forbid-seams, --keep-sharp)")
    text = cut_help(seamgen)
    missing = [f for f in ("--keep-seams", "--forbid-seams", "--keep-sharp") if f not in text]
    if not check("--keep-seams" in text, "seamgen cut --help lists --keep-seams (the add-on's Keep Marked Seams)"):
        return
    clear_scene()
    bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8)
    o = bpy.context.object
    me = o.data
    select_only([o])
    bpy.ops.seamgen.unwrap(keep_seams=False, seed=3)
    first = seam_keys(me)
    cap.take()
    # An edge the model did not cut: the artist marks it, it must stay a seam.
    face_edges = [k for p in me.polygons for k in p.edge_keys]
    artist = next(k for k in face_edges if k not in first)
    for e in me.edges:
        e.use_seam = False
    me.edges[edge_index(me, artist)].use_seam = True
    res = bpy.ops.seamgen.unwrap(keep_seams=True, seed=3)
    (args, seams), = cap.take()
    check(res == {'FINISHED'} and "--keep-seams" in args, "unwrap with Keep Marked Seams passes --keep-seams")
    check(artist in seam_keys(me), "the seam the artist marked %s is still a seam" % (artist,))
    check_object(seamgen, o, seams, "keep_seams")

    # Cut Sharp Edges: an edge marked sharp becomes a seam (through KEEP.json).
    for e in me.edges:
        e.use_seam = False
    sharp = next(k for k in face_edges if k not in seam_keys(me) and k != artist)
    me.edges[edge_index(me, sharp)].use_edge_sharp = True
    res = bpy.ops.seamgen.unwrap(keep_seams=False, cut_sharp=True, seed=3)
    (args, seams), = cap.take()
    check(res == {'FINISHED'} and "--keep-seams" in args, "Cut Sharp Edges passes the sharp edge as a kept seam")
    check(sharp in seam_keys(me), "the sharp edge %s is a seam" % (sharp,))
    me.edges[edge_index(me, sharp)].use_edge_sharp = False

    if check("--forbid-seams" in text, "seamgen cut --help lists --forbid-seams (the add-on's Forbid Cuts)"):
        for e in me.edges:
            e.use_seam = False
        bpy.ops.seamgen.unwrap(keep_seams=False, seed=3)
        cap.take()
        cut = sorted(seam_keys(me))
        forbidden = cut[len(cut) // 2]
        attr = me.attributes.get("seamgen_forbid") or me.attributes.new("seamgen_forbid", 'BOOLEAN', 'EDGE')
        attr.data[edge_index(me, forbidden)].value = True
        for e in me.edges:
            e.use_seam = False
        res = bpy.ops.seamgen.unwrap(keep_seams=False, seed=3)
        (args, seams), = cap.take()
        check(res == {'FINISHED'} and "--forbid-seams" in args, "an edge with seamgen_forbid passes --forbid-seams")
        forced = set()
        for e in runs_report(args).get("constraints", {}).get("forced_edges", []):
            forced.add((min(e[0], e[1]), max(e[0], e[1])))
        check(forbidden not in seam_keys(me) or forbidden in forced,
              "the forbidden edge %s is not cut (or listed as forced in the report)" % (forbidden,))
        check_object(seamgen, o, seams, "forbid")
        me.attributes.remove(me.attributes["seamgen_forbid"])

    if check("--keep-sharp" in text, "seamgen cut --help lists --keep-sharp (the add-on's Keep Sharp Angle)"):
        clear_scene()
        bpy.ops.mesh.primitive_cube_add()
        cube = bpy.context.object
        select_only([cube])
        res = bpy.ops.seamgen.unwrap(keep_seams=False, keep_sharp_angle=math.radians(60.0))
        (args, seams), = cap.take()
        check(res == {'FINISHED'} and args[args.index("--keep-sharp") + 1] == "60",
              "Keep Sharp Angle 60 degrees passes --keep-sharp 60")
        # Every edge of a cube meets at 90 degrees: all 12 are seams.
        check(len(seam_keys(cube.data)) == 12, "keep-sharp 60 on a cube: all 12 edges are seams (%d)"
              % len(seam_keys(cube.data)))
        check_object(seamgen, cube, seams, "keep_sharp")
    if check("--merge-slivers" in text, "seamgen cut --help lists --merge-slivers (the add-on's Merge Slivers)"):
        clear_scene()
        bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8)
        sphere = bpy.context.object
        select_only([sphere])
        res = bpy.ops.seamgen.unwrap(keep_seams=False, merge_slivers=0.1)
        (args, seams), = cap.take()
        check(res == {'FINISHED'} and args[args.index("--merge-slivers") + 1] == "0.1",
              "Merge Slivers 0.1 passes --merge-slivers 0.1")
        check_object(seamgen, sphere, seams, "merge_slivers")
        res = bpy.ops.seamgen.unwrap(keep_seams=False)
        (args, seams), = cap.take()
        check("--merge-slivers" not in args, "Merge Slivers 0 passes no --merge-slivers")
        check("--merge-tiny" not in args and "--candidates" not in args and "--straighten-strips" not in args,
              "Merge Tiny 1, Candidates 1 and Straighten Strips on (the defaults) pass none of their flags")
    if check("--merge-tiny" in text and "--candidates" in text,
             "seamgen cut --help lists --merge-tiny and --candidates (the add-on's Merge Tiny, Candidates)"):
        clear_scene()
        bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8)
        sphere = bpy.context.object
        select_only([sphere])
        res = bpy.ops.seamgen.unwrap(keep_seams=False, merge_tiny=0, candidates=4)
        (args, seams), = cap.take()
        check(res == {'FINISHED'} and args[args.index("--merge-tiny") + 1] == "0"
              and args[args.index("--candidates") + 1] == "4",
              "Merge Tiny 0 and Candidates 4 pass --merge-tiny 0 --candidates 4")
        check(len(runs_report(args).get("candidates", [])) > 0, "the report lists the candidates")
        check_object(seamgen, sphere, seams, "merge_tiny_candidates")
    if check("--straighten-strips" in text, "seamgen cut --help lists --straighten-strips (Straighten Strips)"):
        clear_scene()
        bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8)
        sphere = bpy.context.object
        select_only([sphere])
        res = bpy.ops.seamgen.unwrap(keep_seams=False, straighten_strips=False)
        (args, seams), = cap.take()
        check(res == {'FINISHED'} and args[args.index("--straighten-strips") + 1] == "0",
              "Straighten Strips off passes --straighten-strips 0")
        check_object(seamgen, sphere, seams, "straighten_off")
    if missing:
        print("  seamgen cut has no %s yet: the add-on's options that need them cannot work with %s"
              % (", ".join(missing), seamgen))


def main():
    args = parse_args()
    seamgen = os.path.abspath(args.seamgen)
    print("Blender %s, seamgen %s" % (bpy.app.version_string, seamgen))
    if not os.access(seamgen, os.X_OK):
        raise RuntimeError("no seamgen binary at %s" % seamgen)
    t0 = time.time()
    load_addon(args.addon_dir)
    prefs().seamgen_path = seamgen
    cap = SeamsCapture()
    for case in (case_object_mode, case_edit_mode, case_menus_and_forbid_marks, case_errors, case_new_flags):
        try:
            case(seamgen, cap)
        except Exception:
            traceback.print_exc()
            check(False, "%s raised" % case.__name__)
    print("%d failure(s) in %.1f s" % (len(FAILURES), time.time() - t0))
    for f in FAILURES:
        print("FAILED: %s" % f)
    return 1 if FAILURES else 0


if __name__ == "__main__":
    try:
        code = main()
    except SystemExit:
        raise
    except BaseException:
        traceback.print_exc()
        code = 1
    finally:
        shutil.rmtree(WORK, ignore_errors=True)
    sys.stdout.flush()
    sys.exit(code)
