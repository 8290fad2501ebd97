"""Mesh readers for the seamgen dataset build.

Every reader returns a list of Submesh objects.  A submesh keeps the file's
own vertex split: positions and UVs are indexed separately (faces_v,
faces_t) so formats that index texture coordinates on their own (MD2, OBJ)
and formats with one UV per vertex (PMD, G3D, SPM; there faces_t is
faces_v) share one representation.  Nothing is welded here.
"""

import numpy as np


class FormatError(Exception):
    """The file is not in the expected format (or an unsupported version)."""


class Submesh:
    __slots__ = ("name", "positions", "uvs", "faces_v", "faces_t")

    def __init__(self, name, positions, uvs, faces_v, faces_t=None):
        self.name = name
        self.positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
        self.uvs = None if uvs is None else np.asarray(uvs, dtype=np.float64).reshape(-1, 2)
        self.faces_v = np.asarray(faces_v, dtype=np.int64).reshape(-1, 3)
        if faces_t is None:
            faces_t = self.faces_v if self.uvs is not None else None
        self.faces_t = None if faces_t is None else np.asarray(faces_t, dtype=np.int64).reshape(-1, 3)

    @property
    def has_uvs(self):
        return self.uvs is not None and self.faces_t is not None and len(self.uvs) > 0

    def __repr__(self):
        return "Submesh(%r, %d verts, %d uvs, %d faces)" % (
            self.name, len(self.positions), 0 if self.uvs is None else len(self.uvs), len(self.faces_v))


class Reader:
    """Little-endian cursor over a bytes buffer with bounds checks."""

    __slots__ = ("buf", "pos")

    def __init__(self, buf, pos=0):
        self.buf = memoryview(buf)
        self.pos = pos

    def need(self, n):
        if n < 0 or self.pos + n > len(self.buf):
            raise FormatError("truncated: need %d bytes at offset %d of %d" % (n, self.pos, len(self.buf)))

    def bytes(self, n):
        self.need(n)
        b = bytes(self.buf[self.pos:self.pos + n])
        self.pos += n
        return b

    def skip(self, n):
        self.need(n)
        self.pos += n

    def u8(self):
        self.need(1)
        v = self.buf[self.pos]
        self.pos += 1
        return v

    def _scalar(self, dtype, size):
        self.need(size)
        v = np.frombuffer(self.buf, dtype=dtype, count=1, offset=self.pos)[0]
        self.pos += size
        return v

    def u16(self):
        return int(self._scalar("<u2", 2))

    def u32(self):
        return int(self._scalar("<u4", 4))

    def i32(self):
        return int(self._scalar("<i4", 4))

    def f32(self):
        return float(self._scalar("<f4", 4))

    def array(self, dtype, count):
        dt = np.dtype(dtype)
        self.need(dt.itemsize * count)
        a = np.frombuffer(self.buf, dtype=dt, count=count, offset=self.pos)
        self.pos += dt.itemsize * count
        return a

    def cstr(self, n):
        return self.bytes(n).split(b"\0", 1)[0].decode("latin-1")
