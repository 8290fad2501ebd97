// Reader for the seamgen weights format (weights_format/SPEC.md).
//
// Every field is bounds-checked against the bytes that remain before it is
// read, and every count against the bytes it would need before anything is
// allocated. Errors come back as Status; any std::exception (bad_alloc) is
// caught at the API boundary.
#include "seamgen/weights.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <new>
#include <sstream>
#include <unordered_map>

static_assert(std::endian::native == std::endian::little,
              "the seamgen weights reader assumes a little-endian host");

namespace seamgen::weights {
namespace {

constexpr uint32_t kMaxAlignment = 1u << 20;
constexpr uint32_t kNumDTypes = 6;
constexpr uint32_t kNumMetaTypes = 7;
constexpr uint64_t kChecksumOffset = 24;

struct Header {
  uint32_t version = 0;
  uint32_t alignment = 0;
  uint64_t file_size = 0;
  uint32_t checksum = 0;
  uint64_t metadata_count = 0;
  uint64_t tensor_count = 0;
  uint64_t data_offset = 0;
};

uint32_t load_u32(const uint8_t* p) {
  uint32_t v = 0;
  std::memcpy(&v, p, 4);
  return v;
}
uint64_t load_u64(const uint8_t* p) {
  uint64_t v = 0;
  std::memcpy(&v, p, 8);
  return v;
}

Status error(ErrorCode code, const std::string& message) { return Status(code, message); }

std::string quoted(std::string_view s) {
  std::string out = "'";
  for (char c : s) {
    unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "'";
}

// Strict UTF-8 (no overlong forms, surrogates or code points past U+10FFFF),
// the same rule as Python's str.decode("utf-8").
bool valid_utf8(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    size_t n;
    uint32_t cp, min;
    if ((c & 0xe0) == 0xc0) n = 1, cp = c & 0x1f, min = 0x80;
    else if ((c & 0xf0) == 0xe0) n = 2, cp = c & 0x0f, min = 0x800;
    else if ((c & 0xf8) == 0xf0) n = 3, cp = c & 0x07, min = 0x10000;
    else return false;
    if (s.size() - i <= n) return false;
    for (size_t k = 1; k <= n; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3f);
    }
    if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return false;
    i += n + 1;
  }
  return true;
}

// Owns the file image: a read-only mapping or a heap buffer.
class Storage {
 public:
  Storage() = default;
  Storage(const Storage&) = delete;
  Storage& operator=(const Storage&) = delete;
  ~Storage() { reset(); }

  bool map(int fd, size_t size) {
    void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (p == MAP_FAILED) return false;
    map_ = p;
    data_ = static_cast<const uint8_t*>(p);
    size_ = size;
    return true;
  }
  uint8_t* allocate(size_t size, size_t alignment) {
    align_ = std::max<size_t>(alignment, kDefaultAlignment);
    buffer_ = static_cast<uint8_t*>(::operator new(size, std::align_val_t(align_)));
    data_ = buffer_;
    size_ = size;
    return buffer_;
  }
  // Someone else's bytes, used in place (not freed here).
  void borrow(const uint8_t* p, size_t size) {
    data_ = p;
    size_ = size;
  }
  const uint8_t* data() const { return data_; }
  size_t size() const { return size_; }

 private:
  void reset() {
    if (map_) ::munmap(map_, size_);
    if (buffer_) ::operator delete(buffer_, std::align_val_t(align_));
    map_ = nullptr;
    buffer_ = nullptr;
  }
  void* map_ = nullptr;
  uint8_t* buffer_ = nullptr;
  size_t align_ = kDefaultAlignment;
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
};

// Sequential reader over [pos, end) of the file image. Each read fails, with a
// message naming `what`, if it would cross `end`.
class Cursor {
 public:
  Cursor(const uint8_t* base, uint64_t pos, uint64_t end) : base_(base), pos_(pos), end_(end) {}
  uint64_t pos() const { return pos_; }
  uint64_t left() const { return end_ - pos_; }

