// Loading OBJ, OFF, PLY and STL files into a polygon soup.
//
// seamgen reads every vertex and face exactly as the file holds them (no
// merging beyond what STL's format implies, nothing re-wound or dropped);
// repair happens later, counted, in build_mesh(). Each reader walks its
// file record by record and names the first thing it cannot read (the line,
// or the byte offset in binary data); counts in headers are never trusted
// beyond the data that is there, so a file is read in time linear in its size.
#include <algorithm>
#include <array>
#include <cerrno>
#include <cfloat>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <string_view>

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

// What a reader hands load_mesh: vertices and faces in file order.
struct Soup {
  struct Face {
    std::vector<int64_t> verts;  // 0-based file vertex ids (unvalidated)
    std::vector<Vec2> uvs;       // one per corner, or empty
  };
  std::vector<Vec3> positions;
  std::vector<Vec2> vertex_uv;  // per-vertex texcoords (PLY, STOFF)
  std::vector<uint8_t> vertex_has_uv;
  std::vector<Face> faces;
  size_t skipped_faces = 0;  // OBJ face records with fewer than three distinct vertices

  void add_vertex(double x, double y, double z) {
    positions.push_back({x, y, z});
    vertex_uv.push_back({0, 0});
    vertex_has_uv.push_back(0);
  }
};

// A token for a one-line message: at most 32 bytes, control bytes as '?'.
std::string shown(const std::string& tok) {
  std::string s = tok.substr(0, 32);
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return s;
}

// A coordinate that does not parse ("nan", "inf", a word) is named with its
// line, never turned into some other number.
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

