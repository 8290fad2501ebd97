// OBJ output with per-corner UVs (obj_writer.h).
#include "io/obj_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "atlas/input_uvs.h"
#include "base/error.h"

namespace seamgen {

namespace {

struct OutFace {
  std::vector<uint32_t> corners;  // InputMesh corner ids
  std::vector<Vec2> uv;
};

std::string fmt(const char* f, double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

bool ends_with_obj(const std::string& p) {
  if (p.size() < 4) return false;
  std::string e = p.substr(p.size() - 4);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e == ".obj";
}

// Per input face, the faces to write and their corners' UVs.
std::vector<std::vector<OutFace>> map_faces(const InputMesh& in, const Mesh& m,
                                            const std::vector<std::array<Vec2, 3>>& tri_uv,
                                            const std::vector<int>& tri_chart, ObjWriteReport& rep,
                                            const std::vector<std::vector<int64_t>>& phantoms,
                                            std::vector<std::vector<Vec2>>& phantom_uv) {
  const size_t nf = in.num_faces();
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& t : tri_uv)
    for (const Vec2& uv : t) {
      lo = std::min({lo, uv[0], uv[1]});
      hi = std::max({hi, uv[0], uv[1]});
    }
  const double tol = 1e-9 * std::max(1.0, hi - lo);
  auto chart_of = [&](size_t t) { return t < tri_chart.size() ? tri_chart[t] : 0; };

  std::vector<std::vector<int>> face_tris(nf);
  for (size_t t = 0; t < m.num_tris(); ++t) {
    const int f = m.tri_input_face[t];
    if (f >= 0 && static_cast<size_t>(f) < nf) face_tris[f].push_back(static_cast<int>(t));
  }
  // Corners not set by the face's own kept triangles: atlas/input_uvs.h.
  const InputUvFill filler(m, tri_uv, tri_chart);

  for (size_t p = 0; p < phantoms.size(); ++p) {
    const uint32_t n = static_cast<uint32_t>(phantoms[p].size());
    std::vector<Vec2> uv(n, Vec2{0, 0});
    std::vector<uint8_t> set(n, 0);
    filler.fill(phantoms[p].data(), n, -1, uv.data(), set.data());
    phantom_uv.push_back(std::move(uv));
  }

  std::vector<std::vector<OutFace>> out(nf);
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t c0 = in.face_offsets[f], n = static_cast<uint32_t>(in.face_size(f));
    std::vector<Vec2> uv(n, Vec2{0, 0});
    std::vector<uint8_t> set(n, 0);
    bool consistent = true;
    int own_chart = -1;
    for (int t : face_tris[f]) {
      if (own_chart < 0) own_chart = chart_of(t);
      if (chart_of(t) != own_chart) consistent = false;
      for (int k = 0; k < 3; ++k) {
        const uint32_t i = m.tri_input_corner[t][k] - c0;
        if (i >= n) continue;
        const Vec2& u = tri_uv[t][k];
        if (set[i] && (std::abs(uv[i][0] - u[0]) > tol || std::abs(uv[i][1] - u[1]) > tol)) consistent = false;
        uv[i] = u;
        set[i] = 1;
      }
    }
    if (!consistent) {
      // A seam runs through the polygon: write its triangles, in input winding.
      ++rep.split_polygons;
      for (int t : face_tris[f]) {
        std::array<int, 3> k{0, 1, 2};
        std::sort(k.begin(), k.end(),
                  [&](int a, int b) { return m.tri_input_corner[t][a] < m.tri_input_corner[t][b]; });
        OutFace of;
        for (int j : k) {
          of.corners.push_back(m.tri_input_corner[t][j]);
          of.uv.push_back(tri_uv[t][j]);
        }
        out[f].push_back(std::move(of));
      }
      continue;
    }
    if (std::count(set.begin(), set.end(), 1) < static_cast<long>(n)) {
      ++rep.filled_faces;
      filler.fill(in.corner_vertex.data() + c0, n, own_chart, uv.data(), set.data());
    }
    OutFace of;
    for (uint32_t i = 0; i < n; ++i) of.corners.push_back(c0 + i);
    of.uv = uv;
    out[f].push_back(std::move(of));
  }
  return out;
}

// One OBJ index token: 1-based or negative (relative to `count` so far).
bool parse_index(const char* s, const char* e, long count, long& out) {
  if (s == e) return false;
  char* end = nullptr;
  const long x = std::strtol(s, &end, 10);
  if (end != e || x == 0) return false;
  out = x > 0 ? x - 1 : count + x;
  return true;
}

struct SourceFace {
  std::vector<long> verts, normals;  // 0-based; normal −1 if none
};

struct Source {
  std::vector<std::string> lines;
  std::vector<int> line_face;  // per line: face index for f lines, −1 else
  std::vector<SourceFace> faces;
  long vertices = 0;
};

bool read_source(const std::string& path, Source& src) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  std::string line;
  long nvn = 0;
  while (std::getline(f, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && line.back() == '\\') return false;  // continuation lines: not handled
    const size_t p = line.find_first_not_of(" \t");
    const std::string head = p == std::string::npos ? "" : line.substr(p, line.find_first_of(" \t", p) - p);
    src.line_face.push_back(-1);
    if (head == "v") {
      ++src.vertices;
    } else if (head == "vn") {
      ++nvn;
    } else if (head == "f") {
      SourceFace sf;
      std::istringstream ls(line.substr(p + 1));
      std::string tok;
      while (ls >> tok) {
        const char* s = tok.c_str();
        const char* e = s + tok.size();
        const char* s1 = std::find(s, e, '/');
        long v = -1, vn = -1;
        if (!parse_index(s, s1, src.vertices, v)) return false;
        if (s1 != e) {
          const char* s2 = std::find(s1 + 1, e, '/');
          if (s2 != e && s2 + 1 != e && !parse_index(s2 + 1, e, nvn, vn)) return false;
        }
        sf.verts.push_back(v);
        sf.normals.push_back(vn >= 0 && vn < nvn ? vn : -1);
      }
      src.line_face.back() = static_cast<int>(src.faces.size());
      src.faces.push_back(std::move(sf));
    }
    src.lines.push_back(std::move(line));
  }
  return true;
}

}  // namespace

