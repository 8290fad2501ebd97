# The operator bpy.ops.seamgen.unwrap(): Blender meshes in, seamgen's seams
# and UVs back.
#
# The base mesh (object.data, modifiers not applied) is what seamgen cuts and
# what receives the seams and UVs, so vertex and polygon ids map one to one;
# modifiers (Mirror, Subdivision, ...) then carry the UVs on as usual. The
# vertices are written with the object's rotation and scale applied (not its
# location), so a non-uniformly scaled object is cut by the shape you see.

import math

import bmesh
import bpy
from bpy.props import BoolProperty, FloatProperty, IntProperty, StringProperty

from . import seamgen_io
from .seamgen_io import SeamgenError

FORBID_ATTRIBUTE = "seamgen_forbid"

# Operator options whose default comes from the add-on preferences.
_PREF_DEFAULTS = ("keep_seams", "forbid_attribute", "cut_sharp", "keep_sharp_angle")


def addon_prefs(context):
    addon = context.preferences.addons.get(__package__)
    return addon.preferences if addon is not None else None


def _face_edge_keys(me):
    keys = set()
    for p in me.polygons:
        keys.update(p.edge_keys)
    return keys


def _gather(obj, op):
    """What seamgen needs of one object: positions, polygons, keep/forbid edges."""
    me = obj.data
    m3 = obj.matrix_world.to_3x3()
    positions = [tuple(m3 @ v.co) for v in me.vertices]
    polygons = [tuple(p.vertices) for p in me.polygons]
    face_edges = _face_edge_keys(me)

    keep = []
    if op.keep_seams or op.cut_sharp:
        seen = set()
        for e in me.edges:
            if e.key not in face_edges or e.key in seen:
                continue
            if (op.keep_seams and e.use_seam) or (op.cut_sharp and e.use_edge_sharp):
                keep.append(e.key)
                seen.add(e.key)

    forbid = []
    warnings = []
    if op.forbid_attribute:
        attr = me.attributes.get(FORBID_ATTRIBUTE)
        if attr is not None:
            if attr.domain != 'EDGE' or attr.data_type != 'BOOLEAN':
                warnings.append("%s: attribute '%s' is not a boolean edge attribute; ignored"
                                % (obj.name, FORBID_ATTRIBUTE))
            else:
                values = [False] * len(me.edges)
                attr.data.foreach_get("value", values)
                forbid = [e.key for e, v in zip(me.edges, values) if v and e.key in face_edges]
    return positions, polygons, keep, forbid, warnings


def _apply(me, result, rep, uv_map_name):
    """Writes one cut into a mesh (Object Mode): UVs per face corner, split
    polygons as seamgen's triangles, use_seam on exactly the seam edges."""
    bm = bmesh.new()
    try:
        bm.from_mesh(me)
        bm.faces.ensure_lookup_table()
        bm.verts.ensure_lookup_table()
        layers = bm.loops.layers.uv
        if uv_map_name:
            uvl = layers.get(uv_map_name)
            if uvl is None:
                try:
                    uvl = layers.new(uv_map_name)
                except ValueError as e:
                    raise SeamgenError("%s: cannot add UV map '%s' (%s)" % (me.name, uv_map_name, e))
        else:
            uvl = layers.active
            if uvl is None:
                uvl = layers.new("UVMap")
        name = uvl.name
        uvs = result.uvs

        split = []
        for face, (kind, data) in zip(bm.faces, result.faces):
            if kind == 'poly':
                for loop, t in zip(face.loops, data):
                    loop[uvl].uv = uvs[t]
                continue
            # A seam runs through this polygon: it becomes seamgen's triangles,
            # each keeping the polygon's attributes and its corners' data.
            corner = {l.vert.index: l for l in face.loops}
            for vids, tids in data:
                try:
                    tri = bm.faces.new([bm.verts[i] for i in vids], face)
                except ValueError as e:
                    raise SeamgenError("%s: cannot split polygon %d (%s)" % (me.name, face.index, e))
                for loop in tri.loops:
                    loop.copy_from(corner[loop.vert.index])
                for loop, t in zip(tri.loops, tids):
                    loop[uvl].uv = uvs[t]
            split.append(face)
        if split:
            bmesh.ops.delete(bm, geom=split, context='FACES_ONLY')

        seams = result.seam_edges
        for e in bm.edges:
            if not e.link_faces:
                continue
            a, b = rep[e.verts[0].index], rep[e.verts[1].index]
            e.seam = (min(a, b), max(a, b)) in seams
        bm.to_mesh(me)
    finally:
        bm.free()
    me.update()
    layer = me.uv_layers.get(name)
    if layer is not None:
        me.uv_layers.active = layer
    return len(split)


