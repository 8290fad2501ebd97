#include "test_meshes.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <numeric>

namespace seamgen::testing {

void add_seam(Shape& s, int a, int b) { s.seams.insert({std::min(a, b), std::max(a, b)}); }

Shape cube_cross() {
  Shape s;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) s.positions.push_back({double(x), double(y), double(z)});
  auto id = [](int x, int y, int z) { return x + 2 * y + 4 * z; };
  // Quads counter-clockwise seen from outside.
  const int quads[6][4] = {
      {id(0, 0, 1), id(1, 0, 1), id(1, 1, 1), id(0, 1, 1)},  // front  (z=1)
      {id(1, 0, 0), id(0, 0, 0), id(0, 1, 0), id(1, 1, 0)},  // back   (z=0)
      {id(0, 0, 0), id(0, 0, 1), id(0, 1, 1), id(0, 1, 0)},  // left   (x=0)
      {id(1, 0, 1), id(1, 0, 0), id(1, 1, 0), id(1, 1, 1)},  // right  (x=1)
      {id(0, 1, 1), id(1, 1, 1), id(1, 1, 0), id(0, 1, 0)},  // top    (y=1)
      {id(0, 0, 0), id(1, 0, 0), id(1, 0, 1), id(0, 0, 1)},  // bottom (y=0)
  };
  for (const auto& q : quads) {
    s.tris.push_back({q[0], q[1], q[2]});
    s.tris.push_back({q[0], q[2], q[3]});
  }
  // Latin cross: front in the middle joined to left, right, top, bottom;
  // back hangs off right. The 7 other cube edges are cut.
  const int cuts[7][2] = {
      {id(0, 1, 0), id(1, 1, 0)},  // top-back
      {id(0, 0, 0), id(1, 0, 0)},  // bottom-back
      {id(0, 0, 0), id(0, 1, 0)},  // left-back
      {id(0, 1, 1), id(0, 1, 0)},  // left-top
      {id(0, 0, 1), id(0, 0, 0)},  // left-bottom
      {id(1, 1, 1), id(1, 1, 0)},  // right-top
      {id(1, 0, 1), id(1, 0, 0)},  // right-bottom
  };
  for (const auto& c : cuts) add_seam(s, c[0], c[1]);
  return s;
}

namespace {
// Surface of revolution around y: rings at the given heights (radius 1) and
// a pole below and above. Returns ring vertex ids.
std::vector<std::vector<int>> revolve(Shape& s, const std::vector<double>& ys, double pole_gap, int n) {
  std::vector<std::vector<int>> rings;
  for (double y : ys) {
    std::vector<int> r;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      r.push_back(static_cast<int>(s.positions.size()));
      s.positions.push_back({std::cos(a), y, std::sin(a)});
    }
    rings.push_back(r);
  }
  const int bottom = static_cast<int>(s.positions.size());
  s.positions.push_back({0, ys.front() - pole_gap, 0});
  const int top = static_cast<int>(s.positions.size());
  s.positions.push_back({0, ys.back() + pole_gap, 0});
  // Outward normals: with angle a growing towards +z, the outside of the
  // band (a_k, y_i) → (a_k+1, y_i) → (a_k+1, y_i+1) faces -... choose the
  // winding whose normal points away from the axis.
  for (size_t i = 0; i + 1 < rings.size(); ++i)
    for (int k = 0; k < n; ++k) {
      const int a = rings[i][k], b = rings[i][(k + 1) % n], c = rings[i + 1][(k + 1) % n], d = rings[i + 1][k];
      s.tris.push_back({a, d, c});
      s.tris.push_back({a, c, b});
    }
  for (int k = 0; k < n; ++k) {
    s.tris.push_back({bottom, rings.front()[k], rings.front()[(k + 1) % n]});
    s.tris.push_back({top, rings.back()[(k + 1) % n], rings.back()[k]});
  }
  return rings;
}
void add_ring_seam(Shape& s, const std::vector<int>& ring) {
  for (size_t k = 0; k < ring.size(); ++k) add_seam(s, ring[k], ring[(k + 1) % ring.size()]);
  s.named_loops.push_back(ring);
}
}  // namespace

Shape cylinder_loop_cut(int n) {
  Shape s;
  auto rings = revolve(s, {0.0, 0.5, 1.0, 1.5, 2.0}, 0.4, n);
  add_ring_seam(s, rings[2]);  // the loop cut in the middle
  add_ring_seam(s, rings[0]);  // bottom cap
  add_ring_seam(s, rings[4]);  // top cap
  for (size_t i = 0; i + 1 < rings.size(); ++i) add_seam(s, rings[i][0], rings[i + 1][0]);
  return s;
}

Shape capsule_character(int n) {
  Shape s;
  std::vector<double> ys;
  for (int i = 0; i <= 24; ++i) ys.push_back(0.5 * i);
  auto rings = revolve(s, ys, 0.5, n);
  for (double y : {6.0, 3.0, 9.0, 1.5, 10.5}) add_ring_seam(s, rings[static_cast<int>(y * 2)]);
  return s;
}

