"""The sidebar panel (3D view > N > meshseq)."""

import bpy


class MESHSEQ_PT_space_time_edit(bpy.types.Panel):
    bl_label = "Space-time edit"
    bl_idname = "MESHSEQ_PT_space_time_edit"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "meshseq"

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == "MESH"

    def draw(self, context):
        obj = context.active_object
        s = obj.meshseq
        layout = self.layout
        layout.operator("meshseq.mark_key_frame", icon="KEYFRAME")
        layout.label(text=f"Key frame: {s.key_frame}" if s.key_frame >= 0 else "No key frame yet")
        layout.prop(s, "beta")
        layout.prop(s, "max_iterations")
        layout.prop(s, "use_window", text="Only the window")
        row = layout.row(align=True)
        row.enabled = s.use_window
        row.prop(s, "window_start")
        row.prop(s, "window_end")
        layout.prop_search(s, "roi_group", obj, "vertex_groups", text="Region")
        layout.operator("meshseq.space_time_edit", icon="MOD_MESHDEFORM")
        layout.operator("meshseq.original_cache", icon="LOOP_BACK")


CLASSES = [MESHSEQ_PT_space_time_edit]
