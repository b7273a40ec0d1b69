#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Writes the bad-input corpus of tests/cli/test_cli.cpp into this folder.

Every file in this folder (not in accepted/) must make `chimera inspect` and `chimera convert` fail
with exit code 2 and one error line. accepted/ holds the valid files the corruptions start from, so a
test can tell "rejected for the intended reason" from "the generator writes garbage", plus inputs that
inspect must accept although later stages reject them (a non-manifold fin).

Python standard library only; the output is deterministic. Run: python3 tests/data/bad/make_corpus.py
"""
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
ACCEPTED = os.path.join(HERE, "accepted")

# glTF component types and modes.
FLOAT, UBYTE, USHORT, UINT = 5126, 5121, 5123, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


def write(name, data, folder=HERE):
    if isinstance(data, str):
        data = data.encode("utf-8")
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data)


# ---------------------------------------------------------------------------------------------
# A small skinned glTF: a tetrahedron (4 vertices, 4 outward triangles) bound to a 2-joint chain,
# with one 1-second clip rotating the child joint. Options corrupt one thing at a time.

TET_V = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
TET_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def pad4(b, fill=b"\0"):
    return b + fill * ((4 - len(b) % 4) % 4)


def skinned_gltf(positions=None, faces=None, joints=None, weights=None):
    positions = positions or TET_V
    faces = faces or TET_F
    # Vertices 0,1 follow the root, 2,3 the child, as ubyte joints / float weights (glTF allows both).
    joints = joints or [(0, 0, 0, 0), (0, 0, 0, 0), (1, 0, 0, 0), (1, 0, 0, 0)]
    weights = weights or [(1.0, 0.0, 0.0, 0.0)] * 4

    views, accessors, blob = [], [], b""

    def add(data, target=None):
        nonlocal blob
        blob = pad4(blob)
        v = {"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)}
        if target:
            v["target"] = target
        views.append(v)
        blob += data
        return len(views) - 1

    def accessor(view, ctype, count, typ, **extra):
        accessors.append(dict(bufferView=view, componentType=ctype, count=count, type=typ, **extra))
        return len(accessors) - 1

    # min/max over the finite values only, so that a NaN file has no second, unintended error.
    axis = [[p[i] for p in positions if math.isfinite(p[i])] or [0.0] for i in range(3)]
    pos = accessor(add(b"".join(struct.pack("<3f", *p) for p in positions), ARRAY_BUFFER), FLOAT,
                   len(positions), "VEC3", min=[min(a) for a in axis], max=[max(a) for a in axis])
    idx = accessor(add(b"".join(struct.pack("<3H", *f) for f in faces), ELEMENT_ARRAY_BUFFER), USHORT,
                   3 * len(faces), "SCALAR")
    jnt = accessor(add(b"".join(struct.pack("<4B", *j) for j in joints), ARRAY_BUFFER), UBYTE,
                   len(joints), "VEC4")
    wgt = accessor(add(b"".join(struct.pack("<4f", *w) for w in weights), ARRAY_BUFFER), FLOAT,
                   len(weights), "VEC4")
    # Inverse bind matrices (column-major): root at the origin, child translated by (0, 0.5, 0).
    ident = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    child = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -0.5, 0, 1]
    ibm = accessor(add(struct.pack("<16f", *ident) + struct.pack("<16f", *child)), FLOAT, 2, "MAT4")
    # A clip: the child turns 90 degrees about Z over one second.
    s = math.sqrt(0.5)
    times = accessor(add(struct.pack("<2f", 0.0, 1.0)), FLOAT, 2, "SCALAR", min=[0.0], max=[1.0])
    rots = accessor(add(struct.pack("<8f", 0, 0, 0, 1, 0, 0, s, s)), FLOAT, 2, "VEC4")

    doc = {
        "asset": {"version": "2.0", "generator": "chimera tests/data/bad/make_corpus.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"name": "tetrahedron", "mesh": 0, "skin": 0},
            {"name": "root", "children": [2]},
            {"name": "child", "translation": [0.0, 0.5, 0.0]},
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos, "JOINTS_0": jnt, "WEIGHTS_0": wgt},
                                    "indices": idx, "mode": 4}]}],
        "skins": [{"joints": [1, 2], "inverseBindMatrices": ibm, "skeleton": 1}],
        "animations": [{"name": "Bend",
                        "samplers": [{"input": times, "output": rots, "interpolation": "LINEAR"}],
                        "channels": [{"sampler": 0, "target": {"node": 2, "path": "rotation"}}]}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(pad4(blob))}],
    }
    return doc, pad4(blob)


def glb(doc, blob, magic=b"glTF"):
    js = pad4(json.dumps(doc, separators=(",", ":")).encode(), b" ")
    body = struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(blob), b"BIN\0") + blob
    return magic + struct.pack("<II", 2, 12 + len(body)) + body


def skinned_glb(**kw):
    return glb(*skinned_gltf(**kw))


# ---------------------------------------------------------------------------------------------
# A small IQM v2 file (the format of data/frankie and data/snoutx10k): the tetrahedron with a
# single joint that carries every vertex. Layout from the IQM developer kit's iqm.txt.

def iqm_tetrahedron():
    text = pad4(b"\0tetrahedron\0root\0")
    name_mesh, name_joint = 1, text.index(b"root")
    header_size = 16 + 27 * 4
    IQM_POSITION, IQM_BLENDINDEXES, IQM_BLENDWEIGHTS = 0, 4, 5
    IQM_UBYTE, IQM_FLOAT = 1, 7
    mesh = struct.pack("<6I", name_mesh, 0, 0, len(TET_V), 0, len(TET_F))
    # iqmjoint: name, parent, translate[3], rotate[4] (x, y, z, w), scale[3]
    joint = struct.pack("<Ii10f", name_joint, -1, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1)
    pos = b"".join(struct.pack("<3f", *p) for p in TET_V)
    bidx = struct.pack("<4B", 0, 0, 0, 0) * len(TET_V)
    bwgt = struct.pack("<4B", 255, 0, 0, 0) * len(TET_V)
    tri = b"".join(struct.pack("<3I", *f) for f in TET_F)
    ofs_text = header_size
    ofs_meshes = ofs_text + len(text)
    ofs_joints = ofs_meshes + len(mesh)
    ofs_va = ofs_joints + len(joint)
    ofs_pos = ofs_va + 3 * 20
    ofs_bidx = ofs_pos + len(pos)
    ofs_bwgt = ofs_bidx + len(bidx)
    ofs_tri = ofs_bwgt + len(bwgt)
    size = ofs_tri + len(tri)
    va = (struct.pack("<5I", IQM_POSITION, 0, IQM_FLOAT, 3, ofs_pos) +
          struct.pack("<5I", IQM_BLENDINDEXES, 0, IQM_UBYTE, 4, ofs_bidx) +
          struct.pack("<5I", IQM_BLENDWEIGHTS, 0, IQM_UBYTE, 4, ofs_bwgt))
    fields = [2, size, 0,                      # version, filesize, flags
              len(text), ofs_text,             # text
              1, ofs_meshes,                   # meshes
              3, len(TET_V), ofs_va,           # vertex arrays, vertexes
              len(TET_F), ofs_tri, 0,          # triangles, adjacency
              1, ofs_joints,                   # joints
              0, 0, 0, 0,                      # poses, anims
              0, 0, 0, 0,                      # frames, framechannels, ofs_frames, ofs_bounds
              0, 0, 0, 0]                      # comments, extensions
    assert len(fields) == 27
    out = b"INTERQUAKEMODEL\0" + struct.pack("<27I", *fields) + text + mesh + joint + va + pos + bidx + bwgt + tri
    assert len(out) == size
    return out


# ---------------------------------------------------------------------------------------------

def off(vertices, faces, header="OFF"):
    lines = [header, f"{len(vertices)} {len(faces)} 0"]
    lines += [" ".join(str(c) for c in v) for v in vertices]
    lines += ["3 " + " ".join(str(i) for i in f) for f in faces]
    return "\n".join(lines) + "\n"


BVH_HIERARCHY = """HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
\tJOINT Spine
\t{
\t\tOFFSET 0 10 0
\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 10 0
\t\t}
\t}
}
MOTION
Frames: 3
Frame Time: 0.0333333
"""


def main():
    os.makedirs(ACCEPTED, exist_ok=True)
    for name in os.listdir(HERE):
        # fuzz/ holds inputs the fuzzers found (tests/io/test_bad_corpus.cpp), kept as they are.
        if name not in ("make_corpus.py", "README.txt", "accepted", "fuzz") and not name.startswith("."):
            os.remove(os.path.join(HERE, name))

    # Valid inputs the corruptions start from (accepted/ : must load).
    good = skinned_glb()
    write("skinned_tetrahedron.glb", good, ACCEPTED)
    write("tetrahedron.off", off(TET_V, TET_F), ACCEPTED)
    write("tetrahedron.iqm", iqm_tetrahedron(), ACCEPTED)
    write("two_joints.bvh", BVH_HIERARCHY + "0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 10 0 0\n0 0 0 0 0 0 20 0 0\n",
          ACCEPTED)
    # Exported captures whose "Frames:" count is wrong: they load with one warning line, using
    # the frame lines present (5 promised, 3 there; 2 promised, 3 there).
    frames3 = "0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 10 0 0\n0 0 0 0 0 0 20 0 0\n"
    write("frames_count_too_high.bvh", BVH_HIERARCHY.replace("Frames: 3", "Frames: 5") + frames3, ACCEPTED)
    write("frames_count_too_low.bvh", BVH_HIERARCHY.replace("Frames: 3", "Frames: 2") + frames3, ACCEPTED)
    # A root without position channels: an in-place capture.
    write("in_place_root.bvh",
          BVH_HIERARCHY.replace("CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation",
                                "CHANNELS 3 Zrotation Yrotation Xrotation")
          + "0 0 0 0 0 0\n0 0 0 10 0 0\n0 0 0 20 0 0\n", ACCEPTED)
    # A fin: three triangles share the edge (0,1). Inspect reports it; merge and print reject it.
    fin_v = TET_V + [(0.5, -1.0, 0.5)]
    write("nonmanifold_fin.off", off(fin_v, TET_F + [(0, 1, 4)]), ACCEPTED)

    # glTF binary
    write("truncated.glb", good[: len(good) // 2])
    write("wrong_magic.glb", b"glTX" + good[4:])
    write("index_out_of_range.glb", skinned_glb(faces=TET_F[:3] + [(1, 2, 99)]))
    write("nan_position.glb", skinned_glb(positions=TET_V[:3] + [(0.0, float("nan"), 1.0)]))
    write("inf_position.glb", skinned_glb(positions=TET_V[:3] + [(0.0, float("inf"), 1.0)]))
    write("joint_out_of_range.glb",
          skinned_glb(joints=[(0, 0, 0, 0), (0, 0, 0, 0), (1, 0, 0, 0), (7, 0, 0, 0)]))
    write("weights_sum_half.glb", skinned_glb(weights=[(0.5, 0.0, 0.0, 0.0)] * 4))
    # glTF with an external buffer that is not there
    doc, _ = skinned_gltf()
    doc["buffers"][0]["uri"] = "missing_buffer.bin"
    write("missing_bin.gltf", json.dumps(doc, indent=1) + "\n")

    # OFF
    write("no_faces.off", off(TET_V, []))
    write("nan.off", off(TET_V[:3] + [("nan", 0.0, 1.0)], TET_F))
    write("inf.off", off(TET_V[:3] + [("inf", 0.0, 1.0)], TET_F))
    write("index_out_of_range.off", off(TET_V, TET_F[:3] + [(1, 2, 4)]))

    # IQM cut short: the header promises more than the file holds
    iqm = iqm_tetrahedron()
    write("truncated.iqm", iqm[: len(iqm) * 2 // 3])

    # BVH: 9 channels, but the second frame has 7 values
    write("wrong_values_per_frame.bvh",
          BVH_HIERARCHY + "0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 10\n0 0 0 0 0 0 20 0 0\n")

    # BVH: a frame time of 0 and a negative one (no clock), and frame lines that all hold fewer
    # values (6) than the CHANNELS declare (9)
    write("frame_time_zero.bvh", BVH_HIERARCHY.replace("Frame Time: 0.0333333", "Frame Time: 0") + frames3)
    write("frame_time_negative.bvh", BVH_HIERARCHY.replace("Frame Time: 0.0333333", "Frame Time: -0.0333333") + frames3)
    write("too_few_values.bvh", BVH_HIERARCHY + "0 0 0 0 0 0\n0 0 0 0 0 0\n0 0 0 0 0 0\n")

    # Not models at all
    write("text_named.glb", "This is a plain text file, not a glTF binary.\n")
    write("png_named.obj", b"\x89PNG\r\n\x1a\n" + struct.pack(">I4sIIBBBBB", 13, b"IHDR", 1, 1, 8, 6, 0, 0, 0)
          + struct.pack(">I", 0x1F15C489) + b"\0\0\0\0IEND\xaeB`\x82")
    write("empty.glb", b"")


if __name__ == "__main__":
    main()