class SEAMGEN_OT_unwrap(bpy.types.Operator):
    """Cut UV seams with seamgen's learned model and unwrap the selected meshes into a packed atlas"""
    bl_idname = "seamgen.unwrap"
    bl_label = "Unwrap (seamgen)"
    bl_options = {'REGISTER', 'UNDO'}

    keep_seams: BoolProperty(
        name="Keep Marked Seams",
        description="The seams already marked stay seams (seamgen cut --keep-seams)",
        default=True, options={'SKIP_SAVE'},
    )
    forbid_attribute: BoolProperty(
        name="Forbid Cuts (seamgen_forbid)",
        description="Never cut edges whose boolean edge attribute \"seamgen_forbid\" is set "
                    "(seamgen cut --forbid-seams)",
        default=True, options={'SKIP_SAVE'},
    )
    cut_sharp: BoolProperty(
        name="Cut Sharp Edges",
        description="Edges marked sharp become seams (passed with the kept seams)",
        default=False, options={'SKIP_SAVE'},
    )
    keep_sharp_angle: FloatProperty(
        name="Keep Sharp Angle",
        description="Edges whose faces meet at more than this angle become seams "
                    "(seamgen cut --keep-sharp; 0 = off)",
        subtype='ANGLE', default=0.0, min=0.0, max=math.pi, options={'SKIP_SAVE'},
    )
    merge_slivers: FloatProperty(
        name="Merge Slivers",
        description="Join charts less compact than this (4 pi area / perimeter^2; 0.1 = slivers and combs) "
                    "into a neighbour when the union still flattens (seamgen cut --merge-slivers; 0 = off)",
        default=0.0, min=0.0, max=1.0, options={'SKIP_SAVE'},
    )
    merge_tiny: IntProperty(
        name="Merge Tiny",
        description="Join charts of at most this many triangles (of the model's seams) into a neighbour "
                    "when the union still flattens (seamgen cut --merge-tiny; 0 = off)",
        default=1, min=0, max=1000, options={'SKIP_SAVE'},
    )
    straighten_strips: BoolProperty(
        name="Straighten Strips",
        description="Lay out strips bent into an arc or a chevron (a ring or a strap cut open) straight "
                    "when that keeps the stretch bound (seamgen cut --straighten-strips)",
        default=True, options={'SKIP_SAVE'},
    )
    candidates: IntProperty(
        name="Candidates",
        description="Sample this many seam sets per part and keep the best atlas "
                    "(seamgen cut --candidates; 1 = one)",
        default=1, min=1, max=16, options={'SKIP_SAVE'},
    )
    seed: IntProperty(
        name="Seed",
        description="Sampling seed of seamgen's model (seamgen cut --seed)",
        default=0, min=0,
    )
    uv_map: StringProperty(
        name="UV Map",
        description="UV map to write (created if missing); empty: the active UV map",
        default="",
    )

    @classmethod
    def poll(cls, context):
        return context.mode in {'OBJECT', 'EDIT_MESH'}

    def _objects(self, context):
        if context.mode == 'EDIT_MESH':
            objs = list(getattr(context, "objects_in_mode_unique_data", None) or [context.edit_object])
        else:
            objs = list(context.selected_objects)
        seen = set()
        out = []
        for o in objs:
            if o is None or o.type != 'MESH' or o.data in seen:
                continue
            seen.add(o.data)
            out.append(o)
        return out

    def execute(self, context):
        try:
            return self._execute(context)
        except SeamgenError as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        except Exception as e:  # never a traceback in the user's face
            self.report({'ERROR'}, "seamgen unwrap failed: %s: %s" % (type(e).__name__, e))
            return {'CANCELLED'}

    def _execute(self, context):
        prefs = addon_prefs(context)
        if prefs is not None:
            for name in _PREF_DEFAULTS:
                if not self.properties.is_property_set(name):
                    setattr(self, name, getattr(prefs, name))
        timeout = prefs.timeout if prefs is not None else 120.0

        objects = self._objects(context)
        if not objects:
            raise SeamgenError("no mesh object selected")
        for o in objects:
            if o.data.library is not None or getattr(o.data, "override_library", None) is not None:
                raise SeamgenError("%s: linked mesh data cannot be changed" % o.name)
        binary = seamgen_io.find_binary(prefs.seamgen_path if prefs is not None else "")

        was_edit = context.mode == 'EDIT_MESH'
        if was_edit:
            bpy.ops.object.mode_set(mode='OBJECT')
        try:
            return self._cut_all(context, objects, binary, timeout)
        finally:
            if was_edit:
                bpy.ops.object.mode_set(mode='EDIT')

    def _check_constraints(self, obj, result, rep, keep, forbid):
        """Warns when seamgen's final seams leave out a kept edge or cut a
        forbidden one (seamgen cuts a forbidden edge only where a chart
        cannot be flattened otherwise, and lists it in its report)."""
        def key(e):
            a, b = rep[e[0]], rep[e[1]]
            return (min(a, b), max(a, b))
        lost = sum(1 for e in keep if key(e) not in result.seam_edges)
        if lost:
            self.report({'WARNING'}, "%s: %d kept seam edges are not in seamgen's seams" % (obj.name, lost))
        cut = sum(1 for e in forbid if key(e) in result.seam_edges)
        if cut:
            self.report({'WARNING'}, "%s: seamgen had to cut %d forbidden edges (a chart could not be "
                                     "flattened otherwise)" % (obj.name, cut))

    def _cut_all(self, context, objects, binary, timeout):
        # Everything is cut first; the meshes change only when every cut worked.
        jobs = []
        for obj in objects:
            positions, polygons, keep, forbid, warnings = _gather(obj, self)
            for w in warnings:
                self.report({'WARNING'}, w)
            if not polygons:
                self.report({'WARNING'}, "%s: no faces; skipped" % obj.name)
                continue
            try:
                result, rep = seamgen_io.cut(
                    binary, positions, polygons, keep_edges=keep, forbid_edges=forbid,
                    keep_sharp_deg=math.degrees(self.keep_sharp_angle), merge_slivers=self.merge_slivers,
                    merge_tiny=self.merge_tiny, candidates=self.candidates, seed=self.seed, timeout=timeout,
                    straighten_strips=self.straighten_strips)
            except SeamgenError as e:
                raise SeamgenError("%s: %s" % (obj.name, e))
            jobs.append((obj, result, rep))
            self._check_constraints(obj, result, rep, keep, forbid)
        if not jobs:
            raise SeamgenError("no selected mesh has faces")

        summary = []
        for obj, result, rep in jobs:
            n_split = _apply(obj.data, result, rep, self.uv_map.strip())
            charts = result.report.get("atlas", {}).get("charts")
            text = "%s: %d seam edges" % (obj.name, len(result.seam_edges))
            if charts is not None:
                text += ", %d charts" % charts
            if n_split:
                text += ", %d polygons split by seams" % n_split
            summary.append(text)
        self.report({'INFO'}, "seamgen: " + "; ".join(summary))
        return {'FINISHED'}


