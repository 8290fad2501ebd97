// Seams from UVs, chain tracing, canonical order (Algorithm 2), tokens.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "base/error.h"
#include "mesh/vec3.h"
#include "seams/seams.h"

namespace seamgen {

namespace {

using detail::dot;
using detail::norm;
using detail::sub;

bool rel_equal(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

// -1, 0, 1: lexicographic comparison of two vertex walks by positions.
int compare_walks(const Mesh& m, const std::vector<int>& a, const std::vector<int>& b) {
  const size_t n = std::min(a.size(), b.size());
  for (size_t i = 0; i < n; ++i) {
    if (position_less(m.positions[a[i]], m.positions[b[i]])) return -1;
    if (position_less(m.positions[b[i]], m.positions[a[i]])) return 1;
  }
  return a.size() < b.size() ? -1 : (a.size() > b.size() ? 1 : 0);
}

double walk_length(const Mesh& m, const std::vector<int>& w) {
  double l = 0;
  for (size_t i = 1; i < w.size(); ++i) l += norm(sub(m.positions[w[i]], m.positions[w[i - 1]]));
  return l;
}

// Canonical start and direction of a chain (see trace_chains).
void canonicalise(const Mesh& m, Chain& c) {
  std::vector<int> best = c.verts;
  auto consider = [&](const std::vector<int>& w) {
    if (compare_walks(m, w, best) < 0) best = w;
  };
  if (!c.loop) {
    consider(std::vector<int>(c.verts.rbegin(), c.verts.rend()));
  } else {
    const size_t L = c.verts.size() - 1;  // distinct positions in the cycle
    std::vector<int> w(L + 1);
    for (size_t s = 0; s < L; ++s)
      for (int dir : {1, -1}) {
        for (size_t i = 0; i <= L; ++i) {
          const size_t idx = dir > 0 ? (s + i) % L : (s + L - i % L) % L;
          w[i] = c.verts[idx];
        }
        w[L] = w[0];
        consider(w);
      }
  }
  c.verts = best;
}

// Splits a walk wherever it revisits a vertex: each revisit closes a simple
// loop; what is left is an open chain (if it has an edge).
void split_walk(const std::vector<int>& walk, std::vector<Chain>& out) {
  std::vector<int> stack;
  std::map<int, size_t> at;
  for (int v : walk) {
    auto it = at.find(v);
    if (it != at.end()) {
      Chain loop;
      loop.loop = true;
      loop.verts.assign(stack.begin() + it->second, stack.end());
      loop.verts.push_back(v);
      for (size_t i = it->second + 1; i < stack.size(); ++i) at.erase(stack[i]);
      stack.resize(it->second + 1);
      out.push_back(std::move(loop));
      continue;
    }
    at[v] = stack.size();
    stack.push_back(v);
  }
  if (stack.size() >= 2) {
    Chain open;
    open.verts = stack;
    out.push_back(std::move(open));
  }
}

}  // namespace

namespace detail {

// Pairs of seam ends at one junction (ChainingSeams): repeatedly join the
// two unpaired ends whose directions are most opposite (smallest cosine,
// below 0). Ties go by the far endpoints' positions (the smaller first
// within a pair), then by the ends' order. This greedy matching under a
// strict order is the unique matching in which every pair is the best pair
// of both its ends among the ends still free, so it is found by following
// best partners until two ends choose each other (a nearest-neighbour
// chain): O(k^2) time and O(k) memory for k ends, where sorting all pairs
// took O(k^2 log k) time and memory (a 10,000-edge fan: 1.2 GB).
std::vector<std::pair<int, int>> pair_junction_ends(const std::vector<Vec3>& dir, const std::vector<Vec3>& far) {
  const int k = static_cast<int>(dir.size());
  // key(i, j) < key(x, y): strict order on pairs, symmetric in each pair.
  auto less = [&](int i, int j, int x, int y) {
    const double c1 = dot(dir[i], dir[j]), c2 = dot(dir[x], dir[y]);
    if (c1 != c2) return c1 < c2;
    auto orient = [&](int& a, int& b) {
      if (a > b) std::swap(a, b);
      if (position_less(far[b], far[a])) std::swap(a, b);
    };
    orient(i, j);
    orient(x, y);
    if (far[i] != far[x]) return position_less(far[i], far[x]);
    if (far[j] != far[y]) return position_less(far[j], far[y]);
    if (std::min(i, j) != std::min(x, y)) return std::min(i, j) < std::min(x, y);
    return std::max(i, j) < std::max(x, y);
  };
  std::vector<uint8_t> free(k, 1);
  auto best_of = [&](int i) {
    int best = -1;
    for (int j = 0; j < k; ++j) {
      if (j == i || !free[j] || !(dot(dir[i], dir[j]) < 0)) continue;
      if (best < 0 || less(i, j, i, best)) best = j;
    }
    return best;
  };
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> chain;
  for (int s = 0; s < k; ++s) {
    if (!free[s]) continue;
    chain.assign(1, s);
    while (!chain.empty()) {
      const int top = chain.back();
      const int b = best_of(top);
      if (b < 0) {  // no partner left for it, now or later
        free[top] = 0;
        chain.pop_back();
      } else if (chain.size() >= 2 && chain[chain.size() - 2] == b) {
        pairs.push_back({top, b});
        free[top] = free[b] = 0;
        chain.resize(chain.size() - 2);
      } else if (chain.size() > static_cast<size_t>(k)) {
        break;  // cannot happen under a strict order; never loop for ever
      } else {
        chain.push_back(b);
      }
    }
  }
  return pairs;
}

}  // namespace detail

std::vector<int> seam_edges_from_uv(const Mesh& m, double uv_tolerance) {
  std::vector<int> seams;
  if (!m.has_uv) return seams;
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (size_t t = 0; t < m.tris.size(); ++t) {
    if (!m.tri_has_uv[t]) continue;
    for (const Vec2& uv : m.tri_uv[t])
      for (int d = 0; d < 2; ++d) {
        lo[d] = std::min(lo[d], uv[d]);
        hi[d] = std::max(hi[d], uv[d]);
      }
  }
  const double extent = std::max({1.0, hi[0] - lo[0], hi[1] - lo[1]});
  const double tol = uv_tolerance * extent;
  auto uv_at = [&](int t, int v) -> const Vec2& {
    const auto& T = m.tris[t];
    return m.tri_uv[t][T[0] == v ? 0 : (T[1] == v ? 1 : 2)];
  };
  for (int e = 0; e < static_cast<int>(m.edges.size()); ++e) {
    const int t0 = m.edge_tris[e][0], t1 = m.edge_tris[e][1];
    if (t1 < 0) continue;
    const bool u0 = m.tri_has_uv[t0], u1 = m.tri_has_uv[t1];
    if (u0 != u1) {
      seams.push_back(e);
      continue;
    }
    if (!u0) continue;
    bool differ = false;
    for (int v : m.edges[e]) {
      const Vec2 &a = uv_at(t0, v), &b = uv_at(t1, v);
      differ = differ || std::abs(a[0] - b[0]) > tol || std::abs(a[1] - b[1]) > tol;
    }
    if (differ) seams.push_back(e);
  }
  return seams;
}

std::vector<Chain> trace_chains(const Mesh& m, const std::vector<int>& seam_edges) {
  const int ne = static_cast<int>(seam_edges.size());
  // Edge ends: 2*i at edges[e][0], 2*i+1 at edges[e][1], for e = seam_edges[i].
  std::vector<std::vector<int>> ends_at(m.positions.size());
  for (int i = 0; i < ne; ++i) {
    const auto& E = m.edges[seam_edges[i]];
    ends_at[E[0]].push_back(2 * i);
    ends_at[E[1]].push_back(2 * i + 1);
  }
  auto vertex_of = [&](int end) { return m.edges[seam_edges[end / 2]][end % 2]; };
  auto far_of = [&](int end) { return m.edges[seam_edges[end / 2]][1 - end % 2]; };
  std::vector<int> partner(2 * ne, -1);
  for (size_t v = 0; v < ends_at.size(); ++v) {
    const auto& E = ends_at[v];
    if (E.size() == 2) {
      partner[E[0]] = E[1];
      partner[E[1]] = E[0];
      continue;
    }
    if (E.size() < 3) continue;
    std::vector<Vec3> dir(E.size()), far(E.size());
    for (size_t i = 0; i < E.size(); ++i) {
      far[i] = m.positions[far_of(E[i])];
      Vec3 d = sub(far[i], m.positions[v]);
      const double l = norm(d);
      dir[i] = l > 0 ? Vec3{d[0] / l, d[1] / l, d[2] / l} : Vec3{0, 0, 0};
    }
    for (const auto& [i, j] : detail::pair_junction_ends(dir, far)) {
      partner[E[i]] = E[j];
      partner[E[j]] = E[i];
    }
  }
  // Walks: open ones from free ends, then the closed rest.
  std::vector<uint8_t> used(ne, 0);
  std::vector<Chain> walks;
  auto walk_from = [&](int end, bool closed) {
    Chain c;
    c.verts.push_back(vertex_of(end));
    const int first_edge = end / 2;
    for (int cur = end;;) {
      used[cur / 2] = 1;
      const int other = cur ^ 1;  // the same edge's far end
      c.verts.push_back(vertex_of(other));
      const int nxt = partner[other];
      if (nxt < 0 || (closed && nxt / 2 == first_edge)) break;
      cur = nxt;
    }
    c.loop = c.verts.front() == c.verts.back();
    return c;
  };
  for (int end = 0; end < 2 * ne; ++end)
    if (!used[end / 2] && partner[end] < 0) walks.push_back(walk_from(end, false));
  for (int i = 0; i < ne; ++i)
    if (!used[i]) walks.push_back(walk_from(2 * i, true));
  // Canonical reading of each walk, then split into simple pieces.
  std::vector<Chain> chains;
  for (Chain& w : walks) {
    canonicalise(m, w);
    std::vector<Chain> pieces;
    split_walk(w.verts, pieces);
    for (Chain& p : pieces) {
      canonicalise(m, p);
      chains.push_back(std::move(p));
    }
  }
  return chains;
}

std::vector<Chain> canonical_order(const Mesh& m, std::vector<Chain> chains) {
  const int nt = static_cast<int>(m.tris.size());
  std::vector<double> tri_area(nt);
  for (int t = 0; t < nt; ++t) tri_area[t] = triangle_area(m, t);
  auto edges_of = [&](const Chain& c) {
    std::vector<int> es;
    for (size_t i = 1; i < c.verts.size(); ++i) {
      const int e = m.find_edge(c.verts[i - 1], c.verts[i]);
      if (e < 0) throw Error(ErrorCode::kInvalidArgument, "chain step is not a mesh edge");
      es.push_back(e);
    }
    return es;
  };
  std::vector<int> loops, opens;
  for (int i = 0; i < static_cast<int>(chains.size()); ++i) (chains[i].loop ? loops : opens).push_back(i);
  std::vector<std::vector<int>> loop_edges(chains.size());
  for (int i : loops) loop_edges[i] = edges_of(chains[i]);

  std::vector<uint8_t> cut(m.edges.size(), 0);
  std::vector<int> patch_of(nt);  // patch id per triangle
  struct Patch {
    std::vector<int> tris;
    double area = 0;
    bool alive = true;
  };
  std::vector<Patch> patches;
  {
    std::vector<int> comp;
    const int nc = connected_components(m, comp);
    patches.resize(nc);
    for (int t = 0; t < nt; ++t) {
      patches[comp[t]].tris.push_back(t);
      patches[comp[t]].area += tri_area[t];
      patch_of[t] = comp[t];
    }
  }
  auto min_position = [&](const Patch& p) {
    Vec3 best = m.positions[m.tris[p.tris[0]][0]];
    for (int t : p.tris)
      for (int v : m.tris[t])
        if (position_less(m.positions[v], best)) best = m.positions[v];
    return best;
  };
  // Flood fill within patch pid from seed, not crossing cut edges or `extra`.
  std::vector<int> mark(nt, 0);
  int stamp = 0;
  std::vector<uint8_t> extra(m.edges.size(), 0);
  auto fill = [&](int pid, int seed, std::vector<int>* out) {
    double area = 0;
    std::vector<int> stack = {seed};
    mark[seed] = stamp;
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      area += tri_area[t];
      if (out) out->push_back(t);
      for (int e : m.tri_edges[t]) {
        if (cut[e] || extra[e]) continue;
        for (int u : m.edge_tris[e])
          if (u >= 0 && mark[u] != stamp && patch_of[u] == pid) {
            mark[u] = stamp;
            stack.push_back(u);
          }
      }
    }
    return area;
  };
  // Splits patch pid along loop li: returns balance, or -1 if it does not
  // split it into exactly two pieces. With apply, the pieces become patches.
  auto split = [&](int pid, int li, bool apply) -> double {
    for (int e : loop_edges[li]) extra[e] = 1;
    Patch& P = patches[pid];
    ++stamp;
    std::vector<int> a_tris, b_tris;
    const double a1 = fill(pid, P.tris[0], apply ? &a_tris : nullptr);
    int seed2 = -1;
    for (int t : P.tris)
      if (mark[t] != stamp) { seed2 = t; break; }
    double result = -1;
    if (seed2 >= 0) {
      const double a2 = fill(pid, seed2, apply ? &b_tris : nullptr);
      bool all = true;
      for (int t : P.tris) all = all && mark[t] == stamp;
      if (all) result = std::min(a1, a2) / std::max(a1, a2);
    }
    for (int e : loop_edges[li]) extra[e] = 0;
    if (apply && result >= 0) {
      for (int e : loop_edges[li]) cut[e] = 1;
      P.alive = false;
      for (auto* piece : {&a_tris, &b_tris}) {
        Patch q;
        q.tris = std::move(*piece);
        std::sort(q.tris.begin(), q.tris.end());
        for (int t : q.tris) q.area += tri_area[t];
        const int qid = static_cast<int>(patches.size());
        for (int t : q.tris) patch_of[t] = qid;
        patches.push_back(std::move(q));
      }
    }
    return result;
  };
  std::vector<double> length(chains.size());
  for (size_t i = 0; i < chains.size(); ++i) length[i] = walk_length(m, chains[i].verts);
  // a before b among chains of the same group (longer first, ...)
  auto longer = [&](int a, int b) {
    if (!rel_equal(length[a], length[b])) return length[a] > length[b];
    if (chains[a].verts.size() != chains[b].verts.size()) return chains[a].verts.size() > chains[b].verts.size();
    return compare_walks(m, chains[a].verts, chains[b].verts) < 0;
  };