// A face corner without a vertex index ("f /2 ...") is malformed: named.
[[noreturn]] void bad_face_corner(const std::string& path, size_t line, const std::string& tok) {
  throw Error(ErrorCode::kFormat, path + ": line " + std::to_string(line) + ": face corner '" + shown(tok) +
                                      "' has no vertex index");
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

// The lines of a file as std::getline gives them (a last line without '\n'
// too), numbered from 1.
class Lines {
 public:
  explicit Lines(const std::string& d) : d_(d) {}
  bool next(std::string_view& line) {
    if (pos_ >= d_.size()) return false;
    size_t e = d_.find('\n', pos_);
    if (e == std::string::npos) e = d_.size();
    line = std::string_view(d_).substr(pos_, e - pos_);
    pos_ = e + 1;
    ++lineno_;
    return true;
  }
  size_t lineno() const { return lineno_; }

 private:
  const std::string& d_;
  size_t pos_ = 0, lineno_ = 0;
};

bool is_space(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

std::string_view trimmed(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && is_space(s[b])) ++b;
  while (e > b && is_space(s[e - 1])) --e;
  return s.substr(b, e - b);
}

void split_ws(std::string_view s, std::vector<std::string_view>& out) {
  out.clear();
  for (size_t i = 0; i < s.size();) {
    while (i < s.size() && is_space(s[i])) ++i;
    const size_t b = i;
    while (i < s.size() && !is_space(s[i])) ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
}

// `stream >> int`: an optional sign and at least one digit, up to the first
// other character; false when there is no digit or the value leaves int.
bool leading_int(std::string_view t, int64_t& v) {
  size_t i = 0;
  bool neg = false;
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) neg = t[i++] == '-';
  if (i == t.size() || t[i] < '0' || t[i] > '9') return false;
  int64_t x = 0;
  for (; i < t.size() && t[i] >= '0' && t[i] <= '9'; ++i) {
    x = x * 10 + (t[i] - '0');
    if (x > int64_t(INT_MAX) + 1) return false;
  }
  if (neg) x = -x;
  if (x > INT_MAX || x < INT_MIN) return false;
  v = x;
  return true;
}

float to_float(std::string_view t) { return std::strtof(std::string(t).c_str(), nullptr); }

// OBJ: `v` (three coordinates), `vt` (two) and `f` records, whose corners
// are v, v/vt, v/vt/vn or v//vn with 1-based or negative (relative to the
// records read so far) indices; faces may name vertices defined later.
// Everything else (normals, groups, materials, mtllib) is skipped: material
// files are never opened. A vertex line that does not read as three finite
// decimal numbers within float range is named with its line rather than
// skipped, since skipping it would renumber every later face.
Soup read_obj(const std::string& path, const std::string& data) {
  Soup s;
  std::vector<Vec2> texcoords;
  // A face record: its line, its corner tokens, and how many vertices and
  // texture coordinates came before it (what negative indices count from).
  struct FaceRecord {
    size_t lineno;
    std::vector<std::string_view> corners;
    int64_t n_pos, n_tex;
  };
  std::vector<FaceRecord> records;
  std::vector<std::string_view> tok;
  std::string_view line;
  // Vertices and texture coordinates; faces once every one is known (a face
  // may name vertices defined after it).
  for (Lines lines(data); lines.next(line);) {
    const size_t lineno = lines.lineno();
    if (lineno == 1 && line.substr(0, 3) == "\xEF\xBB\xBF")
      throw Error(ErrorCode::kFormat, path + ": line 1: starts with a UTF-8 byte-order mark, which the OBJ reader "
                                             "cannot skip (save the file without it)");
    line = trimmed(line);
    if (line.empty() || line[0] == '#') continue;
    split_ws(line, tok);
    if (tok[0] == "v" && tok.size() >= 2) {
      size_t k = 1;
      for (; k <= 3 && k < tok.size(); ++k) {
        const std::string t(tok[k]);
        if (!finite_number(t)) bad_coordinate(path, lineno, t);
        if (!stream_float(t))
          throw Error(ErrorCode::kInvalidMesh, path + ": line " + std::to_string(lineno) + ": vertex coordinate '" +
                                                   shown(t) + "' is not a decimal number within float range");
      }
      if (k < 4)
        throw Error(ErrorCode::kInvalidMesh, path + ": line " + std::to_string(lineno) + ": a vertex needs three "
                                                 "coordinates, this one has " + std::to_string(k - 1));
      s.add_vertex(to_float(tok[1]), to_float(tok[2]), to_float(tok[3]));
    } else if (tok[0] == "vt") {
      // A texture coordinate dropped would shift every later vt index.
      for (size_t k = 1; k <= 2 && k < tok.size(); ++k) {
        const std::string t(tok[k]);
        if (!finite_number(t) || !stream_float(t))
          throw Error(ErrorCode::kInvalidMesh, path + ": line " + std::to_string(lineno) + ": texture coordinate '" +
                                                   shown(t) + "' is not a finite decimal number");
      }
      if (tok.size() < 3)
        throw Error(ErrorCode::kFormat, path + ": line " + std::to_string(lineno) +
                                            ": a texture coordinate needs two numbers");
      texcoords.push_back({to_float(tok[1]), to_float(tok[2])});
    } else if (tok[0] == "f") {
      for (size_t k = 1; k < tok.size(); ++k)
        if (tok[k][0] == '/') bad_face_corner(path, lineno, std::string(tok[k]));
      records.push_back({lineno, std::vector<std::string_view>(tok.begin() + 1, tok.end()),
                         static_cast<int64_t>(s.positions.size()), static_cast<int64_t>(texcoords.size())});
    }
  }
  // Corners that carry a texture coordinate, in file order (kept across a
  // face that is skipped, as the corners of the next face follow them).
  std::vector<std::pair<int64_t, Vec2>> pending;
  std::vector<int64_t> verts, distinct;
  std::vector<Vec2> face_tc;
  std::vector<std::string_view> parts;
  for (const FaceRecord& rec : records) {
    verts.clear();
    face_tc.clear();
    for (const std::string_view t : rec.corners) {
      parts.clear();
      for (size_t b = 0;;) {
        const size_t sl = t.find('/', b);
        parts.push_back(t.substr(b, sl == std::string_view::npos ? std::string_view::npos : sl - b));
        if (sl == std::string_view::npos) break;
        b = sl + 1;
      }
      int64_t value = 0;
      if (!leading_int(parts[0], value)) {
        if (parts.size() == 1) continue;  // words after the corners
        bad_face_corner(path, rec.lineno, std::string(t));
      }
      if (value < 0) value = rec.n_pos + value + 1;
      const int64_t v = value - 1;
      verts.push_back(v);
      if (parts.size() >= 2 && !parts[1].empty() && leading_int(parts[1], value)) {
        if (value < 0) value = rec.n_tex + value + 1;
        if (value >= 1 && value <= static_cast<int64_t>(texcoords.size())) {
          pending.push_back({v, texcoords[value - 1]});
          face_tc.push_back(texcoords[value - 1]);
        }
      }
    }
    // A vertex repeated in a face keeps its first corner; with fewer than
    // three distinct vertices the record is no face (counted).
    distinct.clear();
    for (int64_t v : verts)
      if (std::find(distinct.begin(), distinct.end(), v) == distinct.end()) distinct.push_back(v);
    if (distinct.size() < 3) {
      ++s.skipped_faces;
      continue;
    }
    Soup::Face f;
    f.verts = distinct;
    // Where every corner carried a texture coordinate, the face keeps all its
    // corners (a repeated one is dropped later by build_mesh, counted) and
    // their UVs: the last corners reported whose distinct vertices are the
    // face's.
    bool rebuilt = false;
    for (size_t len = distinct.size(); len <= pending.size() && !rebuilt; ++len) {
      const size_t b = pending.size() - len;
      std::vector<int64_t> seen;
      for (size_t i = b; i < pending.size(); ++i)
        if (std::find(seen.begin(), seen.end(), pending[i].first) == seen.end()) seen.push_back(pending[i].first);
      if (seen != distinct) continue;
      f.verts.clear();
      for (size_t i = b; i < pending.size(); ++i) {
        f.verts.push_back(pending[i].first);
        f.uvs.push_back(pending[i].second);
      }
      rebuilt = true;
    }
    pending.clear();
    // Otherwise UVs only when there is one per (distinct) corner.
    if (!rebuilt && face_tc.size() == f.verts.size()) f.uvs = face_tc;
    s.faces.push_back(std::move(f));
  }
  return s;
}

// OFF: header [ST][C][N]OFF[ BINARY] on the first line, then the vertex,
// face and edge counts; vertices x y z [normal] [colour] [s t] (STOFF: the
// last two numbers of the line are s t), faces n i_1 .. i_n [colour]. Binary
// OFF: little-endian u32 counts and f32 vertex records of the header's
// fields, faces u32 n and n u32 indices. Counts are checked against the data
// that is there before anything is allocated for them: a header claiming
// 4000000000 faces is named, not looped over.
class OffReader {
 public:
  OffReader(const std::string& path, const std::string& data) : path_(path), s_(data) {}

  Soup run() {
    const size_t eol = std::min(s_.find('\n'), s_.size());
    const std::string header = s_.substr(0, eol);
    // The reader's header: [ST][C][N][4][n]OFF[ BINARY]; 4OFF and nOFF it refuses.
    size_t p = 0;
    if (header.compare(0, 2, "ST") == 0) st_ = true, p += 2;
    if (p < header.size() && header[p] == 'C') color_ = true, ++p;
    if (p < header.size() && header[p] == 'N') normal_ = true, ++p;
    if (p < header.size() && (header[p] == '4' || header[p] == 'n'))
      throw Error(ErrorCode::kFormat, path_ + ": cannot parse mesh (4OFF and nOFF, other than three dimensions, "
                                              "are not supported)");
    if (header.compare(p, 3, "OFF") != 0)
      throw Error(ErrorCode::kFormat, path_ + ": cannot parse mesh (no OFF header on the first line)");
    const bool binary = header.size() >= p + 10 && header.compare(p + 4, 6, "BINARY") == 0;
    pos_ = eol < s_.size() ? eol + 1 : eol;
    line_ = 2;
    if (binary) {
      check_binary();
      return std::move(soup_);
    }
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
      float xyz[3] = {0, 0, 0};
      for (int k = 0; k < (normal_ ? 6 : 3); ++k) {
        const std::string tok = token();
        if (tok.empty())
          fail(line_, "the OFF header claims " + std::to_string(nv) + " vertices, but the file ends after " +
                          std::to_string(i));
        if (!stream_float(tok)) bad_coordinate(path_, tok_line_, tok);
        if (k < 3) xyz[k] = std::strtof(tok.c_str(), nullptr);
      }
      soup_.add_vertex(xyz[0], xyz[1], xyz[2]);
      const std::string rest = rest_of_line();
      if (st_) {  // s t: the line's last two numbers
        std::istringstream rs(rest);
        std::vector<std::string> extra;
        for (std::string t; rs >> t;) extra.push_back(t);
        if (extra.size() >= 2 && finite_number(extra[extra.size() - 2]) && finite_number(extra.back())) {
          soup_.vertex_uv.back() = {std::strtof(extra[extra.size() - 2].c_str(), nullptr),
                                    std::strtof(extra.back().c_str(), nullptr)};
          soup_.vertex_has_uv.back() = 1;
        }
      }
    }
    for (uint64_t i = 0; i < nf; ++i) {
      const std::string n = token();
      if (n.empty())
        fail(line_, "the OFF header claims " + std::to_string(nf) + " faces, but the file ends after " +
                        std::to_string(i));
      const uint64_t corners = unsigned_value(n);
      if (corners == kBad) fail(tok_line_, "face corner count '" + shown(n) + "' is not a number");
      Soup::Face f;
      for (uint64_t k = 0; k < corners; ++k) {
        const std::string v = token();
        if (v.empty())
          fail(line_, "face " + std::to_string(i) + " claims " + std::to_string(corners) +
                          " corners, but the file ends after " + std::to_string(k));
        int64_t id = 0;
        if (!index(v, id)) fail(tok_line_, "vertex index '" + shown(v) + "' is not a number");
        f.verts.push_back(id);
      }
      soup_.faces.push_back(std::move(f));
      if (color_) rest_of_line();
    }
    return std::move(soup_);
  }

 private:
  static constexpr uint64_t kBad = ~uint64_t{0};
  const std::string& path_;
  const std::string& s_;
  Soup soup_;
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
  std::string rest_of_line() {  // std::getline
    const size_t b = pos_;
    while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
    const std::string rest = s_.substr(b, pos_ - b);
    if (pos_ < s_.size()) ++pos_, ++line_;
    return rest;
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
  // A vertex index as `stream >> unsigned` reads it, as a 32-bit vertex id:
  // "-5" is -5, and a value past 2^31 wraps as unsigned 32-bit arithmetic
  // does. False when it is no number.
  static bool index(const std::string& t, int64_t& id) {
    const bool neg = !t.empty() && t[0] == '-';
    const uint64_t v = unsigned_value(neg ? t.substr(1) : t);
    if (v == kBad) return false;
    id = static_cast<int32_t>(static_cast<uint32_t>(neg ? 0 - v : v));
    return true;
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
    auto le32 = [&](size_t at) {  // the little-endian u32 at `at`
      uint32_t v = 0;
      for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(s_[at + k]);
      return v;
    };
    auto u32 = [&](uint64_t& v) {
      if (s_.size() - pos_ < 4) return false;
      v = le32(pos_);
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
    auto f32 = [&](size_t at) {
      const uint32_t b = le32(at);
      float x;
      std::memcpy(&x, &b, 4);
      return x;
    };
    for (uint64_t i = 0; i < nv; ++i, pos_ += vsize) {
      soup_.add_vertex(f32(pos_), f32(pos_ + 4), f32(pos_ + 8));
      if (st_) {
        const size_t at = pos_ + vsize - 8;
        soup_.vertex_uv.back() = {f32(at), f32(at + 4)};
        soup_.vertex_has_uv.back() = 1;
      }
    }
    for (uint64_t i = 0; i < nf; ++i) {
      uint64_t n = 0;
      if (!u32(n))
        fail_at("the OFF header claims " + std::to_string(nf) + " faces, but the file ends after " +
                std::to_string(i));
      if (n > (s_.size() - pos_) / 4)
        fail_at("face " + std::to_string(i) + " claims " + std::to_string(n) + " corners, past the end of the file");
      Soup::Face f;
      for (uint64_t k = 0; k < n; ++k) {
        uint64_t v = 0;
        u32(v);
        f.verts.push_back(static_cast<int32_t>(static_cast<uint32_t>(v)));
      }
      soup_.faces.push_back(std::move(f));
    }
  }
};

Soup read_off(const std::string& path, const std::string& data) { return OffReader(path, data).run(); }

// PLY (ascii, binary_little_endian, binary_big_endian): the header names
// elements and their properties; the reader takes the "vertex" element's x,
// y, z and texture coordinates (u/s/texture_u/texture_s with
// v/t/texture_v/texture_t) and the "face" element's vertex_indices (or
// vertex_index) list, and walks past everything else by its declared types.
// The header is parsed token by token; binary data starts 12 bytes (14
// after "\r\n") past where "end_header" begins, i.e. after
// "\nend_header\n". The data is walked record by record as the header lays
// it out and the first thing that is not there or not a number is named, so
// reading is linear in the file size whatever the counts claim.
class PlyReader {
 public:
  PlyReader(const std::string& path, const std::string& data) : path_(path), d_(data) {}

  Soup run() {
    const size_t eol = std::min(d_.find('\n'), d_.size());
    std::string first = d_.substr(0, eol);
    const size_t b = first.find_first_not_of(" \t\r"), e = first.find_last_not_of(" \t\r");
    first = b == std::string::npos ? "" : first.substr(b, e - b + 1);
    if (first != "ply" && first != "PLY")
      throw Error(ErrorCode::kFormat, path_ + ": cannot parse mesh (no 'ply' on the first line)");
    pos_ = eol < d_.size() ? eol + 1 : eol;
    line_ = 2;
    std::string tok, format;
    token(tok);  // "format" (not checked by the reader either)
    token(format);
    const bool text = format == "ascii", big = format == "binary_big_endian";
    if (!text && !big && format != "binary_little_endian")
      throw Error(ErrorCode::kFormat, path_ + ": cannot parse mesh (PLY format '" + shown(format) +
                                          "' is not ascii, binary_little_endian or binary_big_endian)");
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
          pr.kind = type_kind(t3);
          if (!pr.size) fail("PLY list property '" + shown(pr.name) + "' has unknown type '" + shown(t3) + "'");
        } else {
          // The reader takes "property <type> <name>" and "property <name> <type>".
          pr.size = type_size(t1);
          pr.kind = type_kind(t1);
          pr.name = t2;
          if (!pr.size) pr.size = type_size(t2), pr.kind = type_kind(t2), pr.name = t1;
          if (!pr.size) fail("PLY property '" + shown(t1) + " " + shown(t2) + "' has no known type");
        }
        elements_.back().props.push_back(pr);
      }
      // any other word the reader skips, token by token
    }
    if (text) {
      walk_text();
      return std::move(soup_);
    }
    // The reader seeks to 12 bytes past where it stood before "end_header"
    // (14 after "\r\n"), i.e. it assumes "\nend_header\n".
    pos_ = before_end + (d_.compare(before_end, 2, "\r\n") == 0 ? 14 : 12);
    if (pos_ > d_.size()) fail("the PLY header ends without a newline after end_header");
    walk_binary(big);
    return std::move(soup_);
  }

 private:
  enum Kind { kSigned, kUnsigned, kFloat };
  struct Property {
    std::string name;
    uint32_t size = 0;        // scalar bytes (list: item bytes)
    Kind kind = kFloat;       // of the scalar (list: of the items)
    uint32_t count_size = 0;  // list count bytes; 0 for a scalar
  };
  // What the reader takes a vertex or face property as.
  enum Role { kSkip, kX, kY, kZ, kU, kV, kIndices };
  struct Element {
    std::string name;
    uint64_t count = 0;
    std::vector<Property> props;
  };
  const std::string& path_;
  const std::string& d_;
  std::vector<Element> elements_;
  size_t pos_ = 0, line_ = 1;
  Soup soup_;

  static Kind type_kind(const std::string& t) {
    if (t == "uchar" || t == "uint8" || t == "ushort" || t == "uint16" || t == "uint" || t == "uint32") return kUnsigned;
    if (t == "float" || t == "float32" || t == "double" || t == "float64") return kFloat;
    return kSigned;
  }
  static Role role(const Element& e, const Property& pr) {
    if (e.name == "vertex" && !pr.count_size) {
      if (pr.name == "x") return kX;
      if (pr.name == "y") return kY;
      if (pr.name == "z") return kZ;
      if (pr.name == "u" || pr.name == "s" || pr.name == "texture_u" || pr.name == "texture_s") return kU;
      if (pr.name == "v" || pr.name == "t" || pr.name == "texture_v" || pr.name == "texture_t") return kV;
    }
    if (e.name == "face" && pr.count_size && (pr.name == "vertex_indices" || pr.name == "vertex_index"))
      return kIndices;
    return kSkip;
  }
  // Starts a record of element e; returns the face to fill (faces only).
  Soup::Face* begin_record(const Element& e, bool& has_u, bool& has_v) {
    has_u = has_v = false;
    if (e.name == "vertex") soup_.add_vertex(0, 0, 0);
    if (e.name != "face") return nullptr;
    soup_.faces.emplace_back();
    return &soup_.faces.back();
  }
  void set(Role r, double x, bool& has_u, bool& has_v) {
    Vec3& p = soup_.positions.back();
    switch (r) {
      case kX: p[0] = x; break;
      case kY: p[1] = x; break;
      case kZ: p[2] = x; break;
      case kU: soup_.vertex_uv.back()[0] = x, has_u = true; break;
      case kV: soup_.vertex_uv.back()[1] = x, has_v = true; break;
      default: break;
    }
    if (has_u && has_v) soup_.vertex_has_uv.back() = 1;
  }
  // A text value of a property of `kind` and `size` bytes: floats as that
  // precision, integers as integers.
  double text_value(const std::string& tok, Kind kind, uint32_t size) const {
    if (kind == kFloat) return size == 4 ? static_cast<double>(std::strtof(tok.c_str(), nullptr)) : std::strtod(tok.c_str(), nullptr);
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(tok.c_str(), &end, 10);
    if (end == tok.c_str() || *end != '\0') fail("PLY integer value '" + shown(tok) + "' is not a number");
    if (errno == ERANGE) fail("PLY integer value '" + shown(tok) + "' is out of range");
    return static_cast<double>(v);
  }
  static std::string shown_number(double x) {
    std::ostringstream o;
    o << x;
    return o.str();
  }
  // A face list item as a vertex id: a number that is no integer within
  // ±2^62 (a float list holding NaN or 1e30) is named, not converted.
  int64_t vertex_id(double x) const {
    if (!(x >= -4.6e18 && x <= 4.6e18))
      throw Error(ErrorCode::kFormat, path_ + ": a PLY face index is not a vertex index (" + shown_number(x) + ")");
    return static_cast<int64_t>(x);
  }
  // The `size` bytes at pos_ as an unsigned number (not advanced).
  uint64_t binary_bits(uint32_t size, bool big) const {
    uint64_t b = 0;
    for (uint32_t k = 0; k < size; ++k)
      b = (b << 8) | static_cast<unsigned char>(d_[pos_ + (big ? k : size - 1 - k)]);
    return b;
  }
  // A binary value at pos_ (not advanced).
  double binary_value(Kind kind, uint32_t size, bool big) const {
    const uint64_t b = binary_bits(size, big);
    if (kind == kFloat) {
      if (size == 4) {
        const uint32_t w = static_cast<uint32_t>(b);
        float f;
        std::memcpy(&f, &w, 4);
        return f;
      }
      double x;
      std::memcpy(&x, &b, 8);
      return x;
    }
    if (kind == kUnsigned) return static_cast<double>(b);
    const int shift = 64 - 8 * static_cast<int>(size);
    return static_cast<double>(static_cast<int64_t>(b << shift) >> shift);
  }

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
  void walk_text() {
    std::string tok;
    for (const auto& e : elements_) {
      if (e.props.empty()) {
        if (e.count > d_.size()) ends(e, 0);  // no data to walk: the count is all there is
        continue;
      }
      for (uint64_t i = 0; i < e.count; ++i) {
        bool has_u = false, has_v = false;
        Soup::Face* face = begin_record(e, has_u, has_v);  // a record cut short throws, soup and all
        for (const auto& pr : e.props) {
          if (!token(tok)) ends(e, i);
          const Role r = role(e, pr);
          if (pr.count_size) {
            if (tok.size() > 19 || tok.find_first_not_of("0123456789") != std::string::npos)
              fail("list length '" + shown(tok) + "' is not a number");
            for (uint64_t k = std::stoull(tok); k > 0; --k) {
              if (!token(tok)) ends(e, i);
              if (r == kIndices && face)
                face->verts.push_back(vertex_id(text_value(tok, pr.kind, pr.size)));
            }
          } else if ((r == kX || r == kY || r == kZ) && !finite_number(tok)) {
            bad_coordinate(path_, line_, tok);
          } else if ((r == kU || r == kV) && !finite_number(tok)) {
            throw Error(ErrorCode::kInvalidMesh, path_ + ": line " + std::to_string(line_) + ": texture coordinate '" +
                                                     shown(tok) + "' is not a finite number");
          } else if (r != kSkip) {
            set(r, text_value(tok, pr.kind, pr.size), has_u, has_v);
          }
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
      for (uint64_t i = 0; i < e.count; ++i) {
        bool has_u = false, has_v = false;
        Soup::Face* face = begin_record(e, has_u, has_v);  // a record cut short throws, soup and all
        for (const auto& pr : e.props) {
          uint64_t n = 1;
          if (pr.count_size) {
            if (d_.size() - pos_ < pr.count_size) ends(e, i);
            n = binary_bits(pr.count_size, big);
            pos_ += pr.count_size;
          }
          if (n > (d_.size() - pos_) / pr.size) ends(e, i);
          const Role r = role(e, pr);
          if (r == kIndices && face) {
            for (uint64_t k = 0; k < n; ++k, pos_ += pr.size)
              face->verts.push_back(vertex_id(binary_value(pr.kind, pr.size, big)));
            continue;
          }
          if (r != kSkip) set(r, binary_value(pr.kind, pr.size, big), has_u, has_v);
          pos_ += n * pr.size;
        }
      }
    }
  }
};

Soup read_ply(const std::string& path, const std::string& data) {
  Soup s = PlyReader(path, data).run();
  // A face record without a vertex list is no face.
  s.faces.erase(std::remove_if(s.faces.begin(), s.faces.end(), [](const Soup::Face& f) { return f.verts.empty(); }),
                s.faces.end());
  return s;
}

// STL: a file whose first non-empty line starts with "solid" is text unless
// its size is exactly 84 + 50 × the triangle count at byte 80 (a binary
// header may start with "solid" too); any other file must have that size.
// Text: each "outer loop" line is followed by three "vertex x y z" lines
// (blank lines between them skipped). Equal
// corner positions (to FLT_MIN) are one vertex, as the format has no
// indices; a triangle whose three corners are not three vertices is no face.
// Non-finite coordinates are named, not dropped.
class StlVertices {
 public:
  int64_t id(Soup& s, const std::array<float, 3>& p) {
    auto it = map_.find(p);
    if (it != map_.end()) return it->second;
    s.add_vertex(p[0], p[1], p[2]);
    const int64_t v = static_cast<int64_t>(s.positions.size()) - 1;
    map_.emplace(p, v);
    return v;
  }
  static void add_triangle(Soup& s, int64_t a, int64_t b, int64_t c) {
    if (a != b && a != c && b != c) s.faces.push_back({{a, b, c}, {}});
  }

 private:
  struct Less {  // lexicographic, coordinates within FLT_MIN equal
    bool operator()(const std::array<float, 3>& a, const std::array<float, 3>& b) const {
      for (int k = 0; k < 2; ++k)
        if (std::fabs(a[k] - b[k]) > FLT_MIN) return a[k] < b[k] - FLT_MIN;
      return a[2] < b[2] - FLT_MIN;
    }
  };
  std::map<std::array<float, 3>, int64_t, Less> map_;
};

// A binary STL's triangle count (at byte 80; the file has at least 84
// bytes) and the file size it implies.
uint32_t binary_triangles(const std::string& s) {
  uint32_t n = 0;
  std::memcpy(&n, s.data() + 80, 4);
  return n;
}
uint64_t binary_bytes(const std::string& s) { return 84 + 50 * static_cast<uint64_t>(binary_triangles(s)); }

Soup read_stl(const std::string& path, const std::string& s) {
  Soup out;
  StlVertices vertices;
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
    if (kw == "solid" && !(s.size() >= 84 && binary_bytes(s) == s.size())) {
      std::vector<std::string_view> tok;
      std::string_view line;
      Lines lines(s);
      while (lines.next(line)) {
        if (line.find("outer") == std::string_view::npos && line.find("OUTER") == std::string_view::npos) continue;
        int64_t corner[3];
        for (int i = 0; i < 3; ++i) {
          do {
            if (!lines.next(line))
              throw Error(ErrorCode::kFormat, path + ": line " + std::to_string(lines.lineno()) +
                                                  ": the file ends inside a facet (three vertex lines follow 'outer "
                                                  "loop')");
            split_ws(line, tok);
          } while (tok.empty());  // blank lines
          std::string kw(tok[0]);
          std::transform(kw.begin(), kw.end(), kw.begin(), [](unsigned char c) { return std::tolower(c); });
          if (kw != "vertex")
            throw Error(ErrorCode::kFormat, path + ": line " + std::to_string(lines.lineno()) + ": expected 'vertex x y "
                                                "z' (three follow 'outer loop'), found '" + shown(kw) + "'");
          if (tok.size() < 4)
            throw Error(ErrorCode::kInvalidMesh, path + ": line " + std::to_string(lines.lineno()) +
                                                     ": a vertex needs three coordinates, this one has " +
                                                     std::to_string(tok.size() - 1));
          std::array<float, 3> v{};
          for (int k = 0; k < 3; ++k) {
            const std::string t(tok[k + 1]);
            if (!finite_number(t)) bad_coordinate(path, lines.lineno(), t);
            v[k] = std::strtof(t.c_str(), nullptr);
          }
          corner[i] = vertices.id(out, v);
        }
        StlVertices::add_triangle(out, corner[0], corner[1], corner[2]);
      }
      return out;
    }
  }
  if (s.size() < 84)
    throw Error(ErrorCode::kFormat, path + ": not a text STL (no 'solid') and too short for a binary STL (" +
                                        std::to_string(s.size()) + " bytes, the header alone is 84)");
  const uint32_t n = binary_triangles(s);
  const uint64_t want = binary_bytes(s);
  if (want != s.size())
    throw Error(ErrorCode::kFormat, path + ": not a text STL (no 'solid') and not a binary STL: its header claims " +
                                        std::to_string(n) + " triangles (" + std::to_string(want) +
                                        " bytes) but the file has " + std::to_string(s.size()) + " bytes");
  for (uint32_t t = 0; t < n; ++t) {
    int64_t corner[3];
    for (int i = 0; i < 3; ++i) {
      std::array<float, 3> v;
      for (int k = 0; k < 3; ++k) {
        std::memcpy(&v[k], s.data() + 84 + 50 * static_cast<size_t>(t) + 12 + 12 * i + 4 * k, 4);
        if (!std::isfinite(v[k]))
          throw Error(ErrorCode::kInvalidMesh, path + ": triangle " + std::to_string(t) +
                                                   " has a non-finite vertex coordinate");
      }
      corner[i] = vertices.id(out, v);
    }
    StlVertices::add_triangle(out, corner[0], corner[1], corner[2]);
  }
  return out;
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
  const std::string ext = lower_ext(path);
  std::string data;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorCode::kIo, path + ": cannot open for reading");
    if (in.peek() == std::ifstream::traits_type::eof()) throw Error(ErrorCode::kFormat, path + ": empty file");
    if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl")
      throw Error(ErrorCode::kFormat,
                  path + ": unsupported format '" + ext + "' (expected .obj, .ply, .off or .stl)");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw Error(ErrorCode::kIo, path + ": read error");
    data = ss.str();
  }

  Soup soup = ext == ".obj"   ? read_obj(path, data)
              : ext == ".off" ? read_off(path, data)
              : ext == ".ply" ? read_ply(path, data)
                              : read_stl(path, data);
  if (soup.faces.empty()) throw Error(ErrorCode::kInvalidMesh, path + ": the mesh has no faces");

  for (size_t v = 0; v < soup.vertex_uv.size(); ++v)
    if (soup.vertex_has_uv[v] && !(std::isfinite(soup.vertex_uv[v][0]) && std::isfinite(soup.vertex_uv[v][1])))
      throw Error(ErrorCode::kInvalidMesh, path + ": vertex " + std::to_string(v) +
                                               " has a texture coordinate that is not a finite number");
  for (size_t f = 0; f < soup.faces.size(); ++f)
    for (const Vec2& t : soup.faces[f].uvs)
      if (!(std::isfinite(t[0]) && std::isfinite(t[1])))
        throw Error(ErrorCode::kInvalidMesh, path + ": face " + std::to_string(f) +
                                                 " has a texture coordinate that is not a finite number");

  InputMesh out;
  out.path = path;
  // OBJ face records with fewer than three distinct vertices ("f 1 2 2 1")
  // are no face; they are counted, as degenerate faces.
  out.reader_skipped_faces = soup.skipped_faces;
  out.positions = std::move(soup.positions);
  for (const auto& f : soup.faces) {
    if (!f.uvs.empty() || ext == ".obj") {  // an OBJ face without vt has no UVs
      out.add_face(f.verts, f.uvs);
      continue;
    }
    // Formats without per-corner UVs (PLY, STOFF) fall back to per-vertex
    // texcoords when every corner has one.
    std::vector<Vec2> uvs;
    for (int64_t v : f.verts) {
      if (v < 0 || static_cast<size_t>(v) >= out.positions.size() || !soup.vertex_has_uv[v]) {
        uvs.clear();
        break;
      }
      uvs.push_back(soup.vertex_uv[v]);
    }
    out.add_face(f.verts, uvs);
  }
  return out;
}

}  // namespace seamgen
