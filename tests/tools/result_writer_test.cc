// ToInputPixels (tools/result_writer.h): results found on a scaled-down working image are
// written in the input image's pixels, every coordinate and pixel length of the document.
#include "tools/result_writer.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace gestalt {
namespace {

// Working pixels per input pixel: the input is twice as wide and four times as high.
constexpr double kSx = 0.5, kSy = 0.25;
// Pixel centres: working x = 0 covers input x in [-0.5, 1.5], centre 0.5.
double InX(double x) { return (x + 0.5) / kSx - 0.5; }
double InY(double y) { return (y + 0.5) / kSy - 0.5; }
// Lengths: divided by the mean scale.
double InLength(double l) { return l / ((kSx + kSy) / 2); }

TEST(ToInputPixels, MapsEveryPointAndLengthAndLeavesTheRest) {
  const nlohmann::json point = {10, 20};
  const nlohmann::json ellipse = {10, 20, 6, 3, 30};
  nlohmann::json doc = {
      {"width", 1280},
      {"shapes",
       {{{"type", "cube"},
         {"score", 5.0},
         {"outline", {point, point}},
         {"vertices", {point}},
         {"hidden_vertex", point}},
        {{"type", "cone"}, {"apex", point}, {"outline", {point}}}}},
      {"gestalts",
       {{"lines", {{10, 20, 30, 40}}},
        {"junctions", {{{"point", point}, {"gap", 3}, {"arms", {{1, 0}, {0, 1}}}, {"acc", 0.1}}}},
        {"apexes", {{{"point", point}, {"gap", 3}}}},
        {"e_junctions", {{{"point", point}, {"gap", {3, 6}}}}},
        {"arcs", {{10, 20, 6, 45, 90}}},
        {"ellipses", {ellipse}},
        {"stage_ellipses", {ellipse}},
        {"cap_ellipses", {ellipse}},
        {"closures", {{{"vertices", {point}}, {"sig", 7.0}}}},
        {"rectangles", {{{"vertices", {point}}}}},
        {"flaps", {{{"vertices", {point}}, {"mean_gap", 3}}}},
        {"cubes", {{{"vertices", {point}}, {"hidden_vertex", point}}}},
        {"cylinders", {{{"caps", {ellipse, nullptr}}}}},
        {"cones", {{{"apex", point}, {"base", ellipse}}}},
        {"ext_ellipses", {{{"attached", {{{"far_point", point}}}}}}}}},
      {"summary", {{"low_level", {{"edgel_noise_px", 0.2}}}}}};
  ToInputPixels(doc, kSx, kSy);

  const auto expect_point = [](const nlohmann::json& p) {
    EXPECT_DOUBLE_EQ(p[0].get<double>(), InX(10)) << p.dump();
    EXPECT_DOUBLE_EQ(p[1].get<double>(), InY(20)) << p.dump();
  };
  const auto expect_ellipse = [&](const nlohmann::json& e) {
    expect_point(e);
    EXPECT_DOUBLE_EQ(e[2].get<double>(), InLength(6)) << e.dump();
    EXPECT_DOUBLE_EQ(e[3].get<double>(), InLength(3)) << e.dump();
    EXPECT_EQ(e[4], 30) << e.dump();  // angles stay
  };
  const nlohmann::json& cube = doc["shapes"][0];
  for (const auto& p : cube["outline"]) expect_point(p);
  expect_point(cube["vertices"][0]);
  expect_point(cube["hidden_vertex"]);
  EXPECT_EQ(cube["score"], 5.0);
  expect_point(doc["shapes"][1]["apex"]);
  expect_point(doc["shapes"][1]["outline"][0]);

  const nlohmann::json& g = doc["gestalts"];
  EXPECT_DOUBLE_EQ(g["lines"][0][2].get<double>(), InX(30));
  EXPECT_DOUBLE_EQ(g["lines"][0][3].get<double>(), InY(40));
  expect_point(g["lines"][0]);
  const nlohmann::json& j = g["junctions"][0];
  expect_point(j["point"]);
  EXPECT_DOUBLE_EQ(j["gap"].get<double>(), InLength(3));
  EXPECT_EQ(j["arms"], nlohmann::json({{1, 0}, {0, 1}}));  // directions stay
  EXPECT_EQ(j["acc"], 0.1);
  expect_point(g["apexes"][0]["point"]);
  EXPECT_DOUBLE_EQ(g["apexes"][0]["gap"].get<double>(), InLength(3));
  expect_point(g["e_junctions"][0]["point"]);
  EXPECT_DOUBLE_EQ(g["e_junctions"][0]["gap"][1].get<double>(), InLength(6));
  expect_point(g["arcs"][0]);
  EXPECT_DOUBLE_EQ(g["arcs"][0][2].get<double>(), InLength(6));
  EXPECT_EQ(g["arcs"][0][3], 45);
  EXPECT_EQ(g["arcs"][0][4], 90);
  for (const char* key : {"ellipses", "stage_ellipses", "cap_ellipses"}) {
    SCOPED_TRACE(key);
    expect_ellipse(g[key][0]);
  }
  for (const char* key : {"closures", "rectangles", "flaps", "cubes"}) {
    SCOPED_TRACE(key);
    expect_point(g[key][0]["vertices"][0]);
  }
  EXPECT_EQ(g["closures"][0]["sig"], 7.0);
  EXPECT_DOUBLE_EQ(g["flaps"][0]["mean_gap"].get<double>(), InLength(3));
  expect_point(g["cubes"][0]["hidden_vertex"]);
  expect_ellipse(g["cylinders"][0]["caps"][0]);
  EXPECT_TRUE(g["cylinders"][0]["caps"][1].is_null());
  expect_point(g["cones"][0]["apex"]);
  expect_ellipse(g["cones"][0]["base"]);
  expect_point(g["ext_ellipses"][0]["attached"][0]["far_point"]);
  // The summary describes the working image.
  EXPECT_EQ(doc["summary"]["low_level"]["edgel_noise_px"], 0.2);
  EXPECT_EQ(doc["width"], 1280);
}

}  // namespace
}  // namespace gestalt
