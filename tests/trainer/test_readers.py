"""Reader tests on small files written here in each format's byte layout."""

import gzip
import os
import struct
import sys
import tempfile
import unittest

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
if REPO not in sys.path:
    sys.path.insert(0, REPO)

from trainer.data.readers import FormatError  # noqa: E402
from trainer.data.readers import c4group  # noqa: E402
from trainer.data.readers.g3d import G3DVersionError, read_g3d  # noqa: E402
from trainer.data.readers.md2 import read_md2  # noqa: E402
from trainer.data.readers.pmd import read_pmd  # noqa: E402
from trainer.data.readers.spm import read_spm, read_spm_ex  # noqa: E402

# A unit quad as two triangles, with a UV split: 4 positions, 4 UVs.
POS = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
UV = np.array([[0, 0], [0.5, 0], [0.5, 0.25], [0, 0.25]], np.float32)
FACES = np.array([[0, 1, 2], [0, 2, 3]], np.int64)


def f32(*v):
    return struct.pack("<%df" % len(v), *v)


# --- PMD ----------------------------------------------------------------------

def make_pmd(version, uv_sets):
    body = bytearray()
    body += struct.pack("<I", len(POS))
    if version >= 4:
        body += struct.pack("<I", len(uv_sets))
    for i in range(len(POS)):
        body += f32(*POS[i]) + f32(0, 0, 1)
        for s in uv_sets:
            body += f32(*s[i])
        body += bytes([0xFF, 0xFF, 0xFF, 0xFF]) + f32(0, 0, 0, 0)
    body += struct.pack("<I", len(FACES))
    for f in FACES:
        body += struct.pack("<3H", *f)
    body += struct.pack("<I", 0)  # bones
    body += struct.pack("<I", 0)  # props
    return b"PSMD" + struct.pack("<II", version, len(body)) + bytes(body)


class TestPMD(unittest.TestCase):
    def test_v3(self):
        (sm,) = read_pmd(make_pmd(3, [UV]))
        np.testing.assert_array_equal(sm.positions, POS)
        np.testing.assert_array_equal(sm.uvs, UV)
        np.testing.assert_array_equal(sm.faces_v, FACES)
        np.testing.assert_array_equal(sm.faces_t, FACES)

    def test_v4_uses_uv_set_0(self):
        other = UV[::-1] + 3
        (sm,) = read_pmd(make_pmd(4, [UV, other]))
        np.testing.assert_array_equal(sm.positions, POS)
        np.testing.assert_array_equal(sm.uvs, UV)
        np.testing.assert_array_equal(sm.faces_v, FACES)

    def test_v4_without_uvs(self):
        (sm,) = read_pmd(make_pmd(4, []))
        self.assertFalse(sm.has_uvs)
        np.testing.assert_array_equal(sm.positions, POS)

    def test_rejects_other_versions_and_truncation(self):
        with self.assertRaises(FormatError):
            read_pmd(make_pmd(3, [UV])[:60])
        data = bytearray(make_pmd(3, [UV]))
        data[4] = 2
        with self.assertRaises(FormatError):
            read_pmd(bytes(data))


# --- G3D ----------------------------------------------------------------------

def g3d_mesh(name, frames, uv, faces, texflags, textures=()):
    nverts = len(frames[0])
    b = bytearray(name.encode().ljust(64, b"\0"))
    b += struct.pack("<III", len(frames), nverts, faces.size)
    b += f32(1, 1, 1) + f32(0, 0, 0) + f32(1) + f32(1)
    b += struct.pack("<II", 0, texflags)
    for t in textures:
        b += t.encode().ljust(64, b"\0")
    for fr in frames:
        for p in fr:
            b += f32(*p)
    for fr in frames:
        for _ in fr:
            b += f32(0, 0, 1)
    if texflags:
        for t in uv:
            b += f32(*t)
    b += struct.pack("<%dI" % faces.size, *faces.ravel())
    return bytes(b)


def make_g3d(meshes, version=4):
    return b"G3D" + bytes([version]) + struct.pack("<HB", len(meshes), 0) + b"".join(meshes)


