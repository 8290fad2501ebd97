# seamgen UV Unwrap: cuts UV seams with seamgen's learned model and unwraps.
#
# Unwrap (seamgen) in the UV menu of Edit Mode and in the Object menu of
# Object Mode runs `seamgen cut` on every selected mesh object and writes the
# result back: `edge.use_seam` on exactly seamgen's final seam edges and the
# atlas UVs into the active UV map (or a named one). Forbid / Allow seamgen
# Cuts (UV menu, Edit Mode) set the "seamgen_forbid" edge attribute on the
# selected edges. See README.md here.

bl_info = {
    "name": "seamgen UV Unwrap",
    "author": "seamgen developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Edit Mode: UV > Unwrap (seamgen); Object Mode: Object > Unwrap (seamgen)",
    "description": "Cut UV seams with seamgen's learned model and unwrap into a packed atlas",
    "category": "UV",
}

import bpy
from bpy.props import BoolProperty, FloatProperty, StringProperty

from . import operator as _operator


class SEAMGEN_AddonPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    seamgen_path: StringProperty(
        name="seamgen Binary",
        description="Path of the seamgen executable (empty: look it up on PATH)",
        subtype='FILE_PATH',
        default="",
    )
    timeout: FloatProperty(
        name="Timeout (s)",
        description="Give up on one mesh after this many seconds",
        default=120.0, min=1.0, soft_max=3600.0,
    )
    keep_seams: BoolProperty(
        name="Keep Marked Seams",
        description="Default for the operator: the seams already marked stay seams",
        default=True,
    )
    forbid_attribute: BoolProperty(
        name="Forbid Cuts (seamgen_forbid)",
        description="Default for the operator: never cut edges whose boolean edge attribute "
                    "\"seamgen_forbid\" is set",
        default=True,
    )
    cut_sharp: BoolProperty(
        name="Cut Sharp Edges",
        description="Default for the operator: edges marked sharp become seams",
        default=False,
    )
    keep_sharp_angle: FloatProperty(
        name="Keep Sharp Angle",
        description="Default for the operator: edges whose faces meet at more than this angle "
                    "become seams (0 = off)",
        subtype='ANGLE', default=0.0, min=0.0, max=3.14159265358979,
    )

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "seamgen_path")
        layout.prop(self, "timeout")
        box = layout.box()
        box.label(text="Operator defaults")
        box.prop(self, "keep_seams")
        box.prop(self, "forbid_attribute")
        box.prop(self, "cut_sharp")
        box.prop(self, "keep_sharp_angle")


def _menu_uv(self, context):
    layout = self.layout
    layout.separator()
    layout.operator(_operator.SEAMGEN_OT_unwrap.bl_idname, text="Unwrap (seamgen)")
    layout.operator(_operator.SEAMGEN_OT_mark_forbid.bl_idname, text="Forbid seamgen Cuts").clear = False
    layout.operator(_operator.SEAMGEN_OT_mark_forbid.bl_idname, text="Allow seamgen Cuts").clear = True


def _menu_object(self, context):
    self.layout.separator()
    self.layout.operator(_operator.SEAMGEN_OT_unwrap.bl_idname, text="Unwrap (seamgen)")


_classes = (SEAMGEN_AddonPreferences, _operator.SEAMGEN_OT_unwrap, _operator.SEAMGEN_OT_mark_forbid)


def register():
    for cls in _classes:
        bpy.utils.register_class(cls)
    bpy.types.VIEW3D_MT_uv_map.append(_menu_uv)
    bpy.types.VIEW3D_MT_object.append(_menu_object)


def unregister():
    bpy.types.VIEW3D_MT_object.remove(_menu_object)
    bpy.types.VIEW3D_MT_uv_map.remove(_menu_uv)
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