Shape torus_two_loops(int major, int minor) {
  Shape s;
  const double R = 2.0, r = 0.6;
  auto id = [&](int i, int j) { return (i % major) * minor + (j % minor); };
  for (int i = 0; i < major; ++i)
    for (int j = 0; j < minor; ++j) {
      const double u = 2 * M_PI * i / major, v = 2 * M_PI * j / minor;
      s.positions.push_back({(R + r * std::cos(v)) * std::cos(u), r * std::sin(v), (R + r * std::cos(v)) * std::sin(u)});
    }
  for (int i = 0; i < major; ++i)
    for (int j = 0; j < minor; ++j) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      s.tris.push_back({a, d, c});
      s.tris.push_back({a, c, b});
    }
  std::vector<int> equator, meridian;
  for (int i = 0; i < major; ++i) equator.push_back(id(i, 0));   // outer equator (v = 0)
  for (int j = 0; j < minor; ++j) meridian.push_back(id(0, j));  // around the tube at u = 0
  add_ring_seam(s, equator);
  add_ring_seam(s, meridian);
  return s;
}

InputMesh without_uvs(const Shape& s) {
  InputMesh m;
  m.positions = s.positions;
  for (const auto& t : s.tris) m.add_face({t[0], t[1], t[2]});
  return m;
}

InputMesh with_uvs(const Shape& s, bool split) {
  // Wedges: union corners (t, k) and (u, k') at the same vertex across a
  // shared non-seam edge.
  const int nt = static_cast<int>(s.tris.size());
  std::vector<int> parent(3 * nt);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
  std::map<std::pair<int, int>, std::vector<int>> edge_tris;
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = s.tris[t][k], b = s.tris[t][(k + 1) % 3];
      edge_tris[{std::min(a, b), std::max(a, b)}].push_back(t);
    }
  for (const auto& [e, ts] : edge_tris) {
    if (ts.size() != 2 || s.seams.count(e)) continue;
    for (int v : {e.first, e.second}) {
      int c0 = -1, c1 = -1;
      for (int k = 0; k < 3; ++k) {
        if (s.tris[ts[0]][k] == v) c0 = 3 * ts[0] + k;
        if (s.tris[ts[1]][k] == v) c1 = 3 * ts[1] + k;
      }
      parent[find(c0)] = find(c1);
    }
  }
  std::map<int, int> wedge_id;
  InputMesh m;
  std::map<std::pair<int, int>, int> split_id;  // (position, wedge) → vertex
  if (!split) m.positions = s.positions;
  for (int t = 0; t < nt; ++t) {
    std::vector<int64_t> vs;
    std::vector<Vec2> uvs;
    for (int k = 0; k < 3; ++k) {
      const int root = find(3 * t + k);
      const int w = wedge_id.emplace(root, static_cast<int>(wedge_id.size())).first->second;
      // a generic planar projection, offset per wedge: faces get a real
      // UV area and the two sides of a seam different UVs
      const Vec3& q = s.positions[s.tris[t][k]];
      uvs.push_back({0.1 * q[0] + 0.03 * q[2] + 3.0 * w, 0.1 * q[1] + 0.07 * q[2]});
      int v = s.tris[t][k];
      if (split) {
        auto it = split_id.find({v, w});
        if (it == split_id.end()) {
          it = split_id.emplace(std::make_pair(v, w), static_cast<int>(m.positions.size())).first;
          m.positions.push_back(s.positions[v]);
        }
        v = it->second;
      }
      vs.push_back(v);
    }
    m.add_face(vs, uvs);
  }
  return m;
}

void append(InputMesh& a, const InputMesh& b, const Vec3& off) {
  const int64_t base = static_cast<int64_t>(a.positions.size());
  for (const auto& p : b.positions) a.positions.push_back({p[0] + off[0], p[1] + off[1], p[2] + off[2]});
  for (size_t f = 0; f < b.num_faces(); ++f) {
    std::vector<int64_t> vs;
    std::vector<Vec2> uvs;
    for (uint32_t c = b.face_offsets[f]; c < b.face_offsets[f + 1]; ++c) {
      vs.push_back(b.corner_vertex[c] + base);
      if (b.corner_has_uv[c]) uvs.push_back(b.corner_uv[c]);
    }
    a.add_face(vs, uvs);
  }
}

