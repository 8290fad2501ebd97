// Loading meshes through OpenMesh's readers into a polygon soup.
//
// OpenMesh's own mesh importer drops faces that would make a non-manifold
// ("complex") edge or vertex. seamgen instead hands the readers an importer
// that records every vertex and face exactly as the file holds them; repair
// happens later, counted, in build_mesh().
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/IO/Options.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>

#include "base/error.h"
#include "mesh/mesh.h"

namespace seamgen {

void InputMesh::add_face(const std::vector<int64_t>& verts, const std::vector<Vec2>& uvs) {
  if (face_offsets.empty()) face_offsets.push_back(0);
  const bool with_uv = !uvs.empty() && uvs.size() == verts.size();
  for (size_t i = 0; i < verts.size(); ++i) {
    corner_vertex.push_back(verts[i]);
    corner_uv.push_back(with_uv ? uvs[i] : Vec2{0, 0});
    corner_has_uv.push_back(with_uv ? 1 : 0);
  }
  has_uv = has_uv || with_uv;
  face_offsets.push_back(static_cast<uint32_t>(corner_vertex.size()));
}

namespace {

namespace OM = OpenMesh;

// Records the soup; never builds half-edge connectivity, never rejects.
class SoupImporter : public OM::IO::BaseImporter {
 public:
  struct RawFace {
    std::vector<int64_t> verts;
    std::vector<Vec2> uvs;
    bool uvs_from_corners = false;
  };
  std::vector<Vec3> positions;
  std::vector<Vec2> vertex_uv;           // per-vertex texcoords (PLY, OBJ fallback)
  std::vector<uint8_t> vertex_has_uv;
  std::vector<RawFace> faces;

