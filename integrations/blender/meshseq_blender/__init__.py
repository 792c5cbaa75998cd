"""Space-time ARAP editing of an animated mesh in Blender, over the meshseq
Python binding (``bindings/python``) and ``libmeshseq.so``.

Workflow: the active mesh is animated by a Mesh Cache modifier (MDD or PC2)
or by shape keys. Go to a frame, press "Mark key frame", move vertices in
edit mode: the selected vertices that moved are handles, the selected ones
that did not are held. Set beta, the window and the region of interest in
the panel (3D view > sidebar > meshseq) and press "Space-time edit". The
result is written as ``<blend>_<object>_meshseq.pc2`` next to the .blend and
the Mesh Cache modifier is pointed at it; the original cache is untouched
("Original cache" switches back). Progress is shown in the status bar and
Esc cancels.
"""

bl_info = {
    "name": "meshseq: space-time edit",
    "author": "meshseq",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D View > Sidebar > meshseq",
    "description": "Space-time ARAP editing of mesh animations (Mesh Cache or shape keys)",
    "category": "Animation",
}

import importlib
import os
import sys

_HERE = os.path.dirname(os.path.abspath(__file__))


def _import_binding():
    """The ``meshseq`` package: installed, or from the source tree
    (``bindings/python`` two levels up), or from ``$MESHSEQ_PYTHON``."""
    try:
        return importlib.import_module("meshseq")
    except ImportError:
        pass
    for path in (os.environ.get("MESHSEQ_PYTHON"),
                 os.path.normpath(os.path.join(_HERE, "..", "..", "..", "bindings", "python"))):
        if path and os.path.isdir(os.path.join(path, "meshseq")) and path not in sys.path:
            sys.path.append(path)
    return importlib.import_module("meshseq")


from . import edit, panel  # noqa: E402

_classes = edit.CLASSES + panel.CLASSES


def register():
    import bpy

    _import_binding()
    for cls in _classes:
        bpy.utils.register_class(cls)
    bpy.types.Object.meshseq = bpy.props.PointerProperty(type=edit.MeshseqSettings)


def unregister():
    import bpy

    del bpy.types.Object.meshseq
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
