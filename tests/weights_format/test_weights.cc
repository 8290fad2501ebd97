// Tests of the weights reader: a valid round trip, one hand-crafted broken
// file per failure mode, robustness against arbitrary corruption, and the
// conversion helpers.
#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <algorithm>
#include <cstring>
#include <vector>

#include "file_builder.h"
#include "seamgen/weights.h"

using namespace seamgen::weights;
using namespace seamgen_test;
using Catch::Matchers::Contains;

namespace {

Result<WeightsFile> open_bytes(const Bytes& b, OpenOptions o = {}) {
  return WeightsFile::from_bytes(b.data(), b.size(), o);
}

std::filesystem::path temp_path(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / "seamgen_test_weights";
  std::filesystem::create_directories(dir);
  return dir / name;
}

void write_file(const std::filesystem::path& p, const Bytes& b) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// Expects `b` to be rejected with `code` and a message containing `text`.
void expect_error(const Bytes& b, ErrorCode code, const std::string& text, OpenOptions o = {}) {
  auto r = open_bytes(b, o);
  REQUIRE_FALSE(r.ok());
  INFO(r.status().message());
  CHECK(r.status().code() == code);
  CHECK_THAT(r.status().message(), Contains(text));
}

TensorSpec f32_tensor(const std::string& name, std::vector<uint64_t> dims) {
  uint64_t n = 1;
  for (uint64_t d : dims) n *= d;
  std::vector<float> v(n);
  for (uint64_t i = 0; i < n; ++i) v[i] = static_cast<float>(i) * 0.5f;
  return {name, 0, std::move(dims), raw(v)};
}

// A model with every metadata type and every dtype.
FileSpec full_spec() {
  FileSpec s;
  s.metadata.push_back({"decoder.layers", meta_i64(4)});
  s.metadata.push_back({"decoder.rope_theta", meta_f64(10000.5)});
  s.metadata.push_back({"decoder.tied", meta_bool(1)});
  s.metadata.push_back({"encoder.widths", meta_i64_array({64, -128, int64_t(1) << 40})});
  s.metadata.push_back({"encoder.scales", meta_f64_array({0.25, -1.5})});
  s.metadata.push_back({"vocab.specials", meta_string_array({"<bos>", "<eos>", ""})});
  s.metadata.push_back({"training.dataset", meta_string("lowpoly-v3")});
  s.metadata.push_back({"training.steps", meta_i64(120000)});
  s.tensors.push_back(f32_tensor("embed", {3, 5}));
  s.tensors.push_back({"decoder.0.wq", 2, {2, 2}, raw(std::vector<uint16_t>{0x3f80, 0xc000, 0x3fc0, 0x0000})});
  s.tensors.push_back({"decoder.0.half", 1, {3}, raw(std::vector<uint16_t>{0x3c00, 0xc000, 0x0001})});
  s.tensors.push_back({"ids", 3, {2}, raw(std::vector<int32_t>{-7, 1 << 30})});
  s.tensors.push_back({"quant", 4, {1, 3}, raw(std::vector<int8_t>{-128, 0, 127})});
  s.tensors.push_back({"mask", 5, {4}, raw(std::vector<uint8_t>{0, 1, 200, 255})});
  s.tensors.push_back({"scalar", 0, {}, raw(std::vector<float>{3.25f})});
  s.tensors.push_back({"empty", 0, {0, 4}, {}});
  return s;
}

}  // namespace

