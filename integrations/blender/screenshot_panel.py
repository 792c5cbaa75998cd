"""Takes docs/blender-panel.png: the add-on's panel beside the elastic cow.

    xvfb-run -a -s "-screen 0 1400x900x24" blender --factory-startup \
        --enable-event-simulate EMPTY.blend --python integrations/blender/screenshot_panel.py

(EMPTY.blend: any saved empty scene, so that no splash screen is shown.)
The sidebar tab is chosen by a simulated click, as Blender 3.4 has no API for it."""

import os
import sys
import tempfile

import bpy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path[:0] = [os.path.join(REPO, "bindings", "python"), HERE]
os.environ.setdefault("MESHSEQ_LIBRARY", os.path.join(REPO, "target", "release", "libmeshseq.so"))
DATA = os.environ.get("MESHSEQ_DATA_DIR", os.path.join(os.path.dirname(REPO), "shared", "data"))
OUT = os.path.join(REPO, "docs", "blender-panel.png")

import meshseq  # noqa: E402
import meshseq_blender  # noqa: E402

TMP = tempfile.mkdtemp()
cow = meshseq.read_obj_dir(os.path.join(DATA, "elastic-cow"))
mdd = os.path.join(TMP, "cow.mdd")
meshseq.write_mdd(mdd, cow.positions, np.arange(cow.n_frames) / 24.0)
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)
mesh = bpy.data.meshes.new("cow")
mesh.from_pydata(cow.positions[0].astype(np.float32).tolist(), [], cow.triangles.tolist())
obj = bpy.data.objects.new("cow", mesh)
bpy.context.scene.collection.objects.link(obj)
obj.rotation_euler = (1.5708, 0, 0)  # the data is Y-up
bpy.context.view_layer.objects.active = obj
obj.select_set(True)
obj.modifiers.new("cache", "MESH_CACHE").filepath = mdd
scene = bpy.context.scene
scene.frame_start, scene.frame_end = 0, cow.n_frames - 1
scene.frame_set(10)
meshseq_blender.register()
s = obj.meshseq
s.key_frame = 10
s.use_window, s.window_start, s.window_end = True, 8, 13
obj.vertex_groups.new(name="ROI")
s.roi_group = "ROI"
AREA = []


def setup():
    for area in bpy.context.screen.areas:
        if area.type == "VIEW_3D":
            area.spaces.active.show_region_ui = True
            window = [r for r in area.regions if r.type == "WINDOW"][0]
            with bpy.context.temp_override(area=area, region=window):
                bpy.ops.view3d.view_selected()
            AREA[:] = [area.x, area.y, area.width, area.height]


def event(kind, value):
    def send():
        x, y, w, h = AREA
        # The "meshseq" tab: the fourth in the sidebar's tab column.
        bpy.context.window.event_simulate(type=kind, value=value, x=x + w - 13, y=y + h - 225)

    return send


def shoot():
    full = os.path.join(TMP, "area.png")
    for area in bpy.context.screen.areas:
        if area.type == "VIEW_3D":
            with bpy.context.temp_override(area=area):
                bpy.ops.screen.screenshot_area(filepath=full)
    image = bpy.data.images.load(full)
    w, h = image.size
    px = np.empty(4 * w * h, np.float32)
    image.pixels.foreach_get(px)
    crop = px.reshape(h, w, 4)[:, w - 760:]
    out = bpy.data.images.new("panel", crop.shape[1], crop.shape[0], alpha=False)
    out.pixels.foreach_set(np.ascontiguousarray(crop).reshape(-1))
    out.filepath_raw = OUT
    out.file_format = "PNG"
    out.save()
    print(f"wrote {OUT}")
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(setup, first_interval=1.0)
bpy.app.timers.register(event("MOUSEMOVE", "NOTHING"), first_interval=2.0)
bpy.app.timers.register(event("LEFTMOUSE", "PRESS"), first_interval=2.4)
bpy.app.timers.register(event("LEFTMOUSE", "RELEASE"), first_interval=2.7)
bpy.app.timers.register(shoot, first_interval=5.0)
