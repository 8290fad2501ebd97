"""Writer and reader for seamgen weights files (weights_format/SPEC.md).

numpy is the only dependency.

    import seamgen_weights as sw
    sw.write("model.sgw",
             {"general.architecture": "seamgen-pointer-v1", "decoder.layers": 4},
             {"decoder.0.wq": wq},          # numpy arrays, PyTorch shape order
             bf16=True)                     # float tensors stored as bfloat16
    metadata, tensors = sw.read("model.sgw")  # bf16 comes back as float32

The reader validates the same things as the C++ reader (seamgen_weights) and
raises WeightsFormatError, whose .code matches the C++ ErrorCode names.
"""

import os
import struct
import zlib

import numpy as np

MAGIC = b"SEAMGENW"
VERSION = 1
ALIGNMENT = 64
HEADER_SIZE = 64
MAX_DIMS = 8
_MAX_ALIGNMENT = 1 << 20
_CHECKSUM_OFFSET = 24
_HEADER = struct.Struct("<8sIIQIIQQQQ")
assert _HEADER.size == HEADER_SIZE

# dtype code -> (name, little-endian storage dtype)
DTYPES = {
    0: ("f32", np.dtype("<f4")),
    1: ("f16", np.dtype("<f2")),
    2: ("bf16", np.dtype("<u2")),
    3: ("i32", np.dtype("<i4")),
    4: ("i8", np.dtype("i1")),
    5: ("u8", np.dtype("u1")),
}
_BF16 = 2
_NUMPY_TO_CODE = {np.dtype(np.float32): 0, np.dtype(np.float16): 1, np.dtype(np.int32): 3,
                  np.dtype(np.int8): 4, np.dtype(np.uint8): 5}

# metadata value type codes
_STRING, _I64, _F64, _BOOL, _I64_ARRAY, _F64_ARRAY, _STRING_ARRAY = range(7)
_I64_MIN, _I64_MAX = -(1 << 63), (1 << 63) - 1