InputMesh capsule_uv_layout(int n) {
  const Shape s = capsule_character(n);
  const int nring = 25, bottom = nring * n, top = bottom + 1;
  const double slant = std::sqrt(1.0 + 0.25);
  const double bands[5] = {1.5, 3, 6, 9, 10.5};
  const double scale = 1.0 / 12.0;
  InputMesh m;
  std::map<std::pair<int, std::pair<long, long>>, int> ids;
  for (const auto& t : s.tris) {
    double cy = 0;
    int kmax = 0;
    for (int v : t) {
      cy += s.positions[v][1] / 3;
      if (v < bottom) kmax = std::max(kmax, v % n);
    }
    std::vector<int64_t> vs;
    std::vector<Vec2> uvs;
    for (int v : t) {
      const double y = s.positions[v][1];
      const int k = v < bottom ? v % n : 0;
      double u, w;
      if (cy < bands[0] || cy > bands[4]) {  // polar disc around a pole
        const bool low = cy < bands[0];
        const double r = (v == bottom || v == top) ? 0.0 : slant + (low ? y : 12.0 - y);
        const double a = 2 * M_PI * k / n;
        u = 9.0 + r * std::cos(a);
        w = (low ? 2.7 : 8.3) + r * std::sin(a);
      } else {  // unrolled band; the k=0 column is the vertical seam
        const double perimeter = n * 2 * std::sin(M_PI / n);
        const bool wrap = k == 0 && kmax == n - 1;
        u = perimeter * (wrap ? 1.0 : double(k) / n);
        int b = 0;
        while (b < 3 && cy > bands[b + 1]) ++b;
        w = y - bands[b] + (bands[b] - bands[0]) + 0.3 * b;  // a gap between bands
      }
      const Vec2 uv = {0.02 + scale * u, 0.02 + scale * w};
      const auto key = std::make_pair(v, std::make_pair(std::lround(uv[0] * 1e9), std::lround(uv[1] * 1e9)));
      auto it = ids.find(key);
      if (it == ids.end()) {
        it = ids.emplace(key, static_cast<int>(m.positions.size())).first;
        m.positions.push_back(s.positions[v]);
      }
      vs.push_back(it->second);
      uvs.push_back(uv);
    }
    m.add_face(vs, uvs);
  }
  return m;
}

void write_obj(const std::string& path, const InputMesh& m) {
  std::ofstream o(path);
  o.precision(17);
  for (const auto& p : m.positions) o << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  for (size_t c = 0; c < m.corner_uv.size(); ++c) o << "vt " << m.corner_uv[c][0] << ' ' << m.corner_uv[c][1] << '\n';
  for (size_t f = 0; f < m.num_faces(); ++f) {
    o << 'f';
    bool uv = m.has_uv;
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) uv = uv && m.corner_has_uv[c];
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) {
      o << ' ' << m.corner_vertex[c] + 1;
      if (uv) o << '/' << c + 1;
    }
    o << '\n';
  }
}

void write_ply(const std::string& path, const InputMesh& m) {
  std::ofstream o(path);
  o.precision(17);
  o << "ply\nformat ascii 1.0\nelement vertex " << m.positions.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << m.num_faces()
    << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : m.positions) o << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  for (size_t f = 0; f < m.num_faces(); ++f) {
    o << m.face_size(f);
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) o << ' ' << m.corner_vertex[c];
    o << '\n';
  }
}

void write_off(const std::string& path, const InputMesh& m) {
  std::ofstream o(path);
  o.precision(17);
  o << "OFF\n" << m.positions.size() << ' ' << m.num_faces() << " 0\n";
  for (const auto& p : m.positions) o << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  for (size_t f = 0; f < m.num_faces(); ++f) {
    o << m.face_size(f);
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) o << ' ' << m.corner_vertex[c];
    o << '\n';
  }
}

void write_stl(const std::string& path, const InputMesh& m) {
  std::ofstream o(path, std::ios::binary);
  char header[80] = {0};
  std::memcpy(header, "seamgen test mesh", 17);
  o.write(header, 80);
  uint32_t n = 0;
  for (size_t f = 0; f < m.num_faces(); ++f) n += m.face_size(f) - 2;
  o.write(reinterpret_cast<const char*>(&n), 4);
  for (size_t f = 0; f < m.num_faces(); ++f) {
    const uint32_t b = m.face_offsets[f];
    for (uint32_t i = 1; i + 1 < m.face_size(f); ++i) {
      float rec[12] = {0};
      const int64_t vs[3] = {m.corner_vertex[b], m.corner_vertex[b + i], m.corner_vertex[b + i + 1]};
      for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 3; ++d) rec[3 + 3 * k + d] = static_cast<float>(m.positions[vs[k]][d]);
      o.write(reinterpret_cast<const char*>(rec), sizeof(rec));
      const uint16_t attr = 0;
      o.write(reinterpret_cast<const char*>(&attr), 2);
    }
  }
}

std::string temp_dir() {
  static std::string dir = [] {
    char tmpl[] = "/tmp/seamgen-test-XXXXXX";
    std::string d = mkdtemp(tmpl);
    static struct Cleanup {
      std::string d;
      ~Cleanup() {
        std::error_code ec;
        std::filesystem::remove_all(d, ec);
      }
    } cleanup{d};
    return d;
  }();
  return dir;
}

}  // namespace seamgen::testing
