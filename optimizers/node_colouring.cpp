#include "optimizers/node_colouring.hpp"

#include "mesh/node_incidence.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <stdexcept>

namespace hexshape::optimizers {
namespace {

// SplitMix64's finalizer: a bijection of the 64-bit integers that spreads neighbouring ids.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::atomic<long> colourings{0};

}  // namespace

long node_colourings() { return colourings.load(std::memory_order_relaxed); }

template <int K>
const NodeColours& NodeColourCache::colours(const std::vector<std::array<int, K>>& cells, int num_points,
                                            const Distribution* distribution) {
  if (!colours_) {
    colours_ = mesh_node_colours<K>(cells, num_points, distribution);
    cells_ = cells.size();
    points_ = num_points;
    distribution_ = distribution;
  } else if (cells.size() != cells_ || num_points != points_ || distribution != distribution_) {
    throw std::logic_error("NodeColourCache: asked for the colours of another mesh or distribution");
  }
  return *colours_;
}

template const NodeColours& NodeColourCache::colours<8>(const std::vector<std::array<int, 8>>&, int, const Distribution*);
template const NodeColours& NodeColourCache::colours<4>(const std::vector<std::array<int, 4>>&, int, const Distribution*);

template <int K>
NodeColours mesh_node_colours(const std::vector<std::array<int, K>>& cells, int num_points, const Distribution* distribution) {
  colourings.fetch_add(1, std::memory_order_relaxed);
  const int n = num_points;
  const mesh::NodeIncidence incidence = mesh::node_incidence<K>(cells, n);
  const std::vector<int>& offsets = incidence.offsets;
  const std::vector<int>& around = incidence.cells;
  const bool ids = distribution && !distribution->global_node.empty();
  std::vector<std::uint64_t> key(n);
  for (int v = 0; v < n; ++v) key[v] = mix(static_cast<std::uint64_t>(ids ? distribution->global_node[v] : v));
  const auto earlier = [&](int u, int v) {
    if (key[u] != key[v]) return key[u] < key[v];
    return ids ? distribution->global_node[u] < distribution->global_node[v] : u < v;
  };
  const auto mine = [&](int v) { return !distribution || distribution->owned[v]; };
  const auto for_each_neighbour = [&](int v, auto&& f) {
    for (int e = offsets[v]; e < offsets[v + 1]; ++e)
      for (int u : cells[around[e]])
        if (u != v) f(u);
  };

  NodeColours out;
  out.colour.assign(n, -1);
  // pending[v]: the (cell, node) incidences around v of nodes earlier than v still uncoloured.
  std::vector<int> pending(n, 0), ready;
  long uncoloured = 0;
  for (int v = 0; v < n; ++v) {
    if (!mine(v) || offsets[v] == offsets[v + 1]) continue;
    ++uncoloured;
    for_each_neighbour(v, [&](int u) { pending[v] += earlier(u, v); });
    if (pending[v] == 0) ready.push_back(v);
  }
  // u has its colour: each later node it shares cells with waits for one incidence fewer (all
  // the cells of an owned node are in the piece, so its counts are complete). The nodes still
  // uncoloured around a coloured node are exactly its later ones (its owner coloured it after
  // all its earlier ones), so no key is compared here.
  const auto release = [&](int u) {
    for_each_neighbour(u, [&](int w) {
      if (out.colour[w] < 0 && mine(w) && --pending[w] == 0) ready.push_back(w);
    });
  };
  std::vector<int> seen_at;  // seen_at[c] == v: colour c is taken by a neighbour of v
  int colours = 0;
  // One pass over v's neighbours: the colours of the earlier ones (all coloured) are taken, the
  // later ones (uncoloured) are released.
  const auto colour_ready = [&] {
    while (!ready.empty()) {
      const int v = ready.back();
      ready.pop_back();
      for_each_neighbour(v, [&](int u) {
        const int c = out.colour[u];
        if (c < 0) {
          if (mine(u) && --pending[u] == 0) ready.push_back(u);
          return;
        }
        if (c >= static_cast<int>(seen_at.size())) seen_at.resize(c + 1, -1);
        seen_at[c] = v;
      });
      int c = 0;
      while (c < static_cast<int>(seen_at.size()) && seen_at[c] == v) ++c;
      out.colour[v] = c;
      colours = std::max(colours, c + 1);
      --uncoloured;
    }
  };
  colour_ready();
  if (distribution) {
    Eigen::Matrix3Xd shared(3, n);
    for (;;) {
      double left = static_cast<double>(uncoloured);
      distribution->group->sum(&left, 1);
      for (int v = 0; v < n; ++v) shared(0, v) = out.colour[v];
      distribution->group->exchange(shared);
      ++out.exchanges;
      for (int v = 0; v < n; ++v)
        if (!mine(v) && out.colour[v] < 0 && shared(0, v) >= 0.0) {
          out.colour[v] = static_cast<int>(shared(0, v));
          release(v);
        }
      if (left == 0.0) break;
      colour_ready();
    }
    double most = colours;
    distribution->group->max(&most, 1);
    colours = static_cast<int>(most);
  }
  out.count = colours;
  return out;
}

template NodeColours mesh_node_colours<8>(const std::vector<std::array<int, 8>>&, int, const Distribution*);
template NodeColours mesh_node_colours<4>(const std::vector<std::array<int, 4>>&, int, const Distribution*);

std::vector<std::vector<int>> group_by_colour(const std::vector<int>& nodes, const NodeColours& colours) {
  std::vector<std::vector<int>> groups(colours.count);
  for (int v : nodes) groups[colours.colour[v]].push_back(v);
  return groups;
}

}  // namespace hexshape::optimizers
