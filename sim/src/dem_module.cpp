// DEM terrain through GDAL: the module libsaegt_dem.so (the only code that includes or links
// GDAL), which sim::load_terrain_dem opens on first use (dem_loader.cpp). GDAL brings about 90
// shared libraries whose start-up costs every process some 60 ms; only a process that reads a
// DEM pays it. Nothing but the entry point crosses the module's boundary, and no exception:
// errors come back as text.
#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal.h>
#include <gdal_utils.h>
#include <ogr_srs_api.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dem_module.hpp"
#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::sim {

namespace {

using core::ConfigError;

std::string last_gdal_error() {
  const char* m = CPLGetLastErrorMsg();
  return m != nullptr && *m != '\0' ? std::string(m) : std::string("no reason given");
}

struct DatasetCloser {
  void operator()(void* d) const {
    if (d != nullptr) GDALClose(d);
  }
};
using Dataset = std::unique_ptr<void, DatasetCloser>;

// GDAL's error handler prints to stderr by default; errors are reported in the ConfigError.
void quiet_gdal() {
  static std::once_flag once;
  std::call_once(once, [] {
    GDALAllRegister();
    CPLSetErrorHandler(CPLQuietErrorHandler);
  });
}

// A band of `ds` as doubles, row 0 first (GDAL's row 0 is the top, north, row).
std::vector<double> read_band(GDALDatasetH ds, int band, int w, int h, const std::string& what) {
  std::vector<double> v(static_cast<std::size_t>(w) * h);
  GDALRasterBandH b = GDALGetRasterBand(ds, band);
  if (b == nullptr ||
      GDALRasterIO(b, GF_Read, 0, 0, w, h, v.data(), w, h, GDT_Float64, 0, 0) != CE_None) {
    throw ConfigError(what + ": cannot read band " + std::to_string(band) + " (" +
                      last_gdal_error() + ")");
  }
  return v;
}

// `gdaldem <mode> -b band -compute_edges` into memory; its values and nodata value.
std::vector<double> dem_processing(GDALDatasetH src, const char* mode, int band, int w, int h,
                                   double& nodata, const std::string& file) {
  const std::string b = std::to_string(band);
  const char* argv[] = {"-of", "MEM", "-b", b.c_str(), "-compute_edges", nullptr};
  GDALDEMProcessingOptions* opt = GDALDEMProcessingOptionsNew(const_cast<char**>(argv), nullptr);
  int usage_error = 0;
  Dataset out(GDALDEMProcessing("", src, mode, nullptr, opt, &usage_error));
  GDALDEMProcessingOptionsFree(opt);
  if (!out) {
    throw ConfigError(file + ": GDAL could not compute the " + std::string(mode) + " (" +
                      last_gdal_error() + ")");
  }
  int has = 0;
  nodata = GDALGetRasterNoDataValue(GDALGetRasterBand(out.get(), 1), &has);
  if (!has) nodata = std::nan("");
  return read_band(out.get(), 1, w, h, file + " (" + mode + ")");
}

// Lowers `f` (w x h, row-major) to the largest function below it that rises at most `g` per
// step of the 3x3 chamfer metric (a = the pixel side, b = a sqrt 2): a forward raster pass with
// the neighbours before a pixel, a backward one with those after it (Borgefors' two passes, the
// distance transform seeded with f). O(w h).
void cap_gradient(std::vector<double>& f, int w, int h, double g, double pixel) {
  const double a = g * pixel, b = g * pixel * std::sqrt(2.0);
  const auto at = [&](int i, int j) -> double& { return f[static_cast<std::size_t>(j) * w + i]; };
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      double& v = at(i, j);
      if (i > 0) v = std::min(v, at(i - 1, j) + a);
      if (j > 0) {
        v = std::min(v, at(i, j - 1) + a);
        if (i > 0) v = std::min(v, at(i - 1, j - 1) + b);
        if (i + 1 < w) v = std::min(v, at(i + 1, j - 1) + b);
      }
    }
  }
  for (int j = h - 1; j >= 0; --j) {
    for (int i = w - 1; i >= 0; --i) {
      double& v = at(i, j);
      if (i + 1 < w) v = std::min(v, at(i + 1, j) + a);
      if (j + 1 < h) {
        v = std::min(v, at(i, j + 1) + a);
        if (i + 1 < w) v = std::min(v, at(i + 1, j + 1) + b);
        if (i > 0) v = std::min(v, at(i - 1, j + 1) + b);
      }
    }
  }
}

}  // namespace