  std::vector<int> order;
  std::vector<uint8_t> placed(chains.size(), 0);
  for (;;) {
    int best = -1;
    for (int p = 0; p < static_cast<int>(patches.size()); ++p) {
      if (!patches[p].alive) continue;
      if (best < 0) { best = p; continue; }
      const double a = patches[p].area, b = patches[best].area;
      if (!rel_equal(a, b) ? a > b : position_less(min_position(patches[p]), min_position(patches[best])))
        best = p;
    }
    if (best < 0) break;
    int chosen = -1;
    double chosen_r = -1;
    for (int li : loops) {
      if (placed[li]) continue;
      bool inside = true;
      for (int e : loop_edges[li])
        for (int t : m.edge_tris[e]) inside = inside && t >= 0 && patch_of[t] == best;
      if (!inside) continue;
      const double r = split(best, li, false);
      if (r < 0) continue;
      if (chosen < 0 || (!rel_equal(r, chosen_r) ? r > chosen_r : longer(li, chosen))) {
        chosen = li;
        chosen_r = r;
      }
    }
    if (chosen < 0) {
      patches[best].alive = false;
      continue;
    }
    split(best, chosen, true);
    placed[chosen] = 1;
    order.push_back(chosen);
  }
  std::vector<int> rest_loops, rest_open = opens;
  for (int li : loops)
    if (!placed[li]) rest_loops.push_back(li);
  std::sort(rest_loops.begin(), rest_loops.end(), longer);
  std::sort(rest_open.begin(), rest_open.end(), longer);
  order.insert(order.end(), rest_loops.begin(), rest_loops.end());
  order.insert(order.end(), rest_open.begin(), rest_open.end());
  std::vector<Chain> out;
  out.reserve(order.size());
  for (int i : order) out.push_back(std::move(chains[i]));
  return out;
}

std::vector<Chain> chaining_seams(const Mesh& m, const std::vector<int>& seam_edges) {
  return canonical_order(m, trace_chains(m, seam_edges));
}

std::vector<int> tokens_from_chains(const std::vector<Chain>& chains) {
  std::vector<int> tok;
  for (size_t i = 0; i < chains.size(); ++i) {
    if (i) tok.push_back(kEOC);
    for (int v : chains[i].verts) tok.push_back(v + kVertexToken);
  }
  tok.push_back(kEOS);
  return tok;
}

std::string validate_tokens(const Mesh& m, const std::vector<int>& tok) {
  const int nv = static_cast<int>(m.positions.size());
  if (tok.empty() || tok.back() != kEOS) return "sequence does not end with [EOS]";
  std::set<int> seen;
  int prev = -1, prev2 = -1;  // previous two vertices of the current chain
  int chain_len = 0;
  for (size_t i = 0; i < tok.size(); ++i) {
    const int t = tok[i];
    const std::string at = " at token " + std::to_string(i);
    if (t == kEOC || t == kEOS) {
      if (t == kEOS && i + 1 != tok.size()) return "[EOS] before the end" + at;
      if (chain_len == 0 && !(t == kEOS && i == 0)) return "control token at a chain start" + at;
      if (chain_len == 1) return "chain without an edge" + at;
      chain_len = 0;
      prev = prev2 = -1;
      continue;
    }
    const int v = t - kVertexToken;
    if (t < kVertexToken || v >= nv) return "vertex id out of range" + at;
    if (chain_len > 0) {
      const int e = m.find_edge(prev, v);
      if (e < 0) return "step is not a mesh edge" + at;
      if (v == prev2) return "immediate backtrack" + at;
      if (!seen.insert(e).second) return "edge emitted twice" + at;
    }
    prev2 = prev;
    prev = v;
    ++chain_len;
  }
  return "";
}

std::vector<int> chain_edges(const Mesh& m, const std::vector<Chain>& chains) {
  std::vector<int> es;
  for (const Chain& c : chains)
    for (size_t i = 1; i < c.verts.size(); ++i) {
      const int e = m.find_edge(c.verts[i - 1], c.verts[i]);
      if (e < 0) throw Error(ErrorCode::kInvalidArgument, "chain step is not a mesh edge");
      es.push_back(e);
    }
  std::sort(es.begin(), es.end());
  es.erase(std::unique(es.begin(), es.end()), es.end());
  return es;
}

}  // namespace seamgen