class SEAMGEN_OT_mark_forbid(bpy.types.Operator):
    """Set (or clear) the "seamgen_forbid" edge attribute on the selected edges: seamgen will not cut them"""
    bl_idname = "seamgen.mark_forbid"
    bl_label = "Forbid seamgen Cuts"
    bl_options = {'REGISTER', 'UNDO'}

    clear: BoolProperty(
        name="Clear",
        description="Clear the attribute on the selected edges instead of setting it",
        default=False,
    )

    @classmethod
    def poll(cls, context):
        return context.mode == 'EDIT_MESH'

    def execute(self, context):
        objs = [o for o in (getattr(context, "objects_in_mode_unique_data", None) or [context.edit_object])
                if o is not None and o.type == 'MESH']
        if not objs:
            self.report({'ERROR'}, "no mesh in Edit Mode")
            return {'CANCELLED'}
        # Boolean attributes are not reachable through bmesh in Blender 3.4:
        # the edit mesh is written back, the attribute set, and Edit Mode resumed.
        bpy.ops.object.mode_set(mode='OBJECT')
        count = 0
        try:
            for o in objs:
                me = o.data
                attr = me.attributes.get(FORBID_ATTRIBUTE)
                if attr is not None and (attr.domain != 'EDGE' or attr.data_type != 'BOOLEAN'):
                    self.report({'ERROR'}, "%s: attribute '%s' exists but is not a boolean edge attribute"
                                % (o.name, FORBID_ATTRIBUTE))
                    return {'CANCELLED'}
                selected = [e.index for e in me.edges if e.select]
                if not selected:
                    continue
                if attr is None:
                    if self.clear:
                        continue
                    attr = me.attributes.new(FORBID_ATTRIBUTE, 'BOOLEAN', 'EDGE')
                for i in selected:
                    attr.data[i].value = not self.clear
                count += len(selected)
        finally:
            bpy.ops.object.mode_set(mode='EDIT')
        self.report({'INFO'}, "%s %s on %d edges" % ("cleared" if self.clear else "set", FORBID_ATTRIBUTE, count))
        return {'FINISHED'}
