#pragma once
/// @file
/// Ground-truth traversability fields f over the continuous plane (the simulator's world; the
/// algorithm never reads them). Values are at the scale the scenario uses (e.g. h = 1000).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "saegt/core/types.hpp"

namespace saegt::sim {

/// An axis-aligned rectangle, metres.
struct Rect {
  core::Vec2 min;
  core::Vec2 max;
  bool contains(core::Vec2 p) const {
    return p.x >= min.x && p.y >= min.y && p.x <= max.x && p.y <= max.y;
  }
};

/// A traversability field f(x). Implementations are immutable after construction, so one field
/// may be shared by the simulator, the sensor and the scoring code.
class TerrainField {
 public:
  virtual ~TerrainField() = default;
  /// f(p) (units of f). Defined on the whole plane (fields extend their border values).
  virtual double value(core::Vec2 p) const = 0;
  /// A proven upper bound of |f(p) - f(q)| / |p - q| over `domain()` (units of f per metre).
  virtual double lipschitz_bound() const = 0;
  /// The region the field was built for (the scenario's grid), metres.
  virtual Rect domain() const = 0;
  /// One line: the kind of field and its parameters.
  virtual std::string describe() const = 0;
};

/// f(p) = base + sum of Gaussian bumps a exp(-|p - c|^2 / (2 w^2)) + sum of Gaussian ridges
/// a exp(-dist(p, segment)^2 / (2 w^2)). Negative amplitudes make low-traversability zones; a
/// ridge along a segment is a "barrier" between a start and a goal.
class FeatureField final : public TerrainField {
 public:
  struct Bump {
    core::Vec2 centre;  ///< metres
    double amplitude;   ///< units of f (negative: a soft, dangerous patch)
    double width;       ///< standard deviation, metres, > 0
  };
  struct Ridge {
    core::Vec2 a, b;   ///< segment end points, metres
    double amplitude;  ///< units of f
    double width;      ///< standard deviation of the profile across the segment, metres, > 0
  };

  /// Computes the Lipschitz bound on `domain` (see lipschitz_bound()).
  /// @throws core::ConfigError when a width is not positive or a value not finite.
  FeatureField(double base, std::vector<Bump> bumps, std::vector<Ridge> ridges, Rect domain);

  double value(core::Vec2 p) const override;
  /// The gradient of f (analytic). Units of f per metre.
  core::Vec2 gradient(core::Vec2 p) const;
  /// `max |grad f|` sampled on a lattice of spacing s over the domain plus `s / sqrt(2) * H`,
  /// H a bound of the Hessian norm (sum over features of 2 |a| / w^2): a proven bound that is
  /// tight to within s H. Cost O(samples * features) once, at construction.
  double lipschitz_bound() const override { return lipschitz_; }
  /// The sampled largest gradient (a lower bound of the true Lipschitz constant).
  double max_sampled_gradient() const { return sampled_gradient_; }
  Rect domain() const override { return domain_; }
  std::string describe() const override;

  double base() const { return base_; }
  const std::vector<Bump>& bumps() const { return bumps_; }
  const std::vector<Ridge>& ridges() const { return ridges_; }

 private:
  double base_;
  std::vector<Bump> bumps_;
  std::vector<Ridge> ridges_;
  Rect domain_;
  double lipschitz_ = 0.0;
  double sampled_gradient_ = 0.0;
};

/// A raster of values at pixel centres, bilinearly interpolated (and clamped at the border).
/// Row 0 of `values` is the row of lowest y. Built from a grayscale PGM/PNG with Nav2
/// map_server-style YAML metadata, or from CSV (see load_terrain_image / load_terrain_csv).
class RasterField final : public TerrainField {
 public:
  /// @param values      width * height values, row-major, row 0 at the lowest y
  /// @param resolution  pixel side, metres, > 0
  /// @param origin      outer corner of pixel (0, 0), metres
  /// @throws core::ConfigError on inconsistent sizes or non-finite values.
  RasterField(std::vector<double> values, int width, int height, double resolution,
              core::Vec2 origin, std::string source);

  double value(core::Vec2 p) const override;
  /// The exact Lipschitz constant of the bilinear interpolant: the largest gradient norm over
  /// the patch corners. O(pixels) once.
  double lipschitz_bound() const override { return lipschitz_; }
  Rect domain() const override;
  std::string describe() const override;