class WeightsFormatError(ValueError):
    """A file that is not a valid seamgen weights file; .code names the failure."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


# --------------------------------------------------------------------------
# bfloat16

def f32_to_bf16_bits(values):
    """float32 values -> uint16 bfloat16 bit patterns, round to nearest even.

    NaN stays NaN (quiet, sign kept); values beyond the bf16 range round to inf.
    """
    u = np.ascontiguousarray(values, dtype=np.float32).view(np.uint32)
    wide = u.astype(np.uint64)
    rounded = ((wide + 0x7FFF + ((wide >> 16) & 1)) >> 16).astype(np.uint16)
    quiet_nan = ((u >> 16) | 0x0040).astype(np.uint16)
    is_nan = (u & 0x7FFFFFFF) > 0x7F800000
    return np.where(is_nan, quiet_nan, rounded)


def bf16_bits_to_f32(bits):
    """uint16 bfloat16 bit patterns -> float32 (exact)."""
    return (np.asarray(bits, dtype=np.uint16).astype(np.uint32) << 16).view(np.float32)


# --------------------------------------------------------------------------
# writer

def _string(s):
    b = s.encode("utf-8")
    return struct.pack("<Q", len(b)) + b


def _is_int(v):
    return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))


def _is_float(v):
    return isinstance(v, (float, np.floating))


def _check_i64(key, v):
    v = int(v)
    if not _I64_MIN <= v <= _I64_MAX:
        raise ValueError(f"metadata {key!r}: {v} does not fit in i64")
    return v


def _encode_value(key, v):
    if isinstance(v, (bool, np.bool_)):
        return struct.pack("<IB", _BOOL, int(bool(v)))
    if _is_int(v):
        return struct.pack("<Iq", _I64, _check_i64(key, v))
    if _is_float(v):
        return struct.pack("<Id", _F64, float(v))
    if isinstance(v, str):
        return struct.pack("<I", _STRING) + _string(v)
    if isinstance(v, np.ndarray):
        if v.ndim != 1:
            raise TypeError(f"metadata {key!r}: arrays must be 1-D, got shape {v.shape}")
        if v.dtype.kind in "iu":
            v = [int(x) for x in v]
            kind = _I64_ARRAY
        elif v.dtype.kind == "f":
            v = [float(x) for x in v]
            kind = _F64_ARRAY
        elif v.dtype.kind == "U":
            v = [str(x) for x in v]
            kind = _STRING_ARRAY
        else:
            raise TypeError(f"metadata {key!r}: unsupported array dtype {v.dtype}")
    elif isinstance(v, (list, tuple)):
        if not v:
            raise TypeError(f"metadata {key!r}: an empty list has no element type; pass "
                            "numpy.array([], dtype=numpy.int64) (or float64, str)")
        if all(isinstance(x, str) for x in v):
            kind = _STRING_ARRAY
        elif all(_is_int(x) for x in v):
            kind = _I64_ARRAY
        elif all(_is_int(x) or _is_float(x) for x in v):
            kind = _F64_ARRAY
        else:
            raise TypeError(f"metadata {key!r}: list elements must be all str, all int or "
                            "all int/float")
    else:
        raise TypeError(f"metadata {key!r}: unsupported value type {type(v).__name__}")
    out = struct.pack("<IQ", kind, len(v))
    if kind == _I64_ARRAY:
        out += struct.pack(f"<{len(v)}q", *(_check_i64(key, x) for x in v))
    elif kind == _F64_ARRAY:
        out += struct.pack(f"<{len(v)}d", *(float(x) for x in v))
    else:
        out += b"".join(_string(x) for x in v)
    return out


def _align(n, a=ALIGNMENT):
    return (n + a - 1) // a * a


def _prepare_tensor(name, array, as_bf16):
    """-> (dtype code, shape, little-endian bytes)."""
    a = np.asarray(array)
    if as_bf16:
        if a.dtype.kind != "f":
            raise TypeError(f"tensor {name!r}: bf16 requested for non-float dtype {a.dtype}")
        return _BF16, a.shape, np.ascontiguousarray(f32_to_bf16_bits(a)).astype("<u2").tobytes()
    code = _NUMPY_TO_CODE.get(a.dtype)
    if code is None:
        raise TypeError(f"tensor {name!r}: dtype {a.dtype} is not storable (use float32, "
                        "float16, int32, int8, uint8, or bf16=); convert it explicitly")
    return code, a.shape, np.ascontiguousarray(a).astype(DTYPES[code][1], copy=False).tobytes()


def write(path, metadata, tensors, bf16=False):
    """Write a weights file.

    metadata: dict key -> str | int | float | bool | list/1-D array of int, float or str.
      Must contain "general.architecture" (str).
    tensors: dict name -> numpy array (shape in PyTorch order). Stored dtypes:
      float32, float16, int32, int8, uint8; others raise TypeError.
    bf16: True stores every float tensor as bfloat16; a set of names stores
      those (they must exist and be float). Rounding is to nearest even.
    The file is written to path + ".tmp" and renamed into place.
    """
    if not isinstance(metadata.get("general.architecture"), str):
        raise ValueError('metadata must contain "general.architecture" (str)')
    if isinstance(bf16, bool):
        bf16_names = {n for n, a in tensors.items() if np.asarray(a).dtype.kind == "f"} if bf16 else set()
    else:
        bf16_names = set(bf16)
        unknown = bf16_names - set(tensors)
        if unknown:
            raise KeyError(f"bf16 names tensors that are not given: {sorted(unknown)}")

    meta = bytearray()
    for key, value in metadata.items():
        if not isinstance(key, str) or not key:
            raise TypeError(f"metadata keys must be non-empty str, got {key!r}")
        meta += _string(key) + _encode_value(key, value)

    prepared = []
    for name, array in tensors.items():
        if not isinstance(name, str) or not name:
            raise TypeError(f"tensor names must be non-empty str, got {name!r}")
        code, shape, data = _prepare_tensor(name, array, name in bf16_names)
        if len(shape) > MAX_DIMS:
            raise ValueError(f"tensor {name!r} has {len(shape)} dims; at most {MAX_DIMS}")
        prepared.append((name, code, shape, data))

    # Entry sizes do not depend on offsets, so lay the table out first.
    table_size = sum(8 + len(n.encode("utf-8")) + 8 + 8 * len(s) + 16 for n, _, s, _ in prepared)
    data_offset = _align(HEADER_SIZE + len(meta) + table_size)
    table = bytearray()
    offset = data_offset
    placed = []
    for name, code, shape, data in prepared:
        table += _string(name) + struct.pack(f"<II{len(shape)}QQQ", code, len(shape), *shape,
                                             offset, len(data))
        placed.append((offset, data))
        offset = _align(offset + len(data))
    file_size = placed[-1][0] + len(placed[-1][1]) if placed else data_offset

    header = bytearray(_HEADER.pack(MAGIC, VERSION, ALIGNMENT, file_size, 0, 0,
                                    len(metadata), len(prepared), data_offset, 0))
    tmp = str(path) + ".tmp"
    with open(tmp, "wb") as f:
        pos = 0
        crc = zlib.crc32(header[_CHECKSUM_OFFSET + 4:], zlib.crc32(header[:_CHECKSUM_OFFSET]))

        def put(chunk):
            nonlocal pos, crc
            f.write(chunk)
            crc = zlib.crc32(chunk, crc)
            pos += len(chunk)

        f.write(header)
        pos = HEADER_SIZE
        put(bytes(meta))
        put(bytes(table))
        for off, data in placed:
            put(bytes(off - pos))
            put(data)
        put(bytes(file_size - pos))  # data section of an empty table
        assert pos == file_size
        f.seek(_CHECKSUM_OFFSET)
        f.write(struct.pack("<I", crc))
    os.replace(tmp, path)


# --------------------------------------------------------------------------
# reader

class _Cursor:
    def __init__(self, buf, pos, end):
        self.buf, self.pos, self.end = buf, pos, end

    def left(self):
        return self.end - self.pos

    def need(self, n, what):
        if n > self.left():
            raise WeightsFormatError(
                "malformed", f"{what} needs {n} bytes at offset {self.pos} but only "
                f"{self.left()} remain before the data section (data_offset {self.end}); "
                "the file is corrupt")

    def values(self, fmt, what):
        size = struct.calcsize(fmt)
        self.need(size, what)
        values = struct.unpack_from(fmt, self.buf, self.pos)
        self.pos += size
        return values

    def unpack(self, fmt, what):
        return self.values(fmt, what)[0]

    def string(self, what):
        n = self.unpack("<Q", what + " length")
        if n > self.left():
            raise WeightsFormatError(
                "malformed", f"{what} has length {n} but only {self.left()} bytes remain "
                "before the data section; the file is corrupt")
        raw = bytes(self.buf[self.pos:self.pos + n])
        self.pos += n
        try:
            return raw.decode("utf-8")
        except UnicodeDecodeError:
            raise WeightsFormatError("malformed", f"{what} is not valid UTF-8") from None

    def count_fits(self, count, min_bytes, what):
        if count > self.left() // min_bytes:
            raise WeightsFormatError(
                "malformed", f"{what} claims {count} entries but the {self.left()} bytes left "
                f"before the data section hold at most {self.left() // min_bytes}; "
                "the file is corrupt")


def _check_header(buf):
    size = len(buf)
    if size == 0:
        raise WeightsFormatError("empty_file", "file is empty (0 bytes): not a seamgen weights file")
    n = min(size, 8)
    if bytes(buf[:n]) != MAGIC[:n]:
        raise WeightsFormatError("bad_magic", f"not a seamgen weights file: it starts with bytes "
                                 f"{bytes(buf[:n]).hex()}, expected the magic \"SEAMGENW\"")
    if size < HEADER_SIZE:
        raise WeightsFormatError("truncated", f"file is truncated: {size} bytes, shorter than "
                                 "the 64-byte header")
    (_, version, alignment, file_size, checksum, res32, meta_count, tensor_count, data_offset,
     res64) = _HEADER.unpack_from(buf, 0)
    if version != VERSION:
        raise WeightsFormatError("unsupported_version",
                                 f"weights format version {version} is not supported: this "
                                 f"reader reads version {VERSION}")
    if res32 or res64:
        raise WeightsFormatError("bad_header", "header reserved fields are not zero; the file is corrupt")
    if not (ALIGNMENT <= alignment <= _MAX_ALIGNMENT) or alignment & (alignment - 1):
        raise WeightsFormatError("bad_header", f"header alignment {alignment} is not a power of "
                                 "two in [64, 1048576]")
    if size < file_size:
        raise WeightsFormatError("truncated", f"file is truncated: header says {file_size} bytes, "
                                 f"file has {size}")
    if size > file_size:
        raise WeightsFormatError("trailing_bytes", f"file has {size - file_size} bytes after its "
                                 f"end (header says {file_size} bytes, file has {size})")
    if data_offset < HEADER_SIZE or data_offset > file_size or data_offset % alignment:
        raise WeightsFormatError("bad_header", f"header data_offset {data_offset} is not an "
                                 "aligned offset inside the file")
    return alignment, file_size, checksum, meta_count, tensor_count, data_offset


def _read_metadata(c, count):
    c.count_fits(count, 13, "metadata")
    out = {}
    for i in range(count):
        key = c.string(f"metadata entry {i} key")
        if not key:
            raise WeightsFormatError("malformed", f"metadata entry {i} has an empty key")
        if key in out:
            raise WeightsFormatError("duplicate_name", f"metadata {key!r} appears twice")
        kind = c.unpack("<I", f"metadata {key!r} type")
        what = f"metadata {key!r}"
        if kind == _STRING:
            value = c.string(what + " value")
        elif kind == _I64:
            value = c.unpack("<q", what + " value")
        elif kind == _F64:
            value = c.unpack("<d", what + " value")
        elif kind == _BOOL:
            b = c.unpack("<B", what + " value")
            if b > 1:
                raise WeightsFormatError("malformed", f"{what} is a bool stored as {b}, not 0 or 1")
            value = b == 1
        elif kind in (_I64_ARRAY, _F64_ARRAY):
            n = c.unpack("<Q", what + " count")
            c.count_fits(n, 8, what)
            value = list(c.values(f"<{n}{'q' if kind == _I64_ARRAY else 'd'}", what))
        elif kind == _STRING_ARRAY:
            n = c.unpack("<Q", what + " count")
            c.count_fits(n, 8, what)
            value = [c.string(f"{what} element {k}") for k in range(n)]
        else:
            raise WeightsFormatError("unknown_metadata_type", f"{what} has unknown value type "
                                     f"{kind} (this reader knows 0..6)")
        out[key] = value
    return out


def read(path, verify_checksum=True):
    """Read and validate a weights file -> (metadata dict, tensors dict).

    Tensors are numpy arrays in PyTorch shape order; bf16 tensors are promoted
    to float32. Raises WeightsFormatError on any invalid file.
    """
    size = os.path.getsize(path)
    buf = bytearray(size)
    with open(path, "rb") as f:
        if f.readinto(buf) != size:
            raise WeightsFormatError("io", f"{path}: short read")
    alignment, file_size, checksum, meta_count, tensor_count, data_offset = _check_header(buf)
    if verify_checksum:
        crc = zlib.crc32(memoryview(buf)[_CHECKSUM_OFFSET + 4:],
                         zlib.crc32(memoryview(buf)[:_CHECKSUM_OFFSET]))
        if crc != checksum:
            raise WeightsFormatError("bad_checksum", f"checksum mismatch: header says "
                                     f"0x{checksum:08x}, contents give 0x{crc:08x}; the file is corrupt")
    c = _Cursor(buf, HEADER_SIZE, data_offset)
    metadata = _read_metadata(c, meta_count)

    c.count_fits(tensor_count, 32, "tensor table")
    entries = []
    names = set()
    for i in range(tensor_count):
        name = c.string(f"tensor entry {i} name")
        if not name:
            raise WeightsFormatError("malformed", f"tensor entry {i} has an empty name")
        what = f"tensor {name!r}"
        if name in names:
            raise WeightsFormatError("duplicate_name", f"{what} appears twice in the tensor table")
        names.add(name)
        code = c.unpack("<I", what + " dtype")
        if code not in DTYPES:
            raise WeightsFormatError("unknown_dtype", f"{what} has unknown dtype {code} (this "
                                     "reader knows f32, f16, bf16, i32, i8, u8)")
        ndim = c.unpack("<I", what + " ndim")
        if ndim > MAX_DIMS:
            raise WeightsFormatError("malformed", f"{what} has {ndim} dims; at most 8 are allowed")
        shape = c.values(f"<{ndim}Q", what + " dims")
        offset, nbytes = c.values("<QQ", what + " offset")
        numel = 1
        for d in shape:
            numel *= d
        want = numel * DTYPES[code][1].itemsize
        if want >= 1 << 64 or any(d >= 1 << 63 for d in shape):
            raise WeightsFormatError("malformed", f"{what}: the element count of its shape "
                                     "overflows 64 bits")
        if want != nbytes:
            raise WeightsFormatError("size_mismatch", f"{what} stores {nbytes} bytes but {numel} "
                                     f"{DTYPES[code][0]} elements need {want}")
        if offset < data_offset or offset + nbytes > file_size:
            raise WeightsFormatError("offset_out_of_range", f"{what} claims bytes [{offset}, "
                                     f"+{nbytes}) outside the data section [{data_offset}, "
                                     f"{file_size})")
        if offset % alignment:
            raise WeightsFormatError("misaligned", f"{what} starts at offset {offset}, not a "
                                     f"multiple of the alignment {alignment}")
        entries.append((name, code, shape, offset, nbytes))

    ordered = sorted(entries, key=lambda e: e[3])
    for a, b in zip(ordered, ordered[1:]):
        if a[4] and b[4] and a[3] + a[4] > b[3]:
            raise WeightsFormatError("overlapping_tensors", f"tensors {a[0]!r} and {b[0]!r} overlap")
    if "general.architecture" not in metadata:
        raise WeightsFormatError("missing_key", "metadata has no 'general.architecture'")
    if not isinstance(metadata["general.architecture"], str):
        raise WeightsFormatError("wrong_type", "metadata 'general.architecture' is not a string")

    tensors = {}
    for name, code, shape, offset, nbytes in entries:
        storage = DTYPES[code][1]
        if nbytes == 0:
            tensors[name] = np.empty(shape, np.float32 if code == _BF16 else storage.newbyteorder("="))
            continue
        a = np.frombuffer(buf, dtype=storage, count=nbytes // storage.itemsize, offset=offset)
        a = bf16_bits_to_f32(a) if code == _BF16 else a.astype(storage.newbyteorder("="), copy=False)
        tensors[name] = a.reshape(shape)
    return metadata, tensors
