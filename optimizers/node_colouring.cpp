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
  // pending[v]: the (cell, node) incidences around v of nodes earlier than v still uncoloured
  // (read only while v is uncoloured). waiting: the own nodes (in cells) still uncoloured,
  // increasing.
  std::vector<int> pending(n, 0), waiting;
  int most_incidences = 0;
  for (int v = 0; v < n; ++v) {
    if (!mine(v) || offsets[v] == offsets[v + 1]) continue;
    waiting.push_back(v);
    most_incidences = std::max(most_incidences, offsets[v + 1] - offsets[v]);
    for_each_neighbour(v, [&](int u) { pending[v] += earlier(u, v); });
  }
  // u has its colour: each later node it shares cells with waits for one incidence fewer (all
  // the cells of an owned node are in the piece, so its counts are complete). The nodes still
  // uncoloured around a coloured node are exactly its later ones (its owner coloured it after
  // all its earlier ones), so no key is compared here.
  const auto release = [&](int u) {
    for_each_neighbour(u, [&](int w) {
      if (out.colour[w] < 0 && mine(w)) --pending[w];
    });
  };
  // seen_at[c + 1] == v: colour c is taken by a neighbour of v (seen_at[0]: the uncoloured
  // ones'). A node has at most K - 1 earlier neighbours per cell, so colours stay below that.
  std::vector<int> seen_at(static_cast<std::size_t>(most_incidences) * (K - 1) + 2, -1);
  int colours = 0;
  // Sweeps in increasing node order over the waiting nodes, until one colours none: a node
  // whose earlier neighbours all have their colours takes the smallest colour none of them has,
  // in one pass over its cells' nodes without a branch: each marks its colour seen (the
  // uncoloured ones, the later neighbours and the node itself, mark slot 0) and the uncoloured
  // ones wait for one incidence fewer (the node's own count is not read again). A later node
  // may then go in the same sweep, an earlier one in the next. A node's colour depends only on
  // its earlier neighbours', so the order changes no colour.
  const auto colour_ready = [&] {
    int* const seen = seen_at.data();
    int* const colour = out.colour.data();
    int* const waits = pending.data();
    for (bool progress = true; progress;) {
      progress = false;
      std::size_t kept = 0;
      const std::size_t count = waiting.size();
      for (std::size_t k = 0; k < count; ++k) {
        const int v = waiting[k];
        if (waits[v] != 0) {
          waiting[kept++] = v;
          continue;
        }
        // A sweep is sparse (a few per cent of the waiting nodes are ready), so the cells of
        // the next ready nodes are fetched ahead.
        for (std::size_t a = k + 1, found = 0; a < count && a < k + 64 && found < 2; ++a)
          if (const int w = waiting[a]; waits[w] == 0) {
            for (int e = offsets[w]; e < offsets[w + 1]; ++e) __builtin_prefetch(cells[around[e]].data());
            ++found;
          }
        for (int e = offsets[v]; e < offsets[v + 1]; ++e)
          for (const int u : cells[around[e]]) {
            const int c = colour[u];
            seen[c + 1] = v;
            waits[u] -= c < 0;
          }
        int c = 0;
        while (seen[c + 1] == v) ++c;
        colour[v] = c;
        colours = std::max(colours, c + 1);
        progress = true;
      }
      waiting.resize(kept);
    }
  };
  colour_ready();
  if (distribution) {
    Eigen::Matrix3Xd shared(3, n);
    for (;;) {
      double left = static_cast<double>(waiting.size());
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