TEST_CASE("valid file round trip: metadata, tensors, data", "[weights]") {
  const Bytes bytes = full_spec().build();
  const auto path = temp_path("full.sgw");
  write_file(path, bytes);

  for (bool from_file : {false, true}) {
    auto r = from_file ? WeightsFile::open(path.string()) : open_bytes(bytes);
    INFO(r.status().message());
    REQUIRE(r.ok());
    const WeightsFile& wf = *r;
    CHECK(wf.version() == 1);
    CHECK(wf.file_size() == bytes.size());
    CHECK(wf.checksum_verified());
    CHECK(wf.has_data());
    CHECK(wf.path() == (from_file ? path.string() : std::string()));

    const Metadata& m = wf.metadata();
    CHECK(m.size() == 9);
    CHECK(m.entries()[1].key == "decoder.layers");  // file order kept
    CHECK(*m.get_string("general.architecture") == "seamgen-test");
    CHECK(*m.get_i64("decoder.layers") == 4);
    CHECK(*m.get_f64("decoder.rope_theta") == 10000.5);
    CHECK(*m.get_bool("decoder.tied") == true);
    CHECK(*m.get_i64_array("encoder.widths") == std::vector<int64_t>{64, -128, int64_t(1) << 40});
    CHECK(*m.get_f64_array("encoder.scales") == std::vector<double>{0.25, -1.5});
    CHECK(*m.get_string_array("vocab.specials") == std::vector<std::string>{"<bos>", "<eos>", ""});

    REQUIRE(wf.tensors().size() == 8);
    CHECK(wf.tensors()[0].name == "embed");
    for (const TensorView& t : wf.tensors()) {
      CHECK(t.offset % 64 == 0);
      CHECK(reinterpret_cast<uintptr_t>(t.data) % 64 == 0);
    }
    auto embed = wf.tensor("embed");
    REQUIRE(embed.ok());
    CHECK(embed->dtype == DType::f32);
    CHECK(embed->shape_string() == "[3,5]");
    CHECK(embed->numel() == 15);
    CHECK(static_cast<const float*>(embed->data)[14] == 7.0f);

    std::vector<float> wq(4);
    REQUIRE(to_f32(*wf.tensor("decoder.0.wq"), wq).ok());
    CHECK(wq == std::vector<float>{1.0f, -2.0f, 1.5f, 0.0f});
    std::vector<float> half(3);
    REQUIRE(to_f32(*wf.tensor("decoder.0.half"), half).ok());
    CHECK(half == std::vector<float>{1.0f, -2.0f, std::ldexp(1.0f, -24)});
    CHECK(static_cast<const int32_t*>(wf.tensor("ids")->data)[0] == -7);
    CHECK(static_cast<const int8_t*>(wf.tensor("quant")->data)[0] == -128);
    CHECK(static_cast<const uint8_t*>(wf.tensor("mask")->data)[3] == 255);
    CHECK(wf.tensor("scalar")->shape.empty());
    CHECK(wf.tensor("scalar")->numel() == 1);
    CHECK(wf.tensor("empty")->numel() == 0);

    CHECK(wf.expect("embed", {DType::f32}, {3, 5}).ok());
    CHECK(wf.expect("embed", {}, {-1, 5}).ok());
    CHECK(wf.expect("decoder.0.wq", {DType::bf16, DType::f32}, {2, 2}).ok());
  }
}

TEST_CASE("moved WeightsFile keeps its views valid", "[weights]") {
  auto r = open_bytes(full_spec().build());
  REQUIRE(r.ok());
  WeightsFile a = std::move(r).value();
  const TensorView* before = a.find_tensor("embed");
  WeightsFile b = std::move(a);
  CHECK(b.find_tensor("embed") == before);
  CHECK(b.find_tensor("embed")->name == "embed");
  CHECK(static_cast<const float*>(b.find_tensor("embed")->data)[2] == 1.0f);
}

TEST_CASE("from_bytes with borrow uses aligned bytes in place and copies others", "[weights]") {
  const Bytes bytes = full_spec().build();
  // 64-byte aligned copy, and one at an odd address.
  std::vector<uint8_t> store(bytes.size() + 128);
  uint8_t* aligned = store.data() + (64 - reinterpret_cast<uintptr_t>(store.data()) % 64) % 64;
  std::copy(bytes.begin(), bytes.end(), aligned);
  uint8_t* odd = aligned + 1 + 64 <= store.data() + store.size() - bytes.size() ? aligned + 1 : nullptr;
  OpenOptions o;
  o.borrow = true;
  auto r = WeightsFile::from_bytes(aligned, bytes.size(), o);
  REQUIRE(r.ok());
  const TensorView* e = r->find_tensor("embed");
  REQUIRE(e != nullptr);
  const auto* d = static_cast<const uint8_t*>(e->data);
  CHECK((d >= aligned && d < aligned + bytes.size()));  // in place
  CHECK(r->checksum_verified());
  // Without borrow the bytes are always copied.
  auto k = WeightsFile::from_bytes(aligned, bytes.size());
  REQUIRE(k.ok());
  const auto* dk = static_cast<const uint8_t*>(k->find_tensor("embed")->data);
  CHECK_FALSE((dk >= aligned && dk < aligned + bytes.size()));
  if (odd) {  // (moves the bytes under r: r is not used again)
    std::memmove(odd, aligned, bytes.size());
    auto c = WeightsFile::from_bytes(odd, bytes.size(), o);
    REQUIRE(c.ok());
    const auto* dc = static_cast<const uint8_t*>(c->find_tensor("embed")->data);
    CHECK_FALSE((dc >= odd && dc < odd + bytes.size()));  // copied
    CHECK(static_cast<const float*>(c->find_tensor("embed")->data)[2] == 1.0f);
  }
}