class TestG3D(unittest.TestCase):
    def test_v4_with_textures_uses_frame_0(self):
        frame1 = POS + 10
        # flags 0b101: diffuse and a third texture -> two names
        m = g3d_mesh("quad", [POS, frame1], UV, FACES, 0b101, ["diffuse.tga", "normal.tga"])
        tri = np.array([[0, 1, 2]], np.int64)
        m2 = g3d_mesh("tri", [POS[:3] * 2], UV[:3], tri, 1, ["d.tga"])
        a, b = read_g3d(make_g3d([m, m2]))
        self.assertEqual(a.name, "quad")
        np.testing.assert_array_equal(a.positions, POS)
        np.testing.assert_array_equal(a.uvs, UV)
        np.testing.assert_array_equal(a.faces_v, FACES)
        np.testing.assert_array_equal(b.positions, POS[:3] * 2)
        np.testing.assert_array_equal(b.uvs, UV[:3])
        np.testing.assert_array_equal(b.faces_v, tri)

    def test_v4_without_textures(self):
        m = g3d_mesh("plain", [POS], None, FACES, 0)
        m2 = g3d_mesh("tex", [POS], UV, FACES, 1, ["x.tga"])
        a, b = read_g3d(make_g3d([m, m2]))
        self.assertFalse(a.has_uvs)
        np.testing.assert_array_equal(a.positions, POS)
        np.testing.assert_array_equal(a.faces_v, FACES)
        self.assertTrue(b.has_uvs)
        np.testing.assert_array_equal(b.uvs, UV)

    def test_old_version_is_refused(self):
        with self.assertRaises(G3DVersionError):
            read_g3d(b"G3D\x03" + b"\0" * 16)
        with self.assertRaises(FormatError):
            read_g3d(make_g3d([g3d_mesh("q", [POS], UV, FACES, 1, ["x"])])[:-5])


# --- SPM ----------------------------------------------------------------------

def make_spm(buffers, materials, skinned=False, normals=True, colours=False, tangents=False, tail=b""):
    """buffers: list of (positions, uvs, uvs2 or None, faces, material id)."""
    b = bytearray(b"SP")
    b.append((1 << 3) | (1 if skinned else 2))
    b.append((1 if normals else 0) | (2 if colours else 0) | (4 if tangents else 0))
    b += f32(0, 0, 0, 1, 1, 1)
    b += struct.pack("<H", len(materials))
    for t1, t2 in materials:
        b += bytes([len(t1)]) + t1.encode() + bytes([len(t2)]) + t2.encode()
    b += struct.pack("<H", 1)  # one object
    b += struct.pack("<H", len(buffers))
    for pos, uv, uv2, faces, mat in buffers:
        b += struct.pack("<IIH", len(pos), faces.size, mat)
        has_uv = materials[mat][0] != ""
        for i, p in enumerate(pos):
            b += f32(*p)
            if normals:
                b += struct.pack("<I", 0x1FF << 10)
            if colours:
                b += bytes([128]) if i % 2 == 0 else bytes([10, 20, 30, 40])
            if has_uv:
                b += np.asarray(uv[i], "<f2").tobytes()
                if materials[mat][1] != "":
                    b += np.asarray(uv2[i], "<f2").tobytes()
                if tangents:
                    b += struct.pack("<I", 0x12345678)
            if skinned:
                b += struct.pack("<4h", 0, -1, -1, -1) + np.asarray([1, 0, 0, 0], "<f2").tobytes()
        idx = faces.ravel()
        b += (np.asarray(idx, "u1") if len(pos) <= 255 else np.asarray(idx, "<u2")).tobytes()
    return bytes(b) + tail


def grid(n):
    """An n x n vertex grid with UVs (exact in float16) and its triangles."""
    xs, ys = np.meshgrid(np.arange(n), np.arange(n), indexing="xy")
    pos = np.stack([xs.ravel(), ys.ravel(), np.zeros(n * n)], 1).astype(np.float32)
    uv = (np.stack([xs.ravel(), ys.ravel()], 1) / 32.0).astype(np.float32)
    faces = []
    for y in range(n - 1):
        for x in range(n - 1):
            a = y * n + x
            faces += [[a, a + 1, a + n + 1], [a, a + n + 1, a + n]]
    return pos, uv, np.array(faces, np.int64)