  Status need(uint64_t n, const std::string& what) const {
    if (n > left())
      return error(ErrorCode::malformed,
                   what + " needs " + std::to_string(n) + " bytes at offset " +
                       std::to_string(pos_) + " but only " + std::to_string(left()) +
                       " remain before the data section (data_offset " + std::to_string(end_) +
                       "); the file is corrupt");
    return {};
  }
  Status u8(uint8_t& v, const std::string& what) {
    if (auto s = need(1, what); !s.ok()) return s;
    v = base_[pos_++];
    return {};
  }
  Status u32(uint32_t& v, const std::string& what) {
    if (auto s = need(4, what); !s.ok()) return s;
    v = load_u32(base_ + pos_);
    pos_ += 4;
    return {};
  }
  Status u64(uint64_t& v, const std::string& what) {
    if (auto s = need(8, what); !s.ok()) return s;
    v = load_u64(base_ + pos_);
    pos_ += 8;
    return {};
  }
  // A string: u64 length then bytes. The view points into the image.
  Status str(std::string_view& v, const std::string& what) {
    uint64_t len = 0;
    if (auto s = u64(len, what + " length"); !s.ok()) return s;
    if (len > left())
      return error(ErrorCode::malformed,
                   what + " has length " + std::to_string(len) + " but only " +
                       std::to_string(left()) + " bytes remain before the data section; " +
                       "the file is corrupt");
    v = std::string_view(reinterpret_cast<const char*>(base_ + pos_), len);
    if (!valid_utf8(v))
      return error(ErrorCode::malformed, what + " at offset " + std::to_string(pos_) +
                                             " is not valid UTF-8; the file is corrupt");
    pos_ += len;
    return {};
  }
  // Checks that `count` items of at least `min_bytes` each can still fit.
  Status count_fits(uint64_t count, uint64_t min_bytes, const std::string& what) const {
    if (count > left() / min_bytes)
      return error(ErrorCode::malformed,
                   what + " claims " + std::to_string(count) + " entries but the " +
                       std::to_string(left()) + " bytes left before the data section hold at most " +
                       std::to_string(left() / min_bytes) + "; the file is corrupt");
    return {};
  }

 private:
  const uint8_t* base_;
  uint64_t pos_ = 0;
  uint64_t end_ = 0;
};

// Validates the fixed header (the first min(size, 64) bytes of the image)
// against the real file size.
Status parse_header(const uint8_t* p, uint64_t available, uint64_t actual_size, Header& h) {
  if (actual_size == 0)
    return error(ErrorCode::empty_file, "file is empty (0 bytes): not a seamgen weights file");
  size_t n = static_cast<size_t>(std::min<uint64_t>(std::min<uint64_t>(available, 8), actual_size));
  if (std::memcmp(p, kMagic, n) != 0) {
    std::string got;
    for (size_t i = 0; i < n; ++i) {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%02x", p[i]);
      got += buf;
    }
    return error(ErrorCode::bad_magic, "not a seamgen weights file: it starts with bytes " + got +
                                           ", expected the magic \"SEAMGENW\"");
  }
  if (actual_size < kHeaderSize)
    return error(ErrorCode::truncated, "file is truncated: " + std::to_string(actual_size) +
                                           " bytes, shorter than the 64-byte header");
  h.version = load_u32(p + 8);
  h.alignment = load_u32(p + 12);
  h.file_size = load_u64(p + 16);
  h.checksum = load_u32(p + 24);
  uint32_t reserved32 = load_u32(p + 28);
  h.metadata_count = load_u64(p + 32);
  h.tensor_count = load_u64(p + 40);
  h.data_offset = load_u64(p + 48);
  uint64_t reserved64 = load_u64(p + 56);

  if (h.version != kVersion)
    return error(ErrorCode::unsupported_version,
                 "weights format version " + std::to_string(h.version) +
                     " is not supported: this seamgen reads version " + std::to_string(kVersion) +
                     (h.version > kVersion ? "; the file was written by a newer seamgen, update it"
                                           : ""));
  if (reserved32 != 0 || reserved64 != 0)
    return error(ErrorCode::bad_header, "header reserved fields are not zero; the file is corrupt");
  if (h.alignment < kDefaultAlignment || h.alignment > kMaxAlignment ||
      (h.alignment & (h.alignment - 1)) != 0)
    return error(ErrorCode::bad_header, "header alignment " + std::to_string(h.alignment) +
                                            " is not a power of two in [64, 1048576]");
  if (actual_size < h.file_size)
    return error(ErrorCode::truncated, "file is truncated: header says " +
                                           std::to_string(h.file_size) + " bytes, file has " +
                                           std::to_string(actual_size) +
                                           "; copy or download it again");
  if (actual_size > h.file_size)
    return error(ErrorCode::trailing_bytes,
                 "file has " + std::to_string(actual_size - h.file_size) +
                     " bytes after its end (header says " + std::to_string(h.file_size) +
                     " bytes, file has " + std::to_string(actual_size) + ")");
  if (h.data_offset < kHeaderSize || h.data_offset > h.file_size ||
      h.data_offset % h.alignment != 0)
    return error(ErrorCode::bad_header,
                 "header data_offset " + std::to_string(h.data_offset) +
                     " is not an aligned offset inside the file (size " +
                     std::to_string(h.file_size) + ", alignment " + std::to_string(h.alignment) +
                     ")");
  return {};
}

struct RawTensor {
  std::string_view name;
  DType dtype;
  size_t dims_begin;
  uint32_t ndim = 0;
  uint64_t offset = 0;
  uint64_t nbytes = 0;
};

}  // namespace