TEST_CASE("metadata-only open reads no tensor data", "[weights]") {
  Bytes bytes = full_spec().build();
  bytes.back() ^= 0xff;  // corrupt the data section: only a full open notices
  const auto path = temp_path("meta_only.sgw");
  write_file(path, bytes);

  auto r = WeightsFile::open(path.string(), {.metadata_only = true});
  INFO(r.status().message());
  REQUIRE(r.ok());
  CHECK_FALSE(r->has_data());
  CHECK_FALSE(r->checksum_verified());
  CHECK(*r->metadata().get_i64("decoder.layers") == 4);
  auto t = r->tensor("embed");
  REQUIRE(t.ok());
  CHECK(t->data == nullptr);
  CHECK(t->nbytes == 60);
  std::vector<float> out(15);
  CHECK(to_f32(*t, out).code() == ErrorCode::no_data);

  auto full = WeightsFile::open(path.string());
  REQUIRE_FALSE(full.ok());
  CHECK(full.status().code() == ErrorCode::bad_checksum);
}

TEST_CASE("describe prints metadata and the tensor table", "[weights]") {
  auto r = open_bytes(full_spec().build());
  REQUIRE(r.ok());
  std::ostringstream out;
  describe(*r, out);
  const std::string s = out.str();
  INFO(s);
  CHECK_THAT(s, Contains("format version 1"));
  CHECK_THAT(s, Contains("(verified)"));
  CHECK_THAT(s, Contains("metadata (9 entries)"));
  CHECK_THAT(s, Contains("general.architecture  string    \"seamgen-test\""));
  CHECK_THAT(s, Contains("decoder.rope_theta    f64       10000.5"));
  CHECK_THAT(s, Contains("[64, -128, 1099511627776]"));
  CHECK_THAT(s, Contains("[\"<bos>\", \"<eos>\", \"\"]"));
  CHECK_THAT(s, Contains("tensors (8, "));
  // Columns are as wide as their longest entry ("decoder.0.half", "1344").
  CHECK_THAT(s, Contains("\n  name            dtype  shape  offset  bytes\n"));
  CHECK(r->find_tensor("embed")->offset == 896);
  CHECK_THAT(s, Contains("\n  embed           f32    [3,5]     896     60\n"));
  CHECK_THAT(s, Contains("\n  scalar          f32    []       1280      4\n"));
}

// ---------------------------------------------------------------------------
// One broken file per failure mode.

TEST_CASE("empty file", "[weights][broken]") {
  expect_error({}, ErrorCode::empty_file, "file is empty (0 bytes)");
  const auto path = temp_path("empty.sgw");
  write_file(path, {});
  auto r = WeightsFile::open(path.string());
  REQUIRE_FALSE(r.ok());
  CHECK(r.status().code() == ErrorCode::empty_file);
  CHECK_THAT(r.status().message(), Contains(path.string()));
}

TEST_CASE("missing or unreadable file", "[weights][broken]") {
  auto r = WeightsFile::open("/nonexistent/seamgen/model.sgw");
  REQUIRE_FALSE(r.ok());
  CHECK(r.status().code() == ErrorCode::io);
  CHECK_THAT(r.status().message(), Contains("cannot open /nonexistent/seamgen/model.sgw"));
  auto dir = WeightsFile::open(std::filesystem::temp_directory_path().string());
  REQUIRE_FALSE(dir.ok());
  CHECK_THAT(dir.status().message(), Contains("is not a regular file"));
}

TEST_CASE("bad magic", "[weights][broken]") {
  Bytes b = full_spec().build();
  b[0] = 'G';
  b[1] = 'G';
  b[2] = 'U';
  b[3] = 'F';
  expect_error(b, ErrorCode::bad_magic, "not a seamgen weights file: it starts with bytes 47475546");
  expect_error({'S', 'E', 'A', 'X'}, ErrorCode::bad_magic, "not a seamgen weights file");
}

TEST_CASE("file shorter than the header", "[weights][broken]") {
  Bytes b = full_spec().build();
  b.resize(20);
  expect_error(b, ErrorCode::truncated, "20 bytes, shorter than the 64-byte header");
}

TEST_CASE("future version", "[weights][broken]") {
  FileSpec s = full_spec();
  s.version = 2;
  expect_error(s.build(), ErrorCode::unsupported_version,
               "weights format version 2 is not supported: this seamgen reads version 1; the file "
               "was written by a newer seamgen");
}

