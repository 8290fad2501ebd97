"""OpenClonk / Clonk C4Group archive reader.

A packed group file is a gzip stream whose first two bytes are 1E 8C
instead of 1F 8B.  Uncompressed it holds a 204-byte header, the entry table
(316 bytes per entry) and the entries' contents back to back.  The header
is obfuscated: every byte XOR 0xED, and in every run of three bytes the
first and third are swapped (the operation is its own inverse).  Header
fields: char[28] id "RedWolf Design GrpFolder", i32 version 1, i32 version
2, i32 entry count, char[32] maker, char[32] password, i32 creation, i32
original, 92 reserved bytes.  Entry: char[260] file name, i32 packed, i32
child group, i32 size, i32 unused, i32 offset (from the end of the entry
table), u32 time, char has-CRC, u32 CRC, char executable, 26 reserved
bytes.  Child groups are stored uncompressed inside their parent, in the
same header + table + contents layout.
"""

import struct
import zlib

from . import FormatError

MAGIC = b"\x1e\x8c"
GROUP_ID = b"RedWolf Design GrpFolder"
HEADER_SIZE = 204
ENTRY_SIZE = 316


def scramble(buf):
    """The C4Group header obfuscation (self-inverse)."""
    b = bytearray(x ^ 0xED for x in buf)
    for i in range(0, len(b) - 2, 3):
        b[i], b[i + 2] = b[i + 2], b[i]
    return bytes(b)


def decompress(data):
    """The raw group bytes of a packed group file."""
    if data[:2] != MAGIC:
        raise FormatError("not a packed C4Group (magic %r)" % data[:2])
    d = zlib.decompressobj(16 + zlib.MAX_WBITS)
    out = d.decompress(b"\x1f\x8b" + bytes(data[2:]))
    return out + d.flush()


def parse_group(raw, base=0):
    """Entries of the group starting at raw[base:] as a list of dicts
    (name, size, offset (absolute in raw), child)."""
    if base + HEADER_SIZE > len(raw):
        raise FormatError("group header truncated")
    head = scramble(raw[base:base + HEADER_SIZE])
    if head[:24] != GROUP_ID:
        raise FormatError("bad group id")
    ver1, ver2, count = struct.unpack_from("<iii", head, 28)
    if ver1 != 1 or count < 0:
        raise FormatError("group version %d.%d, %d entries" % (ver1, ver2, count))
    table = base + HEADER_SIZE
    contents = table + count * ENTRY_SIZE
    if contents > len(raw):
        raise FormatError("entry table truncated")
    entries = []
    for i in range(count):
        e = raw[table + i * ENTRY_SIZE: table + (i + 1) * ENTRY_SIZE]
        fname = e[:260].split(b"\0", 1)[0].decode("utf-8", "replace")
        packed, child, size, _unused, offset = struct.unpack_from("<iiiii", e, 260)
        start = contents + offset
        if size < 0 or start + size > len(raw):
            raise FormatError("entry %r out of bounds" % fname)
        entries.append({"name": fname, "size": size, "offset": start, "child": bool(child)})
    return entries


def walk(raw, base=0, prefix=""):
    """Yield (path, bytes) for every file in the group, descending into
    child groups (whose own path is yielded too)."""
    for e in parse_group(raw, base):
        path = prefix + e["name"]
        if e["child"]:
            yield from walk(raw, e["offset"], path + "/")
        else:
            yield path, bytes(raw[e["offset"]:e["offset"] + e["size"]])


def read_group_file(path):
    """Decompressed group bytes of a packed group file on disk."""
    with open(path, "rb") as f:
        return decompress(f.read())