struct WeightsFile::Impl {
  std::string path;
  Header header;
  Storage storage;
  bool has_data = false;
  bool checksum_verified = false;
  Metadata metadata;
  std::vector<int64_t> dims;  // all tensors' dims, back to back
  std::vector<TensorView> tensors;
  std::unordered_map<std::string_view, size_t> index;

  Status parse_metadata(Cursor& c);
  Status parse_tensors(Cursor& c);
  Status finish(bool verify_checksum);
};

Status WeightsFile::Impl::parse_metadata(Cursor& c) {
  // Smallest entry: key length (8) + type (4) + a bool (1).
  if (auto s = c.count_fits(header.metadata_count, 13, "metadata"); !s.ok()) return s;
  auto& entries = metadata.entries_;
  entries.reserve(header.metadata_count);
  std::unordered_map<std::string_view, size_t> seen;
  for (uint64_t i = 0; i < header.metadata_count; ++i) {
    const std::string where = "metadata entry " + std::to_string(i);
    std::string_view key;
    if (auto s = c.str(key, where + " key"); !s.ok()) return s;
    if (key.empty()) return error(ErrorCode::malformed, where + " has an empty key");
    const std::string named = "metadata " + quoted(key);
    if (!seen.emplace(key, i).second)
      return error(ErrorCode::duplicate_name, named + " appears twice");
    uint32_t type = 0;
    if (auto s = c.u32(type, named + " type"); !s.ok()) return s;
    if (type >= kNumMetaTypes)
      return error(ErrorCode::unknown_metadata_type,
                   named + " has unknown value type " + std::to_string(type) +
                       " (this reader knows 0..6); the file may need a newer seamgen");
    MetaValue value;
    switch (static_cast<MetaType>(type)) {
      case MetaType::string: {
        std::string_view v;
        if (auto s = c.str(v, named + " value"); !s.ok()) return s;
        value.value = std::string(v);
        break;
      }
      case MetaType::i64: {
        uint64_t v = 0;
        if (auto s = c.u64(v, named + " value"); !s.ok()) return s;
        value.value = static_cast<int64_t>(v);
        break;
      }
      case MetaType::f64: {
        uint64_t v = 0;
        if (auto s = c.u64(v, named + " value"); !s.ok()) return s;
        value.value = std::bit_cast<double>(v);
        break;
      }
      case MetaType::boolean: {
        uint8_t v = 0;
        if (auto s = c.u8(v, named + " value"); !s.ok()) return s;
        if (v > 1)
          return error(ErrorCode::malformed,
                       named + " is a bool stored as " + std::to_string(v) + ", not 0 or 1");
        value.value = v == 1;
        break;
      }
      case MetaType::i64_array:
      case MetaType::f64_array: {
        uint64_t n = 0;
        if (auto s = c.u64(n, named + " count"); !s.ok()) return s;
        if (auto s = c.count_fits(n, 8, named); !s.ok()) return s;
        std::vector<uint64_t> raw(n);
        for (auto& v : raw) c.u64(v, named);  // cannot fail: count_fits checked
        if (type == static_cast<uint32_t>(MetaType::i64_array)) {
          std::vector<int64_t> out(raw.begin(), raw.end());
          value.value = std::move(out);
        } else {
          std::vector<double> out(n);
          for (uint64_t k = 0; k < n; ++k) out[k] = std::bit_cast<double>(raw[k]);
          value.value = std::move(out);
        }
        break;
      }
      case MetaType::string_array: {
        uint64_t n = 0;
        if (auto s = c.u64(n, named + " count"); !s.ok()) return s;
        if (auto s = c.count_fits(n, 8, named); !s.ok()) return s;
        std::vector<std::string> out;
        out.reserve(n);
        for (uint64_t k = 0; k < n; ++k) {
          std::string_view v;
          if (auto s = c.str(v, named + " element " + std::to_string(k)); !s.ok()) return s;
          out.emplace_back(v);
        }
        value.value = std::move(out);
        break;
      }
    }
    entries.push_back({std::string(key), std::move(value)});
  }
  return {};
}

