// sim::load_terrain_dem: opens the GDAL module (dem_module.cpp) the first time a DEM is read.
#include <dlfcn.h>
#include <unistd.h>

#include <mutex>
#include <string>

#include "dem_module.hpp"
#include "saegt/core/error.hpp"
#include "saegt/sim/terrain.hpp"

namespace saegt::sim {

namespace {

// The directory of the running executable (/proc/self/exe), "" when it cannot be read.
std::string executable_dir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "";
  std::string path(buf, static_cast<std::size_t>(n));
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

struct Module {
  DemReadFunction read = nullptr;
  std::string path, error;
};

// Opened once per process and kept (RTLD_LOCAL: GDAL's symbols stay out of the executable's).
const Module& module() {
  static Module m;
  static std::once_flag once;
  std::call_once(once, [] {
    // From bin/, or from the full `saegt` tool set in libexec/saegt (the rule of
    // services/paths, which sim/ does not depend on).
    const std::string dir = executable_dir();
    const std::string tools = std::string("/") + SAEGT_TOOLS_DIR;
    const bool in_tools = dir.size() > tools.size() &&
                          dir.compare(dir.size() - tools.size(), tools.size(), tools) == 0;
    m.path = dir + "/" + (in_tools ? SAEGT_TOOLS_TO_DEM_MODULE : SAEGT_BIN_TO_DEM_MODULE) + "/" +
             kDemModule;
    void* handle = ::dlopen(m.path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* e = ::dlerror();
      m.error = e != nullptr ? e : "dlopen failed";
      return;
    }
    m.read = reinterpret_cast<DemReadFunction>(::dlsym(handle, kDemEntryPoint));
    if (m.read == nullptr) m.error = std::string("no ") + kDemEntryPoint + " in it";
  });
  return m;
}

}  // namespace

std::unique_ptr<RasterField> load_terrain_dem(const DemSource& source) {
  const Module& m = module();
  if (m.read == nullptr) {
    throw core::ConfigError(source.file + ": reading a DEM needs the GDAL module " + m.path + " (" +
                            m.error + ")");
  }
  DemRaster raster;
  std::string error;
  if (!m.read(source, raster, error)) throw core::ConfigError(error);
  return std::make_unique<RasterField>(std::move(raster.values), raster.width, raster.height,
                                       raster.resolution, raster.origin, source.file + " (DEM)");
}

}  // namespace saegt::sim
