"""Quake II MD2 model reader (frame 0), as used by UFO:AI.

Header (17 x i32, little-endian): "IDP2", version (8), skin width, skin
height, frame size, then the counts of skins, vertices, texture
coordinates, triangles, GL commands and frames, then the offsets of skins,
texture coordinates, triangles, frames, GL commands and the end.  Texture
coordinates are s16 pairs in texels (divided here by the skin size);
triangles are u16[3] vertex indices and u16[3] texture-coordinate indices;
a frame is f32[3] scale, f32[3] translate, char[16] name, then per vertex
u8[3] position and a u8 normal index (position = byte * scale + translate).

Only the arrays that are used are bounds-checked; the end offset and GL
commands are ignored (UFO:AI writes some of them inconsistently).
"""

import numpy as np

from . import FormatError, Reader, Submesh

HEADER = ["ident", "version", "skinwidth", "skinheight", "framesize", "num_skins", "num_xyz",
          "num_st", "num_tris", "num_glcmds", "num_frames", "ofs_skins", "ofs_st", "ofs_tris",
          "ofs_frames", "ofs_glcmds", "ofs_end"]


def read_md2_header(data):
    if len(data) < 68 or bytes(data[:4]) != b"IDP2":
        raise FormatError("not an MD2 file")
    vals = np.frombuffer(data, dtype="<i4", count=17).tolist()
    return dict(zip(HEADER, vals))


def read_md2(data, name="md2"):
    h = read_md2_header(data)
    if h["version"] != 8:
        raise FormatError("MD2 version %d" % h["version"])
    w, ht = h["skinwidth"], h["skinheight"]
    if w <= 0 or ht <= 0:
        raise FormatError("skin size %dx%d" % (w, ht))
    nv, nst, ntri = h["num_xyz"], h["num_st"], h["num_tris"]
    if h["num_frames"] < 1 or nv < 0 or nst < 0 or ntri < 0:
        raise FormatError("no frames or negative counts")
    st = Reader(data, h["ofs_st"]).array("<i2", nst * 2).reshape(-1, 2).astype(np.float64)
    uvs = st / np.array([w, ht], np.float64)
    tris = Reader(data, h["ofs_tris"]).array("<u2", ntri * 6).reshape(-1, 6).astype(np.int64)
    fr = Reader(data, h["ofs_frames"])
    scale = fr.array("<f4", 3).astype(np.float64)
    translate = fr.array("<f4", 3).astype(np.float64)
    fr.skip(16)
    verts = fr.array("u1", nv * 4).reshape(-1, 4)
    pos = verts[:, :3].astype(np.float64) * scale + translate
    return [Submesh(name, pos, uvs, tris[:, :3], tris[:, 3:])]
