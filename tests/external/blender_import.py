# SPDX-License-Identifier: GPL-3.0-or-later
# Imports one .glb with Blender's own glTF importer, headless, and prints one line
#   CHIMERA_BLENDER {"armatures": n, "bones": n, "meshes": n, "skinned_meshes": n, "actions": [names]}
# Run: blender -b --factory-startup --python-exit-code 1 --python blender_import.py -- FILE.glb
# (--python-exit-code 1 makes an exception in this script a non-zero exit; Blender exits 0 otherwise).
import json
import sys

# Debian's Blender 3.4 importer still uses numpy.bool, which numpy 1.24 removed.
import numpy

if not hasattr(numpy, "bool"):
    numpy.bool = bool

import bpy

path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
result = bpy.ops.import_scene.gltf(filepath=path)  # raises RuntimeError when the importer fails
if "FINISHED" not in result:
    raise RuntimeError(f"glTF import of {path} returned {result}")

armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
meshes = [o for o in bpy.data.objects if o.type == "MESH"]
skinned = [m for m in meshes if any(md.type == "ARMATURE" and md.object for md in m.modifiers)]
summary = {
    "armatures": len(armatures),
    "bones": sum(len(a.data.bones) for a in armatures),
    "meshes": len(meshes),
    "skinned_meshes": len(skinned),
    "triangles": sum(sum(len(p.vertices) - 2 for p in m.data.polygons) for m in meshes),
    "actions": [a.name for a in bpy.data.actions],
}
print("CHIMERA_BLENDER " + json.dumps(summary), flush=True)