TEST_CASE("bad header fields", "[weights][broken]") {
  FileSpec s = full_spec();
  s.alignment = 48;
  expect_error(s.build(), ErrorCode::bad_header, "alignment 48 is not a power of two");
  Bytes b = full_spec().build();
  set_u32(b, 28, 1);
  reseal(b);
  expect_error(b, ErrorCode::bad_header, "reserved fields are not zero");
  s = full_spec();
  s.data_offset = 96;  // not a multiple of 64
  expect_error(s.build(), ErrorCode::bad_header, "data_offset 96 is not an aligned offset");
}

TEST_CASE("truncated data", "[weights][broken]") {
  Bytes b = full_spec().build();
  const size_t full = b.size();
  b.resize(full - 10);
  expect_error(b, ErrorCode::truncated,
               "file is truncated: header says " + std::to_string(full) + " bytes, file has " +
                   std::to_string(full - 10));
  // Same through the file path, also for a metadata-only open.
  const auto path = temp_path("truncated.sgw");
  write_file(path, b);
  auto r = WeightsFile::open(path.string(), {.metadata_only = true});
  REQUIRE_FALSE(r.ok());
  CHECK(r.status().code() == ErrorCode::truncated);
}

TEST_CASE("trailing bytes", "[weights][broken]") {
  Bytes b = full_spec().build();
  b.resize(b.size() + 3, 0);
  expect_error(b, ErrorCode::trailing_bytes, "file has 3 bytes after its end");
}

TEST_CASE("bad checksum", "[weights][broken]") {
  Bytes b = full_spec().build();
  b[b.size() - 1] ^= 0x01;  // one bit in the last tensor
  expect_error(b, ErrorCode::bad_checksum, "checksum mismatch");
  auto unchecked = open_bytes(b, {.verify_checksum = false});
  REQUIRE(unchecked.ok());
  CHECK_FALSE(unchecked->checksum_verified());
}

TEST_CASE("offset out of range", "[weights][broken]") {
  FileSpec s;
  s.tensors.push_back(f32_tensor("a", {4}));
  s.tensors.push_back(f32_tensor("b", {4}));
  s.tensors[1].offset = 1 << 20;  // aligned, far beyond the end
  expect_error(s.build(), ErrorCode::offset_out_of_range,
               "tensor 'b' claims bytes [1048576, +16) outside the data section");
  s.tensors[1].offset = 0;  // inside the header
  expect_error(s.build(), ErrorCode::offset_out_of_range, "tensor 'b' claims bytes [0, +16)");
  s.tensors[1].offset = std::numeric_limits<uint64_t>::max() - 63;  // offset + nbytes wraps
  expect_error(s.build(), ErrorCode::offset_out_of_range, "outside the data section");
}

TEST_CASE("misaligned tensor", "[weights][broken]") {
  FileSpec s;
  s.tensors.push_back(f32_tensor("a", {4}));
  Bytes b = s.build();
  const uint64_t good = s.build().size() - 16;
  s.tensors[0].offset = good + 4;
  s.file_size = good + 4 + 16;
  b = s.build();
  b.resize(good + 20, 0);
  set_u64(b, 16, b.size());
  reseal(b);
  expect_error(b, ErrorCode::misaligned, "tensor 'a' starts at offset " + std::to_string(good + 4) +
                                             ", not a multiple of the alignment 64");
}

TEST_CASE("overlapping tensors", "[weights][broken]") {
  FileSpec s;
  s.tensors.push_back(f32_tensor("first", {32}));  // 128 bytes
  s.tensors.push_back(f32_tensor("second", {16}));
  const uint64_t first_offset = s.build().size() - 64 - 128;  // layout: first, then second at +128
  s.tensors[1].offset = first_offset + 64;                     // inside "first"
  Bytes b = s.build();
  b.resize(first_offset + 192, 0);
  set_u64(b, 16, b.size());
  reseal(b);
  expect_error(b, ErrorCode::overlapping_tensors, "tensors 'first' [");
  expect_error(b, ErrorCode::overlapping_tensors, "and 'second' [");
}

TEST_CASE("unknown dtype", "[weights][broken]") {
  FileSpec s;
  s.tensors.push_back({"w", 17, {4}, Bytes(4)});
  expect_error(s.build(), ErrorCode::unknown_dtype,
               "tensor 'w' has unknown dtype 17 (this reader knows f32, f16, bf16, i32, i8, u8)");
}

TEST_CASE("nbytes disagrees with the shape", "[weights][broken]") {
  FileSpec s;
  s.tensors.push_back({"w", 2, {3, 3}, Bytes(16)});  // bf16 3x3 needs 18
  expect_error(s.build(), ErrorCode::size_mismatch, "tensor 'w' stores 16 bytes but 9 bf16 elements need 18");
}

