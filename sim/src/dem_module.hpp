#pragma once
// The interface between sim::load_terrain_dem and the GDAL module libsaegt_dem.so (private to
// sim/src). The module's one entry point, looked up with dlsym:
//
//     extern "C" bool saegt_dem_read(const DemSource&, DemRaster&, std::string& error);
//
// Both sides are built by this project with one compiler and libstdc++, so the C++ types may
// cross; exceptions do not (each side has its own copy of saegt_core's type information).

#include <string>
#include <vector>

#include "saegt/core/types.hpp"
#include "saegt/sim/terrain.hpp"

namespace saegt::sim {

/// A DEM turned into traversability: RasterField's constructor arguments.
struct DemRaster {
  std::vector<double> values;  ///< width * height, row-major, row 0 at the lowest y
  int width = 0, height = 0;
  double resolution = 0.0;  ///< metres
  core::Vec2 origin;        ///< outer corner of pixel (0, 0) in the map frame, metres
};

/// The entry point's type.
using DemReadFunction = bool (*)(const DemSource&, DemRaster&, std::string&);

/// The module's file name, and its entry point's name.
inline constexpr const char* kDemModule = "libsaegt_dem.so";
inline constexpr const char* kDemEntryPoint = "saegt_dem_read";

}  // namespace saegt::sim
