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
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>

#include "seamgen/error.h"
#include "seamgen/mesh.h"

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

std::string lower_ext(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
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
                                           tok.substr(0, 32) + "' is not a finite number");
}

// Returns the number of face records of an OBJ file (0 for OFF).
size_t check_text_coordinates(const std::string& path, const std::string& ext) {
  std::ifstream in(path, std::ios::binary);
  std::string line, tok;
  size_t lineno = 0, faces = 0;
  if (ext == ".obj") {
    while (std::getline(in, line)) {
      ++lineno;
      if (line.size() >= 2 && line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) ++faces;
      if (line.size() < 2 || line[0] != 'v' || (line[1] != ' ' && line[1] != '\t')) continue;
      std::istringstream ls(line.substr(2));
      for (int k = 0; k < 3 && ls >> tok; ++k)
        if (!finite_number(tok)) bad_coordinate(path, lineno, tok);
    }
    return faces;
  }
  // OFF: header keyword, counts, then one vertex per line.
  auto next_content = [&](std::string& out) {
    while (std::getline(in, out)) {
      ++lineno;
      const size_t p = out.find_first_not_of(" \t\r");
      if (p != std::string::npos && out[p] != '#') return true;
    }
    return false;
  };
  if (!next_content(line)) return 0;
  std::istringstream hs(line);
  hs >> tok;
  if (tok != "OFF") return 0;  // variants (COFF, NOFF, binary) are left to the reader
  long nv = -1;
  if (!(hs >> nv)) {
    if (!next_content(line)) return 0;
    std::istringstream cs(line);
    if (!(cs >> nv)) return 0;
  }
  for (long i = 0; i < nv && next_content(line); ++i) {
    std::istringstream ls(line);
    for (int k = 0; k < 3 && ls >> tok; ++k)
      if (!finite_number(tok)) bad_coordinate(path, lineno, tok);
  }
  return 0;
}

}  // namespace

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

  size_t obj_face_records = 0;
  if (ext == ".obj" || ext == ".off") obj_face_records = check_text_coordinates(path, ext);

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