TEST_CASE("missing tensor", "[weights][broken]") {
  auto r = open_bytes(full_spec().build());
  REQUIRE(r.ok());
  Status st = r->expect("decoder.9.wk", {DType::f32}, {2, 2});
  CHECK(st.code() == ErrorCode::missing_tensor);
  CHECK(st.message() == "missing tensor decoder.9.wk");
  CHECK(r->find_tensor("decoder.9.wk") == nullptr);
  auto t = r->tensor("decoder.9.wk");
  REQUIRE_FALSE(t.ok());
  CHECK(t.status().message() == "missing tensor decoder.9.wk");
}

TEST_CASE("wrong shape and wrong dtype", "[weights][broken]") {
  FileSpec s;
  s.tensors.push_back(f32_tensor("decoder.3.wq", {256, 256}));
  auto r = open_bytes(s.build());
  REQUIRE(r.ok());
  Status st = r->expect("decoder.3.wq", {DType::f32, DType::bf16}, {256, 512});
  CHECK(st.code() == ErrorCode::wrong_shape);
  CHECK(st.message() == "tensor decoder.3.wq has shape [256,256], expected [256,512]");
  st = r->expect("decoder.3.wq", {}, {256, 256, 1});
  CHECK(st.message() == "tensor decoder.3.wq has shape [256,256], expected [256,256,1]");
  st = r->expect("decoder.3.wq", {}, {-1, 128});
  CHECK(st.message() == "tensor decoder.3.wq has shape [256,256], expected [*,128]");
  st = r->expect("decoder.3.wq", {DType::bf16, DType::f16}, {256, 256});
  CHECK(st.code() == ErrorCode::wrong_dtype);
  CHECK(st.message() == "tensor decoder.3.wq has dtype f32, expected one of bf16, f16");
}

TEST_CASE("huge tensor count", "[weights][broken][overflow]") {
  FileSpec s;
  s.tensors.push_back(f32_tensor("a", {4}));
  s.tensor_count = uint64_t(1) << 62;
  expect_error(s.build(), ErrorCode::malformed, "tensor table claims 4611686018427387904 entries");
  s.tensor_count = std::numeric_limits<uint64_t>::max();
  expect_error(s.build(), ErrorCode::malformed, "tensor table claims 18446744073709551615 entries");
}

TEST_CASE("huge metadata count", "[weights][broken][overflow]") {
  FileSpec s;
  s.metadata_count = uint64_t(1) << 61;
  expect_error(s.build(), ErrorCode::malformed, "metadata claims 2305843009213693952 entries");
}

TEST_CASE("huge string length", "[weights][broken][overflow]") {
  Bytes b = full_spec().build();
  set_u64(b, 64, std::numeric_limits<uint64_t>::max());  // first key's length
  reseal(b);
  expect_error(b, ErrorCode::malformed, "metadata entry 0 key has length 18446744073709551615");

  FileSpec s;
  s.tensors.push_back(f32_tensor("a", {4}));
  b = s.build();
  const size_t name_at = 64 + 8 + 20 + 4 + 8 + 12;  // after the architecture entry
  REQUIRE(get_u64(b, name_at) == 1);
  set_u64(b, name_at, uint64_t(1) << 63);
  reseal(b);
  expect_error(b, ErrorCode::malformed, "tensor entry 0 name has length 9223372036854775808");
}

TEST_CASE("huge metadata array count", "[weights][broken][overflow]") {
  FileSpec s;
  Bytes v = meta_i64_array({1, 2});
  set_u64(v, 4, uint64_t(1) << 61);  // 2^61 * 8 bytes wraps to 0
  s.metadata.push_back({"widths", v});
  expect_error(s.build(), ErrorCode::malformed, "metadata 'widths' claims 2305843009213693952 entries");
  FileSpec t;
  Bytes w = meta_string_array({"a"});
  set_u64(w, 4, std::numeric_limits<uint64_t>::max());
  t.metadata.push_back({"names", w});
  expect_error(t.build(), ErrorCode::malformed, "metadata 'names' claims 18446744073709551615 entries");
}

TEST_CASE("shape whose element count overflows", "[weights][broken][overflow]") {
  FileSpec s;
  s.tensors.push_back({"w", 0, {uint64_t(1) << 32, uint64_t(1) << 32}, Bytes(16)});
  expect_error(s.build(), ErrorCode::malformed, "tensor 'w': the element count of its shape overflows");
  s.tensors[0].dims = {uint64_t(1) << 62};  // numel fits, numel * 4 does not
  expect_error(s.build(), ErrorCode::malformed, "overflows 64 bits");
}