Status WeightsFile::Impl::parse_tensors(Cursor& c) {
  const Header& h = header;
  // Smallest entry: name length, dtype, ndim, offset, nbytes.
  if (auto s = c.count_fits(h.tensor_count, 32, "tensor table"); !s.ok()) return s;
  std::vector<RawTensor> raw;
  raw.reserve(h.tensor_count);
  for (uint64_t i = 0; i < h.tensor_count; ++i) {
    const std::string where = "tensor entry " + std::to_string(i);
    RawTensor t{};
    if (auto s = c.str(t.name, where + " name"); !s.ok()) return s;
    if (t.name.empty()) return error(ErrorCode::malformed, where + " has an empty name");
    const std::string named = "tensor " + quoted(t.name);
    if (!index.emplace(t.name, i).second)
      return error(ErrorCode::duplicate_name, named + " appears twice in the tensor table");
    uint32_t dtype = 0;
    if (auto s = c.u32(dtype, named + " dtype"); !s.ok()) return s;
    if (dtype >= kNumDTypes)
      return error(ErrorCode::unknown_dtype,
                   named + " has unknown dtype " + std::to_string(dtype) +
                       " (this reader knows f32, f16, bf16, i32, i8, u8); "
                       "the file may need a newer seamgen");
    t.dtype = static_cast<DType>(dtype);
    if (auto s = c.u32(t.ndim, named + " ndim"); !s.ok()) return s;
    if (t.ndim > kMaxDims)
      return error(ErrorCode::malformed, named + " has " + std::to_string(t.ndim) +
                                             " dims; at most 8 are allowed");
    t.dims_begin = dims.size();
    uint64_t numel = 1;
    bool overflow = false;
    for (uint32_t d = 0; d < t.ndim; ++d) {
      uint64_t dim = 0;
      if (auto s = c.u64(dim, named + " dims"); !s.ok()) return s;
      if (dim > static_cast<uint64_t>(INT64_MAX) || __builtin_mul_overflow(numel, dim, &numel))
        overflow = true;
      dims.push_back(static_cast<int64_t>(dim));
    }
    if (auto s = c.u64(t.offset, named + " offset"); !s.ok()) return s;
    if (auto s = c.u64(t.nbytes, named + " nbytes"); !s.ok()) return s;
    uint64_t want = 0;
    if (overflow || __builtin_mul_overflow(numel, dtype_size(t.dtype), &want))
      return error(ErrorCode::malformed, named + ": the element count of its shape overflows 64 bits");
    if (want != t.nbytes)
      return error(ErrorCode::size_mismatch,
                   named + " stores " + std::to_string(t.nbytes) + " bytes but " +
                       std::to_string(numel) + " " + to_string(t.dtype) + " elements need " +
                       std::to_string(want));
    if (t.offset < h.data_offset || t.offset > h.file_size || t.nbytes > h.file_size - t.offset)
      return error(ErrorCode::offset_out_of_range,
                   named + " claims bytes [" + std::to_string(t.offset) + ", +" +
                       std::to_string(t.nbytes) + ") outside the data section [" +
                       std::to_string(h.data_offset) + ", " + std::to_string(h.file_size) +
                       "); the file is corrupt or truncated");
    if (t.offset % h.alignment != 0)
      return error(ErrorCode::misaligned, named + " starts at offset " + std::to_string(t.offset) +
                                              ", not a multiple of the alignment " +
                                              std::to_string(h.alignment));
    raw.push_back(t);
  }

  // Overlaps: sort by offset and compare neighbours.
  std::vector<size_t> order(raw.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return raw[a].offset != raw[b].offset ? raw[a].offset < raw[b].offset : a < b;
  });
  for (size_t k = 1; k < order.size(); ++k) {
    const RawTensor& a = raw[order[k - 1]];
    const RawTensor& b = raw[order[k]];
    if (a.offset + a.nbytes > b.offset && a.nbytes != 0 && b.nbytes != 0)
      return error(ErrorCode::overlapping_tensors,
                   "tensors " + quoted(a.name) + " [" + std::to_string(a.offset) + ", " +
                       std::to_string(a.offset + a.nbytes) + ") and " + quoted(b.name) + " [" +
                       std::to_string(b.offset) + ", " + std::to_string(b.offset + b.nbytes) +
                       ") overlap; the file is corrupt");
  }

  // dims is final now, so spans into it stay valid.
  tensors.reserve(raw.size());
  for (const RawTensor& t : raw) {
    TensorView v;
    v.name = t.name;
    v.dtype = t.dtype;
    v.shape = std::span<const int64_t>(dims.data() + t.dims_begin, t.ndim);
    v.offset = t.offset;
    v.nbytes = t.nbytes;
    v.data = has_data ? storage.data() + t.offset : nullptr;
    tensors.push_back(v);
  }
  return {};
}

