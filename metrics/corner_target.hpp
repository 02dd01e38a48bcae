#pragma once
// Target matrices (Knupp's target-matrix paradigm, as in Mesquite's TMP): a corner's Jacobian A
// (its edge vectors as columns) is measured as T = A W^-1 against a target W, so a metric's mu(T)
// is minimal where A has W's shape (any size, any rotation: every metric here is invariant under
// rotations and, except for scale-dependent user metrics, under scale).
//
//   ideal:   W = I: the paper's T = A, every corner wants to be a cube corner.
//   initial: W_k = J_c E_k / det(J_c)^(1/3) for corner k of a cell, where J_c is the Jacobian of
//            the cell's trilinear (bilinear) map at its centre in the mesh the shape stage starts
//            from and E_k the corner matrix of the unit cube (square) at corner k. A cell that is
//            an affine image of the cube (a box, a stretched boundary-layer cell, a sheared
//            parallelepiped) has T = I at every corner: it is already optimal. What is penalized is
//            the corners' departure from the cell's own mean shape - the distortion - not its
//            stretch. (Each corner's own matrix would make every input optimal: F would start at
//            its minimum and nothing would move.) Normalizing det W to 1 keeps T on the scale of A.
//            A cell whose centre Jacobian has det <= 0 (only a tangled or degenerate cell; after
//            untangling no cell that moves has one) gets the ideal target.
//
// The storage is W^-1 per corner: 8 x 9 doubles per hex (576 bytes), 4 x 4 per quad.
#include "metrics/corner_algebra.hpp"

#include <Eigen/Core>

#include <string>

namespace hexshape::metrics {

enum class TargetKind { kIdeal, kInitial };
std::string to_string(TargetKind t);
TargetKind parse_target_kind(const std::string& text);  // "ideal" | "initial"; InputError otherwise

// W_k^-1 of the eight corners of a hex in lanes: inverse[m][j][k] = (W_k^-1)(m, j).
struct HexTarget {
  Lanes inverse[3][3];
};

// W_k^-1 of the four corners of a quad, in the quad's own plane frame at the start (the frame
// ElementObjective measures quad corners in).
struct QuadTarget {
  Eigen::Matrix2d inverse[4];
};

// The identity target (W = I at every corner): the ideal.
HexTarget identity_hex_target();
QuadTarget identity_quad_target();

// The `initial` targets of one cell from its coordinates: a hex in structure-of-arrays order
// (x[8 d + k]), a quad node by node (x[3 k + d]).
HexTarget initial_hex_target_soa(const double* x);
QuadTarget initial_quad_target(const double* x);

}  // namespace hexshape::metrics