TEST_CASE("too many dims", "[weights][broken]") {
  FileSpec s;
  s.tensors.push_back({"w", 5, {1, 1, 1, 1, 1, 1, 1, 1, 1}, Bytes(1)});
  expect_error(s.build(), ErrorCode::malformed, "tensor 'w' has 9 dims; at most 8 are allowed");
}

TEST_CASE("table runs past data_offset", "[weights][broken]") {
  FileSpec s;
  s.tensors.push_back(f32_tensor("a", {4}));
  s.tensors.push_back(f32_tensor("b", {4}));
  s.data_offset = 192;  // the table ends at 198: the last field of "b" crosses 192
  expect_error(s.build(), ErrorCode::malformed,
               "tensor 'b' nbytes needs 8 bytes at offset 190 but only 2 remain before the data "
               "section (data_offset 192)");
}

TEST_CASE("bad metadata entries", "[weights][broken]") {
  FileSpec s;
  s.metadata.push_back({"flag", meta_bool(2)});
  expect_error(s.build(), ErrorCode::malformed, "metadata 'flag' is a bool stored as 2, not 0 or 1");

  s = FileSpec();
  Bytes v;
  put_u32(v, 42);
  s.metadata.push_back({"future", v});
  expect_error(s.build(), ErrorCode::unknown_metadata_type, "metadata 'future' has unknown value type 42");

  s = FileSpec();
  s.metadata.push_back({"general.architecture", meta_string("again")});
  expect_error(s.build(), ErrorCode::duplicate_name, "metadata 'general.architecture' appears twice");

  s = FileSpec();
  s.metadata.push_back({"", meta_i64(1)});
  expect_error(s.build(), ErrorCode::malformed, "metadata entry 1 has an empty key");

  s = FileSpec();
  s.metadata = {{"decoder.layers", meta_i64(2)}};
  expect_error(s.build(), ErrorCode::missing_key, "metadata has no 'general.architecture'");
  s.metadata = {{"general.architecture", meta_i64(2)}};
  expect_error(s.build(), ErrorCode::wrong_type, "'general.architecture' has type i64, expected string");
}

TEST_CASE("strings that are not UTF-8", "[weights][broken]") {
  for (const std::string bad : {"\xff", "a\xc3", "\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80"}) {
    FileSpec s;
    s.metadata.push_back({"note", meta_string(bad)});
    expect_error(s.build(), ErrorCode::malformed, "metadata 'note' value at offset");
    expect_error(s.build(), ErrorCode::malformed, "is not valid UTF-8");
  }
  FileSpec s;
  s.metadata.push_back({"note", meta_string("\xc3\xa9t\xc3\xa9 \xe2\x82\xac \xf0\x9f\x99\x82")});
  auto r = open_bytes(s.build());
  INFO(r.status().message());
  CHECK(r.ok());
}

TEST_CASE("duplicate and empty tensor names", "[weights][broken]") {
  FileSpec s;
  s.tensors.push_back(f32_tensor("w", {4}));
  s.tensors.push_back(f32_tensor("w", {4}));
  expect_error(s.build(), ErrorCode::duplicate_name, "tensor 'w' appears twice in the tensor table");
  s.tensors = {f32_tensor("", {4})};
  expect_error(s.build(), ErrorCode::malformed, "tensor entry 0 has an empty name");
}

TEST_CASE("metadata lookups report missing keys and wrong types", "[weights]") {
  auto r = open_bytes(full_spec().build());
  REQUIRE(r.ok());
  const Metadata& m = r->metadata();
  auto missing = m.get_i64("decoder.heads");
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.status().code() == ErrorCode::missing_key);
  CHECK(missing.status().message() == "missing metadata key decoder.heads");
  auto wrong = m.get_i64("decoder.rope_theta");
  REQUIRE_FALSE(wrong.ok());
  CHECK(wrong.status().code() == ErrorCode::wrong_type);
  CHECK(wrong.status().message() == "metadata key decoder.rope_theta has type f64, expected i64");
  CHECK(m.get_string_array("encoder.widths").status().message() ==
        "metadata key encoder.widths has type i64[], expected string[]");
  CHECK(m.find("decoder.heads") == nullptr);
}

// ---------------------------------------------------------------------------
// Robustness: no input crashes the reader.

