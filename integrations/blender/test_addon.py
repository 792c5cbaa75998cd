"""Headless test of the add-on:

    blender -b --factory-startup --python-exit-code 1 --python integrations/blender/test_addon.py

Builds a scene with the shared elastic cow as an MDD cache on a mesh, registers
the add-on, marks frame 10, moves the top of the cow, runs "Space-time edit"
and checks the written PC2 against the Python binding's own result for the
same edit. Needs ``$MESHSEQ_LIBRARY`` (default ``target/release/libmeshseq.so``)
and the shared data (``$MESHSEQ_DATA_DIR``, default ``../shared/data``)."""

import hashlib
import os
import sys
import tempfile
import traceback

import bpy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path[:0] = [os.path.join(REPO, "bindings", "python"), HERE]
os.environ.setdefault("MESHSEQ_LIBRARY", os.path.join(REPO, "target", "release", "libmeshseq.so"))
DATA = os.environ.get("MESHSEQ_DATA_DIR", os.path.join(os.path.dirname(REPO), "shared", "data"))

import meshseq  # noqa: E402
import meshseq_blender  # noqa: E402

KEY, WINDOW, BETA = 10, (8, 13), 1.0


def check(cond, what):
    if not cond:
        raise AssertionError(what)
    print(f"ok: {what}")


