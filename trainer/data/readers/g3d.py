"""MegaGlest G3D model reader (version 4 only).

Layout (little-endian): "G3D", u8 version (4), u16 mesh count, u8 model
type; per mesh: char[64] name, u32 frame count, u32 vertex count, u32 index
count, f32[3] diffuse, f32[3] specular, f32 specular power, f32 opacity,
u32 properties, u32 texture flags, then char[64] per set bit among the 5
low flag bits; then frames x vertices x f32[3] positions, the same count of
f32[3] normals, vertices x f32[2] UVs when any texture flag is set, and
indices x u32.  Frame 0 is used.
"""

import numpy as np

from . import FormatError, Reader, Submesh


class G3DVersionError(FormatError):
    """An older G3D version; the dataset skips these with a warning."""


def read_g3d(data, name="g3d"):
    r = Reader(data)
    if r.bytes(3) != b"G3D":
        raise FormatError("not a G3D file")
    version = r.u8()
    if version != 4:
        raise G3DVersionError("G3D version %d (only 4 is read)" % version)
    nmeshes = r.u16()
    r.u8()  # model type
    out = []
    for mi in range(nmeshes):
        mname = r.cstr(64)
        nframes = r.u32()
        nverts = r.u32()
        nidx = r.u32()
        r.skip(4 * (3 + 3 + 1 + 1))  # diffuse, specular, specular power, opacity
        r.u32()  # properties
        texflags = r.u32()
        for bit in range(5):
            if texflags & (1 << bit):
                r.skip(64)
        if nframes == 0 and nverts > 0:
            raise FormatError("mesh %d has vertices but no frames" % mi)
        pos = r.array("<f4", nframes * nverts * 3).reshape(max(nframes, 1) if nverts else 0, nverts, 3) \
            if nverts else np.zeros((0, 3), np.float32)
        r.skip(nframes * nverts * 12)  # normals
        uvs = r.array("<f4", nverts * 2).reshape(-1, 2) if texflags else None
        idx = r.array("<u4", nidx)
        if nidx % 3:
            raise FormatError("mesh %d index count %d not a multiple of 3" % (mi, nidx))
        p0 = pos[0] if nverts else pos
        out.append(Submesh(mname or "%s_%d" % (name, mi), p0, uvs, idx.reshape(-1, 3).astype(np.int64)))
    return out
