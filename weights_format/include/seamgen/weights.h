// seamgen weights file reader (format: weights_format/SPEC.md).
//
// Opens a weights file, validates everything in it against the file size and
// returns errors as values: no exception leaves this API and no input makes it
// abort or crash. Only standard-library types appear here.
//
//   auto wf = seamgen::weights::WeightsFile::open("model.sgw");
//   if (!wf.ok()) { std::cerr << wf.status().message() << "\n"; return 1; }
//   auto layers = wf->metadata().get_i64("decoder.layers");
//   auto st = wf->expect("decoder.0.wq", {DType::bf16, DType::f32}, {256, 256});
//   auto wq = wf->tensor("decoder.0.wq");  // wq->data, wq->shape, wq->dtype
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace seamgen::weights {

inline constexpr char kMagic[8] = {'S', 'E', 'A', 'M', 'G', 'E', 'N', 'W'};
inline constexpr uint32_t kVersion = 1;
inline constexpr uint32_t kDefaultAlignment = 64;
inline constexpr size_t kHeaderSize = 64;
inline constexpr uint32_t kMaxDims = 8;

// ---------------------------------------------------------------------------
// Errors

enum class ErrorCode {
  ok = 0,
  io,                   // cannot open / stat / read / map the file
  empty_file,           // 0 bytes
  bad_magic,            // not a seamgen weights file
  unsupported_version,  // written by a newer (or unknown) format version
  bad_header,           // bad alignment, non-zero reserved field, bad data_offset
  truncated,            // file shorter than its header says
  trailing_bytes,       // file longer than its header says
  bad_checksum,         // CRC-32 mismatch: the file is corrupt
  malformed,            // a count, length, ndim or value that cannot be right
  unknown_metadata_type,
  unknown_dtype,
  duplicate_name,       // duplicate metadata key or tensor name
  offset_out_of_range,  // tensor bytes outside the data section
  misaligned,           // tensor offset not a multiple of the alignment
  size_mismatch,        // nbytes disagrees with dims × element size
  overlapping_tensors,
  missing_key,          // metadata lookup
  wrong_type,           // metadata lookup
  missing_tensor,       // tensor lookup
  wrong_dtype,          // expect()
  wrong_shape,          // expect()
  no_data,              // tensor data requested from a metadata-only open
};
const char* to_string(ErrorCode code);

class Status {
 public:
  Status() = default;
  Status(ErrorCode code, std::string message) : code_(code), message_(std::move(message)) {}
  bool ok() const { return code_ == ErrorCode::ok; }
  ErrorCode code() const { return code_; }
  // A sentence a user can act on, e.g. "tensor decoder.3.wq has shape
  // [256,256], expected [256,512]". Empty when ok().
  const std::string& message() const { return message_; }

 private:
  ErrorCode code_ = ErrorCode::ok;
  std::string message_;
};

// A value or the Status explaining why there is none.
template <class T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}
  Result(Status status) : status_(std::move(status)) {}
  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T& operator*() & { return *value_; }
  const T& operator*() const& { return *value_; }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }

 private:
  std::optional<T> value_;
  Status status_;
};

// ---------------------------------------------------------------------------
// Tensor element types (codes are the on-disk values).

enum class DType : uint32_t { f32 = 0, f16 = 1, bf16 = 2, i32 = 3, i8 = 4, u8 = 5 };
const char* to_string(DType dtype);
size_t dtype_size(DType dtype);  // bytes per element

// ---------------------------------------------------------------------------
// Metadata

enum class MetaType : uint32_t {
  string = 0, i64 = 1, f64 = 2, boolean = 3, i64_array = 4, f64_array = 5, string_array = 6
};
const char* to_string(MetaType type);

struct MetaValue {
  // Index of the alternative == MetaType code.
  using Storage = std::variant<std::string, int64_t, double, bool, std::vector<int64_t>,
                               std::vector<double>, std::vector<std::string>>;
  Storage value;
  MetaType type() const { return static_cast<MetaType>(value.index()); }
};

struct MetaEntry {
  std::string key;
  MetaValue value;
};