// The DEM's traversability raster (row 0 the lowest y). @throws core::ConfigError.
DemRaster read_dem(const DemSource& src) {
  quiet_gdal();
  const std::string& file = src.file;
  const DemTraversability& t = src.traversability;
  SAEGT_THROW_UNLESS(std::isfinite(t.base) && std::isfinite(t.floor) && std::isfinite(t.nodata),
                     file + ": traversability", "a value that is not finite",
                     "finite base, floor and nodata");
  SAEGT_THROW_UNLESS(std::isfinite(t.per_degree) && t.per_degree >= 0.0,
                     file + ": traversability.per_degree", core::format_number(t.per_degree),
                     "a finite number >= 0 (units of f per degree of slope)");
  SAEGT_THROW_UNLESS(std::isfinite(t.max_gradient) && t.max_gradient > 0.0,
                     file + ": traversability.max_gradient", core::format_number(t.max_gradient),
                     "a finite number > 0 (units of f per metre)");
  SAEGT_THROW_UNLESS(std::isfinite(t.per_metre) && t.per_metre >= 0.0,
                     file + ": traversability.per_metre", core::format_number(t.per_metre),
                     "a finite number >= 0 (units of f per metre of roughness)");
  CPLErrorReset();
  Dataset ds(
      GDALOpenEx(file.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (!ds) throw ConfigError(file + ": cannot open as a raster (" + last_gdal_error() + ")");
  const int w = GDALGetRasterXSize(ds.get()), h = GDALGetRasterYSize(ds.get());
  const int bands = GDALGetRasterCount(ds.get());
  SAEGT_THROW_UNLESS(src.band >= 1 && src.band <= bands, file + ": band", std::to_string(src.band),
                     "a band of the file, 1 to " + std::to_string(bands));
  SAEGT_THROW_UNLESS(w >= 2 && h >= 2 && static_cast<long long>(w) * h <= src.max_pixels,
                     file + ": size", std::to_string(w) + " x " + std::to_string(h) + " pixels",
                     "at least 2 x 2 and at most " + std::to_string(src.max_pixels) + " pixels");
  double gt[6];
  if (GDALGetGeoTransform(ds.get(), gt) != CE_None) {
    throw ConfigError(file + ": geotransform", "none",
                      "a georeferenced DEM (a geotransform giving pixel size and position)");
  }
  SAEGT_THROW_UNLESS(
      gt[2] == 0.0 && gt[4] == 0.0, file + ": geotransform",
      "rotation terms " + core::format_number(gt[2]) + ", " + core::format_number(gt[4]),
      "a north-up raster (rotation terms 0; gdalwarp it first)");
  SAEGT_THROW_UNLESS(gt[1] > 0.0 && gt[5] < 0.0 && std::abs(gt[1] + gt[5]) <= 1e-9 * gt[1],
                     file + ": pixel size",
                     core::format_number(gt[1]) + " x " + core::format_number(-gt[5]) + " m",
                     "square pixels, north-up (gdalwarp -tr R R first)");
  if (OGRSpatialReferenceH srs = GDALGetSpatialRef(ds.get())) {
    SAEGT_THROW_UNLESS(!OSRIsGeographic(srs), file + ": CRS", "a geographic CRS (degrees)",
                       "a projected CRS in metres (gdalwarp -t_srs to one first)");
    char* unit = nullptr;
    const double to_metres = OSRGetLinearUnits(srs, &unit);
    SAEGT_THROW_UNLESS(
        std::abs(to_metres - 1.0) < 1e-12, file + ": CRS unit",
        std::string(unit != nullptr ? unit : "?") + " (" + core::format_number(to_metres) + " m)",
        "metres");
  }
  const double res = gt[1];

  const std::vector<double> z = read_band(ds.get(), src.band, w, h, file);
  int has_nodata = 0;
  const double z_nodata =
      GDALGetRasterNoDataValue(GDALGetRasterBand(ds.get(), src.band), &has_nodata);
  double slope_nodata = 0.0, rough_nodata = 0.0;
  const std::vector<double> slope =
      dem_processing(ds.get(), "slope", src.band, w, h, slope_nodata, file);
  const std::vector<double> rough =
      dem_processing(ds.get(), "roughness", src.band, w, h, rough_nodata, file);

  // A pixel whose own elevation or any neighbour's is missing: its slope and roughness would
  // rest on elevations nobody measured (gdaldem -compute_edges interpolates them), so its shape
  // is unknown.
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const auto missing = [](double v, double nodata) {
    return !std::isfinite(v) || (std::isfinite(nodata) && v == nodata);
  };
  std::vector<unsigned char> unknown(n, 0);
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      const std::size_t k = static_cast<std::size_t>(row) * w + col;
      if (!std::isfinite(z[k]) || (has_nodata && z[k] == z_nodata)) {
        for (int r = std::max(0, row - 1); r <= std::min(h - 1, row + 1); ++r) {
          for (int c = std::max(0, col - 1); c <= std::min(w - 1, col + 1); ++c) {
            unknown[static_cast<std::size_t>(r) * w + c] = 1;
          }
        }
      }
      if (missing(slope[k], slope_nodata) || missing(rough[k], rough_nodata)) unknown[k] = 1;
    }
  }
  // GDAL's row 0 is the north row; RasterField's row 0 is the lowest y.
  std::vector<double> f(n);
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      const std::size_t k = static_cast<std::size_t>(row) * w + col;
      const std::size_t out = static_cast<std::size_t>(h - 1 - row) * w + col;
      f[out] = unknown[k]
                   ? t.nodata
                   : std::max(t.floor, t.base - t.per_degree * slope[k] - t.per_metre * rough[k]);
    }
  }
  cap_gradient(f, w, h, t.max_gradient, res);
  const core::Vec2 lower_left{gt[0], gt[3] + h * gt[5]};
  const core::Vec2 map0 = src.origin.value_or(lower_left);
  DemRaster out;
  out.values = std::move(f);
  out.width = w;
  out.height = h;
  out.resolution = res;
  out.origin = {lower_left.x - map0.x, lower_left.y - map0.y};
  return out;
}

}  // namespace saegt::sim

extern "C" bool saegt_dem_read(const saegt::sim::DemSource& source, saegt::sim::DemRaster& out,
                               std::string& error) {
  try {
    out = saegt::sim::read_dem(source);
    return true;
  } catch (const std::exception& e) {
    error = e.what();
  } catch (...) {
    error = source.file + ": unknown error reading the DEM";
  }
  return false;
}
