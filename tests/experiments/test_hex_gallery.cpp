// The hex gallery (paper Fig. 1 / Table II): every family reaches every target shape within
// 1e-6 with an untangled hex, the shear family matches its closed form, and f falls steadily
// along the pinch family.
#include "experiments/hex_gallery.hpp"
#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "metrics/quality.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

namespace hexshape::experiments {
namespace {

TEST(HexGallery, EveryFamilyHitsEveryTableTwoShape) {
  for (const auto& family : hex_family_names()) {
    const std::vector<GalleryHex> hexes = hex_gallery(family, kTableTwoShapes);
    ASSERT_EQ(hexes.size(), kTableTwoShapes.size());
    for (const auto& h : hexes) {
      EXPECT_NEAR(h.shape, h.target, 1e-6) << family;
      EXPECT_FALSE(h.tangled) << family;
      for (double d : mesh::hex_corner_determinants(h.nodes)) EXPECT_GT(d, 0.0) << family;
      EXPECT_GT(h.parameter, 0.0);
      EXPECT_LT(h.parameter, 1.0);
      // Reported measures are those of the nodes.
      const metrics::ElementQuality q = metrics::hex_quality(h.nodes);
      EXPECT_EQ(q.shape, h.shape);
      EXPECT_EQ(q.worst_condition, h.worst_condition);
      EXPECT_EQ(q.scaled_jacobian, h.scaled_jacobian);
      EXPECT_GE(h.worst_condition, 1.0);
      EXPECT_GT(h.scaled_jacobian, 0.0);
    }
  }
}

TEST(HexGallery, ShearFamilyMatchesItsClosedForm) {
  // Shear 3 s: every corner has kappa = 3 + 9 s^2, so f = 9 / (3 + 9 s^2)^2.
  for (double s : {0.0, 0.1, 0.37, 0.8, 1.0}) {
    const double expected = 9.0 / std::pow(3.0 + 9.0 * s * s, 2);
    EXPECT_NEAR(metrics::hex_quality(distorted_cube("shear", s)).shape, expected, 1e-13) << s;
  }
}

TEST(HexGallery, PinchFamilyFallsFromCubeToDegenerate) {
  double previous = 1.0 + 1e-15;
  for (int i = 0; i <= 100; ++i) {
    const double f = metrics::hex_quality(distorted_cube("pinch", i / 100.0)).shape;
    EXPECT_LT(f, previous) << i;
    previous = f;
  }
  EXPECT_DOUBLE_EQ(metrics::hex_quality(distorted_cube("pinch", 0.0)).shape, 1.0);
  EXPECT_EQ(metrics::hex_quality(distorted_cube("pinch", 1.0)).shape, 0.0);  // the end collapses
}

TEST(HexGallery, UnreachableShapesAndUnknownFamiliesAreErrors) {
  EXPECT_THROW(hex_with_shape("shear", 0.05), InputError);  // shear reaches only f > 9/144
  EXPECT_THROW(hex_with_shape("pinch", 1.2), InputError);
  EXPECT_THROW(distorted_cube("twist", 0.5), InputError);
}

TEST(HexGallery, JsonHoldsNodesAndMeasures) {
  const nlohmann::json j = gallery_json("pinch", hex_gallery("pinch", {0.15, 0.97}));
  ASSERT_EQ(j["hexes"].size(), 2u);
  EXPECT_EQ(j["hexes"][0]["nodes"].size(), 8u);
  EXPECT_EQ(j["hexes"][0]["nodes"][0].size(), 3u);
  EXPECT_NEAR(j["hexes"][1]["shape"].get<double>(), 0.97, 1e-6);
  EXPECT_EQ(j["family"], "pinch");
}

TEST(HexGallery, CommandWritesTheGallery) {
  testing::ScratchDir dir;
  const auto run = testing::run_hexshape({"gallery", "--out", (dir / "g").string(), "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json g = nlohmann::json::parse(testing::read_text(dir / "g" / "hex-gallery.json"));
  ASSERT_EQ(g["hexes"].size(), kTableTwoShapes.size());
  for (std::size_t i = 0; i < kTableTwoShapes.size(); ++i)
    EXPECT_NEAR(g["hexes"][i]["shape"].get<double>(), kTableTwoShapes[i], 1e-6);
  const auto bad = testing::run_hexshape({"gallery", "--out", (dir / "h").string(), "--family", "twist"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--family"), std::string::npos);
}

}  // namespace
}  // namespace hexshape::experiments
