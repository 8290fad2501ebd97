#!/usr/bin/env python3
"""Writes small valid seed inputs for the fuzz targets (no downloads).

    tests/fuzz/make_seeds.py OUT_DIR   ->  OUT_DIR/{obj,ply,off,stl,gltf,weights}/...
"""
import math
import os
import struct
import sys
import zlib

# A unit cube with per-corner UVs, quads, and one triangle fan.
CUBE_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
CUBE_Q = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
CUBE_T = [t for q in CUBE_Q for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]


def tri_normal(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    l = math.sqrt(sum(x * x for x in n)) or 1.0
    return tuple(x / l for x in n)


def obj_files():
    lines = [f"v {x} {y} {z}" for x, y, z in CUBE_V]
    lines += ["vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1"]
    lines += ["f " + " ".join(f"{v + 1}/{k + 1}" for k, v in enumerate(q)) for q in CUBE_Q]
    yield "cube_uv.obj", ("\n".join(lines) + "\n").encode()
    yield "tri.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n"
    yield "negative.obj", b"o a\ng b\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf -4 -3 -2\nf -3 -1 -2\ns 1\n"


def ply_files():
    head = ["ply", "format ascii 1.0", f"element vertex {len(CUBE_V)}", "property float x",
            "property float y", "property float z", "property float s", "property float t",
            f"element face {len(CUBE_Q)}", "property list uchar int vertex_indices", "end_header"]
    body = [f"{x} {y} {z} {x} {y}" for x, y, z in CUBE_V] + ["4 " + " ".join(map(str, q)) for q in CUBE_Q]
    yield "cube_ascii.ply", ("\n".join(head + body) + "\n").encode()
    head = ["ply", "format binary_little_endian 1.0", f"element vertex {len(CUBE_V)}", "property float x",
            "property float y", "property float z", f"element face {len(CUBE_T)}",
            "property list uchar int vertex_indices", "end_header"]
    data = b"".join(struct.pack("<3f", *p) for p in CUBE_V)
    data += b"".join(struct.pack("<B3i", 3, *t) for t in CUBE_T)
    yield "cube_binary.ply", ("\n".join(head) + "\n").encode() + data


def off_files():
    body = [f"{x} {y} {z}" for x, y, z in CUBE_V] + ["4 " + " ".join(map(str, q)) for q in CUBE_Q]
    yield "cube.off", ("\n".join(["OFF", f"{len(CUBE_V)} {len(CUBE_Q)} 0"] + body) + "\n").encode()
    yield "tri.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
    yield "tri_color.off", b"COFF\n3 1 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n3 0 1 2 10 20 30\n"
    yield "tri_normal.off", b"NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n"
    data = struct.pack("<3I", len(CUBE_V), len(CUBE_Q), 0) + b"".join(struct.pack("<3f", *p) for p in CUBE_V)
    data += b"".join(struct.pack("<5I", 4, *q) for q in CUBE_Q)
    yield "cube_binary.off", b"OFF BINARY\n" + data


def stl_files():
    lines = ["solid cube"]
    for t in CUBE_T:
        p = [CUBE_V[i] for i in t]
        lines.append("facet normal %g %g %g" % tri_normal(*p))
        lines.append("outer loop")
        lines += ["vertex %g %g %g" % q for q in p]
        lines += ["endloop", "endfacet"]
    lines.append("endsolid cube")
    yield "cube_ascii.stl", ("\n".join(lines) + "\n").encode()
    data = b"seamgen binary stl seed".ljust(80, b" ") + struct.pack("<I", len(CUBE_T))
    for t in CUBE_T:
        p = [CUBE_V[i] for i in t]
        data += struct.pack("<3f", *tri_normal(*p)) + b"".join(struct.pack("<3f", *q) for q in p) + b"\0\0"
    yield "cube_binary.stl", data


def _str(s):
    b = s.encode()
    return struct.pack("<Q", len(b)) + b


def weights_image(meta, tensors):
    """meta: list of (key, type code, encoded value); tensors: (name, dtype, dims, bytes)."""
    body = b"".join(_str(k) + struct.pack("<I", t) + v for k, t, v in meta)
    table_size = sum(8 + len(n) + 8 + 8 * len(d) + 16 for n, _, d, _ in tensors)
    data_off = (64 + len(body) + table_size + 63) // 64 * 64
    off, placed, table = data_off, [], b""
    for n, dt, dims, data in tensors:
        table += _str(n) + struct.pack(f"<II{len(dims)}QQQ", dt, len(dims), *dims, off, len(data))
        placed.append((off, data))
        off = (off + len(data) + 63) // 64 * 64
    size = placed[-1][0] + len(placed[-1][1]) if placed else data_off
    img = bytearray(size)
    img[64:64 + len(body) + len(table)] = body + table
    for o, d in placed:
        img[o:o + len(d)] = d
    img[0:64] = struct.pack("<8sIIQIIQQQQ", b"SEAMGENW", 1, 64, size, 0, 0, len(meta), len(tensors), data_off, 0)
    crc = zlib.crc32(bytes(img[28:]), zlib.crc32(bytes(img[:24])))
    img[24:28] = struct.pack("<I", crc)
    return bytes(img)


def weights_files():
    meta = [("general.architecture", 0, _str("seamgen-test")),
            ("decoder.layers", 1, struct.pack("<q", 2)),
            ("rope.theta", 2, struct.pack("<d", 10000.0)),
            ("tied", 3, b"\x01"),
            ("dims", 4, struct.pack("<Q3q", 3, 8, 16, 32)),
            ("scales", 5, struct.pack("<Q2d", 2, 0.5, 2.0)),
            ("names", 6, struct.pack("<Q", 2) + _str("a") + _str("bc"))]
    tensors = [("w.f32", 0, [2, 3], struct.pack("<6f", *range(6))),
               ("w.f16", 1, [4], struct.pack("<4H", 0x3C00, 0x4000, 0x7C00, 0x8001)),
               ("w.bf16", 2, [2, 2], struct.pack("<4H", 0x3F80, 0x4000, 0x7F80, 0x7FC0)),
               ("w.i32", 3, [3], struct.pack("<3i", -1, 0, 1)),
               ("w.i8", 4, [1, 1, 2], b"\x80\x7f"),
               ("w.u8", 5, [5], b"\x00\x01\x02\x03\xff")]
    yield "full.sgw", weights_image(meta, tensors)
    yield "meta_only.sgw", weights_image(meta[:1], [])
    yield "one_tensor.sgw", weights_image(meta[:1], tensors[:1])


def _gltf_json(buffer_uri, n_bytes):
    import json
    # Two primitives of one mesh: an indexed quad (uint16 indices) with
    # TEXCOORD_0 and a non-indexed triangle; one node with a non-uniform scale.
    return {
        "asset": {"version": "2.0"},
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "scale": [1, 2, 1]}],
        "meshes": [{"name": "quad", "primitives": [
            {"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0},
            {"attributes": {"POSITION": 3}, "mode": 4}]}],
        "materials": [{"name": "m"}],
        "buffers": ([{"byteLength": n_bytes, "uri": buffer_uri}] if buffer_uri else [{"byteLength": n_bytes}]),
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                        {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                        {"buffer": 0, "byteOffset": 80, "byteLength": 12},
                        {"buffer": 0, "byteOffset": 92, "byteLength": 36}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
                      {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"},
                      {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 1], "max": [1, 1, 1]}],
    }


