#pragma once
// Disjoint sets over 0 … n−1 with path halving; each set's root is its smallest member, so
// results come out in index order whatever the order of the joins.

#include <algorithm>
#include <numeric>
#include <vector>

namespace crowdbench {

struct UnionFind {
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void Join(int a, int b) {
    a = Find(a), b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<int> parent;
};

}  // namespace crowdbench
