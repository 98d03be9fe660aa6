// DEM terrain: GeoTIFFs written here through GDAL, read back by load_terrain_dem, checked
// against slopes and roughness computed independently (closed forms on planes).
#include <cpl_conv.h>
#include <gdal.h>
#include <gtest/gtest.h>
#include <ogr_srs_api.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "saegt/core/error.hpp"
#include "saegt/sim/terrain.hpp"

namespace saegt::sim {
namespace {

namespace fs = std::filesystem;
using core::Vec2;

constexpr double kPi = 3.14159265358979323846;

struct Tiff {
  int w = 8, h = 6;
  double x0 = 500000.0, y0 = 4000000.0;  // top-left corner (DEM metres)
  double px = 0.5, py = 0.5;             // pixel width, height
  double rotation = 0.0;
  std::string srs = "+proj=utm +zone=33 +datum=WGS84 +units=m +no_defs";
  std::optional<double> nodata;
};

// Writes a one-band Float64 GeoTIFF with z(col, row) (row 0 the north row).
template <typename Z>
std::string write_tiff(const std::string& name, const Tiff& t, Z&& z) {
  GDALAllRegister();
  const fs::path dir = fs::temp_directory_path() / "saegt_dem_test";
  fs::create_directories(dir);
  const std::string file = (dir / name).string();
  GDALDatasetH ds =
      GDALCreate(GDALGetDriverByName("GTiff"), file.c_str(), t.w, t.h, 1, GDT_Float64, nullptr);
  double gt[6] = {t.x0, t.px, t.rotation, t.y0, 0.0, -t.py};
  GDALSetGeoTransform(ds, gt);
  if (!t.srs.empty()) {
    OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
    OSRImportFromProj4(srs, t.srs.c_str());
    GDALSetSpatialRef(ds, srs);
    OSRDestroySpatialReference(srs);
  }
  std::vector<double> v(static_cast<std::size_t>(t.w) * t.h);
  for (int r = 0; r < t.h; ++r) {
    for (int c = 0; c < t.w; ++c) v[static_cast<std::size_t>(r) * t.w + c] = z(c, r);
  }
  GDALRasterBandH b = GDALGetRasterBand(ds, 1);
  if (t.nodata) GDALSetRasterNoDataValue(b, *t.nodata);
  EXPECT_EQ(GDALRasterIO(b, GF_Write, 0, 0, t.w, t.h, v.data(), t.w, t.h, GDT_Float64, 0, 0),
            CE_None);
  GDALClose(ds);
  return file;
}

DemSource source(const std::string& file) {
  DemSource s;
  s.file = file;
  s.traversability.max_gradient = 1e9;  // no cap unless a test sets one
  return s;
}

// The centre of pixel (col, row) in the map frame (its (0, 0) the DEM's south-west corner).
Vec2 centre(const Tiff& t, int col, int row) {
  return {(col + 0.5) * t.px, (t.h - 1 - row + 0.5) * t.py};
}

// On a plane z = a x + b y, Horn's slope is atan(|(a, b)|) and the range of a 3x3 window is twice
// the diagonal step, 2 (|a| + |b|) times the pixel side, at every pixel off the edge (GDAL
// computes both in single precision: 0.05 in f is 2e-3 degrees or 2.5e-5 m).
TEST(Dem, APlaneGivesItsSlopeAndRoughnessExactly) {
  const Tiff t;
  const double a = 0.1, b = -0.05;  // rise per metre east and north
  const std::string file = write_tiff("plane.tif", t, [&](int c, int r) {
    return 100.0 + a * (c + 0.5) * t.px + b * (t.h - 1 - r + 0.5) * t.py;
  });
  DemSource s = source(file);
  s.traversability = {1500.0, 25.0, 2000.0, 0.0, 0.0, 1e9};
  const auto f = load_terrain_dem(s);
  const double slope_deg = std::atan(std::hypot(a, b)) * 180.0 / kPi;
  const double roughness = 2.0 * (std::abs(a) + std::abs(b)) * t.px;
  const double expected = 1500.0 - 25.0 * slope_deg - 2000.0 * roughness;
  for (int r = 1; r + 1 < t.h; ++r) {
    for (int c = 1; c + 1 < t.w; ++c) {
      EXPECT_NEAR(f->value(centre(t, c, r)), expected, 0.05) << c << ", " << r;
    }
  }
  // The domain: 8 x 6 pixels of 0.5 m from the map origin.
  EXPECT_NEAR(f->domain().max.x, 4.0, 1e-12);
  EXPECT_NEAR(f->domain().max.y, 3.0, 1e-12);
}

// Rows: GDAL's first row is the north one; the field's y grows northwards. An origin moves the
// map frame within the DEM's coordinates.
TEST(Dem, GeoreferencingPutsEveryPixelWhereTheGeotransformSays) {
  Tiff t;
  t.w = 4;
  t.h = 3;
  // z grows to the north only in the middle row's north neighbour: a field that tells rows apart.
  const std::string file =
      write_tiff("rows.tif", t, [&](int, int r) { return r == 0 ? 1.0 : 0.0; });
  DemSource s = source(file);
  s.traversability = {1500.0, 0.0, 100.0, 0.0, 0.0, 1e9};
  const auto f = load_terrain_dem(s);
  // Roughness 0 in row 2 (the south row), 1 m in row 1 (its window spans rows 0 to 2), 2 m in
  // row 0: the row beyond the north edge is extrapolated, 2 z(row 0) - z(row 1) = 2.
  EXPECT_NEAR(f->value(centre(t, 1, 2)), 1500.0, 1e-9);
  EXPECT_NEAR(f->value(centre(t, 1, 1)), 1400.0, 1e-9);
  EXPECT_NEAR(f->value(centre(t, 1, 0)), 1300.0, 1e-9);
  // The map's (0, 0) at the DEM point (x0 + 1, south edge + 0.5): everything moves by (-1, -0.5).
  s.origin = Vec2{t.x0 + 1.0, t.y0 - t.h * t.py + 0.5};
  const auto g = load_terrain_dem(s);
  EXPECT_NEAR(g->domain().min.x, -1.0, 1e-9);
  EXPECT_NEAR(g->domain().min.y, -0.5, 1e-9);
  const Vec2 p = centre(t, 1, 2);
  EXPECT_NEAR(g->value({p.x - 1.0, p.y - 0.5}), 1500.0, 1e-9);
}

// No elevation: the pixel and its 8 neighbours (whose slope needs it) get `nodata`.
TEST(Dem, NodataAndItsNeighboursAreUntraversable) {
  Tiff t;
  t.nodata = -32767.0;
  const std::string file =
      write_tiff("hole.tif", t, [&](int c, int r) { return c == 4 && r == 2 ? -32767.0 : 50.0; });
  DemSource s = source(file);
  s.traversability = {1500.0, 25.0, 2000.0, 0.0, 10.0, 1e9};
  const auto f = load_terrain_dem(s);
  for (int r = 0; r < t.h; ++r) {
    for (int c = 0; c < t.w; ++c) {
      const bool near_hole = std::abs(c - 4) <= 1 && std::abs(r - 2) <= 1;
      EXPECT_NEAR(f->value(centre(t, c, r)), near_hole ? 10.0 : 1500.0, 1e-9) << c << ", " << r;
    }
  }
}

// The gradient cap only lowers f, and bounds the field's Lipschitz constant by sqrt 2 times it;
// without the cap, a noisy DEM's bound is far larger (the negative control).
TEST(Dem, TheGradientCapLowersFAndBoundsItsLipschitzConstant) {
  Tiff t;
  t.w = 40;
  t.h = 30;
  t.nodata = -9999.0;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  const std::string file = write_tiff("noisy.tif", t, [&](int c, int r) {
    if (c > 30 && r > 20) return -9999.0;
    return 10.0 + 0.3 * std::sin(c * 0.4) * std::cos(r * 0.3) + noise(rng);
  });
  DemSource s = source(file);
  const auto raw = load_terrain_dem(s);
  s.traversability.max_gradient = 300.0;
  const auto capped = load_terrain_dem(s);
  EXPECT_GT(raw->lipschitz_bound(), 1000.0);
  EXPECT_LE(capped->lipschitz_bound(), std::sqrt(2.0) * 300.0 + 1e-6);
  for (int r = 0; r < t.h; ++r) {
    for (int c = 0; c < t.w; ++c) {
      EXPECT_LE(capped->value(centre(t, c, r)), raw->value(centre(t, c, r)) + 1e-9);
    }
  }
}

void expect_refused(const DemSource& s, const std::string& what) {
  try {
    load_terrain_dem(s);
    ADD_FAILURE() << "accepted: expected an error naming " << what;
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(s.file), std::string::npos) << e.what();
  }
}

TEST(Dem, RefusesWhatItCannotReadAsAMetricNorthUpDem) {
  const auto flat = [](int, int) { return 1.0; };
  Tiff geographic;
  geographic.srs = "+proj=longlat +datum=WGS84 +no_defs";
  geographic.px = geographic.py = 1e-5;
  expect_refused(source(write_tiff("geo.tif", geographic, flat)),
                 "CRS: got a geographic CRS (degrees), expected a projected CRS in metres");
  Tiff feet;
  feet.srs = "+proj=utm +zone=33 +datum=WGS84 +units=us-ft +no_defs";
  expect_refused(source(write_tiff("feet.tif", feet, flat)), "CRS unit");
  Tiff rotated;
  rotated.rotation = 0.1;
  expect_refused(source(write_tiff("rotated.tif", rotated, flat)), "geotransform: got rotation");
  Tiff oblong;
  oblong.py = 1.0;
  expect_refused(source(write_tiff("oblong.tif", oblong, flat)), "pixel size: got 0.5 x 1 m");
  DemSource band = source(write_tiff("band.tif", Tiff{}, flat));
  band.band = 2;
  expect_refused(band, "band: got 2, expected a band of the file, 1 to 1");
  DemSource big = band;
  big.band = 1;
  big.max_pixels = 10;
  expect_refused(big, "size: got 8 x 6 pixels");
  DemSource missing = source("/nonexistent/dem.tif");
  expect_refused(missing, "cannot open as a raster");
  DemSource text = source((fs::temp_directory_path() / "saegt_dem_test" / "text.tif").string());
  std::ofstream(text.file) << "not a raster\n";
  expect_refused(text, "cannot open as a raster");
  DemSource gradient = big;
  gradient.max_pixels = 1000;
  gradient.traversability.max_gradient = 0.0;
  expect_refused(gradient, "traversability.max_gradient: got 0");
}

}  // namespace
}  // namespace saegt::sim