std::string obj_with_uvs(const InputMesh& in, const Mesh& m, const std::vector<std::array<Vec2, 3>>& tri_uv,
                         const std::vector<int>& tri_chart, ObjWriteReport* report) {
  if (tri_uv.size() != m.num_tris())
    throw Error(ErrorCode::kInvalidArgument, "obj_with_uvs: one UV triple per triangle expected");
  ObjWriteReport rep;
  const size_t nf = in.num_faces();

  // The source OBJ's f lines, aligned with the InputMesh faces. The reader
  // skips faces with fewer than three distinct vertices ("f 5 6 6 5"); they
  // are kept here (as "phantoms") and mapped like the faces build_mesh drops.
  Source src;
  bool copy = ends_with_obj(in.path) && read_source(in.path, src) &&
              static_cast<size_t>(src.vertices) == in.positions.size();
  std::vector<int> src_in, src_phantom;  // per source face: InputMesh face / phantom index, −1 if not
  std::vector<std::vector<int64_t>> phantoms;
  if (copy) {
    size_t f = 0;
    for (const SourceFace& sf : src.faces) {
      if (f < nf && sf.verts.size() == in.face_size(f) &&
          std::equal(sf.verts.begin(), sf.verts.end(), in.corner_vertex.begin() + in.face_offsets[f])) {
        src_in.push_back(static_cast<int>(f++));
        src_phantom.push_back(-1);
        continue;
      }
      std::vector<int64_t> v(sf.verts.begin(), sf.verts.end());
      std::vector<int64_t> d = v;
      std::sort(d.begin(), d.end());
      const bool in_range = std::all_of(v.begin(), v.end(), [&](int64_t x) {
        return x >= 0 && static_cast<size_t>(x) < in.positions.size();
      });
      if (std::unique(d.begin(), d.end()) - d.begin() >= 3 || !in_range) {
        copy = false;
        break;
      }
      src_in.push_back(-1);
      src_phantom.push_back(static_cast<int>(phantoms.size()));
      phantoms.push_back(std::move(v));
    }
    copy = copy && f == nf;
    if (!copy) phantoms.clear();
  }
  std::vector<std::vector<Vec2>> phantom_uv;
  const auto faces = map_faces(in, m, tri_uv, tri_chart, rep, phantoms, phantom_uv);
  rep.filled_faces += phantoms.size();

  // Deduplicated vt in order of first use (in file order when copying).
  std::map<std::pair<double, double>, size_t> vt_index;
  std::vector<Vec2> vts;
  auto vt_of = [&](const Vec2& u) {
    auto [it, added] = vt_index.try_emplace({u[0], u[1]}, vts.size());
    if (added) vts.push_back(u);
    return it->second;
  };
  std::vector<std::vector<std::vector<size_t>>> face_vt(faces.size());
  std::vector<std::vector<size_t>> phantom_vt(phantoms.size());
  auto index_face = [&](size_t f) {
    for (const OutFace& of : faces[f]) {
      std::vector<size_t> ids;
      for (const Vec2& u : of.uv) ids.push_back(vt_of(u));
      face_vt[f].push_back(std::move(ids));
    }
  };
  if (copy) {
    for (size_t i = 0; i < src.faces.size(); ++i)
      if (src_in[i] >= 0)
        index_face(src_in[i]);
      else
        for (const Vec2& u : phantom_uv[src_phantom[i]]) phantom_vt[src_phantom[i]].push_back(vt_of(u));
  } else {
    for (size_t f = 0; f < faces.size(); ++f) index_face(f);
  }
  rep.uvs = vts.size();

  std::string out;
  out.reserve(64 * (in.positions.size() + vts.size() + in.num_faces()));
  out += "# UVs by seamgen\n";
  auto write_vts = [&] {
    for (const Vec2& u : vts) {
      out += "vt ";
      out += fmt("%.9g", u[0]);
      out += ' ';
      out += fmt("%.9g", u[1]);
      out += '\n';
    }
  };
  auto corner = [&](int64_t v, size_t vt, long vn) {  // " v/vt[/vn]", 1-based
    out += ' ';
    out += std::to_string(v + 1);
    out += '/';
    out += std::to_string(vt + 1);
    if (vn >= 0) {
      out += '/';
      out += std::to_string(vn + 1);
    }
  };
  auto write_face = [&](size_t f, const SourceFace* sf) {
    // A source face with the same corners keeps its normals.
    const bool same = sf && sf->verts.size() == in.face_size(f) &&
                      std::equal(sf->verts.begin(), sf->verts.end(), in.corner_vertex.begin() + in.face_offsets[f]);
    for (size_t k = 0; k < faces[f].size(); ++k) {
      const OutFace& of = faces[f][k];
      out += "f";
      for (size_t i = 0; i < of.corners.size(); ++i) {
        const uint32_t c = of.corners[i];
        corner(in.corner_vertex[c], face_vt[f][k][i], same ? sf->normals[c - in.face_offsets[f]] : -1);
      }
      out += "\n";
      ++rep.faces_written;
    }
  };

  if (copy) {
    rep.copied_source = true;
    bool vts_done = false;
    for (size_t i = 0; i < src.lines.size(); ++i) {
      const std::string& line = src.lines[i];
      const size_t p = line.find_first_not_of(" \t");
      const bool is_vt = p != std::string::npos && line.compare(p, 3, "vt ") == 0;
      if (is_vt || (p != std::string::npos && line.compare(p, 3, "vt\t") == 0)) continue;
      if (src.line_face[i] >= 0) {
        if (!vts_done) {
          write_vts();
          vts_done = true;
        }
        const int sfi = src.line_face[i];
        if (src_in[sfi] >= 0) {
          write_face(src_in[sfi], &src.faces[sfi]);
        } else {
          const SourceFace& sf = src.faces[sfi];
          out += "f";
          for (size_t k = 0; k < sf.verts.size(); ++k) corner(sf.verts[k], phantom_vt[src_phantom[sfi]][k], sf.normals[k]);
          out += "\n";
          ++rep.faces_written;
        }
        continue;
      }
      out += line;
      out += "\n";
    }
    if (!vts_done) write_vts();
  } else {
    for (const Vec3& p : in.positions) {
      out += "v";
      for (double x : p) {
        out += ' ';
        out += fmt("%.17g", x);
      }
      out += '\n';
    }
    write_vts();
    for (size_t f = 0; f < faces.size(); ++f) write_face(f, nullptr);
  }
  if (report) *report = rep;
  return out;
}

}  // namespace seamgen
