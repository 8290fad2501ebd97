// seamgen — disjoint sets over 0..n-1 (path halving; the smaller index of
// two joined roots stays the root, so roots, and everything numbered by
// them, do not depend on the order of the unions' arguments).
#pragma once

#include <cstddef>
#include <numeric>
#include <vector>

namespace seamgen {

struct UnionFind {
  std::vector<int> parent;
  UnionFind() = default;
  explicit UnionFind(size_t n) { reset(n); }
  void reset(size_t n) {
    parent.resize(n);
    std::iota(parent.begin(), parent.end(), 0);
  }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  // Joins the sets of a and b; false when they were one already.
  bool unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (a < b) parent[b] = a;
    else parent[a] = b;
    return true;
  }
};

}  // namespace seamgen
