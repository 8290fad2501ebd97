# Blender's own unwrappers on a list of OBJ parts, in one Blender process,
# for bench/atlas_baselines.py:
#
#   blender -b --factory-startup -noaudio --python bench/blender_uv.py -- \
#       LIST.txt OUT_DIR [--margin M] [--keep-islands] [--conformal]
#
# LIST.txt holds one input OBJ per line: its path, or NAME, a tab and its
# path (NAME defaults to the file name without .obj). For each part it writes
#   OUT_DIR/smart_NAME.obj  Smart UV Project (angle limit 66°, the default),
#                           island margin M as a fraction of the square;
#   OUT_DIR/abf_NAME.obj    the same islands' boundaries marked as seams, then
#                           Unwrap (Angle Based, i.e. ABF++) and Pack Islands
#                           with rotation, margin M;
# With --keep-islands the input's own UV islands (e.g. seamgen's charts) are
# marked as seams instead, and only OUT_DIR/abf_NAME.obj is written (its
# SMART_MS is 0): Blender's ABF++ flattening of another unwrapper's charts.
# --conformal unwraps with Blender's LSCM (method CONFORMAL) instead of ABF++.
# Prints one line "ms NAME SMART_MS ABF_MS" (the operators' wall time,
# not the import and export) per part. A part whose import or unwrap fails
# is reported as "fail NAME WHAT" and skipped.
import math
import os
import sys
import time

import bpy


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) < 2:
        print("usage: blender_uv.py -- LIST.txt OUT_DIR [--margin M]")
        sys.exit(2)
    margin = float(argv[argv.index("--margin") + 1]) if "--margin" in argv else 0.005
    keep = "--keep-islands" in argv
    method = "CONFORMAL" if "--conformal" in argv else "ANGLE_BASED"
    lines = [l.rstrip("\n") for l in open(argv[0]) if l.strip()]
    out_dir = argv[1]
    os.makedirs(out_dir, exist_ok=True)
    for line in lines:
        name, path = line.split("\t", 1) if "\t" in line else (None, line.strip())
        name = name or os.path.splitext(os.path.basename(path))[0]
        try:
            times = unwrap_one(path, out_dir, name, margin, keep, method)
            print("ms %s %.3f %.3f" % (name, times[0], times[1]), flush=True)
        except Exception as e:  # one bad part must not stop the run
            print("fail %s %s" % (name, str(e).replace("\n", " ")), flush=True)


def clear():
    bpy.ops.object.mode_set(mode="OBJECT") if bpy.context.object and bpy.context.object.mode != "OBJECT" else None
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob, do_unlink=True)
    for me in list(bpy.data.meshes):
        bpy.data.meshes.remove(me)


def export(path):
    bpy.ops.object.mode_set(mode="OBJECT")
    bpy.ops.wm.obj_export(filepath=path, export_selected_objects=True, export_uv=True, export_normals=False,
                          export_materials=False, export_triangulated_mesh=False)


def unwrap_one(path, out_dir, name, margin, keep=False, method="ANGLE_BASED"):
    clear()
    bpy.ops.wm.obj_import(filepath=path)
    obs = [o for o in bpy.context.selected_objects if o.type == "MESH"]
    if not obs:
        raise RuntimeError("no mesh imported")
    bpy.context.view_layer.objects.active = obs[0]
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    smart_ms = 0.0
    if not keep:
        t = time.perf_counter()
        bpy.ops.uv.smart_project(angle_limit=math.radians(66), margin_method="FRACTION", island_margin=margin)
        smart_ms = 1000 * (time.perf_counter() - t)
        export(os.path.join(out_dir, "smart_%s.obj" % name))
        bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    t = time.perf_counter()
    bpy.ops.uv.select_all(action="SELECT")
    bpy.ops.uv.seams_from_islands(mark_seams=True, mark_sharp=False)
    bpy.ops.uv.unwrap(method=method, fill_holes=True, margin_method="FRACTION", margin=margin)
    bpy.ops.uv.pack_islands(rotate=True, margin_method="FRACTION", margin=margin)
    abf_ms = 1000 * (time.perf_counter() - t)
    export(os.path.join(out_dir, "abf_%s.obj" % name))
    return smart_ms, abf_ms


main()
