// The preview picture (preview.h): a small software rasteriser.
#include "io/preview.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "base/error.h"
#include "mesh/vec3.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb_image_write.h>

#include <stb_easy_font.h>

namespace seamgen {

namespace {

using detail::cross;
using detail::dot;
using detail::norm;
using detail::sub;

using Rgb = std::array<float, 3>;

Rgb mix(const Rgb& a, const Rgb& b, float t) {
  return {a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t};
}
Rgb scale(const Rgb& a, float s) { return {a[0] * s, a[1] * s, a[2] * s}; }
Vec3 scale3(const Vec3& a) {  // unit length
  const double n = norm(a);
  return n > 0 ? Vec3{a[0] / n, a[1] / n, a[2] / n} : a;
}

Rgb hsv(double h, double s, double v) {
  h = std::fmod(h, 1.0) * 6;
  const int i = static_cast<int>(h);
  const double f = h - i, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i % 6) {
    case 0: return {float(v), float(t), float(p)};
    case 1: return {float(q), float(v), float(p)};
    case 2: return {float(p), float(v), float(t)};
    case 3: return {float(p), float(q), float(v)};
    case 4: return {float(t), float(p), float(v)};
    default: return {float(v), float(p), float(q)};
  }
}

// Seam chain colours: saturated, far apart, first ones the most distinct.
Rgb chain_colour(size_t i) {
  static const Rgb kPalette[] = {
      {0.90f, 0.10f, 0.10f}, {0.10f, 0.35f, 0.95f}, {0.05f, 0.70f, 0.15f}, {1.00f, 0.55f, 0.00f},
      {0.60f, 0.15f, 0.80f}, {0.00f, 0.75f, 0.80f}, {0.95f, 0.20f, 0.65f}, {0.75f, 0.70f, 0.00f},
      {0.55f, 0.30f, 0.10f}, {0.00f, 0.45f, 0.40f}, {1.00f, 0.45f, 0.45f}, {0.45f, 0.85f, 0.20f},
  };
  constexpr size_t n = sizeof(kPalette) / sizeof(kPalette[0]);
  if (i < n) return kPalette[i];
  return hsv(0.13 + 0.618034 * i, 0.9, 0.85);
}
Rgb chart_tint(int c) { return c < 0 ? Rgb{0.8f, 0.8f, 0.8f} : hsv(0.07 + 0.618034 * c, 0.30, 1.0); }

struct Canvas {
  int w = 0, h = 0;
  std::vector<Rgb> px;
  std::vector<float> z;
  Canvas(int w_, int h_, const Rgb& bg) : w(w_), h(h_), px(size_t(w_) * h_, bg), z(size_t(w_) * h_, INFINITY) {}
  Rgb& at(int x, int y) { return px[size_t(y) * w + x]; }
};

// Fills a 2D triangle; shade(b0, b1, b2) gives the colour from barycentrics,
// depth (if given) is z-tested and written.
template <class Shade>
void fill_triangle(Canvas& cv, const std::array<double, 2>* p, const double* depth, Shade shade) {
  const double area = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
  if (std::abs(area) < 1e-12) return;
  const int x0 = std::max(0, int(std::floor(std::min({p[0][0], p[1][0], p[2][0]}))));
  const int x1 = std::min(cv.w - 1, int(std::ceil(std::max({p[0][0], p[1][0], p[2][0]}))));
  const int y0 = std::max(0, int(std::floor(std::min({p[0][1], p[1][1], p[2][1]}))));
  const int y1 = std::min(cv.h - 1, int(std::ceil(std::max({p[0][1], p[1][1], p[2][1]}))));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double px = x + 0.5, py = y + 0.5;
      double b[3];
      for (int k = 0; k < 3; ++k) {
        const auto &a = p[(k + 1) % 3], &c = p[(k + 2) % 3];
        b[k] = ((c[0] - a[0]) * (py - a[1]) - (c[1] - a[1]) * (px - a[0])) / area;
      }
      if (b[0] < 0 || b[1] < 0 || b[2] < 0) continue;
      if (depth) {
        const float zz = float(b[0] * depth[0] + b[1] * depth[1] + b[2] * depth[2]);
        float& zb = cv.z[size_t(y) * cv.w + x];
        if (zz >= zb) continue;
        zb = zz;
      }
      cv.at(x, y) = shade(b[0], b[1], b[2]);
    }
}

