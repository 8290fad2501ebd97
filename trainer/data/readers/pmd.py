"""0 A.D. PMD mesh reader (versions 3 and 4).

Layout (little-endian): "PSMD", u32 version, u32 data size, u32 vertex
count, [v4: u32 UV set count], then per vertex f32[3] position, f32[3]
normal, n x f32[2] UV sets, u8[4] bone ids, f32[4] bone weights; then u32
face count and u16[3] per face.  Props and bones follow and are ignored.
UV set 0 is the diffuse layout.
"""

import numpy as np

from . import FormatError, Reader, Submesh


def read_pmd(data, name="pmd"):
    r = Reader(data)
    if r.bytes(4) != b"PSMD":
        raise FormatError("not a PMD file")
    version = r.u32()
    if version not in (3, 4):
        raise FormatError("unsupported PMD version %d" % version)
    r.u32()  # data size
    nverts = r.u32()
    nuvs = r.u32() if version >= 4 else 1
    if nuvs > 16:
        raise FormatError("implausible UV set count %d" % nuvs)
    vdt = np.dtype([("pos", "<f4", 3), ("nrm", "<f4", 3), ("uv", "<f4", (max(nuvs, 1), 2)),
                    ("bones", "u1", 4), ("weights", "<f4", 4)]) if nuvs > 0 else \
        np.dtype([("pos", "<f4", 3), ("nrm", "<f4", 3), ("bones", "u1", 4), ("weights", "<f4", 4)])
    verts = r.array(vdt, nverts)
    nfaces = r.u32()
    faces = r.array("<u2", nfaces * 3).reshape(-1, 3)
    uvs = verts["uv"][:, 0, :] if nuvs > 0 else None
    return [Submesh(name, verts["pos"], uvs, faces)]