def gltf_files():
    import base64
    import json
    quad = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    data = b"".join(struct.pack("<3f", *p) for p in quad)
    data += b"".join(struct.pack("<2f", p[0], p[1]) for p in quad)
    data += struct.pack("<6H", 0, 1, 2, 0, 2, 3)
    data += b"".join(struct.pack("<3f", *p) for p in [(0, 0, 1), (1, 0, 1), (0, 1, 1)])
    uri = "data:application/octet-stream;base64," + base64.b64encode(data).decode()
    yield "quad.gltf", json.dumps(_gltf_json(uri, len(data))).encode()
    js = json.dumps(_gltf_json(None, len(data))).encode()
    js += b" " * (-len(js) % 4)
    binc = data + b"\0" * (-len(data) % 4)
    glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(binc))
    glb += struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(binc), b"BIN\0") + binc
    yield "quad.glb", glb
    # Buffer URIs: the asset folder's buf.bin (fuzz_load_gltf puts 128 bytes
    # there) and ways out of the folder to its secret.bin, each with an image
    # whose bufferView would carry the foreign bytes into the output.
    for name, u in (("uri_sibling", "buf.bin"), ("uri_dotdot", "../secret.bin"),
                    ("uri_percent", "%2e%2e/secret.bin"), ("uri_sub", "sub/../../secret.bin"),
                    ("uri_absolute", "/etc/hostname"), ("uri_missing", "missing.bin"),
                    ("uri_backslash", "..\\secret.bin"), ("uri_file", "file:///etc/hostname")):
        j = _gltf_json(uri, len(data))
        j["buffers"].append({"byteLength": 64, "uri": u})
        j["bufferViews"].append({"buffer": 1, "byteOffset": 0, "byteLength": 64})
        j["images"] = [{"bufferView": 4, "mimeType": "image/png"}]
        yield name + ".gltf", json.dumps(j).encode()
    # Deep JSON: nested arrays and objects in extras (the reader's depth limit).
    for depth in (60, 70, 400):
        j = _gltf_json(uri, len(data))
        j["extras"] = "__NEST__"
        text = json.dumps(j)
        yield f"nest_arrays_{depth}.gltf", text.replace('"__NEST__"', "[" * depth + "]" * depth).encode()
        yield f"nest_objects_{depth}.gltf", text.replace('"__NEST__"', '{"a":' * depth + "0" + "}" * depth).encode()


def main():
    out = sys.argv[1]
    for sub, gen in (("obj", obj_files), ("ply", ply_files), ("off", off_files), ("stl", stl_files),
                     ("gltf", gltf_files), ("weights", weights_files)):
        os.makedirs(os.path.join(out, sub), exist_ok=True)
        for name, data in gen():
            with open(os.path.join(out, sub, name), "wb") as f:
                f.write(data)


if __name__ == "__main__":
    main()