// A thick segment (radius r pixels); depth-tested with bias when za/zb given.
void draw_line(Canvas& cv, double ax, double ay, double bx, double by, double r, const Rgb& col, const double* za,
               double bias) {
  const int x0 = std::max(0, int(std::floor(std::min(ax, bx) - r - 1)));
  const int x1 = std::min(cv.w - 1, int(std::ceil(std::max(ax, bx) + r + 1)));
  const int y0 = std::max(0, int(std::floor(std::min(ay, by) - r - 1)));
  const int y1 = std::min(cv.h - 1, int(std::ceil(std::max(ay, by) + r + 1)));
  const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double px = x + 0.5 - ax, py = y + 0.5 - ay;
      const double t = len2 > 0 ? std::clamp((px * dx + py * dy) / len2, 0.0, 1.0) : 0.0;
      const double ex = px - t * dx, ey = py - t * dy;
      if (ex * ex + ey * ey > r * r) continue;
      if (za) {
        const double zz = za[0] + t * (za[1] - za[0]);
        if (zz > cv.z[size_t(y) * cv.w + x] + bias) continue;
      }
      cv.at(x, y) = col;
    }
}

float checker(const Vec2& uv, double freq) {
  const long a = long(std::floor(uv[0] * freq)), b = long(std::floor(uv[1] * freq));
  return ((a + b) & 1) ? 0.70f : 1.0f;
}

// Box-filters a supersampled canvas into dst at (ox, oy).
void blit(const Canvas& src, int ss, Canvas& dst, int ox, int oy) {
  const int w = src.w / ss, h = src.h / ss;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Rgb s{0, 0, 0};
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i) {
          const Rgb& c = src.px[size_t(y * ss + j) * src.w + x * ss + i];
          s[0] += c[0];
          s[1] += c[1];
          s[2] += c[2];
        }
      if (ox + x < dst.w && oy + y < dst.h) dst.at(ox + x, oy + y) = scale(s, 1.0f / (ss * ss));
    }
}

void text(Canvas& cv, int x, int y, const std::string& s, const Rgb& col, int size = 2) {
  static char buf[60000];
  std::string t = s;
  const int quads = stb_easy_font_print(0, 0, t.data(), nullptr, buf, sizeof buf);
  for (int q = 0; q < quads; ++q) {
    float v[4][2];
    for (int k = 0; k < 4; ++k) std::memcpy(v[k], buf + (q * 4 + k) * 16, 2 * sizeof(float));
    const float qx0 = std::min({v[0][0], v[1][0], v[2][0], v[3][0]}), qx1 = std::max({v[0][0], v[1][0], v[2][0], v[3][0]});
    const float qy0 = std::min({v[0][1], v[1][1], v[2][1], v[3][1]}), qy1 = std::max({v[0][1], v[1][1], v[2][1], v[3][1]});
    for (int yy = int(y + qy0 * size); yy < int(y + qy1 * size); ++yy)
      for (int xx = int(x + qx0 * size); xx < int(x + qx1 * size); ++xx)
        if (xx >= 0 && yy >= 0 && xx < cv.w && yy < cv.h) cv.at(xx, yy) = col;
  }
}

struct Scene {
  const Mesh& m;
  const std::vector<std::array<Vec2, 3>>& uv;
  std::vector<int> chart;
  std::vector<int> edge_chain;  // chain index per edge, −1 if not a seam
  std::vector<int8_t> flipped;
  double freq = 16;
  Vec3 center{0, 0, 0};
  double radius = 1;
};

