// UVs for input faces the Mesh does not hold (input_uvs.h).
#include "atlas/input_uvs.h"

#include <algorithm>

namespace seamgen {

InputUvFill::InputUvFill(const Mesh& mesh, const std::vector<std::array<Vec2, 3>>& tri_uv,
                         const std::vector<int>& tri_chart)
    : m_(mesh), tri_uv_(tri_uv), at_vertex_(mesh.num_vertices()) {
  const size_t nt = std::min(mesh.num_tris(), tri_uv.size());
  chart_.resize(nt);
  for (size_t t = 0; t < nt; ++t) {
    chart_[t] = t < tri_chart.size() ? tri_chart[t] : 0;
    for (int k = 0; k < 3; ++k) {
      auto& list = at_vertex_[mesh.tris[t][k]];
      const int c = chart_[t];
      if (std::none_of(list.begin(), list.end(), [c](const auto& e) { return e.first == c; }))
        list.push_back({c, tri_uv[t][k]});
    }
    std::array<int, 3> key = mesh.tris[t];
    std::sort(key.begin(), key.end());
    by_vertices_.emplace(key, static_cast<int>(t));
  }
}

int InputUvFill::mesh_vertex(int64_t v) const {
  if (v < 0 || static_cast<size_t>(v) >= m_.input_to_vertex.size()) return -1;
  return m_.input_to_vertex[v];
}

int InputUvFill::fill(const int64_t* verts, uint32_t n, int own_chart, Vec2* uv, uint8_t* set) const {
  // 1. The twin of a kept triangle.
  if (own_chart < 0 && n == 3) {
    std::array<int, 3> key{mesh_vertex(verts[0]), mesh_vertex(verts[1]), mesh_vertex(verts[2])};
    std::array<int, 3> sorted = key;
    std::sort(sorted.begin(), sorted.end());
    if (sorted[0] >= 0) {
      const auto twin = by_vertices_.find(sorted);
      if (twin != by_vertices_.end()) {
        const int t = twin->second;
        for (int k = 0; k < 3; ++k)
          for (int j = 0; j < 3; ++j)
            if (!set[k] && m_.tris[t][j] == key[k]) {
              uv[k] = tri_uv_[t][j];
              set[k] = 1;
            }
        return chart_[t];
      }
    }
  }
  // 2. A chart by vote, then each corner's UV in it.
  auto entries = [&](int64_t v) -> const std::vector<std::pair<int, Vec2>>* {
    const int mv = mesh_vertex(v);
    return mv < 0 ? nullptr : &at_vertex_[mv];
  };
  int chart = own_chart;
  if (chart < 0) {
    std::map<int, int> votes;
    for (uint32_t i = 0; i < n; ++i)
      if (const auto* e = entries(verts[i]))
        for (const auto& [c, u] : *e) ++votes[c];
    int best = 0;
    for (const auto& [c, k] : votes)
      if (k > best) best = k, chart = c;
  }
  for (uint32_t i = 0; i < n; ++i) {
    if (set[i]) continue;
    const auto* e = entries(verts[i]);
    if (!e || e->empty()) continue;
    auto it = std::find_if(e->begin(), e->end(), [chart](const auto& x) { return x.first == chart; });
    uv[i] = (it != e->end() ? *it : e->front()).second;
    set[i] = 1;
  }
  // 3. A corner no kept triangle touches: a UV of its own face.
  for (uint32_t i = 0; i < n; ++i)
    if (!set[i])
      for (uint32_t j = 0; j < n; ++j)
        if (set[j]) {
          uv[i] = uv[j];
          break;
        }
  return chart;
}

}  // namespace seamgen
