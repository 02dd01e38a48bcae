#include "optimizers/node_neighbourhood.hpp"

#include "optimizers/cell_coordinates.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>

namespace hexshape::optimizers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Below this many cells the scan for bad cells runs on one thread.
constexpr int kParallelCells = 2048;

template <int K>
class CellNeighbourhood final : public NodeNeighbourhood {
 public:
  CellNeighbourhood(const std::vector<std::array<int, K>>& cells, const mesh::Topology<K>& topology,
                    const Eigen::Matrix3Xd& points, const mesh::FreeNodes& free, const NodeMap& node_map,
                    const std::vector<int>& active_cells, const std::vector<int>& around_offsets,
                    const std::vector<int>& around, const CellMeasure& measure, int threads)
      : cells_(cells), topology_(topology), points_(points), free_(free), node_map_(node_map), active_(active_cells),
        around_offsets_(around_offsets), around_(around), measure_(measure), threads_(threads) {}

  std::span<const int> edge_neighbors(int i) const override {
    const int v = free_.nodes[i];
    return {topology_.edge_neighbors.data() + topology_.edge_offsets[v],
            static_cast<std::size_t>(topology_.edge_offsets[v + 1] - topology_.edge_offsets[v])};
  }

  std::span<const int> cell_nodes(int cell) const override { return {cells_[cell].data(), K}; }

  Eigen::Vector3d position(int node, const double* x) const override {
    const int i = free_.index[node];
    return i >= 0 ? node_map_.position(i, x) : Eigen::Vector3d(points_.col(node));
  }

  double worst_condition_around(int i, const double* x) const override {
    double worst = 0.0;
    alignas(64) double xc[3 * K];
    for (int a = around_offsets_[i]; a < around_offsets_[i + 1]; ++a) {
      const int slot = around_[a] / K;
      gather_at(active_[slot], x, xc);
      const double c = measure_.condition(slot, xc);
      if (!(c < kInf)) return kInf;
      worst = std::max(worst, c);
    }
    return worst;
  }

  double local_value(int i, const double* x, metrics::Power power) const override {
    double sum = 0.0;
    alignas(64) double xc[3 * K];
    for (int a = around_offsets_[i]; a < around_offsets_[i + 1]; ++a) {
      const int slot = around_[a] / K;
      gather_at(active_[slot], x, xc);
      const double c = measure_.contribution(slot, xc, power);
      if (!(c < kInf)) return kInf;
      sum += c;
    }
    return sum;
  }

  std::vector<double> cell_conditions(const double* x) const override {
    const int n = static_cast<int>(active_.size());
    std::vector<double> conditions(n);
#pragma omp parallel for schedule(static) num_threads(threads_) if (n >= kParallelCells)
    for (int s = 0; s < n; ++s) conditions[s] = cell_condition(s, x);
    return conditions;
  }

  double cell_condition(int slot, const double* x) const override {
    alignas(64) double xc[3 * K];
    gather_at(active_[slot], x, xc);
    return measure_.condition(slot, xc);
  }

  void slots_around(int i, std::vector<int>& slots) const override {
    slots.clear();
    for (int a = around_offsets_[i]; a < around_offsets_[i + 1]; ++a) slots.push_back(around_[a] / K);
  }

  std::vector<int> free_nodes_of_cells_above(const std::vector<double>& conditions, double threshold) const override {
    const int n = static_cast<int>(active_.size());
    std::vector<std::uint8_t> marked(free_.size(), 0);
    for (int s = 0; s < n; ++s)
      if (!(conditions[s] < threshold))
        for (int v : cells_[active_[s]])
          if (free_.index[v] >= 0) marked[free_.index[v]] = 1;
    std::vector<int> nodes;
    for (int i = 0; i < free_.size(); ++i)
      if (marked[i]) nodes.push_back(i);
    return nodes;
  }

 private:
  void gather_at(int cell, const double* x, double* xc) const {
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d p = position(cells_[cell][k], x);
      for (int d = 0; d < 3; ++d) xc[at<K>(k, d)] = p[d];
    }
  }

  const std::vector<std::array<int, K>>& cells_;
  const mesh::Topology<K>& topology_;
  const Eigen::Matrix3Xd& points_;
  const mesh::FreeNodes& free_;
  const NodeMap& node_map_;
  const std::vector<int>& active_;
  const std::vector<int>& around_offsets_;
  const std::vector<int>& around_;
  const CellMeasure& measure_;
  int threads_;
};

}  // namespace

Eigen::Vector3d NodeNeighbourhood::neighbour_centroid(int i, const double* x) const {
  const std::span<const int> neighbors = edge_neighbors(i);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int v : neighbors) sum += position(v, x);
  return sum / static_cast<double>(neighbors.size());
}

template <int K>
std::unique_ptr<NodeNeighbourhood> make_node_neighbourhood(
    const std::vector<std::array<int, K>>& cells, const mesh::Topology<K>& topology, const Eigen::Matrix3Xd& points,
    const mesh::FreeNodes& free, const NodeMap& node_map, const std::vector<int>& active_cells,
    const std::vector<int>& around_offsets, const std::vector<int>& around, const CellMeasure& measure, int threads) {
  return std::make_unique<CellNeighbourhood<K>>(cells, topology, points, free, node_map, active_cells, around_offsets,
                                                around, measure, threads);
}

template std::unique_ptr<NodeNeighbourhood> make_node_neighbourhood<8>(
    const std::vector<std::array<int, 8>>&, const mesh::Topology<8>&, const Eigen::Matrix3Xd&, const mesh::FreeNodes&,
    const NodeMap&, const std::vector<int>&, const std::vector<int>&, const std::vector<int>&, const CellMeasure&, int);
template std::unique_ptr<NodeNeighbourhood> make_node_neighbourhood<4>(
    const std::vector<std::array<int, 4>>&, const mesh::Topology<4>&, const Eigen::Matrix3Xd&, const mesh::FreeNodes&,
    const NodeMap&, const std::vector<int>&, const std::vector<int>&, const std::vector<int>&, const CellMeasure&, int);

}  // namespace hexshape::optimizers
