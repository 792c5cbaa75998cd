"""The editing operators: reading the object's animation, collecting the
handles, running the binding's ARAP session, writing and hooking up the PC2."""

import os
import threading

import bpy
import numpy as np


def _binding():
    from . import _import_binding

    return _import_binding()


class MeshseqSettings(bpy.types.PropertyGroup):
    """Per-object settings of the space-time edit (shown in the panel)."""

    beta: bpy.props.FloatProperty(
        name="Beta", default=1.0, min=1e-9, soft_max=1000.0,
        description="Time scale of the space-time metric: large decouples the frames, "
                    "small lets the edit spread over time (times in scene frames)")
    use_window: bpy.props.BoolProperty(
        name="Window", default=False, description="Edit only the frames of the window")
    window_start: bpy.props.IntProperty(name="Start", default=1, description="First scene frame edited")
    window_end: bpy.props.IntProperty(name="End", default=250, description="Last scene frame edited")
    roi_group: bpy.props.StringProperty(
        name="Region", default="",
        description="Vertex group of the vertices that may move (empty: all)")
    max_iterations: bpy.props.IntProperty(name="Iterations", default=50, min=1, max=10000)
    key_frame: bpy.props.IntProperty(name="Key frame", default=-1,
                                     description="Scene frame marked as the key frame (-1: none)")
    original_cache: bpy.props.StringProperty(
        name="Original cache", default="", subtype="FILE_PATH",
        description="The Mesh Cache file before the edit (to switch back)")
    original_format: bpy.props.StringProperty(default="")


REST_ATTRIBUTE = "meshseq_rest"


class EditError(Exception):
    """A problem the user can fix, reported in Blender's info area."""


class Animation:
    """The object's animation: ``points`` ``K x V x 3`` (object space),
    ``scene_frames`` (``K`` scene frames of the samples, increasing)."""

    def __init__(self, points, scene_frames, source):
        self.points = points
        self.scene_frames = np.asarray(scene_frames, dtype=np.float64)
        self.source = source

    def index_of(self, scene_frame):
        k = int(np.argmin(np.abs(self.scene_frames - scene_frame)))
        if abs(self.scene_frames[k] - scene_frame) > 1e-6:
            raise EditError(f"scene frame {scene_frame} is not a frame of the cache "
                            f"(frames {self.scene_frames[0]:g}..{self.scene_frames[-1]:g})")
        return k


def mesh_cache_modifier(obj):
    """The object's first Mesh Cache modifier, or None."""
    return next((m for m in obj.modifiers if m.type == "MESH_CACHE"), None)


def read_animation(obj, scene):
    """The animation of ``obj``: its Mesh Cache file, else its shape keys sampled
    at every scene frame. Raises :class:`EditError` when there is none."""
    meshseq = _binding()
    mod = mesh_cache_modifier(obj)
    n_vertices = len(obj.data.vertices)
    if mod is not None:
        path = bpy.path.abspath(mod.filepath)
        if not os.path.isfile(path):
            raise EditError(f"Mesh Cache file {path} does not exist")
        if (mod.forward_axis, mod.up_axis) != ("POS_Y", "POS_Z") or len(mod.flip_axis):
            raise EditError("the Mesh Cache modifier must use the default axes (forward Y, up Z, no flip)")
        if mod.play_mode != "SCENE" or mod.time_mode != "FRAME" or mod.deform_mode != "OVERWRITE":
            raise EditError("the Mesh Cache modifier must play by scene frame and overwrite")
        try:
            cache = meshseq.read_point_cache(path)
        except ValueError as e:
            raise EditError(str(e)) from None
        if cache.points.shape[1] != n_vertices:
            raise EditError(f"{path}: {cache.points.shape[1]} points per frame, the mesh has "
                            f"{n_vertices} vertices")
        k = np.arange(cache.points.shape[0], dtype=np.float64)
        frames = mod.frame_start + k / mod.frame_scale
        return Animation(cache.points, frames, "cache")
    keys = obj.data.shape_keys
    if keys is None or keys.animation_data is None:
        raise EditError(f"{obj.name} has neither a Mesh Cache modifier nor animated shape keys")
    frames = list(range(scene.frame_start, scene.frame_end + 1))
    current = scene.frame_current
    points = np.empty((len(frames), n_vertices, 3), np.float32)
    try:
        for j, f in enumerate(frames):
            scene.frame_set(f)
            ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
            me = ev.to_mesh()
            if len(me.vertices) != n_vertices:
                ev.to_mesh_clear()
                raise EditError("the evaluated mesh changes its vertex count (remove "
                                "topology-changing modifiers)")
            me.vertices.foreach_get("co", points[j].reshape(-1))
            ev.to_mesh_clear()
    finally:
        scene.frame_set(current)
    return Animation(points, frames, "shape keys")