// Verifies the checksum, then parses and validates the metadata and tensor
// table of an image whose header has been checked. `impl.storage` holds at
// least [0, data_offset) (the whole file unless metadata_only).
Status WeightsFile::Impl::finish(bool verify_checksum) {
  const Header& h = header;
  const uint8_t* base = storage.data();
  if (has_data && verify_checksum) {
    uint32_t crc = crc32(base, kChecksumOffset);
    crc = crc32(base + kChecksumOffset + 4, h.file_size - kChecksumOffset - 4, crc);
    if (crc != h.checksum) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "checksum mismatch: header says 0x%08x, contents give 0x%08x",
                    h.checksum, crc);
      return error(ErrorCode::bad_checksum,
                   std::string(buf) + "; the file is corrupt, copy or export it again");
    }
    checksum_verified = true;
  }
  Cursor c(base, kHeaderSize, h.data_offset);
  if (auto s = parse_metadata(c); !s.ok()) return s;
  if (auto s = parse_tensors(c); !s.ok()) return s;

  const MetaValue* arch = metadata.find("general.architecture");
  if (!arch)
    return error(ErrorCode::missing_key,
                 "metadata has no 'general.architecture': the file does not say which model it "
                 "holds; re-export it with the trainer's exporter");
  if (arch->type() != MetaType::string)
    return error(ErrorCode::wrong_type, std::string("metadata 'general.architecture' has type ") +
                                            to_string(arch->type()) + ", expected string");
  return {};
}