TEST_CASE("every truncation of a valid file is rejected", "[weights][robust]") {
  const Bytes good = full_spec().build();
  for (size_t n = 0; n < good.size(); ++n) {
    Bytes b(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    auto r = open_bytes(b, {.verify_checksum = false});
    INFO("length " << n);
    REQUIRE_FALSE(r.ok());
    CHECK_FALSE(r.status().message().empty());
  }
}

TEST_CASE("random corruption never crashes", "[weights][robust]") {
  const Bytes good = full_spec().build();
  const uint64_t data_offset = get_u64(good, 48);
  std::mt19937_64 rng(1234);
  int rejected = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    Bytes b = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < flips; ++k) {
      const size_t at = rng() % data_offset;  // header, metadata and table
      switch (rng() % 3) {
        case 0: b[at] ^= static_cast<uint8_t>(1u << (rng() % 8)); break;
        case 1: b[at] = static_cast<uint8_t>(rng()); break;
        case 2: b[at] = 0xff; break;
      }
    }
    reseal(b);  // reach the structural checks, past the checksum
    auto r = open_bytes(b, {.metadata_only = (iter % 2) == 1});
    if (!r.ok()) {
      ++rejected;
      CHECK_FALSE(r.status().message().empty());
    } else {
      for (const TensorView& t : r->tensors()) CHECK(t.offset + t.nbytes <= b.size());
    }
  }
  CHECK(rejected > 10000);
}

// ---------------------------------------------------------------------------
// Conversions

TEST_CASE("crc32 matches the standard check value", "[weights][convert]") {
  const char* s = "123456789";
  CHECK(crc32(s, 9) == 0xCBF43926u);
  CHECK(crc32(s + 4, 5, crc32(s, 4)) == 0xCBF43926u);
  CHECK(crc32(nullptr, 0) == 0u);
}

TEST_CASE("bf16 conversion rounds to nearest even", "[weights][convert]") {
  CHECK(bf16_to_f32(0x3f80) == 1.0f);
  CHECK(bf16_to_f32(0xc0a0) == -5.0f);
  CHECK(f32_to_bf16(1.0f) == 0x3f80);
  CHECK(f32_to_bf16(1.0f + std::ldexp(1.0f, -8)) == 0x3f80);      // tie, even stays
  CHECK(f32_to_bf16(1.0f + 3 * std::ldexp(1.0f, -8)) == 0x3f82);  // tie, odd rounds up
  CHECK(f32_to_bf16(1.0f + std::ldexp(1.0f, -8) + std::ldexp(1.0f, -20)) == 0x3f81);  // above tie
  CHECK(f32_to_bf16(-0.0f) == 0x8000);
  CHECK(f32_to_bf16(std::numeric_limits<float>::max()) == 0x7f80);  // rounds to inf
  CHECK(f32_to_bf16(std::numeric_limits<float>::infinity()) == 0x7f80);
  const uint16_t nan = f32_to_bf16(-std::numeric_limits<float>::quiet_NaN());
  CHECK(std::isnan(bf16_to_f32(nan)));
  CHECK((nan & 0x8000) != 0);
  // A signalling NaN whose payload sits in the low 16 bits must not become inf.
  CHECK(std::isnan(bf16_to_f32(f32_to_bf16(std::bit_cast<float>(0x7f800001u)))));
  std::vector<uint16_t> src{0x3f80, 0x4000, 0xbf80};
  std::vector<float> dst(3);
  bf16_to_f32(src.data(), dst.data(), 3);
  CHECK(dst == std::vector<float>{1.0f, 2.0f, -1.0f});
}

TEST_CASE("f16 conversion", "[weights][convert]") {
  CHECK(f16_to_f32(0x3c00) == 1.0f);
  CHECK(f16_to_f32(0xc000) == -2.0f);
  CHECK(f16_to_f32(0x7bff) == 65504.0f);
  CHECK(f16_to_f32(0x0001) == std::ldexp(1.0f, -24));
  CHECK(f16_to_f32(0x03ff) == std::ldexp(1023.0f, -24));
  CHECK(f16_to_f32(0x7c00) == std::numeric_limits<float>::infinity());
  CHECK(std::isnan(f16_to_f32(0x7e00)));
  CHECK(std::signbit(f16_to_f32(0x8000)));
}

TEST_CASE("to_f32 rejects integer tensors and wrong sizes", "[weights][convert]") {
  auto r = open_bytes(full_spec().build());
  REQUIRE(r.ok());
  std::vector<float> out(2);
  Status st = to_f32(*r->tensor("ids"), out);
  CHECK(st.code() == ErrorCode::wrong_dtype);
  CHECK(st.message() == "tensor ids has dtype i32, expected a float dtype (f32, bf16, f16)");
  std::vector<float> small(3);
  CHECK(to_f32(*r->tensor("embed"), small).code() == ErrorCode::wrong_shape);
}