def triangles_of(mesh):
    """``F x 3`` vertex indices of the mesh's triangulation (Blender's loop triangles)."""
    mesh.calc_loop_triangles()
    tris = np.empty(3 * len(mesh.loop_triangles), np.int32)
    mesh.loop_triangles.foreach_get("vertices", tris)
    return tris.reshape(-1, 3)


def base_coordinates(mesh):
    co = np.empty(3 * len(mesh.vertices), np.float32)
    mesh.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def mark_key_frame(obj, scene):
    """Records the mesh's vertex coordinates (to see later which vertices moved)
    and the current scene frame as the key frame."""
    if obj.mode == "EDIT":
        obj.update_from_editmode()
    mesh = obj.data
    attr = mesh.attributes.get(REST_ATTRIBUTE)
    if attr is None:
        attr = mesh.attributes.new(REST_ATTRIBUTE, "FLOAT_VECTOR", "POINT")
    attr.data.foreach_set("vector", base_coordinates(mesh).reshape(-1))
    obj.meshseq.key_frame = scene.frame_current


def collect_handles(obj, animation, k):
    """Handles of key frame ``k``: every selected vertex, its target the
    animation's position plus how far it was moved since "Mark key frame"
    (0 for the selected vertices not moved: those are held)."""
    mesh = obj.data
    attr = mesh.attributes.get(REST_ATTRIBUTE)
    if attr is None:
        raise EditError('press "Mark key frame" before moving vertices')
    rest = np.empty(3 * len(mesh.vertices), np.float32)
    attr.data.foreach_get("vector", rest)
    rest = rest.reshape(-1, 3)
    moved = base_coordinates(mesh) - rest
    selected = np.empty(len(mesh.vertices), bool)
    mesh.vertices.foreach_get("select", selected)
    handles = np.flatnonzero(selected)
    size = float(np.linalg.norm(animation.points[k].max(0) - animation.points[k].min(0)))
    is_moved = np.linalg.norm(moved[handles], axis=1) > 1e-6 * size
    if not is_moved.any():
        raise EditError("no selected vertex was moved since the key frame was marked")
    targets = animation.points[k][handles].astype(np.float64) + moved[handles]
    return handles, targets, rest


def roi_vertices(obj, group_name):
    """Indices of the vertices in vertex group ``group_name`` (weight > 0), or None."""
    if not group_name:
        return None
    group = obj.vertex_groups.get(group_name)
    if group is None:
        raise EditError(f"no vertex group named {group_name!r}")
    gi = group.index
    roi = [v.index for v in obj.data.vertices
           if any(g.group == gi and g.weight > 0 for g in v.groups)]
    if not roi:
        raise EditError(f"vertex group {group_name!r} is empty")
    return roi


class Job:
    """One edit: prepared on the main thread, solved by :meth:`run` (any thread),
    applied on the main thread."""

    def __init__(self, context):
        obj = context.active_object
        if obj is None or obj.type != "MESH":
            raise EditError("the active object must be a mesh")
        if not bpy.data.filepath:
            raise EditError("save the .blend first: the edited cache is written next to it")
        if obj.mode == "EDIT":
            obj.update_from_editmode()
        s = obj.meshseq
        if s.key_frame < 0:
            raise EditError('press "Mark key frame" first')
        self.obj = obj
        self.settings = s
        self.animation = read_animation(obj, context.scene)
        self.k = self.animation.index_of(s.key_frame)
        self.handles, self.targets, self.rest = collect_handles(obj, self.animation, self.k)
        self.roi = roi_vertices(obj, s.roi_group)
        self.triangles = triangles_of(obj.data)
        if s.use_window:
            self.window = (self.animation.index_of(s.window_start), self.animation.index_of(s.window_end))
        else:
            self.window = (0, self.animation.points.shape[0] - 1)
        self.progress = None
        self.cancel = threading.Event()
        self.result = None
        self.error = None

    def run(self):
        """Runs the ARAP session; sets ``result`` (``K x V x 3``) or ``error``."""
        meshseq = _binding()
        try:
            a = self.animation
            with meshseq.Sequence(self.triangles, a.points, times=a.scene_frames) as seq, \
                    meshseq.ArapSession(seq, beta=self.settings.beta,
                                        max_iterations=self.settings.max_iterations) as session:
                session.set_region_of_interest(self.roi)
                session.set_window(*self.window)
                session.add_key_frame_handles(self.k, self.handles, self.targets)

                def on_progress(p):
                    self.progress = p
                    return self.cancel.is_set()

                self.stats = session.deform(progress=on_progress)
                self.result = session.positions
        except Exception as e:  # reported on the main thread
            self.error = e

    def output_path(self):
        blend = bpy.path.basename(bpy.data.filepath)
        stem = os.path.splitext(blend)[0]
        name = bpy.path.clean_name(self.obj.name)
        return os.path.join(os.path.dirname(bpy.data.filepath), f"{stem}_{name}_meshseq.pc2")

    def apply(self):
        """Writes the PC2 and points the object's Mesh Cache modifier at it (adding
        one for shape-key animation); puts the mesh's vertices back."""
        meshseq = _binding()
        path = self.output_path()
        meshseq.write_pc2(path, self.result, start=0.0, rate=1.0)
        obj = self.obj
        was_edit = obj.mode == "EDIT"
        if was_edit:
            bpy.ops.object.mode_set(mode="OBJECT")
        obj.data.vertices.foreach_set("co", self.rest.reshape(-1))
        obj.data.update()
        mod = mesh_cache_modifier(obj)
        s = self.settings
        if mod is None:
            mod = obj.modifiers.new("meshseq edit", "MESH_CACHE")
            mod.frame_start = float(self.animation.scene_frames[0])
            s.original_cache = ""
            s.original_format = ""
        elif not s.original_cache or bpy.path.abspath(mod.filepath) != path:
            s.original_cache = mod.filepath
            s.original_format = mod.cache_format
        mod.cache_format = "PC2"
        mod.filepath = bpy.path.relpath(path)
        if was_edit:
            bpy.ops.object.mode_set(mode="EDIT")
        return path