namespace {

std::string errno_text() { return std::strerror(errno); }

bool read_all(int fd, uint8_t* dst, uint64_t n, uint64_t at) {
  while (n > 0) {
    ssize_t got = ::pread(fd, dst, std::min<uint64_t>(n, 1u << 30), static_cast<off_t>(at));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    dst += got;
    n -= static_cast<uint64_t>(got);
    at += static_cast<uint64_t>(got);
  }
  return true;
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

WeightsFile::WeightsFile(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
WeightsFile::WeightsFile(WeightsFile&&) noexcept = default;
WeightsFile& WeightsFile::operator=(WeightsFile&&) noexcept = default;
WeightsFile::~WeightsFile() = default;

Result<WeightsFile> WeightsFile::open(const std::string& path, OpenOptions options) try {
  // O_NONBLOCK: opening a FIFO must not wait for a writer (it is refused below).
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
  if (fd.get() < 0) return error(ErrorCode::io, "cannot open " + path + ": " + errno_text());
  struct stat st;
  if (::fstat(fd.get(), &st) != 0)
    return error(ErrorCode::io, "cannot stat " + path + ": " + errno_text());
  if (!S_ISREG(st.st_mode)) return error(ErrorCode::io, path + " is not a regular file");
  const uint64_t size = static_cast<uint64_t>(st.st_size);

  uint8_t head[kHeaderSize] = {};
  const uint64_t head_len = std::min<uint64_t>(size, kHeaderSize);
  if (!read_all(fd.get(), head, head_len, 0))
    return error(ErrorCode::io, "cannot read " + path + ": " + errno_text());
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  if (auto s = parse_header(head, head_len, size, impl->header); !s.ok())
    return Status(s.code(), path + ": " + s.message());

  const Header& h = impl->header;
  if (options.metadata_only) {
    uint8_t* buf = impl->storage.allocate(h.data_offset, h.alignment);
    if (!read_all(fd.get(), buf, h.data_offset, 0))
      return error(ErrorCode::io, "cannot read " + path + ": " + errno_text());
  } else if (!impl->storage.map(fd.get(), size)) {
    uint8_t* buf = impl->storage.allocate(size, h.alignment);
    if (!read_all(fd.get(), buf, size, 0))
      return error(ErrorCode::io, "cannot read " + path + ": " + errno_text());
  }
  impl->has_data = !options.metadata_only;
  if (auto s = impl->finish(options.verify_checksum); !s.ok())
    return Status(s.code(), path + ": " + s.message());
  return WeightsFile(std::move(impl));
} catch (const std::exception& e) {
  return error(ErrorCode::io, path + ": " + e.what());
}

Result<WeightsFile> WeightsFile::from_bytes(const void* bytes, size_t size, OpenOptions options) try {
  const auto* p = static_cast<const uint8_t*>(bytes);
  auto impl = std::make_unique<Impl>();
  if (auto s = parse_header(p, size, size, impl->header); !s.ok()) return s;
  const Header& h = impl->header;
  const uint64_t keep = options.metadata_only ? h.data_offset : size;
  const size_t align = std::max<size_t>(h.alignment, kDefaultAlignment);
  if (options.borrow && reinterpret_cast<uintptr_t>(p) % align == 0)
    impl->storage.borrow(p, keep);
  else
    std::memcpy(impl->storage.allocate(keep, h.alignment), p, keep);
  impl->has_data = !options.metadata_only;
  if (auto s = impl->finish(options.verify_checksum); !s.ok()) return s;
  return WeightsFile(std::move(impl));
} catch (const std::exception& e) {
  return error(ErrorCode::io, e.what());
}

const std::string& WeightsFile::path() const { return impl_->path; }
uint32_t WeightsFile::version() const { return impl_->header.version; }
uint32_t WeightsFile::alignment() const { return impl_->header.alignment; }
uint64_t WeightsFile::file_size() const { return impl_->header.file_size; }
uint64_t WeightsFile::data_offset() const { return impl_->header.data_offset; }
uint32_t WeightsFile::checksum() const { return impl_->header.checksum; }
bool WeightsFile::checksum_verified() const { return impl_->checksum_verified; }
bool WeightsFile::has_data() const { return impl_->has_data; }
const Metadata& WeightsFile::metadata() const { return impl_->metadata; }
const std::vector<TensorView>& WeightsFile::tensors() const { return impl_->tensors; }

const TensorView* WeightsFile::find_tensor(std::string_view name) const {
  auto it = impl_->index.find(name);
  return it == impl_->index.end() ? nullptr : &impl_->tensors[it->second];
}

Result<TensorView> WeightsFile::tensor(std::string_view name) const {
  if (const TensorView* t = find_tensor(name)) return *t;
  return error(ErrorCode::missing_tensor, "missing tensor " + std::string(name));
}

namespace {
std::string shape_text(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ",";
    s += shape[i] < 0 ? std::string("*") : std::to_string(shape[i]);
  }
  return s + "]";
}
}  // namespace

Status WeightsFile::expect(std::string_view name, const std::vector<DType>& dtypes,
                           const std::vector<int64_t>& shape) const try {
  const TensorView* t = find_tensor(name);
  if (!t) return error(ErrorCode::missing_tensor, "missing tensor " + std::string(name));
  if (!dtypes.empty() && std::find(dtypes.begin(), dtypes.end(), t->dtype) == dtypes.end()) {
    std::string want;
    for (size_t i = 0; i < dtypes.size(); ++i) want += (i ? ", " : "") + std::string(to_string(dtypes[i]));
    return error(ErrorCode::wrong_dtype, "tensor " + std::string(name) + " has dtype " +
                                             to_string(t->dtype) +
                                             (dtypes.size() > 1 ? ", expected one of " : ", expected ") +
                                             want);
  }
  bool match = shape.size() == t->shape.size();
  for (size_t i = 0; match && i < shape.size(); ++i)
    match = shape[i] < 0 || shape[i] == t->shape[i];
  if (!match)
    return error(ErrorCode::wrong_shape, "tensor " + std::string(name) + " has shape " +
                                             t->shape_string() + ", expected " + shape_text(shape));
  return {};
} catch (const std::exception& e) {
  return error(ErrorCode::io, e.what());
}

// ---------------------------------------------------------------------------

int64_t TensorView::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;  // the reader checked this cannot overflow
  return n;
}

std::string TensorView::shape_string() const {
  return shape_text(std::vector<int64_t>(shape.begin(), shape.end()));
}

template <class T>
Result<T> Metadata::get(std::string_view key, MetaType type) const {
  const MetaValue* v = find(key);
  if (!v) return error(ErrorCode::missing_key, "missing metadata key " + std::string(key));
  if (v->type() != type)
    return error(ErrorCode::wrong_type, "metadata key " + std::string(key) + " has type " +
                                            to_string(v->type()) + ", expected " + to_string(type));
  return std::get<T>(v->value);
}

const MetaValue* Metadata::find(std::string_view key) const {
  for (const MetaEntry& e : entries_)
    if (e.key == key) return &e.value;
  return nullptr;
}

Result<std::string> Metadata::get_string(std::string_view key) const {
  return get<std::string>(key, MetaType::string);
}
Result<int64_t> Metadata::get_i64(std::string_view key) const { return get<int64_t>(key, MetaType::i64); }
Result<double> Metadata::get_f64(std::string_view key) const { return get<double>(key, MetaType::f64); }
Result<bool> Metadata::get_bool(std::string_view key) const { return get<bool>(key, MetaType::boolean); }
Result<std::vector<int64_t>> Metadata::get_i64_array(std::string_view key) const {
  return get<std::vector<int64_t>>(key, MetaType::i64_array);
}
Result<std::vector<double>> Metadata::get_f64_array(std::string_view key) const {
  return get<std::vector<double>>(key, MetaType::f64_array);
}
Result<std::vector<std::string>> Metadata::get_string_array(std::string_view key) const {
  return get<std::vector<std::string>>(key, MetaType::string_array);
}

}  // namespace seamgen::weights