class TestSPM(unittest.TestCase):
    def test_static_u8_indices(self):
        data = make_spm([(POS, UV, None, FACES, 0)], [("tex.png", "")])
        subs, skinned, left = read_spm_ex(data)
        self.assertFalse(skinned)
        self.assertEqual(left, 0)
        (sm,) = subs
        np.testing.assert_array_equal(sm.positions, POS)
        np.testing.assert_array_equal(sm.uvs, UV)
        np.testing.assert_array_equal(sm.faces_v, FACES)

    def test_static_u16_indices(self):
        pos, uv, faces = grid(18)          # 324 vertices > 255
        data = make_spm([(pos, uv, uv * 0.5, faces, 0)], [("a.png", "lightmap.png")], tangents=True)
        (sm,) = read_spm(data)
        np.testing.assert_array_equal(sm.positions, pos)
        np.testing.assert_array_equal(sm.uvs, uv)
        np.testing.assert_array_equal(sm.faces_v, faces)

    def test_colours_and_untextured_buffer(self):
        data = make_spm([(POS, UV, None, FACES, 1), (POS + 1, None, None, FACES, 0)],
                        [("", ""), ("b.png", "")], colours=True, tangents=True)
        a, b = read_spm(data)
        np.testing.assert_array_equal(a.positions, POS)
        np.testing.assert_array_equal(a.uvs, UV)
        np.testing.assert_array_equal(a.faces_v, FACES)
        self.assertFalse(b.has_uvs)
        np.testing.assert_array_equal(b.positions, POS + 1)

    def test_skinned_bind_pose(self):
        anim = b"\x01\x00" + b"\xAB" * 57   # armature data that the reader ignores
        data = make_spm([(POS, UV, None, FACES, 0)], [("skin.png", "")], skinned=True, tail=anim)
        subs, skinned, left = read_spm_ex(data)
        self.assertTrue(skinned)
        self.assertEqual(left, len(anim))
        (sm,) = subs
        np.testing.assert_array_equal(sm.positions, POS)
        np.testing.assert_array_equal(sm.uvs, UV)
        np.testing.assert_array_equal(sm.faces_v, FACES)

    def test_rejects_bad_header(self):
        with self.assertRaises(FormatError):
            read_spm(b"SP" + bytes([(2 << 3) | 2]) + b"\0" * 40)
        with self.assertRaises(FormatError):
            read_spm(make_spm([(POS, UV, None, FACES, 0)], [("t", "")])[:-3])


# --- MD2 ----------------------------------------------------------------------

def make_md2(skin=(64, 32)):
    # Texture coordinates indexed on their own: 5 st pairs for 4 vertices.
    st = np.array([[0, 0], [32, 0], [32, 16], [0, 16], [64, 32]], np.int16)
    tris = np.array([[0, 1, 2, 0, 1, 2], [0, 2, 3, 4, 2, 3]], np.uint16)
    scale = np.array([0.5, 0.25, 2.0], np.float32)
    translate = np.array([1.0, -2.0, 3.0], np.float32)
    qverts = np.array([[0, 0, 0], [2, 0, 0], [2, 4, 0], [0, 4, 1]], np.uint8)
    skins = b"models/test/skin.png".ljust(64, b"\0")
    ofs_skins = 68
    ofs_st = ofs_skins + len(skins)
    ofs_tris = ofs_st + st.nbytes
    ofs_frames = ofs_tris + tris.nbytes
    frame = scale.tobytes() + translate.tobytes() + b"frame0".ljust(16, b"\0") + \
        np.concatenate([qverts, np.zeros((4, 1), np.uint8)], 1).tobytes()
    ofs_gl = ofs_frames + len(frame)
    # ofs_end deliberately wrong, as in some UFO:AI files
    hdr = struct.pack("<4s16i", b"IDP2", 8, skin[0], skin[1], len(frame), 1, 4, len(st), len(tris), 0, 1,
                      ofs_skins, ofs_st, ofs_tris, ofs_frames, ofs_gl, ofs_gl + 999)
    data = hdr + skins + st.tobytes() + tris.tobytes() + frame
    pos = qverts.astype(np.float64) * scale + translate
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = st.astype(np.float64) / np.array(skin, np.float64)
    return data, pos, uv, tris[:, :3].astype(np.int64), tris[:, 3:].astype(np.int64)


class TestMD2(unittest.TestCase):
    def test_frame0_and_texcoords(self):
        data, pos, uv, fv, ft = make_md2()
        (sm,) = read_md2(data)
        np.testing.assert_allclose(sm.positions, pos)
        np.testing.assert_allclose(sm.uvs, uv)
        np.testing.assert_array_equal(sm.faces_v, fv)
        np.testing.assert_array_equal(sm.faces_t, ft)
        self.assertEqual(sm.uvs[4].tolist(), [1.0, 1.0])

    def test_bad_files(self):
        data, *_ = make_md2(skin=(0, 32))
        with self.assertRaises(FormatError):
            read_md2(data)
        data, *_ = make_md2()
        with self.assertRaises(FormatError):
            read_md2(data[:-10])
        with self.assertRaises(FormatError):
            read_md2(b"IDP3" + data[4:])