def _report_error(op, e):
    op.report({"ERROR"}, f"meshseq: {e}")
    return {"CANCELLED"}


class MESHSEQ_OT_mark_key_frame(bpy.types.Operator):
    """Make the current frame the key frame and remember the vertices' positions
    (then move vertices in edit mode)"""

    bl_idname = "meshseq.mark_key_frame"
    bl_label = "Mark key frame"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == "MESH"

    def execute(self, context):
        mark_key_frame(context.active_object, context.scene)
        self.report({"INFO"}, f"meshseq: key frame {context.scene.frame_current}")
        return {"FINISHED"}


class MESHSEQ_OT_space_time_edit(bpy.types.Operator):
    """Space-time ARAP edit of the animation from the moved vertices of the key
    frame; writes a PC2 next to the .blend and points the Mesh Cache modifier at it"""

    bl_idname = "meshseq.space_time_edit"
    bl_label = "Space-time edit"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == "MESH"

    def execute(self, context):
        # Synchronous (scripts, background mode).
        try:
            job = Job(context)
        except (EditError, ValueError) as e:
            return _report_error(self, e)
        job.run()
        return self._finish(context, job)

    def invoke(self, context, event):
        # Interactive: the solve runs on a thread; progress in the status bar, Esc cancels.
        try:
            self._job = Job(context)
        except (EditError, ValueError) as e:
            return _report_error(self, e)
        self._thread = threading.Thread(target=self._job.run, daemon=True)
        self._thread.start()
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        wm.progress_begin(0, max(1, self._job.settings.max_iterations))
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        job = self._job
        if event.type == "ESC":
            job.cancel.set()
        if event.type == "TIMER":
            p = job.progress
            if p is not None:
                context.window_manager.progress_update(p.iteration)
                context.workspace.status_text_set(
                    f"meshseq: iteration {p.iteration}, energy {p.energy:.4g}, "
                    f"max change {p.max_change:.3g} (Esc cancels)")
            if not self._thread.is_alive():
                context.window_manager.event_timer_remove(self._timer)
                context.window_manager.progress_end()
                context.workspace.status_text_set(None)
                return self._finish(context, job)
        return {"RUNNING_MODAL"} if event.type in {"ESC", "TIMER"} else {"PASS_THROUGH"}

    def _finish(self, context, job):
        if job.error is not None:
            meshseq = _binding()
            if isinstance(job.error, meshseq.CancelledError):
                self.report({"WARNING"}, "meshseq: cancelled; nothing changed")
                return {"CANCELLED"}
            return _report_error(self, job.error)
        path = job.apply()
        st = job.stats
        self.report({"INFO"}, f"meshseq: {st.iterations} iterations, wrote {path}")
        return {"FINISHED"}


class MESHSEQ_OT_original_cache(bpy.types.Operator):
    """Point the Mesh Cache modifier back at the cache before the edit"""

    bl_idname = "meshseq.original_cache"
    bl_label = "Original cache"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == "MESH" and mesh_cache_modifier(obj) is not None

    def execute(self, context):
        obj = context.active_object
        s = obj.meshseq
        mod = mesh_cache_modifier(obj)
        if s.original_cache:
            mod.cache_format = s.original_format or "MDD"
            mod.filepath = s.original_cache
        else:  # the animation was shape keys: drop the cache
            obj.modifiers.remove(mod)
        return {"FINISHED"}


CLASSES = [MeshseqSettings, MESHSEQ_OT_mark_key_frame, MESHSEQ_OT_space_time_edit,
           MESHSEQ_OT_original_cache]
