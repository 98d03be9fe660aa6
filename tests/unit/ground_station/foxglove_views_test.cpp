// The Foxglove views: the Grid assembled from map tiles, the certificate only when it verifies,
// the scene's entities.
#include "foxglove_views.hpp"

#include <gtest/gtest.h>
#include <websocketpp/base64/base64.hpp>

#include <cmath>
#include <cstring>

#include "codec.hpp"

namespace saegt::gs {
namespace {

msg::TraversabilityMap tile(std::uint32_t nx, std::uint32_t ny, std::uint32_t ix0,
                            std::uint32_t tnx, std::uint16_t q) {
  msg::TraversabilityMap t;
  t.agent_id("scout");
  t.grid().origin_x(-1.0);
  t.grid().origin_y(2.0);
  t.grid().resolution(0.5);
  t.grid().nx(nx);
  t.grid().ny(ny);
  t.tile_ix0(ix0);
  t.tile_iy0(0);
  t.tile_nx(tnx);
  t.tile_ny(ny);
  t.value_offset(10.0);
  t.value_scale(0.5);
  const std::size_t n = static_cast<std::size_t>(tnx) * ny;
  t.mean(std::vector<std::uint16_t>(n, q));
  t.lower(std::vector<std::uint16_t>(n, static_cast<std::uint16_t>(q - 1)));
  t.upper(std::vector<std::uint16_t>(n, 65535));  // unbounded: NaN
  return t;
}

float field(const std::string& data, std::size_t cell, int offset) {
  float v;
  std::memcpy(&v, data.data() + cell * 16 + static_cast<std::size_t>(offset), 4);
  return v;
}

TEST(FoxgloveViews, GridAssemblesTilesWithFourFloatFields) {
  MissionView view;
  EXPECT_FALSE(view.grid_json(0).has_value());
  ASSERT_TRUE(view.add(tile(4, 2, 0, 2, 4)));  // left half
  auto g = view.grid_json(1500000000ull);
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ((*g)["column_count"], 4);
  EXPECT_EQ((*g)["cell_stride"], 16);
  EXPECT_EQ((*g)["row_stride"], 64);
  EXPECT_EQ((*g)["timestamp"]["sec"], 1);
  EXPECT_EQ((*g)["timestamp"]["nsec"], 500000000);
  EXPECT_DOUBLE_EQ((*g)["pose"]["position"]["x"].get<double>(), -1.0);
  EXPECT_DOUBLE_EQ((*g)["cell_size"]["x"].get<double>(), 0.5);
  std::string data = websocketpp::base64_decode((*g)["data"].get<std::string>());
  ASSERT_EQ(data.size(), 8u * 16u);
  EXPECT_FLOAT_EQ(field(data, 0, 0), 12.0f);   // mean = 10 + 0.5 * 4
  EXPECT_FLOAT_EQ(field(data, 0, 4), 11.5f);   // lower
  EXPECT_TRUE(std::isnan(field(data, 0, 8)));  // upper unbounded
  EXPECT_FLOAT_EQ(field(data, 0, 12), 0.0f);   // not certified
  EXPECT_TRUE(std::isnan(field(data, 2, 0)));  // right half unknown so far
  ASSERT_TRUE(view.add(tile(4, 2, 2, 2, 8)));
  data = websocketpp::base64_decode(view.grid_json(0)->at("data").get<std::string>());
  EXPECT_FLOAT_EQ(field(data, 7, 0), 14.0f);
  // A tile that does not fit its grid is refused and counted.
  EXPECT_FALSE(view.add(tile(4, 2, 3, 2, 8)));
  EXPECT_EQ(view.bad_tiles, 1);
}

TEST(FoxgloveViews, OnlyVerifiedCertificatesAreDrawn) {
  // A well-formed certificate on an 8 x 8 grid whose polygon (the whole grid) no disc covers.
  core::GridParams gp;
  gp.nx = gp.ny = 8;
  gp.resolution = 1.0;
  std::vector<std::uint8_t> safe(64, 0), discs(64, 0);
  for (int k : {18, 19, 26, 27}) safe[static_cast<std::size_t>(k)] = 1;
  msg::SafeRegion forged;
  forged.grid(transport::to_msg(gp));
  forged.beta(9.0);
  forged.lipschitz(1.0);
  forged.h(0.3);
  forged.safe_runs(transport::encode_runs(safe));
  forged.disc_runs(transport::encode_runs(discs));
  forged.radius_quantum_m(0.001);
  MissionView view;
  std::string why;
  forged.agent_id("scout");
  forged.header().mission_id("m/seed=1");
  msg::PolygonWithHoles whole;
  for (auto [x, y] : {std::pair{0.0, 0.0}, {8.0, 0.0}, {8.0, 8.0}, {0.0, 8.0}}) {
    msg::Point2 p;
    p.x(x);
    p.y(y);
    whole.outer().points().push_back(p);
  }
  forged.polygons({whole});
  transport::seal(forged);
  EXPECT_FALSE(view.add(forged, why));
  // Refused by verification (the encoding is fine): the polygon leaves the certified discs.
  EXPECT_NE(why.find("outside the union of the certified discs"), std::string::npos) << why;
  EXPECT_EQ(view.refused_certificates, 1);
  const auto scene = view.scene_json(0);
  ASSERT_EQ(scene["entities"].size(), 1u);  // only the (empty) certified entity
  EXPECT_TRUE(scene["entities"][0]["lines"].empty());
  // Bad CRC: refused as well.
  msg::SafeRegion corrupt = forged;
  corrupt.crc32(corrupt.crc32() + 1);
  EXPECT_FALSE(view.add(corrupt, why));
  EXPECT_NE(why.find("crc32"), std::string::npos) << why;
}

TEST(FoxgloveViews, SceneHasFootprintsPathsAndFrontier) {
  MissionView view(0.5);
  msg::AgentState s;
  s.agent_id("rover");
  s.x(1.0);
  s.y(2.0);
  view.add(s);
  msg::RoverPlan plan;
  plan.agent_id("rover");
  for (double x : {1.0, 2.0, 3.0}) {
    msg::Point2 p;
    p.x(x);
    p.y(2.0);
    plan.path().push_back(p);
  }
  view.add(plan);
  ASSERT_TRUE(view.add(tile(4, 2, 0, 4, 1)));
  msg::Frontier f;
  f.agent_id("scout");
  f.cells({1, 6, 1000});  // 1000 is outside the grid: skipped
  view.add(f);
  const auto scene = view.scene_json(0);
  std::map<std::string, nlohmann::json> by_id;
  for (const auto& e : scene["entities"]) by_id[e["id"]] = e;
  ASSERT_TRUE(by_id.count("footprint/rover"));
  const auto& circle = by_id["footprint/rover"]["lines"][0];
  EXPECT_EQ(circle["type"], 1);  // LINE_LOOP
  EXPECT_NEAR(circle["points"][0]["x"].get<double>(), 1.5, 1e-12);
  ASSERT_TRUE(by_id.count("path/rover"));
  EXPECT_EQ(by_id["path/rover"]["lines"][0]["points"].size(), 3u);
  ASSERT_TRUE(by_id.count("frontier"));
  EXPECT_EQ(by_id["frontier"]["cubes"].size(), 2u);
  EXPECT_NEAR(by_id["frontier"]["cubes"][1]["pose"]["position"]["x"].get<double>(),
              -1.0 + 2.5 * 0.5, 1e-12);
  // The advertised JSON schemas parse and name their types.
  EXPECT_EQ(nlohmann::json::parse(grid_json_schema())["title"], "foxglove.Grid");
  EXPECT_EQ(nlohmann::json::parse(scene_update_json_schema())["title"], "foxglove.SceneUpdate");
}

}  // namespace
}  // namespace saegt::gs
