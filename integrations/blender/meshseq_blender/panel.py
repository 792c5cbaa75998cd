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
        row = layout.row()
        row.operator("meshseq.mark_key_frame", icon="KEYFRAME")
        row.label(text=f"key: {s.key_frame}" if s.key_frame >= 0 else "no key frame")
        layout.prop(s, "beta")
        layout.prop(s, "max_iterations")
        row = layout.row(align=True)
        row.prop(s, "use_window", text="Window")
        sub = row.row(align=True)
        sub.enabled = s.use_window
        sub.prop(s, "window_start")
        sub.prop(s, "window_end")
        layout.prop_search(s, "roi_group", obj, "vertex_groups", text="Region")
        layout.operator("meshseq.space_time_edit", icon="MOD_MESHDEFORM")
        layout.operator("meshseq.original_cache", icon="LOOP_BACK")


CLASSES = [MESHSEQ_PT_space_time_edit]