void render_view(const Scene& sc, double az_deg, double el_deg, Canvas& cv, int ss) {
  const double az = az_deg * M_PI / 180, el = el_deg * M_PI / 180;
  const Vec3 d{std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};  // towards the camera
  Vec3 up{0, 1, 0};
  Vec3 right = cross(up, d);
  if (norm(right) < 1e-6) right = {1, 0, 0};
  right = scale3(right);
  up = cross(d, right);
  const Vec3 light = scale3(Vec3{d[0] + 0.35 * up[0] - 0.3 * right[0], d[1] + 0.35 * up[1] - 0.3 * right[1],
                                 d[2] + 0.35 * up[2] - 0.3 * right[2]});
  // Orthographic, fitted to this view's projected extent.
  const Mesh& m = sc.m;
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (const Vec3& p : m.positions) {
    const Vec3 q = sub(p, sc.center);
    const double a = dot(q, right), b = dot(q, up);
    lo[0] = std::min(lo[0], a), hi[0] = std::max(hi[0], a);
    lo[1] = std::min(lo[1], b), hi[1] = std::max(hi[1], b);
  }
  const double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], 1e-12 * sc.radius});
  const double s = cv.w * 0.86 / ext, mx = 0.5 * (lo[0] + hi[0]), my = 0.5 * (lo[1] + hi[1]);
  const double half = cv.w * 0.5;
  std::vector<std::array<double, 3>> P(m.num_vertices());
  for (size_t v = 0; v < m.num_vertices(); ++v) {
    const Vec3 q = sub(m.positions[v], sc.center);
    P[v] = {half + s * (dot(q, right) - mx), cv.h * 0.5 + 0.02 * cv.h - s * (dot(q, up) - my), -dot(q, d)};
  }
  for (size_t t = 0; t < m.num_tris(); ++t) {
    const auto& T = m.tris[t];
    std::array<double, 2> p[3];
    double z[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = {P[T[k]][0], P[T[k]][1]};
      z[k] = P[T[k]][2];
    }
    const Vec3 n = triangle_normal(m, int(t));
    const double facing = dot(n, d);
    const float lambert = float(0.30 + 0.70 * std::abs(dot(n, light)));
    const Rgb tint = chart_tint(sc.chart[t]);
    const auto& uv = sc.uv[t];
    const bool back = facing < 0;
    fill_triangle(cv, p, z, [&](double b0, double b1, double b2) {
      const Vec2 u{b0 * uv[0][0] + b1 * uv[1][0] + b2 * uv[2][0], b0 * uv[0][1] + b1 * uv[1][1] + b2 * uv[2][1]};
      Rgb c = scale(tint, checker(u, sc.freq) * lambert);
      if (back) c = mix(c, Rgb{0.35f, 0.30f, 0.45f}, 0.55f);
      return c;
    });
  }
  const double bias = 0.015 * 2 * sc.radius;
  // Seam width follows the mesh density on screen: thick on coarse meshes,
  // thinner where edges are short, so dense seams do not bury the surface.
  std::vector<double> lens;
  lens.reserve(m.edges.size());
  for (const auto& e : m.edges) lens.push_back(std::hypot(P[e[0]][0] - P[e[1]][0], P[e[0]][1] - P[e[1]][1]));
  double med = 0;
  if (!lens.empty()) {
    std::nth_element(lens.begin(), lens.begin() + lens.size() / 2, lens.end());
    med = lens[lens.size() / 2] / ss;
  }
  const double r = std::clamp(0.12 * med, 0.7, 1.6) * ss;
  for (int pass = 0; pass < 2; ++pass)
    for (size_t e = 0; e < m.edges.size(); ++e) {
      if (sc.edge_chain[e] < 0) continue;
      const auto& a = P[m.edges[e][0]];
      const auto& b = P[m.edges[e][1]];
      const double zz[2] = {a[2], b[2]};
      if (pass == 0)
        draw_line(cv, a[0], a[1], b[0], b[1], r * 1.55, Rgb{0.05f, 0.05f, 0.05f}, zz, bias);
      else
        draw_line(cv, a[0], a[1], b[0], b[1], r, chain_colour(sc.edge_chain[e]), zz, bias);
    }
}

