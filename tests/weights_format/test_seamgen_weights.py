"""Unit tests of weights_format/python/seamgen_weights.py (run with /usr/bin/python3)."""
import os
import struct
import sys
import tempfile
import unittest
import zlib

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "weights_format", "python"))
import seamgen_weights as sw  # noqa: E402

ARCH = {"general.architecture": "seamgen-test"}
# With only ARCH as metadata, the tensor table starts here:
TABLE = 64 + (8 + 20) + 4 + (8 + len("seamgen-test"))


def reseal(b):
    crc = zlib.crc32(b[28:], zlib.crc32(b[:24]))
    b[24:28] = struct.pack("<I", crc)


class Case(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.path = os.path.join(self.dir.name, "m.sgw")

    def tearDown(self):
        self.dir.cleanup()

    def write_bytes(self, b):
        with open(self.path, "wb") as f:
            f.write(bytes(b))

    def read_bytes(self):
        with open(self.path, "rb") as f:
            return bytearray(f.read())

    def assert_rejected(self, b, code, text):
        self.write_bytes(b)
        with self.assertRaises(sw.WeightsFormatError) as cm:
            sw.read(self.path)
        self.assertEqual(cm.exception.code, code, str(cm.exception))
        self.assertIn(text, str(cm.exception))


class RoundTrip(Case):
    def test_metadata_and_every_dtype(self):
        meta = dict(ARCH, **{
            "decoder.layers": 4, "decoder.rope_theta": 0.1, "flag": False, "neg": -(1 << 63),
            "ints": [1, -2, 3], "floats": [1, 2.5], "names": ["a", "", "\u00fc"],
            "np_ints": np.array([7, 8], dtype=np.int32), "np_floats": np.array([], dtype=np.float64),
            "np_scalar": np.int64(5),
        })
        tensors = {
            "f32": np.random.default_rng(0).standard_normal((3, 7)).astype(np.float32),
            "f16": np.array([1.5, -2], dtype=np.float16),
            "i32": np.array([[-(2**31), 2**31 - 1]], dtype=np.int32),
            "i8": np.array([-128, 5, 127], dtype=np.int8),
            "u8": np.arange(256, dtype=np.uint8).reshape(2, 2, 64),
            "scalar": np.array(2.0, dtype=np.float32),
            "empty": np.zeros((4, 0), dtype=np.int8),
            "fortran": np.asfortranarray(np.arange(6, dtype=np.float32).reshape(2, 3)),
        }
        sw.write(self.path, meta, tensors)
        got_meta, got = sw.read(self.path)
        self.assertEqual(list(got_meta), list(meta))  # order kept
        self.assertEqual(got_meta["decoder.layers"], 4)
        self.assertIsInstance(got_meta["flag"], bool)
        self.assertEqual(got_meta["neg"], -(1 << 63))
        self.assertEqual(got_meta["floats"], [1.0, 2.5])
        self.assertEqual(got_meta["names"], ["a", "", "\u00fc"])
        self.assertEqual(got_meta["np_ints"], [7, 8])
        self.assertEqual(got_meta["np_floats"], [])
        self.assertEqual(got_meta["np_scalar"], 5)
        self.assertEqual(list(got), list(tensors))
        for name, a in tensors.items():
            self.assertEqual(got[name].dtype, a.dtype, name)
            self.assertEqual(got[name].shape, a.shape, name)
            np.testing.assert_array_equal(got[name], a)

    def test_layout(self):
        sw.write(self.path, ARCH, {"a": np.ones(3, np.float32), "b": np.ones(5, np.int8)})
        b = self.read_bytes()
        self.assertEqual(b[:8], b"SEAMGENW")
        version, alignment, file_size, crc = struct.unpack_from("<IIQI", b, 8)
        self.assertEqual((version, alignment, file_size), (1, 64, len(b)))
        self.assertEqual(crc, zlib.crc32(b[28:], zlib.crc32(b[:24])))
        data_offset = struct.unpack_from("<Q", b, 48)[0]
        self.assertEqual(data_offset % 64, 0)
        # a: name(9) dtype ndim dims(8) offset nbytes
        off_a, n_a = struct.unpack_from("<QQ", b, TABLE + 9 + 8 + 8)
        self.assertEqual((off_a, n_a), (data_offset, 12))
        self.assertEqual(len(b), data_offset + 64 + 5)  # b at the next aligned offset
        self.assertFalse(os.path.exists(self.path + ".tmp"))

    def test_bf16_true_converts_float_tensors_only(self):
        tensors = {"w": np.array([1 + 2.0**-8], np.float32), "h": np.array([3], np.float16),
                   "i": np.array([3], np.int32)}
        sw.write(self.path, ARCH, tensors, bf16=True)
        b = self.read_bytes()
        self.assertEqual(struct.unpack_from("<I", b, TABLE + 9)[0], 2)  # w stored as bf16
        _, got = sw.read(self.path)
        self.assertEqual(got["w"].dtype, np.float32)
        self.assertEqual(got["w"][0], 1.0)
        self.assertEqual(got["h"].dtype, np.float32)
        self.assertEqual(got["i"].dtype, np.int32)

    def test_bf16_set(self):
        sw.write(self.path, ARCH, {"a": np.array([0.1], np.float32),
                                   "b": np.array([0.1], np.float32)}, bf16={"a"})
        _, got = sw.read(self.path)
        self.assertNotEqual(got["a"][0], np.float32(0.1))
        self.assertEqual(got["a"][0], sw.bf16_bits_to_f32(sw.f32_to_bf16_bits([0.1]))[0])
        self.assertEqual(got["b"][0], np.float32(0.1))


class Bf16Rounding(unittest.TestCase):
    def bits(self, x):
        return int(sw.f32_to_bf16_bits(np.array([x], np.float32))[0])

    def test_ties_to_even(self):
        self.assertEqual(self.bits(1.0), 0x3F80)
        self.assertEqual(self.bits(1 + 2.0**-8), 0x3F80)        # tie, even stays
        self.assertEqual(self.bits(1 + 3 * 2.0**-8), 0x3F82)    # tie, odd rounds up
        self.assertEqual(self.bits(-(1 + 3 * 2.0**-8)), 0xBF82)
        self.assertEqual(self.bits(1 + 2.0**-8 + 2.0**-20), 0x3F81)  # above the tie

    def test_specials(self):
        self.assertEqual(self.bits(-0.0), 0x8000)
        self.assertEqual(self.bits(np.inf), 0x7F80)
        self.assertEqual(self.bits(np.finfo(np.float32).max), 0x7F80)  # overflows to inf
        signalling = np.array([0x7F800001, 0xFFFFFFFF], np.uint32).view(np.float32)
        out = sw.bf16_bits_to_f32(sw.f32_to_bf16_bits(signalling))
        self.assertTrue(np.isnan(out).all())
        self.assertTrue(np.signbit(out[1]))
        tiny = np.array([2.0**-149], np.float32)  # smallest subnormal rounds to 0
        self.assertEqual(self.bits(tiny[0]), 0)

    def test_nearest_for_random_values(self):
        rng = np.random.default_rng(7)
        u = rng.integers(0, 2**32, 200000, dtype=np.uint64).astype(np.uint32)
        x = u.view(np.float32)
        x = x[np.isfinite(x) & (np.abs(x) < np.finfo(np.float32).max / 2)]
        got = sw.bf16_bits_to_f32(sw.f32_to_bf16_bits(x)).astype(np.float64)
        lo = ((x.view(np.uint32) >> 16) << 16).view(np.float32).astype(np.float64)
        hi = (((x.view(np.uint32) >> 16) + 1) << 16).view(np.float32).astype(np.float64)
        xd = x.astype(np.float64)
        err = np.abs(got - xd)
        self.assertTrue((err <= np.minimum(np.abs(lo - xd), np.abs(hi - xd))).all())
        ties = np.abs(lo - xd) == np.abs(hi - xd)
        got_bits = sw.f32_to_bf16_bits(x[ties])
        self.assertTrue((got_bits & 1 == 0).all())


class Broken(Case):
    def good(self):
        sw.write(self.path, ARCH, {"t": np.arange(4, dtype=np.float32),
                                   "u": np.arange(4, dtype=np.float32)})
        return self.read_bytes()

    def test_empty(self):
        self.assert_rejected(b"", "empty_file", "file is empty")

    def test_bad_magic(self):
        b = self.good()
        b[:4] = b"GGUF"
        self.assert_rejected(b, "bad_magic", "not a seamgen weights file")

    def test_future_version(self):
        b = self.good()
        b[8:12] = struct.pack("<I", 2)
        self.assert_rejected(b, "unsupported_version", "version 2 is not supported")

    def test_truncated(self):
        b = self.good()
        self.assert_rejected(b[:-1], "truncated", f"header says {len(b)} bytes, file has {len(b) - 1}")
        self.assert_rejected(b[:30], "truncated", "shorter than the 64-byte header")

    def test_bad_checksum(self):
        b = self.good()
        b[-1] ^= 0x10
        self.assert_rejected(b, "bad_checksum", "checksum mismatch")
        _, t = sw.read(self.path, verify_checksum=False)
        self.assertEqual(t["u"].shape, (4,))

    def test_offset_out_of_range(self):
        b = self.good()
        b[TABLE + 25:TABLE + 33] = struct.pack("<Q", 1 << 20)
        reseal(b)
        self.assert_rejected(b, "offset_out_of_range", "tensor 't' claims bytes [1048576, +16)")

    def test_overlapping(self):
        b = self.good()
        second = TABLE + 9 + 8 + 8 + 16
        off_t = struct.unpack_from("<Q", b, TABLE + 25)[0]
        b[second + 25:second + 33] = struct.pack("<Q", off_t)
        reseal(b)
        self.assert_rejected(b, "overlapping_tensors", "tensors 't' and 'u' overlap")

    def test_unknown_dtype(self):
        b = self.good()
        b[TABLE + 9:TABLE + 13] = struct.pack("<I", 16)
        reseal(b)
        self.assert_rejected(b, "unknown_dtype", "tensor 't' has unknown dtype 16")

    def test_huge_counts_and_lengths(self):
        b = self.good()
        b[40:48] = struct.pack("<Q", 1 << 62)
        reseal(b)
        self.assert_rejected(b, "malformed", "tensor table claims 4611686018427387904 entries")
        b = self.good()
        b[TABLE:TABLE + 8] = struct.pack("<Q", (1 << 64) - 1)
        reseal(b)
        self.assert_rejected(b, "malformed", "tensor entry 0 name has length 18446744073709551615")

    def test_not_utf8(self):
        b = self.good()
        b[TABLE + 8] = 0xFF  # the name "t"
        reseal(b)
        self.assert_rejected(b, "malformed", "tensor entry 0 name is not valid UTF-8")

    def test_size_mismatch(self):
        b = self.good()
        b[TABLE + 17:TABLE + 25] = struct.pack("<Q", 5)  # dims [5] but nbytes 16
        reseal(b)
        self.assert_rejected(b, "size_mismatch", "tensor 't' stores 16 bytes but 5 f32 elements need 20")


class WriterRejects(Case):
    def test_bad_inputs(self):
        with self.assertRaises(ValueError):
            sw.write(self.path, {}, {})
        with self.assertRaises(TypeError):
            sw.write(self.path, ARCH, {"x": np.zeros(2, np.float64)})
        with self.assertRaises(TypeError):
            sw.write(self.path, dict(ARCH, empty=[]), {})
        with self.assertRaises(TypeError):
            sw.write(self.path, dict(ARCH, mixed=[1, "a"]), {})
        with self.assertRaises(KeyError):
            sw.write(self.path, ARCH, {"x": np.zeros(2, np.float32)}, bf16={"y"})
        with self.assertRaises(TypeError):
            sw.write(self.path, ARCH, {"x": np.zeros(2, np.int8)}, bf16={"x"})
        with self.assertRaises(ValueError):
            sw.write(self.path, dict(ARCH, big=1 << 63), {})
        self.assertFalse(os.path.exists(self.path))


if __name__ == "__main__":
    unittest.main()