// ---------------------------------------------------------------------------
// Cross-language: a file written by weights_format/python/seamgen_weights.py
// (tests/weights_format/write_cross_fixture.py). Hidden from test discovery;
// ctest runs it after the Python writer, with SEAMGEN_CROSS_FILE set.

TEST_CASE("file written by the Python writer", "[.cross]") {
  const char* path = std::getenv("SEAMGEN_CROSS_FILE");
  REQUIRE(path != nullptr);
  auto r = WeightsFile::open(path);
  INFO(r.status().message());
  REQUIRE(r.ok());
  const WeightsFile& wf = *r;
  CHECK(wf.checksum_verified());
  const Metadata& m = wf.metadata();
  CHECK(*m.get_string("general.architecture") == "seamgen-cross-test");
  CHECK(*m.get_i64("decoder.layers") == 3);
  CHECK(*m.get_i64("big") == std::numeric_limits<int64_t>::min());
  CHECK(*m.get_f64("decoder.rope_theta") == 10000.5);
  CHECK(*m.get_bool("decoder.tied") == true);
  CHECK(*m.get_bool("encoder.causal") == false);
  CHECK(*m.get_i64_array("encoder.widths") == std::vector<int64_t>{4, -5, int64_t(1) << 40});
  CHECK(*m.get_f64_array("encoder.scales") == std::vector<double>{0.5, -1.25, 3.0});
  CHECK(*m.get_string_array("labels") == std::vector<std::string>{"seam", "chart", "\xc3\xa9t\xc3\xa9"});
  CHECK(*m.get_string("training.dataset") == "cross-fixture");
  CHECK(*m.get_i64("training.steps") == 1234);
  CHECK(*m.get_string("training.date") == "2025-01-31T12:00:00Z");

  CHECK(wf.expect("embed", {DType::f32}, {3, 4}).ok());
  const float* embed = static_cast<const float*>(wf.tensor("embed")->data);
  for (int i = 0; i < 12; ++i) CHECK(embed[i] == static_cast<float>(i) * 0.5f - 1.0f);

  REQUIRE(wf.expect("w_bf16", {DType::bf16}, {2, 3}).ok());
  std::vector<float> w(6);
  REQUIRE(to_f32(*wf.tensor("w_bf16"), w).ok());
  CHECK(w[0] == 1.0f);                     // 1 + 2^-8: tie, stays even
  CHECK(w[1] == 1.0f + std::ldexp(1.0f, -6));  // 1 + 3*2^-8: tie, rounds up
  CHECK(w[2] == -2.5f);
  CHECK(w[3] == std::numeric_limits<float>::infinity());  // FLT_MAX rounds up
  CHECK(std::isnan(w[4]));
  CHECK(w[5] == 0.0f);
  CHECK(std::signbit(w[5]));

  REQUIRE(wf.expect("ids", {DType::i32}, {2, 2}).ok());
  const int32_t* ids = static_cast<const int32_t*>(wf.tensor("ids")->data);
  CHECK(std::vector<int32_t>(ids, ids + 4) == std::vector<int32_t>{1, -2, 3, 2147483647});
  REQUIRE(wf.expect("q", {DType::i8}, {2}).ok());
  const int8_t* q = static_cast<const int8_t*>(wf.tensor("q")->data);
  CHECK((q[0] == -128 && q[1] == 127));
  REQUIRE(wf.expect("mask", {DType::u8}, {3}).ok());
  const uint8_t* mask = static_cast<const uint8_t*>(wf.tensor("mask")->data);
  CHECK((mask[0] == 0 && mask[1] == 255 && mask[2] == 7));
  REQUIRE(wf.expect("half", {DType::f16}, {3}).ok());
  std::vector<float> half(3);
  REQUIRE(to_f32(*wf.tensor("half"), half).ok());
  CHECK(half == std::vector<float>{0.5f, -65504.0f, std::ldexp(1.0f, -24)});
  REQUIRE(wf.expect("scalar", {DType::f32}, {}).ok());
  CHECK(*static_cast<const float*>(wf.tensor("scalar")->data) == 3.25f);
  REQUIRE(wf.expect("empty", {DType::f32}, {0, 5}).ok());
  CHECK(wf.tensor("empty")->nbytes == 0);
  for (const TensorView& t : wf.tensors()) CHECK(t.offset % 64 == 0);
}