  OM::VertexHandle add_vertex(const OM::Vec3f& p) override {
    return add_vertex_d(p[0], p[1], p[2]);
  }
  OM::VertexHandle add_vertex(const OM::Vec3d& p) override {
    return add_vertex_d(p[0], p[1], p[2]);
  }
  OM::VertexHandle add_vertex() override { return add_vertex_d(0, 0, 0); }
  OM::HalfedgeHandle add_edge(OM::VertexHandle, OM::VertexHandle) override {
    return OM::HalfedgeHandle();
  }
  OM::FaceHandle add_face(const VHandles& idx) override {
    RawFace f;
    f.verts.reserve(idx.size());
    for (auto vh : idx) f.verts.push_back(vh.idx());
    // The OBJ reader drops repeated corners ("f 1/1 2/2 2/3 3/4") before
    // add_face but hands the texcoords of all corners. It reported each
    // corner's vertex and texcoord through set_texcoord just before, so the
    // face is rebuilt from those reports when they match: no corner and no
    // UV is lost, and the repeated corner is dropped later, counted.
    for (size_t len = idx.size(); len <= pending_.size(); ++len) {
      const size_t b = pending_.size() - len;
      std::vector<int64_t> seen;
      for (size_t i = b; i < pending_.size(); ++i)
        if (std::find(seen.begin(), seen.end(), pending_[i].first) == seen.end()) seen.push_back(pending_[i].first);
      if (seen != f.verts) continue;
      f.verts.clear();
      for (size_t i = b; i < pending_.size(); ++i) {
        f.verts.push_back(pending_[i].first);
        f.uvs.push_back(pending_[i].second);
      }
      f.uvs_from_corners = true;
      break;
    }
    pending_.clear();
    faces.push_back(std::move(f));
    return OM::FaceHandle(static_cast<int>(faces.size() - 1));
  }
  OM::FaceHandle add_face(OM::HalfedgeHandle) override { return OM::FaceHandle(); }
  void add_face_texcoords(OM::FaceHandle fh, OM::VertexHandle,
                          const std::vector<OM::Vec2f>& tc) override {
    if (!fh.is_valid() || static_cast<size_t>(fh.idx()) >= faces.size()) return;
    auto& f = faces[fh.idx()];
    // The reader lists one texcoord per corner in file order; a face whose
    // corner count changed (and was not rebuilt above) gets no UVs.
    if (f.uvs_from_corners || tc.size() != f.verts.size()) return;
    f.uvs.clear();
    for (const auto& t : tc) f.uvs.push_back({t[0], t[1]});
  }
  void add_face_texcoords(OM::FaceHandle, OM::VertexHandle,
                          const std::vector<OM::Vec3f>&) override {}
  void set_face_texindex(OM::FaceHandle, int) override {}
  void set_point(OM::VertexHandle vh, const OM::Vec3f& p) override {
    if (valid(vh)) positions[vh.idx()] = {p[0], p[1], p[2]};
  }
  void set_halfedge(OM::VertexHandle, OM::HalfedgeHandle) override {}
  void set_normal(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_normal(OM::VertexHandle, const OM::Vec3d&) override {}
  void set_color(OM::VertexHandle, const OM::Vec3uc&) override {}
  void set_color(OM::VertexHandle, const OM::Vec4uc&) override {}
  void set_color(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_color(OM::VertexHandle, const OM::Vec4f&) override {}
  void set_texcoord(OM::VertexHandle vh, const OM::Vec2f& t) override {
    pending_.push_back({vh.idx(), {t[0], t[1]}});
    if (!valid(vh)) return;
    vertex_uv[vh.idx()] = {t[0], t[1]};
    vertex_has_uv[vh.idx()] = 1;
  }
  void set_status(OM::VertexHandle, const OM::Attributes::StatusInfo&) override {}
  void set_next(OM::HalfedgeHandle, OM::HalfedgeHandle) override {}
  void set_face(OM::HalfedgeHandle, OM::FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(OM::HalfedgeHandle, const OM::Vec2f&) override {}
  void set_texcoord(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_texcoord(OM::HalfedgeHandle, const OM::Vec3f&) override {}
  void set_status(OM::HalfedgeHandle, const OM::Attributes::StatusInfo&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec3uc&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec4uc&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec3f&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec4f&) override {}
  void set_status(OM::EdgeHandle, const OM::Attributes::StatusInfo&) override {}
  void set_normal(OM::FaceHandle, const OM::Vec3f&) override {}
  void set_normal(OM::FaceHandle, const OM::Vec3d&) override {}
  void set_color(OM::FaceHandle, const OM::Vec3uc&) override {}
  void set_color(OM::FaceHandle, const OM::Vec4uc&) override {}
  void set_color(OM::FaceHandle, const OM::Vec3f&) override {}
  void set_color(OM::FaceHandle, const OM::Vec4f&) override {}
  void set_status(OM::FaceHandle, const OM::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}
  size_t n_vertices() const override { return positions.size(); }
  size_t n_faces() const override { return faces.size(); }
  size_t n_edges() const override { return 0; }

 private:
  std::vector<std::pair<int64_t, Vec2>> pending_;  // corners reported since the last face
  bool valid(OM::VertexHandle vh) const {
    return vh.idx() >= 0 && static_cast<size_t>(vh.idx()) < positions.size();
  }
  OM::VertexHandle add_vertex_d(double x, double y, double z) {
    positions.push_back({x, y, z});
    vertex_uv.push_back({0, 0});
    vertex_has_uv.push_back(0);
    return OM::VertexHandle(static_cast<int>(positions.size() - 1));
  }
};

// OpenMesh prints reader complaints on its own streams; the library never
// prints, so they are switched off once.
void silence_openmesh() {
  static std::once_flag once;
  std::call_once(once, [] {
    ::omerr().disable();
    ::omlog().disable();
    ::omout().disable();
  });
}

// A token for a one-line message: at most 32 bytes, control bytes as '?'.
std::string shown(const std::string& tok) {
  std::string s = tok.substr(0, 32);
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return s;
}

// OpenMesh's text readers turn a coordinate they cannot parse ("nan",
// "inf", a word) into some other number without a word; seamgen checks the
// vertex lines of OBJ and OFF files first and names the line.
bool finite_number(const std::string& tok) {
  if (tok.empty()) return false;
  char* end = nullptr;
  const double x = std::strtod(tok.c_str(), &end);
  return end == tok.c_str() + tok.size() && std::isfinite(x);
}

[[noreturn]] void bad_coordinate(const std::string& path, size_t line, const std::string& tok) {
  throw Error(ErrorCode::kInvalidMesh, path + ": line " + std::to_string(line) + ": vertex coordinate '" +
                                           shown(tok) + "' is not a finite number");
}

// OpenMesh's OBJ reader asserts (and Debian builds it with assertions on, so
// the process aborts) when a face line's first corner has no vertex index
// ("f /2 ..."); a corner without one is malformed anyway and named here.
[[noreturn]] void bad_face_corner(const std::string& path, size_t line, const std::string& tok) {
  throw Error(ErrorCode::kFormat, path + ": line " + std::to_string(line) + ": face corner '" + shown(tok) +
                                      "' has no vertex index");
}

// OpenMesh's OBJ reader opens and reads the `mtllib` file itself: a device
// (/dev/zero) would be read without end and a FIFO would block for ever. A
// material file that exists must be a regular file of at most 16 MiB; one
// that is missing is left to the reader (it goes on without materials).
void check_material_file(const std::string& obj, size_t lineno, std::string name) {
  namespace fs = std::filesystem;
  const size_t b = name.find_first_not_of(" \t"), e = name.find_last_not_of(" \t\r");
  if (b == std::string::npos) return;
  name = name.substr(b, e - b + 1);
  const fs::path dir = fs::path(obj).parent_path();
  for (const fs::path& p : {dir / name, fs::path(name)}) {  // the reader's own lookups
    std::error_code ec;
    const fs::file_status st = fs::status(p, ec);
    if (ec || !fs::exists(st)) continue;
    if (!fs::is_regular_file(st) || fs::file_size(p, ec) > (uintmax_t(16) << 20))
      throw Error(ErrorCode::kFormat, obj + ": line " + std::to_string(lineno) + ": mtllib '" + shown(name) +
                                          "' is not a regular material file of at most 16 MiB");
  }
}

struct ObjCounts {
  size_t faces = 0;     // face records
  size_t vertices = 0;  // vertex ('v') records
};

bool stream_float(const std::string& t);

// Counts an OBJ file's records and checks every vertex line the way
// OpenMesh's reader reads it (three `stream >> float`): a line it would drop
// (a coordinate out of float range, hexadecimal, a word, fewer than three
// numbers) would renumber every later face, so it is named instead. A UTF-8
// byte-order mark would hide the first line from the reader the same way.
ObjCounts check_obj(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line, tok;
  size_t lineno = 0;
  ObjCounts n;
  while (std::getline(in, line)) {
    ++lineno;
    if (lineno == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0)
      throw Error(ErrorCode::kFormat, path + ": line 1: starts with a UTF-8 byte-order mark, which the OBJ reader "
                                             "cannot skip (save the file without it)");
    const size_t b = line.find_first_not_of(" \t\r\v\f");
    if (b != std::string::npos && b > 0) line.erase(0, b);
    if (line.size() >= 2 && line[0] == 'f' && std::isspace(static_cast<unsigned char>(line[1]))) {
      ++n.faces;
      std::istringstream ls(line.substr(2));
      while (ls >> tok)
        if (tok[0] == '/') bad_face_corner(path, lineno, tok);
      continue;
    }
    if (line.compare(0, 6, "mtllib") == 0 && line.size() > 6 && std::isspace(static_cast<unsigned char>(line[6]))) {
      check_material_file(path, lineno, line.substr(7));
      continue;
    }
    if (line.size() >= 3 && line[0] == 'v' && line[1] == 't' && std::isspace(static_cast<unsigned char>(line[2]))) {
      // A texture coordinate the reader drops would shift every later vt index.
      std::istringstream ls(line.substr(3));
      for (int k = 0; k < 2 && ls >> tok; ++k)
        if (!finite_number(tok) || !stream_float(tok))
          throw Error(ErrorCode::kInvalidMesh, path + ": line " + std::to_string(lineno) + ": texture coordinate '" +
                                                   shown(tok) + "' is not a finite decimal number");
      continue;
    }
    if (line.size() < 2 || line[0] != 'v' || !std::isspace(static_cast<unsigned char>(line[1]))) continue;
    ++n.vertices;
    std::istringstream ls(line.substr(2));
    int k = 0;
    for (; k < 3 && ls >> tok; ++k) {
      if (!finite_number(tok)) bad_coordinate(path, lineno, tok);
      if (!stream_float(tok))
        throw Error(ErrorCode::kInvalidMesh, path + ": line " + std::to_string(lineno) + ": vertex coordinate '" +
                                                 shown(tok) + "' is not a decimal number within float range");
    }
    if (k < 3)
      throw Error(ErrorCode::kInvalidMesh, path + ": line " + std::to_string(lineno) + ": a vertex needs three "
                                               "coordinates, this one has " + std::to_string(k));
  }
  return n;
}

// What `stream >> float` reads without failing and leaving nothing behind:
// a plain decimal number within float range.
bool stream_float(const std::string& t) {
  size_t i = 0, digits = 0;
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  for (; i < t.size() && std::isdigit(static_cast<unsigned char>(t[i])); ++i) ++digits;
  if (i < t.size() && t[i] == '.')
    for (++i; i < t.size() && std::isdigit(static_cast<unsigned char>(t[i])); ++i) ++digits;
  if (!digits) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    size_t e = 0;
    for (; i < t.size() && std::isdigit(static_cast<unsigned char>(t[i])); ++i) ++e;
    if (!e) return false;
  }
  return i == t.size() && std::isfinite(std::strtof(t.c_str(), nullptr));  // overflow fails the stream
}

// OpenMesh's OFF reader trusts the header: it loops over the vertex and face
// counts without stopping at the end of the file, and once its stream fails
// (a word, a comment, a number out of range, the end of the file) every later
// record repeats stale values, so a header claiming 4000000000 faces hangs it
// and one claiming 4000000000 vertices exhausts memory. The file is walked
// here first, record by record the way the reader will read it, and rejected
// with the line (or byte offset) at fault unless every record it will read is
// there and well formed; the reader then never reads past what was checked.
class OffChecker {
 public:
  OffChecker(const std::string& path, std::string data) : path_(path), s_(std::move(data)) {}

  void run() {
    const size_t eol = std::min(s_.find('\n'), s_.size());
    const std::string header = s_.substr(0, eol);
    // The reader's header: [ST][C][N][4][n]OFF[ BINARY]; 4OFF and nOFF it refuses.
    size_t p = 0;
    if (header.compare(0, 2, "ST") == 0) st_ = true, p += 2;
    if (p < header.size() && header[p] == 'C') color_ = true, ++p;
    if (p < header.size() && header[p] == 'N') normal_ = true, ++p;
    if (p < header.size() && (header[p] == '4' || header[p] == 'n')) return;  // the reader refuses it
    if (header.compare(p, 3, "OFF") != 0) return;                           // the reader refuses it
    const bool binary = header.size() >= p + 10 && header.compare(p + 4, 6, "BINARY") == 0;
    pos_ = eol < s_.size() ? eol + 1 : eol;
    line_ = 2;
    if (binary) return check_binary();
    // The reader takes the counts from the lines after the header line.
    std::istringstream hs(header.substr(p + 3));
    std::string extra;
    if (hs >> extra)
      fail(1, "the OFF counts must be on the line after 'OFF', found '" + shown(extra) + "'");
    uint64_t nv = 0, nf = 0, ne = 0;
    count(nv, "vertex");
    count(nf, "face");
    count(ne, "edge");
    for (uint64_t i = 0; i < nv; ++i) {
      for (int k = 0; k < (normal_ ? 6 : 3); ++k) {
        const std::string tok = token();
        if (tok.empty())
          fail(line_, "the OFF header claims " + std::to_string(nv) + " vertices, but the file ends after " +
                          std::to_string(i));
        if (!stream_float(tok)) bad_coordinate(path_, tok_line_, tok);
      }
      rest_of_line();
    }
    for (uint64_t i = 0; i < nf; ++i) {
      const std::string n = token();
      if (n.empty())
        fail(line_, "the OFF header claims " + std::to_string(nf) + " faces, but the file ends after " +
                        std::to_string(i));
      const uint64_t corners = unsigned_value(n);
      if (corners == kBad) fail(tok_line_, "face corner count '" + shown(n) + "' is not a number");
      for (uint64_t k = 0; k < corners; ++k) {
        const std::string v = token();
        if (v.empty())
          fail(line_, "face " + std::to_string(i) + " claims " + std::to_string(corners) +
                          " corners, but the file ends after " + std::to_string(k));
        if (!index(v)) fail(tok_line_, "vertex index '" + shown(v) + "' is not a number");
      }
      if (color_) rest_of_line();
    }
  }

 private:
  static constexpr uint64_t kBad = ~uint64_t{0};
  std::string path_, s_;
  size_t pos_ = 0, line_ = 1, tok_line_ = 1;
  bool st_ = false, color_ = false, normal_ = false;

  [[noreturn]] void fail(size_t line, const std::string& what) const {
    throw Error(ErrorCode::kFormat, path_ + ": line " + std::to_string(line) + ": " + what);
  }
  // The next whitespace-separated token, as `stream >> x` sees it ("" at the end).
  std::string token() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) {
      if (s_[pos_] == '\n') ++line_;
      ++pos_;
    }
    tok_line_ = line_;
    const size_t b = pos_;
    while (pos_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    return s_.substr(b, pos_ - b);
  }
  void rest_of_line() {  // std::getline
    while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
    if (pos_ < s_.size()) ++pos_, ++line_;
  }
  // What `stream >> unsigned` reads without failing: [+-]digits within 32 bits.
  static uint64_t unsigned_value(const std::string& t) {
    size_t i = (!t.empty() && (t[0] == '+' || t[0] == '-')) ? 1 : 0;
    if (i == t.size() || t.size() - i > 10) return kBad;
    uint64_t v = 0;
    for (; i < t.size(); ++i) {
      if (t[i] < '0' || t[i] > '9') return kBad;
      v = v * 10 + static_cast<uint64_t>(t[i] - '0');
    }
    return v > 0xffffffffULL || t[0] == '-' ? kBad : v;
  }
  static bool index(const std::string& t) {
    if (!t.empty() && t[0] == '-') return unsigned_value(t.substr(1)) != kBad;
    return unsigned_value(t) != kBad;
  }
  void count(uint64_t& n, const char* what) {
    const std::string t = token();
    n = unsigned_value(t);
    if (t.empty() || n == kBad)
      fail(tok_line_, std::string("expected the OFF ") + what + " count, found '" +
                          (t.empty() ? std::string("end of file") : shown(t)) +
                          "' (comments before the counts are not supported)");
  }
  void check_binary() {
    auto u32 = [&](uint64_t& v) {
      if (s_.size() - pos_ < 4) return false;
      v = 0;
      for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(s_[pos_ + k]);
      pos_ += 4;
      return true;
    };
    auto fail_at = [&](const std::string& what) {
      throw Error(ErrorCode::kFormat, path_ + ": byte " + std::to_string(pos_) + ": " + what);
    };
    uint64_t nv = 0, nf = 0, ne = 0;
    if (!u32(nv) || !u32(nf) || !u32(ne)) fail_at("binary OFF header cut short");
    const uint64_t vsize = 12 + (normal_ ? 12 : 0) + (color_ ? 12 : 0) + (st_ ? 8 : 0);
    if (nv > (s_.size() - pos_) / vsize)
      fail_at("the OFF header claims " + std::to_string(nv) + " vertices, but the file holds at most " +
              std::to_string((s_.size() - pos_) / vsize));
    pos_ += nv * vsize;
    for (uint64_t i = 0; i < nf; ++i) {
      uint64_t n = 0;
      if (!u32(n))
        fail_at("the OFF header claims " + std::to_string(nf) + " faces, but the file ends after " +
                std::to_string(i));
      if (n > (s_.size() - pos_) / 4)
        fail_at("face " + std::to_string(i) + " claims " + std::to_string(n) + " corners, past the end of the file");
      pos_ += n * 4;
    }
  }
};

void check_off(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  OffChecker(path, ss.str()).run();
}

// OpenMesh's PLY reader parses its header token by token until it meets
// "end_header", and any stream failure on the way (a version or count that is
// not a number, the end of the file) leaves it looping forever on the same
// token; a "property" before any "element" makes it index an empty list (a
// segfault). Its data readers trust the counts: data that ends early gives
// "cannot parse mesh" or a half-read mesh, and its text parser turns "nan"
// into some other number. So the header is parsed here the way the reader
// parses it, then the data is walked record by record as the header lays it
// out; the first thing the reader could not read is named. The walk stops at
// the end of the data, so it is linear in the file size whatever the counts.
class PlyChecker {
 public:
  PlyChecker(const std::string& path, std::string data) : path_(path), d_(std::move(data)) {}

  void run() {
    const size_t eol = std::min(d_.find('\n'), d_.size());
    std::string first = d_.substr(0, eol);
    const size_t b = first.find_first_not_of(" \t\r"), e = first.find_last_not_of(" \t\r");
    first = b == std::string::npos ? "" : first.substr(b, e - b + 1);
    if (first != "ply" && first != "PLY") return;  // the reader refuses it
    pos_ = eol < d_.size() ? eol + 1 : eol;
    line_ = 2;
    std::string tok, format;
    token(tok);  // "format" (not checked by the reader either)
    token(format);
    const bool text = format == "ascii", big = format == "binary_big_endian";
    if (!text && !big && format != "binary_little_endian") return;  // the reader refuses it
    if (!token(tok) || !stream_float(tok)) fail("PLY format version '" + shown(tok) + "' is not a number");
    size_t before_end = pos_;  // where the reader's stream stands before the "end_header" token
    for (;;) {
      before_end = pos_;
      if (!token(tok)) fail("the PLY header has no end_header");
      if (tok == "end_header") break;
      if (tok == "comment") {
        rest_of_line();
      } else if (tok == "element") {
        Element el;
        std::string count;
        if (!token(el.name) || !token(count)) fail("the PLY header has no end_header");
        if (count.empty() || count.size() > 10 || count.find_first_not_of("0123456789") != std::string::npos ||
            std::stoull(count) > 0xffffffffULL)
          fail("PLY element count '" + shown(count) + "' is not a number");
        el.count = std::stoull(count);
        elements_.push_back(el);
      } else if (tok == "property") {
        if (elements_.empty()) fail("PLY property before any element");
        Property pr;
        std::string t1, t2, t3;
        if (!token(t1) || !token(t2)) fail("the PLY header has no end_header");
        if (t1 == "list") {
          if (!token(t3) || !token(pr.name)) fail("the PLY header has no end_header");
          pr.count_size = (t2 == "uint8" || t2 == "uchar") ? 1 : t2 == "uint16" ? 2 : t2 == "int" ? 4 : 0;
          if (!pr.count_size)
            fail("PLY list count type '" + shown(t2) + "' is not supported (uchar, uint8, uint16 or int)");
          pr.size = type_size(t3);
          if (!pr.size) fail("PLY list property '" + shown(pr.name) + "' has unknown type '" + shown(t3) + "'");
        } else {
          // The reader takes "property <type> <name>" and "property <name> <type>".
          pr.size = type_size(t1);
          pr.name = t2;
          if (!pr.size) pr.size = type_size(t2), pr.name = t1;
          if (!pr.size) fail("PLY property '" + shown(t1) + " " + shown(t2) + "' has no known type");
        }
        elements_.back().props.push_back(pr);
      }
      // any other word the reader skips, token by token
    }
    if (text) {
      walk_text();
      return;
    }
    // The reader seeks to 12 bytes past where it stood before "end_header"
    // (14 after "\r\n"), i.e. it assumes "\nend_header\n".
    pos_ = before_end + (d_.compare(before_end, 2, "\r\n") == 0 ? 14 : 12);
    if (pos_ > d_.size()) fail("the PLY header ends without a newline after end_header");
    walk_binary(big);
  }

 private:
  struct Property {
    std::string name;
    uint32_t size = 0;        // scalar bytes (list: item bytes)
    uint32_t count_size = 0;  // list count bytes; 0 for a scalar
  };
  struct Element {
    std::string name;
    uint64_t count = 0;
    std::vector<Property> props;
  };
  std::string path_, d_;
  std::vector<Element> elements_;
  size_t pos_ = 0, line_ = 1;

  static uint32_t type_size(const std::string& t) {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(ErrorCode::kFormat, path_ + ": line " + std::to_string(line_) + ": " + what);
  }
  [[noreturn]] void ends(const Element& e, uint64_t i) const {
    throw Error(ErrorCode::kFormat, path_ + ": the PLY header claims " + std::to_string(e.count) + " " + e.name +
                                        " records, but the data ends after " + std::to_string(i));
  }
  bool token(std::string& tok) {
    while (pos_ < d_.size() && std::isspace(static_cast<unsigned char>(d_[pos_]))) {
      if (d_[pos_] == '\n') ++line_;
      ++pos_;
    }
    const size_t b = pos_;
    while (pos_ < d_.size() && !std::isspace(static_cast<unsigned char>(d_[pos_]))) ++pos_;
    tok.assign(d_, b, pos_ - b);
    return !tok.empty();
  }
  void rest_of_line() {
    while (pos_ < d_.size() && d_[pos_] != '\n') ++pos_;
    if (pos_ < d_.size()) ++pos_, ++line_;
  }
  // The vertex properties OpenMesh's PLY reader takes as texture coordinates.
  static bool is_texcoord(const std::string& n) {
    return n == "u" || n == "v" || n == "s" || n == "t" || n == "texture_u" || n == "texture_v" ||
           n == "texture_s" || n == "texture_t";
  }
  void walk_text() {
    std::string tok;
    for (const auto& e : elements_) {
      if (e.props.empty()) {
        if (e.count > d_.size()) ends(e, 0);  // the reader would still loop e.count times
        continue;
      }
      const bool vertex = e.name == "vertex";
      for (uint64_t i = 0; i < e.count; ++i)
        for (const auto& pr : e.props) {
          if (!token(tok)) ends(e, i);
          if (pr.count_size) {
            if (tok.size() > 19 || tok.find_first_not_of("0123456789") != std::string::npos)
              fail("list length '" + shown(tok) + "' is not a number");
            for (uint64_t k = std::stoull(tok); k > 0; --k)
              if (!token(tok)) ends(e, i);
          } else if (vertex && (pr.name == "x" || pr.name == "y" || pr.name == "z") && !finite_number(tok)) {
            bad_coordinate(path_, line_, tok);
          } else if (vertex && is_texcoord(pr.name) && !finite_number(tok)) {
            throw Error(ErrorCode::kInvalidMesh, path_ + ": line " + std::to_string(line_) + ": texture coordinate '" +
                                                     shown(tok) + "' is not a finite number");
          }
        }
    }
  }
  void walk_binary(bool big) {
    for (const auto& e : elements_) {
      if (e.props.empty()) {
        if (e.count > d_.size()) ends(e, 0);
        continue;
      }
      for (uint64_t i = 0; i < e.count; ++i)
        for (const auto& pr : e.props) {
          uint64_t n = 1;
          if (pr.count_size) {
            if (d_.size() - pos_ < pr.count_size) ends(e, i);
            n = 0;
            for (uint32_t k = 0; k < pr.count_size; ++k)
              n = (n << 8) | static_cast<unsigned char>(d_[pos_ + (big ? k : pr.count_size - 1 - k)]);
            pos_ += pr.count_size;
          }
          if (n > (d_.size() - pos_) / pr.size) ends(e, i);
          pos_ += n * pr.size;
        }
    }
  }
};

void check_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  PlyChecker(path, ss.str()).run();
}

// OpenMesh's STL reader takes a file whose first line starts with "solid" as
// text, else as binary if its size is 84 + 50 × the triangle count at byte 80,
// else gives up without a word. Binary triangles are merged into vertices
// through a map ordered by float comparisons, which NaN breaks (the triangle
// silently vanishes; the text reader drops it too), so non-finite coordinates
// are named here first, and a file that is neither kind says which sizes
// disagree.
void check_stl(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  size_t p = 0;
  while (p < s.size()) {  // the first non-empty line
    const size_t e = std::min(s.find('\n', p), s.size());
    if (e > p) break;
    p = e + 1;
  }
  const size_t b = s.find_first_not_of(" \t", p);
  if (b != std::string::npos && s.size() - b >= 5) {
    std::string kw = s.substr(b, 5);
    std::transform(kw.begin(), kw.end(), kw.begin(), [](unsigned char c) { return std::tolower(c); });
    // A binary STL's 80-byte header may start with "solid" too: where the
    // size fits the binary layout the reader takes it as binary, so its
    // triangles are checked as such.
    bool binary_size = false;
    if (s.size() >= 84) {
      uint32_t nb = 0;
      std::memcpy(&nb, s.data() + 80, 4);
      binary_size = 84 + 50 * static_cast<uint64_t>(nb) == s.size();
    }
    if (kw == "solid" && !binary_size) {  // text STL: its reader drops a facet at "nan" without a word
      std::istringstream ts(s);
      std::string line, tok;
      for (size_t lineno = 1; std::getline(ts, line); ++lineno) {
        std::istringstream ls(line);
        if (!(ls >> tok) || tok != "vertex") continue;
        for (int k = 0; k < 3 && ls >> tok; ++k)
          if (!finite_number(tok)) bad_coordinate(path, lineno, tok);
      }
      return;
    }
  }
  if (s.size() < 84)
    throw Error(ErrorCode::kFormat, path + ": not a text STL (no 'solid') and too short for a binary STL (" +
                                        std::to_string(s.size()) + " bytes, the header alone is 84)");
  uint32_t n = 0;
  std::memcpy(&n, s.data() + 80, 4);
  const uint64_t want = 84 + 50 * static_cast<uint64_t>(n);
  if (want != s.size())
    throw Error(ErrorCode::kFormat, path + ": not a text STL (no 'solid') and not a binary STL: its header claims " +
                                        std::to_string(n) + " triangles (" + std::to_string(want) +
                                        " bytes) but the file has " + std::to_string(s.size()) + " bytes");
  for (uint32_t t = 0; t < n; ++t)
    for (int k = 0; k < 9; ++k) {
      float x;
      std::memcpy(&x, s.data() + 84 + 50 * static_cast<size_t>(t) + 12 + 4 * k, 4);
      if (!std::isfinite(x))
        throw Error(ErrorCode::kInvalidMesh, path + ": triangle " + std::to_string(t) +
                                                 " has a non-finite vertex coordinate");
    }
}

}  // namespace

std::string lower_ext(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

InputMesh load_mesh(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(ErrorCode::kIo, path + ": no such file");
  if (fs::is_directory(path, ec)) throw Error(ErrorCode::kIo, path + ": is a directory, not a mesh file");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw Error(ErrorCode::kIo, path + ": cannot open for reading");
    if (probe.peek() == std::ifstream::traits_type::eof())
      throw Error(ErrorCode::kFormat, path + ": empty file");
  }
  const std::string ext = lower_ext(path);
  if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl")
    throw Error(ErrorCode::kFormat,
                path + ": unsupported format '" + ext + "' (expected .obj, .ply, .off or .stl)");

  ObjCounts obj_counts;
  if (ext == ".obj") obj_counts = check_obj(path);
  const size_t obj_face_records = obj_counts.faces;
  if (ext == ".off") check_off(path);
  if (ext == ".ply") check_ply(path);
  if (ext == ".stl") check_stl(path);

  silence_openmesh();
  SoupImporter imp;
  OM::IO::Options opt = OM::IO::Options::FaceTexCoord | OM::IO::Options::VertexTexCoord;
  bool ok = false;
  try {
    ok = OM::IO::IOManager().read(path, imp, opt);
  } catch (const std::exception& e) {
    throw Error(ErrorCode::kFormat, path + ": cannot parse mesh (" + e.what() + ")");
  }
  if (!ok) throw Error(ErrorCode::kFormat, path + ": cannot parse mesh");
  if (imp.faces.empty()) throw Error(ErrorCode::kInvalidMesh, path + ": the mesh has no faces");

  // Every vertex record read, or the file refused: a dropped one would
  // shift every later face onto the wrong vertex.
  if (ext == ".obj" && imp.positions.size() != obj_counts.vertices)
    throw Error(ErrorCode::kFormat, path + ": read " + std::to_string(imp.positions.size()) + " of its " +
                                        std::to_string(obj_counts.vertices) + " vertex lines");
  for (size_t v = 0; v < imp.vertex_uv.size(); ++v)
    if (v < imp.vertex_has_uv.size() && imp.vertex_has_uv[v] &&
        !(std::isfinite(imp.vertex_uv[v][0]) && std::isfinite(imp.vertex_uv[v][1])))
      throw Error(ErrorCode::kInvalidMesh, path + ": vertex " + std::to_string(v) +
                                               " has a texture coordinate that is not a finite number");
  for (size_t f = 0; f < imp.faces.size(); ++f)
    for (const Vec2& t : imp.faces[f].uvs)
      if (!(std::isfinite(t[0]) && std::isfinite(t[1])))
        throw Error(ErrorCode::kInvalidMesh, path + ": face " + std::to_string(f) +
                                                 " has a texture coordinate that is not a finite number");

  InputMesh out;
  out.path = path;
  // OpenMesh's OBJ reader skips faces with fewer than three distinct
  // vertices ("f 1 2 2 1"); they are counted, as degenerate faces.
  if (obj_face_records > imp.faces.size()) out.reader_skipped_faces = obj_face_records - imp.faces.size();
  out.positions = std::move(imp.positions);
  for (const auto& f : imp.faces) {
    if (!f.uvs.empty()) {
      out.add_face(f.verts, f.uvs);
      continue;
    }
    // Formats without per-corner UVs (PLY) fall back to per-vertex texcoords
    // when every corner has one. An OBJ face without vt has no UVs.
    std::vector<Vec2> uvs;
    if (ext == ".obj") {
      out.add_face(f.verts, uvs);
      continue;
    }
    for (int64_t v : f.verts) {
      if (v < 0 || static_cast<size_t>(v) >= out.positions.size() || !imp.vertex_has_uv[v]) {
        uvs.clear();
        break;
      }
      uvs.push_back(imp.vertex_uv[v]);
    }
    out.add_face(f.verts, uvs);
  }
  return out;
}

}  // namespace seamgen