# --- C4Group -----------------------------------------------------------------

def group_bytes(entries):
    """Raw (uncompressed) group: entries are (name, bytes) or
    (name, [child entries]) for a child group."""
    blobs = []
    table = bytearray()
    offset = 0
    for name, content in entries:
        child = isinstance(content, list)
        blob = group_bytes(content) if child else content
        table += name.encode().ljust(260, b"\0")
        table += struct.pack("<iiiiiI", 1, 1 if child else 0, len(blob), 0, offset, 0)
        table += b"\0" + struct.pack("<I", 0) + b"\0" + b"\0" * 26
        blobs.append(blob)
        offset += len(blob)
    head = bytearray(c4group.HEADER_SIZE)
    head[:24] = c4group.GROUP_ID
    struct.pack_into("<iii", head, 28, 1, 2, len(entries))
    head[40:40 + 11] = b"seamgen\0\0\0\0"
    return c4group.scramble(bytes(head)) + bytes(table) + b"".join(blobs)


def packed_group(entries):
    gz = gzip.compress(group_bytes(entries))
    return c4group.MAGIC + gz[2:]


class TestC4Group(unittest.TestCase):
    MESH41 = b"\x00\x10[MeshSerializer_v1.41]\n" + bytes(range(40))

    def entries(self):
        return [("Title.txt", b"hello"),
                ("Tools.ocd", [("Hammer.ocd", [("Graphics.mesh", self.MESH41),
                                               ("Graphics.material", b"material Hammer {}")]),
                               ("DefCore.txt", b"[DefCore]")]),
                ("Graphics.mesh", b"\x00\x10[MeshSerializer_v1.8]\nabc")]

    def test_scramble_is_self_inverse(self):
        raw = bytes(range(204))
        self.assertEqual(c4group.scramble(c4group.scramble(raw)), raw)
        self.assertNotEqual(c4group.scramble(raw), raw)

    def test_walk_nested_entries(self):
        raw = c4group.decompress(packed_group(self.entries()))
        got = dict(c4group.walk(raw))
        self.assertEqual(got, {"Title.txt": b"hello",
                               "Tools.ocd/Hammer.ocd/Graphics.mesh": self.MESH41,
                               "Tools.ocd/Hammer.ocd/Graphics.material": b"material Hammer {}",
                               "Tools.ocd/DefCore.txt": b"[DefCore]",
                               "Graphics.mesh": b"\x00\x10[MeshSerializer_v1.8]\nabc"})

    def test_bad_magic_and_id(self):
        with self.assertRaises(FormatError):
            c4group.decompress(gzip.compress(b"x"))
        raw = bytearray(group_bytes([("a", b"b")]))
        raw[0] ^= 1
        with self.assertRaises(FormatError):
            c4group.parse_group(bytes(raw))

    def test_extract_meshes_patches_v141(self):
        from trainer.data.build_dataset import extract_openclonk
        with tempfile.TemporaryDirectory() as tmp:
            root = os.path.join(tmp, "game")
            os.makedirs(root)
            with open(os.path.join(root, "Objects.ocd"), "wb") as fh:
                fh.write(packed_group(self.entries()))
            with open(os.path.join(root, "notes.txt"), "wb") as fh:
                fh.write(b"not a group")
            out = extract_openclonk(root, os.path.join(tmp, "out"))
            self.assertEqual(sorted((r, p) for r, _, p in out),
                             [("Objects.ocd/Graphics.mesh", 0),
                              ("Objects.ocd/Tools.ocd/Hammer.ocd/Graphics.mesh", 1)])
            path = dict((r, f) for r, f, _ in out)["Objects.ocd/Tools.ocd/Hammer.ocd/Graphics.mesh"]
            with open(path, "rb") as fh:
                self.assertEqual(fh.read(), b"\x00\x10[MeshSerializer_v1.8]\n" + bytes(range(40)))
            self.assertTrue(os.path.exists(os.path.join(os.path.dirname(path), "Graphics.material")))


if __name__ == "__main__":
    unittest.main()
