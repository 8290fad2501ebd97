"""SuperTuxKart SPM mesh reader (format version 1, static and skinned).

Layout (little-endian): "SP"; a byte b with version b >> 3 (must be 1) and
type b & ~8 (1 skinned, 2 static; 0, space-partitioned, is not used); a
flags byte (bit 0 normals, bit 1 vertex colours, bit 2 tangents); bounding
box f32[6]; u16 material count, each two u8-length-prefixed texture names;
u16 object count, each a u16 buffer count, each buffer u32 vertex count,
u32 index count, u16 material id, then the vertices and indices.

Per vertex: f32[3] position; u32 packed normal if flagged; a colour byte
(three more unless it is 128) if flagged; when the material's first texture
name is non-empty: UV as 2 x float16, a second UV (2 x float16) if the
second name is non-empty, and a u32 tangent if flagged; for skinned files
16 bytes of joints and weights.  Indices are u8 when the buffer has at most
255 vertices, else u16.  Skinned files then carry armature and animation
data, which is ignored: the stored positions are the bind pose.
"""

import numpy as np

from . import FormatError, Reader, Submesh


def read_spm(data, name="spm"):
    return read_spm_ex(data, name)[0]


def read_spm_ex(data, name="spm"):
    """Return (submeshes, skinned, bytes left after the mesh data): one
    submesh per buffer; buffers whose material has no first texture carry no
    UVs and come back with uvs None.  Static files should leave 0 bytes."""
    r = Reader(data)
    if r.bytes(2) != b"SP":
        raise FormatError("not an SPM file")
    b = r.u8()
    version = b >> 3
    kind = b & ~0x08
    if version != 1:
        raise FormatError("SPM version %d" % version)
    if kind not in (1, 2):
        raise FormatError("SPM type %d not supported" % kind)
    skinned = kind == 1
    flags = r.u8()
    has_normal = bool(flags & 1)
    has_colour = bool(flags & 2)
    has_tangent = bool(flags & 4)
    r.skip(24)  # bounding box
    nmat = r.u16()
    materials = []
    for _ in range(nmat):
        t1 = r.bytes(r.u8()).decode("latin-1")
        t2 = r.bytes(r.u8()).decode("latin-1")
        materials.append((t1, t2))
    nobj = r.u16()
    out = []
    for oi in range(nobj):
        nbuf = r.u16()
        for bi in range(nbuf):
            nv = r.u32()
            ni = r.u32()
            mat = r.u16()
            if mat >= len(materials):
                raise FormatError("material id %d out of %d" % (mat, len(materials)))
            uv1 = materials[mat][0] != ""
            uv2 = uv1 and materials[mat][1] != ""
            # Bytes after the UV: second UV, tangent (only stored with a
            # first UV), joints and weights.
            tail = (4 if uv2 else 0) + (4 if (uv1 and has_tangent) else 0) + (16 if skinned else 0)
            if not has_colour:
                # Fixed-size vertices: read the buffer in one go.
                fields = [("pos", "<f4", 3)]
                if has_normal:
                    fields.append(("nrm", "<u4"))
                if uv1:
                    fields.append(("uv", "<f2", 2))
                if tail:
                    fields.append(("tail", "V%d" % tail))
                vs = r.array(np.dtype(fields), nv)
                pos = vs["pos"].astype(np.float32)
                uvs = vs["uv"].astype(np.float32) if uv1 else None
            else:
                # A colour byte of 128 stands for white, else 3 more bytes.
                pos = np.empty((nv, 3), np.float32)
                uvs = np.empty((nv, 2), np.float32) if uv1 else None
                for i in range(nv):
                    pos[i] = r.array("<f4", 3)
                    if has_normal:
                        r.skip(4)
                    if r.u8() != 128:
                        r.skip(3)
                    if uv1:
                        uvs[i] = r.array("<f2", 2)
                    if tail:
                        r.skip(tail)
            if ni % 3:
                raise FormatError("buffer index count %d not a multiple of 3" % ni)
            idx = r.array("u1" if nv <= 255 else "<u2", ni).astype(np.int64)
            out.append(Submesh("%s_o%d_b%d" % (name, oi, bi), pos, uvs, idx.reshape(-1, 3)))
    return out, skinned, len(r.buf) - r.pos