def main(tmp):
    cow = meshseq.read_obj_dir(os.path.join(DATA, "elastic-cow"))
    x, tris = cow.positions, cow.triangles
    k_frames, n_vertices = x.shape[:2]
    mdd = os.path.join(tmp, "cow.mdd")
    meshseq.write_mdd(mdd, x, np.arange(k_frames) / 24.0)
    mdd_hash = hashlib.sha256(open(mdd, "rb").read()).hexdigest()
    x32 = meshseq.read_point_cache(mdd).points

    # The scene: the cow's mesh with a Mesh Cache modifier playing the MDD.
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    mesh = bpy.data.meshes.new("cow")
    mesh.from_pydata(x32[0].tolist(), [], tris.tolist())
    mesh.update()
    obj = bpy.data.objects.new("cow", mesh)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    mod = obj.modifiers.new("cache", "MESH_CACHE")
    mod.cache_format = "MDD"
    mod.filepath = mdd
    mod.frame_start = 0.0
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 0, k_frames - 1
    blend = os.path.join(tmp, "scene.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)

    def evaluated(frame):
        scene.frame_set(frame)
        ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
        me = ev.to_mesh()
        co = np.empty(3 * len(me.vertices), np.float32)
        me.vertices.foreach_get("co", co)
        ev.to_mesh_clear()
        return co.reshape(-1, 3)

    check(np.array_equal(evaluated(KEY), x32[KEY]), "the modifier plays MDD frame k at scene frame k")

    meshseq_blender.register()
    try:
        scene.frame_set(KEY)
        check(bpy.ops.meshseq.mark_key_frame() == {"FINISHED"}, "mark key frame")
        # Move the top 10% of the key frame sideways, hold the bottom 15%.
        y = x32[KEY][:, 1]
        span = y.max() - y.min()
        top = np.flatnonzero(y > y.max() - 0.1 * span)
        bottom = np.flatnonzero(y < y.min() + 0.15 * span)
        shift = np.float32(0.05 * np.linalg.norm(x32[KEY].max(0) - x32[KEY].min(0)))
        select = np.zeros(n_vertices, bool)
        select[top] = select[bottom] = True
        mesh.vertices.foreach_set("select", select)
        base = np.empty(3 * n_vertices, np.float32)
        mesh.vertices.foreach_get("co", base)
        base = base.reshape(-1, 3)
        moved = base.copy()
        moved[top, 0] += shift
        mesh.vertices.foreach_set("co", moved.reshape(-1))
        s = obj.meshseq
        s.beta = BETA
        s.use_window, s.window_start, s.window_end = True, WINDOW[0], WINDOW[1]
        check(bpy.ops.meshseq.space_time_edit() == {"FINISHED"}, "space-time edit")

        pc2 = os.path.join(tmp, "scene_cow_meshseq.pc2")
        check(os.path.isfile(pc2), "the PC2 is written next to the .blend")
        check(hashlib.sha256(open(mdd, "rb").read()).hexdigest() == mdd_hash, "the MDD is untouched")
        check(mod.cache_format == "PC2" and bpy.path.abspath(mod.filepath) == pc2,
              "the modifier points at the PC2")
        after = np.empty(3 * n_vertices, np.float32)
        mesh.vertices.foreach_get("co", after)
        check(np.array_equal(after.reshape(-1, 3), base), "the mesh's own vertices are put back")

        # The binding's own result for the same edit.
        handles = np.flatnonzero(select)
        # Targets: the key frame plus each handle's displacement in the mesh
        # (a float32 difference, as Blender stores coordinates).
        targets = x32[KEY][handles].astype(np.float64) + (moved - base)[handles]
        with meshseq.Sequence(tris, x32, times=np.arange(k_frames, dtype=float)) as seq, \
                meshseq.ArapSession(seq, beta=BETA) as session:
            session.set_window(*WINDOW)
            session.add_key_frame_handles(KEY, handles, targets)
            session.deform()
            expected = session.positions
        got = meshseq.read_point_cache(pc2)
        check(got.points.shape == (k_frames, n_vertices, 3), "PC2 shape K x V x 3")
        size = float(np.linalg.norm(x32.max((0, 1)) - x32.min((0, 1))))
        err = float(np.abs(got.points - expected).max())
        print(f"max |PC2 - binding| = {err:.3g} (bounding box {size:.3g})")
        check(err <= 1e-6 * size, "the PC2 equals the binding's result (to float32)")
        # With Blender's own triangulation (the same triangles, corners maybe
        # rotated) the binding gives the PC2 bit for bit.
        mesh.calc_loop_triangles()
        lt = np.empty(3 * len(mesh.loop_triangles), np.int32)
        mesh.loop_triangles.foreach_get("vertices", lt)
        lt = lt.reshape(-1, 3)
        check(np.array_equal(np.sort(lt, 1), np.sort(tris.astype(np.int32), 1)),
              "Blender's triangles are the cow's")
        with meshseq.Sequence(lt, x32, times=np.arange(k_frames, dtype=float)) as seq, \
                meshseq.ArapSession(seq, beta=BETA) as session:
            session.set_window(*WINDOW)
            session.add_key_frame_handles(KEY, handles, targets)
            session.deform()
            same = session.positions.astype(np.float32)
        check(np.array_equal(got.points, same), "the PC2 is the binding's result, bit for bit")
        check(np.abs(expected[KEY, top] - x32[KEY, top]).max() > 0.5 * shift, "the top moved")
        check(np.array_equal(got.points[: WINDOW[0]], x32[: WINDOW[0]]), "frames before the window kept")
        check(np.array_equal(evaluated(KEY), got.points[KEY]), "Blender plays the edited frame")

        check(bpy.ops.meshseq.original_cache() == {"FINISHED"}, "back to the original cache")
        check(mod.cache_format == "MDD" and bpy.path.abspath(mod.filepath) == mdd,
              "the modifier points at the MDD again")
        check(np.array_equal(evaluated(KEY), x32[KEY]), "Blender plays the original frame")

        # Errors are reported, not raised: no key frame marked on a fresh object.
        s.key_frame = -1
        try:
            bpy.ops.meshseq.space_time_edit()
            check(False, "an edit without key frame fails")
        except RuntimeError as e:
            check("Mark key frame" in str(e), f"an edit without key frame is refused: {e}")
    finally:
        meshseq_blender.unregister()


try:
    with tempfile.TemporaryDirectory() as tmp:
        main(tmp)
    print("test_addon: all checks passed")
except Exception:
    traceback.print_exc()
    sys.exit(1)