 private:
  std::vector<double> values_;
  int width_, height_;
  double res_;
  core::Vec2 origin_;
  std::string source_;
  double lipschitz_ = 0.0;
};

/// Loads a grayscale image (binary/ASCII PGM, or 8/16-bit PNG through libpng) described by a
/// YAML file in Nav2 map_server style: `image` (path relative to the YAML), `resolution`,
/// `origin: [x, y, yaw]` (yaw must be 0), and `mode`: `scale` (the default) with `value_min` and
/// `value_max`: sample 0 maps to value_min and the largest sample (2^bits - 1, or the PGM maxval)
/// to value_max, linearly (`negate: 1` swaps them); or `raw`: the sample values themselves.
/// Grayscale samples of 8 and 16 bits are read exactly (no gamma); colour PNGs are converted to
/// 8-bit gray. map_server's occupancy keys (`occupied_thresh`, `free_thresh`, `mode: trinary`)
/// are refused: a traversability map has no occupied/free cut.
/// @throws core::ConfigError naming the file and key.
std::unique_ptr<RasterField> load_terrain_image(const std::string& yaml_path);

/// Loads a CSV of values (one row of the raster per line, the first line the highest y, like an
/// image), with the given pixel resolution and origin. @throws core::ConfigError.
std::unique_ptr<RasterField> load_terrain_csv(const std::string& csv_path, double resolution,
                                              core::Vec2 origin);

/// How a digital elevation model becomes a traversability field: per pixel,
///
///     f = max(floor, base - per_degree * slope - per_metre * roughness)
///
/// with `slope` in degrees (Horn's 3x3 method, `gdaldem slope`) and `roughness` in metres (the
/// range, largest minus smallest elevation, of the pixel's 3x3 window: `gdaldem roughness`),
/// both computed by GDAL (in single precision) at the DEM's own resolution. At the raster's edge
/// GDAL extrapolates the missing neighbours (`-compute_edges`). A pixel without elevation
/// (the band's nodata value), and every pixel whose 3x3 window holds one, gets `nodata`: it
/// must be below the mission's h, so that the scout never certifies ground of unknown shape.
/// Last, f is lowered where it rises faster than `max_gradient` per metre from a pixel to its
/// neighbour (including from unknown ground): f becomes the largest function below it with
///
///     f(p) <= f(q) + max_gradient * d(p, q)   for all pixels p, q
///
/// (d the 3x3 chamfer distance: pixel side along rows and columns, its sqrt 2 diagonally;
/// two raster passes, O(pixels)). Lowering f is on the safe side; it keeps a DTM's nodata
/// cliffs and pixel noise from setting the field's Lipschitz bound, which is then at most
/// sqrt(2) max_gradient.
struct DemTraversability {
  double base = 1500.0;         ///< f of flat, smooth ground (units of f)
  double per_degree = 25.0;     ///< f lost per degree of slope (units of f per degree), >= 0
  double per_metre = 2000.0;    ///< f lost per metre of roughness (units of f per metre), >= 0
  double floor = 0.0;           ///< f is never below this (units of f)
  double nodata = 0.0;          ///< f where the elevation is unknown (units of f)
  double max_gradient = 400.0;  ///< largest rise of f per metre between pixels, > 0
};

/// Where a DEM is and how to read it.
struct DemSource {
  std::string file;  ///< any raster GDAL reads (a GeoTIFF DTM, say); elevations in metres
  int band = 1;      ///< the elevation band, 1-based
  /// The DEM coordinates (its CRS, metres) of the map frame's (0, 0); default: the raster's
  /// lower-left (south-west) corner, so the map frame starts at the DEM's corner.
  std::optional<core::Vec2> origin;
  DemTraversability traversability;
  /// Largest raster accepted (pixels): the field holds every pixel and its Lipschitz bound is
  /// computed over all of them.
  long long max_pixels = 16'000'000;
};

/// Loads a DEM through GDAL (libgdal): the geotransform gives the pixel size and position, which
/// must be north-up (no rotation terms) with square pixels; the CRS, when the file has one, must
/// be projected with metres as its unit (a geographic CRS in degrees is refused: its slopes
/// would be meaningless). Elevations become traversability by DemTraversability. O(pixels).
/// GDAL lives in the module `<libdir>/saegt/libsaegt_dem.so` next to the executable's prefix,
/// opened on the first call (so a process that reads no DEM does not load GDAL's libraries);
/// a missing module is a ConfigError naming its path.
/// @throws core::ConfigError naming the file and what is wrong with it.
std::unique_ptr<RasterField> load_terrain_dem(const DemSource& source);

}  // namespace saegt::sim
