#pragma once
// The gradient at each free node from the per-corner gradients its cells wrote first:
// g_i = scale * sum over e in [offsets[i], offsets[i+1]) of cell_grad[3 gather[e] .. 3 gather[e] + 2].
// One pass per node, so the element loop needs no atomics.
#include <vector>

namespace hexshape::optimizers {

inline void gather_node_gradients(const std::vector<int>& offsets, const std::vector<int>& gather, const double* cell_grad,
                                  double scale, int threads, bool parallel, double* g) {
  const int nodes = static_cast<int>(offsets.size()) - 1;
  // Raw pointers, so the writes to g are not taken to change the vectors' storage.
  const int* __restrict off = offsets.data();
  const int* __restrict at = gather.data();
#pragma omp parallel for schedule(static) num_threads(threads) if (parallel)
  for (int i = 0; i < nodes; ++i) {
    double gx = 0, gy = 0, gz = 0;
    for (int e = off[i]; e < off[i + 1]; ++e) {
      const double* ge = cell_grad + 3 * at[e];
      gx += ge[0];
      gy += ge[1];
      gz += ge[2];
    }
    g[3 * i] = gx * scale;
    g[3 * i + 1] = gy * scale;
    g[3 * i + 2] = gz * scale;
  }
}

}  // namespace hexshape::optimizers