void render_uv(const Scene& sc, Canvas& cv, int ss) {
  const Mesh& m = sc.m;
  double lo[2] = {0, 0}, hi[2] = {1, 1};
  for (const auto& t : sc.uv)
    for (const Vec2& u : t)
      for (int d = 0; d < 2; ++d) {
        lo[d] = std::min(lo[d], u[d]);
        hi[d] = std::max(hi[d], u[d]);
      }
  const double ext = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  const double s = cv.w * 0.94 / ext;
  const double ox = cv.w * 0.03 - lo[0] * s + (ext - (hi[0] - lo[0])) * s / 2;
  const double oy = cv.h * 0.97 + lo[1] * s - (ext - (hi[1] - lo[1])) * s / 2;
  auto X = [&](const Vec2& u) { return std::array<double, 2>{ox + u[0] * s, oy - u[1] * s}; };
  // the unit square
  {
    const std::array<double, 2> q[4] = {X({0, 0}), X({1, 0}), X({1, 1}), X({0, 1})};
    const std::array<double, 2> t1[3] = {q[0], q[1], q[2]}, t2[3] = {q[0], q[2], q[3]};
    auto white = [](double, double, double) { return Rgb{1, 1, 1}; };
    fill_triangle(cv, t1, nullptr, white);
    fill_triangle(cv, t2, nullptr, white);
    for (int k = 0; k < 4; ++k)
      draw_line(cv, q[k][0], q[k][1], q[(k + 1) % 4][0], q[(k + 1) % 4][1], 0.6 * ss, Rgb{0.6f, 0.6f, 0.6f},
                nullptr, 0);
  }
  for (size_t t = 0; t < m.num_tris(); ++t) {
    const auto& uv = sc.uv[t];
    const std::array<double, 2> p[3] = {X(uv[0]), X(uv[1]), X(uv[2])};
    const Rgb tint = sc.flipped[t] ? Rgb{1.0f, 0.15f, 0.15f} : chart_tint(sc.chart[t]);
    fill_triangle(cv, p, nullptr, [&](double b0, double b1, double b2) {
      const Vec2 u{b0 * uv[0][0] + b1 * uv[1][0] + b2 * uv[2][0], b0 * uv[0][1] + b1 * uv[1][1] + b2 * uv[2][1]};
      return scale(tint, 0.55f + 0.45f * checker(u, sc.freq));
    });
  }
  // chart outlines: mesh borders first, then seams in their chain's colour
  for (int pass = 0; pass < 2; ++pass)
    for (size_t t = 0; t < m.num_tris(); ++t)
      for (int k = 0; k < 3; ++k) {
        const int e = m.tri_edges[t][k];
        const bool border = m.edge_tris[e][1] < 0;
        const int chain = sc.edge_chain[e];
        if (pass == 0 ? !border : chain < 0) continue;
        const auto a = X(sc.uv[t][k]), b = X(sc.uv[t][(k + 1) % 3]);
        draw_line(cv, a[0], a[1], b[0], b[1], 1.1 * ss, pass == 0 ? Rgb{0.2f, 0.2f, 0.2f} : chain_colour(chain),
                  nullptr, 0);
      }
}

}  // namespace