class Metadata {
 public:
  // Typed lookups: missing_key if absent, wrong_type if stored as another type.
  Result<std::string> get_string(std::string_view key) const;
  Result<int64_t> get_i64(std::string_view key) const;
  Result<double> get_f64(std::string_view key) const;
  Result<bool> get_bool(std::string_view key) const;
  Result<std::vector<int64_t>> get_i64_array(std::string_view key) const;
  Result<std::vector<double>> get_f64_array(std::string_view key) const;
  Result<std::vector<std::string>> get_string_array(std::string_view key) const;

  const MetaValue* find(std::string_view key) const;  // nullptr if absent
  const std::vector<MetaEntry>& entries() const { return entries_; }  // file order
  size_t size() const { return entries_.size(); }

 private:
  friend class WeightsFile;
  template <class T>
  Result<T> get(std::string_view key, MetaType type) const;
  std::vector<MetaEntry> entries_;
};

// ---------------------------------------------------------------------------
// Tensors

// A view of one tensor. `name`, `shape` and `data` point into the WeightsFile
// that produced the view and stay valid while it lives (moves included).
struct TensorView {
  std::string_view name;
  DType dtype = DType::f32;
  std::span<const int64_t> shape;  // PyTorch order, outermost first
  uint64_t offset = 0;             // absolute file offset
  uint64_t nbytes = 0;
  const void* data = nullptr;      // 64-byte aligned; nullptr after a metadata-only open

  int64_t numel() const;
  std::string shape_string() const;  // "[256,512]"
};

struct OpenOptions {
  // Read only the header, metadata and tensor table (the first data_offset
  // bytes). Tensor views then have data == nullptr and the checksum is not
  // verified. Default false: map the whole file.
  bool metadata_only = false;
  // Verify the CRC-32 over the whole file. Default true; ignored (treated as
  // false) with metadata_only.
  bool verify_checksum = true;
  // from_bytes only: use the caller's bytes in place instead of copying them
  // (they must stay unchanged for the WeightsFile's lifetime, e.g. a blob
  // compiled into the program). Ignored, and the bytes copied, when they are
  // not aligned to the file's alignment.
  bool borrow = false;
};

class WeightsFile {
 public:
  // Maps (or, if mapping fails, reads) the file and validates it.
  static Result<WeightsFile> open(const std::string& path, OpenOptions options = {});
  // Validates a file image held in memory; the bytes are copied (unless
  // options.borrow).
  static Result<WeightsFile> from_bytes(const void* bytes, size_t size, OpenOptions options = {});

  WeightsFile(WeightsFile&&) noexcept;
  WeightsFile& operator=(WeightsFile&&) noexcept;
  ~WeightsFile();

  const std::string& path() const;  // "" for from_bytes
  uint32_t version() const;
  uint32_t alignment() const;
  uint64_t file_size() const;
  uint64_t data_offset() const;
  uint32_t checksum() const;         // as stored in the header
  bool checksum_verified() const;
  bool has_data() const;             // false after a metadata-only open

  const Metadata& metadata() const;
  const std::vector<TensorView>& tensors() const;  // table order
  const TensorView* find_tensor(std::string_view name) const;  // nullptr if absent
  Result<TensorView> tensor(std::string_view name) const;      // missing_tensor if absent

  // ok() iff `name` exists, its dtype is one of `dtypes` (any if empty) and its
  // shape equals `shape`, where a negative expected dim matches any size.
  Status expect(std::string_view name, const std::vector<DType>& dtypes,
                const std::vector<int64_t>& shape) const;

 private:
  struct Impl;
  explicit WeightsFile(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Prints the header summary, every metadata entry and the tensor table (name,
// dtype, shape, offset, bytes). For `seamgen info WEIGHTS`.
void describe(const WeightsFile& file, std::ostream& out);

// ---------------------------------------------------------------------------
// Conversions

float bf16_to_f32(uint16_t bits);
uint16_t f32_to_bf16(float value);  // round to nearest even; NaN stays NaN
float f16_to_f32(uint16_t bits);
void bf16_to_f32(const uint16_t* src, float* dst, size_t n);
// Converts an f32, bf16 or f16 tensor to f32 into `dst` (dst.size() must be
// numel()). wrong_dtype for integer tensors, no_data after a metadata-only open.
Status to_f32(const TensorView& tensor, std::span<float> dst);

// CRC-32 (zlib polynomial); pass a previous result as `crc` to continue.
uint32_t crc32(const void* data, size_t size, uint32_t crc = 0);

}  // namespace seamgen::weights
