#pragma once
// Hexes of prescribed shape quality, for a gallery like the paper's Figure 1 / Table II: a unit
// cube distorted along a one-parameter family x(s), s in [0, 1), with the parameter solved by
// bisection so that the element shape (paper, Section 2)
//   f = 8 / sum_k (kappa(A_k)/3)^2,  kappa = |A| |A^-1| (Frobenius), A_k the Table I corner matrices,
// equals each target. Families (all with f = 1 at s = 0 and f -> 0 as s -> 1):
//   pinch        the x = 1 face shrunk about its centre by (1 - s), like the paper's worst hex
//                ("badly pinched off on the right end");
//   shear-pinch  the same pinch with the top face also slid by 0.8 s along x and the whole
//                x = 1 face dropped by 0.3 s in z (a less symmetric distortion);
//   shear        the top face slid by 3 s along x (f = 9 / (3 + 9 s^2)^2, a closed form for tests;
//                f -> 9/144 at s = 1, so targets must exceed 0.0625).
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace hexshape::experiments {

// The shapes of Table II, used here as targets (inputs to the construction).
inline const std::vector<double> kTableTwoShapes = {0.15, 0.31, 0.40, 0.51, 0.61, 0.70, 0.82, 0.90, 0.97};

std::vector<std::string> hex_family_names();
// The family's hex at parameter s in [0, 1]; throws InputError for an unknown family.
Eigen::Matrix<double, 3, 8> distorted_cube(const std::string& family, double s);

struct GalleryHex {
  double target = 0;
  double parameter = 0;  // s
  Eigen::Matrix<double, 3, 8> nodes;
  double shape = 0;            // f
  double worst_condition = 0;  // max_k kappa_k / 3
  double scaled_jacobian = 0;  // min_k det A_k / (|e1| |e2| |e3|)
  bool tangled = false;
};

// Bisection on s until f(s) is within `tolerance` of the target (or s is resolved to machine
// precision). Throws InputError when the target is outside (f(1), 1].
GalleryHex hex_with_shape(const std::string& family, double target, double tolerance = 1e-12);
std::vector<GalleryHex> hex_gallery(const std::string& family, const std::vector<double>& targets);

// {"type": "hex-gallery", "family", "formula", "hexes": [{target, parameter, shape,
//  worst_condition, scaled_jacobian, tangled, nodes [[x, y, z] x 8] (VTK order)}]}
nlohmann::json gallery_json(const std::string& family, const std::vector<GalleryHex>& hexes);
// Writes <dir>/<name>.json and <dir>/<name>.csv (one row per hex) atomically.
std::vector<std::filesystem::path> write_gallery(const nlohmann::json& gallery, const std::filesystem::path& dir,
                                                 const std::string& name = "hex-gallery");

}  // namespace hexshape::experiments