std::string render_preview_png(const Mesh& mesh, const std::vector<std::array<Vec2, 3>>& tri_uv,
                               const std::vector<int>& tri_chart, const std::vector<Chain>& chains,
                               const PreviewOptions& opt) {
  if (opt.up_axis < 0 || opt.up_axis > 2) throw Error(ErrorCode::kInvalidArgument, "preview: up axis must be 0, 1 or 2");
  // The views look at a y-up scene: a z-up or x-up mesh is turned (a
  // rotation, so windings and normals stay right) to stand upright.
  Mesh turned;
  if (opt.up_axis != 1) {
    turned = mesh;
    for (Vec3& p : turned.positions)
      p = opt.up_axis == 2 ? Vec3{p[0], p[2], -p[1]}   // -90 deg about x: +z -> +y
                           : Vec3{-p[1], p[0], p[2]};  // +90 deg about z: +x -> +y
  }
  const Mesh& m = opt.up_axis != 1 ? turned : mesh;
  if (tri_uv.size() != m.num_tris())
    throw Error(ErrorCode::kInvalidArgument, "preview: one UV triple per triangle expected");
  const int ss = std::clamp(opt.supersample, 1, 4);
  const int S = std::clamp(opt.panel, 64, 2048);
  Scene sc{m, tri_uv, {}, {}, {}};
  sc.chart = tri_chart.size() == m.num_tris() ? tri_chart : std::vector<int>(m.num_tris(), 0);
  sc.edge_chain.assign(m.edges.size(), -1);
  for (size_t c = 0; c < chains.size(); ++c)
    for (size_t i = 0; i + 1 < chains[c].verts.size(); ++i) {
      const int e = m.find_edge(chains[c].verts[i], chains[c].verts[i + 1]);
      if (e >= 0 && sc.edge_chain[e] < 0) sc.edge_chain[e] = int(c);
    }
  // flipped: UV orientation against the area-weighted majority of the chart
  {
    int nc = 0;
    for (int c : sc.chart) nc = std::max(nc, c + 1);
    std::vector<double> sum(nc, 0.0);
    std::vector<double> a(m.num_tris());
    for (size_t t = 0; t < m.num_tris(); ++t) {
      const auto& u = tri_uv[t];
      a[t] = (u[1][0] - u[0][0]) * (u[2][1] - u[0][1]) - (u[1][1] - u[0][1]) * (u[2][0] - u[0][0]);
      if (sc.chart[t] >= 0) sum[sc.chart[t]] += a[t];
    }
    sc.flipped.assign(m.num_tris(), 0);
    for (size_t t = 0; t < m.num_tris(); ++t)
      if (sc.chart[t] >= 0 && a[t] != 0 && ((a[t] > 0) != (sum[sc.chart[t]] >= 0))) sc.flipped[t] = 1;
  }
  // checker frequency from the UV extent; bounding sphere for the views
  {
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (const auto& t : tri_uv)
      for (const Vec2& u : t)
        for (int d = 0; d < 2; ++d) {
          lo[d] = std::min(lo[d], u[d]);
          hi[d] = std::max(hi[d], u[d]);
        }
    const double ext = std::max(hi[0] - lo[0], hi[1] - lo[1]);
    sc.freq = ext > 0 && std::isfinite(ext) ? std::max(1, opt.checker) / ext : 1.0;
    Vec3 blo{INFINITY, INFINITY, INFINITY}, bhi{-INFINITY, -INFINITY, -INFINITY};
    for (const Vec3& p : m.positions)
      for (int d = 0; d < 3; ++d) {
        blo[d] = std::min(blo[d], p[d]);
        bhi[d] = std::max(bhi[d], p[d]);
      }
    for (int d = 0; d < 3; ++d) sc.center[d] = 0.5 * (blo[d] + bhi[d]);
    double r = 0;
    for (const Vec3& p : m.positions) r = std::max(r, norm(sub(p, sc.center)));
    sc.radius = r > 0 ? r : 1;
  }

  const int top = 28;  // title bar
  const Rgb bg{0.95f, 0.95f, 0.96f};
  Canvas out(4 * S, 2 * S + top, bg);
  struct View {
    double az, el;
    const char* name;
  };
  const View views[4] = {{30, 20, "front"}, {210, 20, "back"}, {120, 10, "side"}, {30, 75, "top"}};
  for (int v = 0; v < 4; ++v) {
    Canvas cv(S * ss, S * ss, Rgb{0.98f, 0.98f, 0.99f});
    render_view(sc, views[v].az, views[v].el, cv, ss);
    const int ox = (v % 2) * S, oy = top + (v / 2) * S;
    blit(cv, ss, out, ox, oy);
    text(out, ox + 8, oy + 8, views[v].name, Rgb{0.25f, 0.25f, 0.3f});
  }
  {
    Canvas cv(2 * S * ss, 2 * S * ss, Rgb{0.86f, 0.86f, 0.88f});
    render_uv(sc, cv, ss);
    blit(cv, ss, out, 2 * S, top);
  }
  // panel separators
  for (int y = top; y < out.h; ++y) out.at(2 * S, y) = out.at(2 * S - 1, y) = Rgb{0.5f, 0.5f, 0.55f};
  for (int x = 0; x < 2 * S; ++x) out.at(x, top + S) = Rgb{0.75f, 0.75f, 0.8f};
  for (int y = top; y < out.h; ++y) out.at(S, y) = Rgb{0.75f, 0.75f, 0.8f};
  for (int x = 0; x < out.w; ++x) out.at(x, top - 1) = Rgb{0.5f, 0.5f, 0.55f};
  int nc = 0;
  for (int c : sc.chart) nc = std::max(nc, c + 1);
  size_t seam_edges = 0;
  for (int c : sc.edge_chain) seam_edges += c >= 0;
  std::string info = std::to_string(m.num_tris()) + " triangles   " + std::to_string(chains.size()) + " seam chains (" +
                     std::to_string(seam_edges) + " edges)   " + std::to_string(nc) + " charts";
  if (!opt.title.empty()) info = opt.title + "   " + info;
  text(out, 8, 7, info, Rgb{0.1f, 0.1f, 0.15f});
  text(out, 2 * S + 8, top + 8, "UV layout", Rgb{0.25f, 0.25f, 0.3f});

  std::vector<unsigned char> rgb(size_t(out.w) * out.h * 3);
  for (size_t i = 0; i < out.px.size(); ++i)
    for (int k = 0; k < 3; ++k) rgb[i * 3 + k] = static_cast<unsigned char>(std::clamp(out.px[i][k], 0.0f, 1.0f) * 255 + 0.5f);
  std::string png;
  auto sink = [](void* ctx, void* data, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), size);
  };
  if (!stbi_write_png_to_func(sink, &png, out.w, out.h, 3, rgb.data(), out.w * 3) || png.empty())
    throw Error(ErrorCode::kInternal, "preview: PNG encoding failed");
  return png;
}

}  // namespace seamgen
