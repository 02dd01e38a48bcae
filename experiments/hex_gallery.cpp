#include "experiments/hex_gallery.hpp"

#include "experiments/file_name.hpp"
#include "mesh/atomic_file.hpp"
#include "mesh/error.hpp"
#include "metrics/quality.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace hexshape::experiments {
namespace {

Eigen::Matrix<double, 3, 8> unit_cube() {
  Eigen::Matrix<double, 3, 8> x;
  x << 0, 1, 1, 0, 0, 1, 1, 0,  //
      0, 0, 1, 1, 0, 0, 1, 1,   //
      0, 0, 0, 0, 1, 1, 1, 1;
  return x;
}

// VTK order: the x = 1 face is nodes 1, 2, 5, 6; the top face 4..7.
constexpr int kRightFace[] = {1, 2, 5, 6};
constexpr int kTopFace[] = {4, 5, 6, 7};

void pinch(Eigen::Matrix<double, 3, 8>& x, double s) {
  for (int v : kRightFace) {
    x(1, v) = 0.5 + (1.0 - s) * (x(1, v) - 0.5);
    x(2, v) = 0.5 + (1.0 - s) * (x(2, v) - 0.5);
  }
}

}  // namespace

std::vector<std::string> hex_family_names() { return {"pinch", "shear-pinch", "shear"}; }

Eigen::Matrix<double, 3, 8> distorted_cube(const std::string& family, double s) {
  Eigen::Matrix<double, 3, 8> x = unit_cube();
  if (family == "pinch") {
    pinch(x, s);
  } else if (family == "shear-pinch") {
    pinch(x, s);
    for (int v : kTopFace) x(0, v) += 0.8 * s;
    for (int v : kRightFace) x(2, v) -= 0.3 * s;
  } else if (family == "shear") {
    for (int v : kTopFace) x(0, v) += 3.0 * s;
  } else {
    throw InputError("unknown hex family '" + family + "' (known: pinch, shear-pinch, shear)");
  }
  return x;
}

GalleryHex hex_with_shape(const std::string& family, double target, double tolerance) {
  auto shape_at = [&](double s) { return metrics::hex_quality(distorted_cube(family, s)).shape; };
  const double f_end = shape_at(1.0);
  char text[64];
  std::snprintf(text, sizeof text, "%g", target);
  if (!(target > f_end && target <= 1.0))
    throw InputError("hex gallery: shape " + std::string(text) + " is outside what the '" + family +
                     "' family reaches (" + std::to_string(f_end) + ", 1]");
  // f(0) = 1 >= target > f(1): keep the bracket [lo, hi] with f(lo) >= target > f(hi).
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 200 && hi - lo > 1e-16; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double f = shape_at(mid);
    if (f >= target) lo = mid;
    else hi = mid;
    if (std::abs(f - target) <= tolerance) {
      lo = hi = mid;
      break;
    }
  }
  GalleryHex h;
  h.target = target;
  h.parameter = lo;
  h.nodes = distorted_cube(family, lo);
  const metrics::ElementQuality q = metrics::hex_quality(h.nodes);
  h.shape = q.shape;
  h.worst_condition = q.worst_condition;
  h.scaled_jacobian = q.scaled_jacobian;
  h.tangled = q.tangled;
  return h;
}

std::vector<GalleryHex> hex_gallery(const std::string& family, const std::vector<double>& targets) {
  std::vector<GalleryHex> hexes;
  for (double t : targets) hexes.push_back(hex_with_shape(family, t));
  return hexes;
}

nlohmann::json gallery_json(const std::string& family, const std::vector<GalleryHex>& hexes) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& h : hexes) {
    nlohmann::json nodes = nlohmann::json::array();
    for (int k = 0; k < 8; ++k) nodes.push_back({h.nodes(0, k), h.nodes(1, k), h.nodes(2, k)});
    list.push_back({{"target", h.target},
                    {"parameter", h.parameter},
                    {"shape", h.shape},
                    {"worst_condition", h.worst_condition},
                    {"scaled_jacobian", h.scaled_jacobian},
                    {"tangled", h.tangled},
                    {"nodes", nodes}});
  }
  return {{"type", "hex-gallery"},
          {"family", family},
          {"formula", "f = 8 / sum_k (kappa(A_k)/3)^2; worst_condition = max_k kappa(A_k)/3; "
                      "scaled_jacobian = min_k det(A_k) / (|e1| |e2| |e3|)"},
          {"node_order", "VTK hexahedron: 0-3 bottom, 4-7 top"},
          {"hexes", list}};
}

std::vector<std::filesystem::path> write_gallery(const nlohmann::json& gallery, const std::filesystem::path& dir,
                                                 const std::string& name) {
  const auto json_path = file_in(dir, name + ".json", "name"), csv_path = file_in(dir, name + ".csv", "name");
  mesh::write_file_atomically(json_path, gallery.dump(2) + "\n");
  std::ostringstream csv;
  csv << "target,parameter,shape,worst_condition,scaled_jacobian,tangled\n";
  char line[200];
  for (const auto& h : gallery.at("hexes")) {
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,%.17g,%d\n", h["target"].get<double>(),
                  h["parameter"].get<double>(), h["shape"].get<double>(), h["worst_condition"].get<double>(),
                  h["scaled_jacobian"].get<double>(), h["tangled"].get<bool>() ? 1 : 0);
    csv << line;
  }
  mesh::write_file_atomically(csv_path, csv.str());
  return {json_path, csv_path};
}

}  // namespace hexshape::experiments
