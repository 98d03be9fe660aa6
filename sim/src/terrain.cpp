#include "saegt/sim/terrain.hpp"

#include <png.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::sim {

using core::ConfigError;
using core::format_number;
using core::Vec2;

namespace {

Vec2 closest_on_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squared_norm();
  if (len2 == 0.0) return a;
  double t = ((p.x - a.x) * ab.x + (p.y - a.y) * ab.y) / len2;
  t = std::clamp(t, 0.0, 1.0);
  return a + ab * t;
}

}  // namespace

FeatureField::FeatureField(double base, std::vector<Bump> bumps, std::vector<Ridge> ridges,
                           Rect domain)
    : base_(base), bumps_(std::move(bumps)), ridges_(std::move(ridges)), domain_(domain) {
  SAEGT_THROW_UNLESS(std::isfinite(base_), "terrain.base", format_number(base_), "a finite number");
  double hessian = 0.0;
  for (std::size_t i = 0; i < bumps_.size(); ++i) {
    const Bump& b = bumps_[i];
    const std::string key = "terrain.bumps[" + std::to_string(i) + "]";
    SAEGT_THROW_UNLESS(std::isfinite(b.width) && b.width > 0.0, key + ".width",
                       format_number(b.width), "a width > 0 (metres)");
    SAEGT_THROW_UNLESS(
        std::isfinite(b.amplitude) && std::isfinite(b.centre.x) && std::isfinite(b.centre.y), key,
        "a non-finite value", "finite centre and amplitude");
    hessian += 2.0 * std::abs(b.amplitude) / (b.width * b.width);
  }
  for (std::size_t i = 0; i < ridges_.size(); ++i) {
    const Ridge& r = ridges_[i];
    const std::string key = "terrain.ridges[" + std::to_string(i) + "]";
    SAEGT_THROW_UNLESS(std::isfinite(r.width) && r.width > 0.0, key + ".width",
                       format_number(r.width), "a width > 0 (metres)");
    SAEGT_THROW_UNLESS(std::isfinite(r.amplitude) && std::isfinite(r.a.x) && std::isfinite(r.a.y) &&
                           std::isfinite(r.b.x) && std::isfinite(r.b.y),
                       key, "a non-finite value", "finite end points and amplitude");
    hessian += 2.0 * std::abs(r.amplitude) / (r.width * r.width);
  }
  // Sample |grad f| on a lattice covering the domain; the gradient is `hessian`-Lipschitz, so
  // every point of the domain is within s/sqrt(2) of a sample and |grad f| <= max + H s / sqrt(2).
  const double ex = domain_.max.x - domain_.min.x, ey = domain_.max.y - domain_.min.y;
  auto sample_max = [&](int n) {
    double g = 0.0;
    for (int j = 0; j <= n; ++j) {
      for (int i = 0; i <= n; ++i) {
        const Vec2 p{domain_.min.x + ex * i / n, domain_.min.y + ey * j / n};
        g = std::max(g, gradient(p).norm());
      }
    }
    return g;
  };
  if (bumps_.empty() && ridges_.empty()) return;
  double g = sample_max(128);
  int n = 128;
  const double extent = std::max(ex, ey);
  while (n < 1024 && hessian * (extent / n) / std::sqrt(2.0) > 0.02 * g) {
    n *= 2;
    g = std::max(g, sample_max(n));
  }
  sampled_gradient_ = g;
  lipschitz_ = g + hessian * std::hypot(ex / n, ey / n) / 2.0;
}

double FeatureField::value(Vec2 p) const {
  double v = base_;
  for (const Bump& b : bumps_) {
    v += b.amplitude * std::exp(-(p - b.centre).squared_norm() / (2.0 * b.width * b.width));
  }
  for (const Ridge& r : ridges_) {
    const Vec2 q = closest_on_segment(p, r.a, r.b);
    v += r.amplitude * std::exp(-(p - q).squared_norm() / (2.0 * r.width * r.width));
  }
  return v;
}

Vec2 FeatureField::gradient(Vec2 p) const {
  Vec2 g{0.0, 0.0};
  for (const Bump& b : bumps_) {
    const Vec2 d = p - b.centre;
    const double w2 = b.width * b.width;
    g = g + d * (-b.amplitude * std::exp(-d.squared_norm() / (2.0 * w2)) / w2);
  }
  for (const Ridge& r : ridges_) {
    const Vec2 d = p - closest_on_segment(p, r.a, r.b);
    const double w2 = r.width * r.width;
    g = g + d * (-r.amplitude * std::exp(-d.squared_norm() / (2.0 * w2)) / w2);
  }
  return g;
}

std::string FeatureField::describe() const {
  return "features: base " + format_number(base_) + ", " + std::to_string(bumps_.size()) +
         " bumps, " + std::to_string(ridges_.size()) + " ridges, Lipschitz bound " +
         format_number(lipschitz_) + " (sampled max gradient " + format_number(sampled_gradient_) +
         ")";
}

// --- raster -----------------------------------------------------------------------------------

RasterField::RasterField(std::vector<double> values, int width, int height, double resolution,
                         Vec2 origin, std::string source)
    : values_(std::move(values)),
      width_(width),
      height_(height),
      res_(resolution),
      origin_(origin),
      source_(std::move(source)) {
  SAEGT_THROW_UNLESS(
      width_ >= 1 && height_ >= 1 && values_.size() == static_cast<std::size_t>(width_) * height_,
      source_, std::to_string(values_.size()) + " values",
      "width * height values (" + std::to_string(width_) + " x " + std::to_string(height_) + ")");
  SAEGT_THROW_UNLESS(std::isfinite(res_) && res_ > 0.0, source_ + ": resolution",
                     format_number(res_), "a finite number > 0 (metres)");
  for (double v : values_) {
    SAEGT_THROW_UNLESS(std::isfinite(v), source_, format_number(v), "finite values");
  }
  auto at = [&](int i, int j) { return values_[static_cast<std::size_t>(j) * width_ + i]; };
  for (int j = 0; j < height_; ++j) {
    for (int i = 0; i < width_; ++i) {
      const int i1 = std::min(i + 1, width_ - 1), j1 = std::min(j + 1, height_ - 1);
      const double gx0 = (at(i1, j) - at(i, j)) / res_, gx1 = (at(i1, j1) - at(i, j1)) / res_;
      const double gy0 = (at(i, j1) - at(i, j)) / res_, gy1 = (at(i1, j1) - at(i1, j)) / res_;
      for (double gx : {gx0, gx1}) {
        for (double gy : {gy0, gy1}) lipschitz_ = std::max(lipschitz_, std::hypot(gx, gy));
      }
    }
  }
}

double RasterField::value(Vec2 p) const {
  const double u = std::clamp((p.x - origin_.x) / res_ - 0.5, 0.0, width_ - 1.0);
  const double v = std::clamp((p.y - origin_.y) / res_ - 0.5, 0.0, height_ - 1.0);
  const int i0 = std::min(static_cast<int>(u), std::max(width_ - 2, 0));
  const int j0 = std::min(static_cast<int>(v), std::max(height_ - 2, 0));
  const int i1 = std::min(i0 + 1, width_ - 1), j1 = std::min(j0 + 1, height_ - 1);
  const double s = u - i0, t = v - j0;
  auto at = [&](int i, int j) { return values_[static_cast<std::size_t>(j) * width_ + i]; };
  return (1 - s) * (1 - t) * at(i0, j0) + s * (1 - t) * at(i1, j0) + (1 - s) * t * at(i0, j1) +
         s * t * at(i1, j1);
}

Rect RasterField::domain() const {
  return {origin_, {origin_.x + width_ * res_, origin_.y + height_ * res_}};
}

std::string RasterField::describe() const {
  return "raster " + source_ + ": " + std::to_string(width_) + " x " + std::to_string(height_) +
         " pixels of " + format_number(res_) + " m, Lipschitz bound " + format_number(lipschitz_);
}

namespace {

// Reads a PGM (P2 or P5). Returns pixel values with row 0 at the top, and the maxval.
std::vector<double> read_pgm(const std::string& path, int& w, int& h, double& maxval) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ConfigError(path, "an unreadable file", "a readable PGM image");
  std::string magic;
  f >> magic;
  if (magic != "P5" && magic != "P2") throw ConfigError(path, magic, "a PGM header P5 or P2");
  auto next_int = [&]() {
    for (;;) {
      f >> std::ws;
      if (f.peek() == '#') {
        std::string line;
        std::getline(f, line);
        continue;
      }
      long v = -1;
      f >> v;
      if (!f || v < 0) throw ConfigError(path, "a malformed header", "a valid PGM header");
      return v;
    }
  };
  w = static_cast<int>(next_int());
  h = static_cast<int>(next_int());
  const long mv = next_int();
  if (w < 1 || h < 1 || mv < 1 || mv > 65535) {
    throw ConfigError(path,
                      std::to_string(w) + "x" + std::to_string(h) + " maxval " + std::to_string(mv),
                      "a positive size and maxval in [1, 65535]");
  }
  maxval = static_cast<double>(mv);
  std::vector<double> px(static_cast<std::size_t>(w) * h);
  if (magic == "P2") {
    for (double& v : px) v = static_cast<double>(next_int());
  } else {
    f.get();  // the single whitespace after maxval
    const int bytes = mv > 255 ? 2 : 1;
    std::vector<unsigned char> raw(px.size() * bytes);
    f.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size()));
    if (!f) throw ConfigError(path, "a truncated image", "width * height pixels");
    for (std::size_t i = 0; i < px.size(); ++i) {
      px[i] = bytes == 1 ? raw[i] : raw[2 * i] * 256.0 + raw[2 * i + 1];
    }
  }
  return px;
}

// A grayscale PNG's raw samples, decoded with libpng's full API: what setjmp may skip holds no
// C++ object (libpng reports errors by longjmp), and the rows belong to libpng.
struct PngSamples {
  std::vector<double> values;  // row 0 at the top
  int width = 0, height = 0;
  double maxval = 0;
  bool gray = false;  // false: a colour or palette image (not decoded here)
  char error[256] = {0};
};

void png_error_to(png_structp png, png_const_charp message) {
  auto* out = static_cast<PngSamples*>(png_get_error_ptr(png));
  std::snprintf(out->error, sizeof(out->error), "%s", message);
  png_longjmp(png, 1);
}

void png_warning_ignored(png_structp, png_const_charp) {}

// Fills `out` from `fp`; false with out->error on a libpng error.
bool decode_gray_png(std::FILE* fp, PngSamples* out) {
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, out, png_error_to, png_warning_ignored);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, fp);
  // Bits below 8 are unpacked to one byte each (values unchanged); alpha is dropped; no gamma,
  // sRGB or colour transform is applied: a terrain image holds numbers, not light.
  png_read_png(png, info, PNG_TRANSFORM_PACKING | PNG_TRANSFORM_STRIP_ALPHA, nullptr);
  const int colour = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  out->gray = colour == PNG_COLOR_TYPE_GRAY || colour == PNG_COLOR_TYPE_GRAY_ALPHA;
  if (out->gray) {
    out->width = static_cast<int>(png_get_image_width(png, info));
    out->height = static_cast<int>(png_get_image_height(png, info));
    out->maxval = static_cast<double>((1u << depth) - 1u);
    png_bytepp rows = png_get_rows(png, info);
    out->values.resize(static_cast<std::size_t>(out->width) * out->height);
    for (int j = 0; j < out->height; ++j) {
      const png_bytep row = rows[j];
      for (int i = 0; i < out->width; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * out->width + i;
        // 16-bit samples are big-endian (network order) in the rows.
        out->values[k] = depth == 16 ? row[2 * i] * 256.0 + row[2 * i + 1] : row[i];
      }
    }
  }
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

// Reads a PNG. Grayscale images (1 to 16 bits, alpha ignored) give their samples exactly, with
// maxval 2^depth - 1 (a 16-bit DEM keeps all 65536 levels, linear); colour and palette images
// are converted to 8-bit gray by libpng's simplified API, as before.
std::vector<double> read_png(const std::string& path, int& w, int& h, double& maxval) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> fp(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!fp) throw ConfigError(path, "an unreadable file", "a readable PNG image");
  auto samples = std::make_unique<PngSamples>();
  if (!decode_gray_png(fp.get(), samples.get())) {
    throw ConfigError(path, std::string("an undecodable PNG (") + samples->error + ")",
                      "a PNG image");
  }
  if (samples->gray) {
    w = samples->width;
    h = samples->height;
    maxval = samples->maxval;
    return std::move(samples->values);
  }
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    throw ConfigError(path, std::string("an unreadable PNG (") + image.message + ")",
                      "a PNG image");
  }
  image.format = PNG_FORMAT_GRAY;
  std::vector<png_byte> buf(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, buf.data(), 0, nullptr)) {
    png_image_free(&image);
    throw ConfigError(path, std::string("an undecodable PNG (") + image.message + ")",
                      "a PNG image");
  }
  w = static_cast<int>(image.width);
  h = static_cast<int>(image.height);
  maxval = 255.0;
  return std::vector<double>(buf.begin(), buf.end());
}

double yaml_number(const YAML::Node& n, const std::string& key, const std::string& file) {
  if (!n || !n.IsScalar()) throw ConfigError(file + ": " + key, "nothing", "a number");
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    throw ConfigError(file + ": " + key, n.as<std::string>(), "a number");
  }
}

}  // namespace

std::unique_ptr<RasterField> load_terrain_image(const std::string& yaml_path) {
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(yaml_path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(yaml_path, "unreadable YAML (" + std::string(e.what()) + ")",
                      "a map_server-style YAML file");
  }
  if (!doc.IsMap()) throw ConfigError(yaml_path, "not a mapping", "a map_server-style YAML file");
  for (const auto& kv : doc) {
    const std::string k = kv.first.as<std::string>();
    static const char* known[] = {"image",     "resolution", "origin", "negate",
                                  "value_min", "value_max",  "mode"};
    if (k == "occupied_thresh" || k == "free_thresh") {
      // map_server's occupancy thresholds: a traversability map has no occupied/free cut.
      throw ConfigError(yaml_path + ": " + k,
                        "an occupancy threshold (a traversability map does not use one)",
                        "value_min and value_max, between which samples map linearly");
    }
    if (std::find(std::begin(known), std::end(known), k) == std::end(known)) {
      throw ConfigError(yaml_path + ": " + k, "an unknown key",
                        "image, resolution, origin, negate, value_min, value_max, mode");
    }
  }
  // map_server's `mode`: `scale` (the default) maps samples linearly onto [value_min,
  // value_max]; `raw` takes the sample values themselves; `trinary` is occupancy only.
  std::string mode = "scale";
  if (doc["mode"]) {
    mode = doc["mode"].IsScalar() ? doc["mode"].as<std::string>() : std::string("a non-scalar");
    if (mode != "scale" && mode != "raw") {
      throw ConfigError(yaml_path + ": mode", "'" + mode + "'",
                        "scale (samples mapped onto [value_min, value_max], the default) or raw "
                        "(the sample values themselves)");
    }
  }
  if (mode == "raw") {
    for (const char* k : {"value_min", "value_max", "negate"}) {
      if (doc[k]) {
        throw ConfigError(yaml_path + ": " + k, "a value with mode raw",
                          "no value_min, value_max or negate (raw takes the samples as they are)");
      }
    }
  }
  if (!doc["image"]) throw ConfigError(yaml_path + ": image", "nothing", "an image path");
  std::string image = doc["image"].as<std::string>();
  if (!image.empty() && image[0] != '/') {
    const auto slash = yaml_path.find_last_of('/');
    if (slash != std::string::npos) image = yaml_path.substr(0, slash + 1) + image;
  }
  const double res = yaml_number(doc["resolution"], "resolution", yaml_path);
  Vec2 origin{0, 0};
  if (doc["origin"]) {
    const YAML::Node o = doc["origin"];
    if (!o.IsSequence() || o.size() < 2 || o.size() > 3) {
      throw ConfigError(yaml_path + ": origin", "a malformed value", "[x, y] or [x, y, yaw]");
    }
    origin = {o[0].as<double>(), o[1].as<double>()};
    if (o.size() == 3 && o[2].as<double>() != 0.0) {
      throw ConfigError(yaml_path + ": origin[2]", o[2].as<std::string>(), "yaw 0");
    }
  }
  const bool raw = mode == "raw";
  const double vmin = raw ? 0.0 : yaml_number(doc["value_min"], "value_min", yaml_path);
  const double vmax = raw ? 0.0 : yaml_number(doc["value_max"], "value_max", yaml_path);
  const bool negate = doc["negate"] && doc["negate"].as<int>() != 0;
  int w = 0, h = 0;
  double maxval = 255;
  const bool png = image.size() > 4 && image.substr(image.size() - 4) == ".png";
  std::vector<double> px = png ? read_png(image, w, h, maxval) : read_pgm(image, w, h, maxval);
  std::vector<double> values(px.size());
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const double sample = px[static_cast<std::size_t>(h - 1 - j) * w + i];  // row 0 = low y
      double s = sample / maxval;
      if (negate) s = 1.0 - s;
      values[static_cast<std::size_t>(j) * w + i] = raw ? sample : vmin + s * (vmax - vmin);
    }
  }
  return std::make_unique<RasterField>(std::move(values), w, h, res, origin, image);
}

std::unique_ptr<RasterField> load_terrain_csv(const std::string& csv_path, double resolution,
                                              Vec2 origin) {
  std::ifstream f(csv_path);
  if (!f) throw ConfigError(csv_path, "an unreadable file", "a readable CSV file");
  std::vector<std::vector<double>> rows;
  std::string line;
  int lineno = 0;
  while (std::getline(f, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      while (end && (*end == ' ' || *end == '\r' || *end == '\t')) ++end;
      if (end == cell.c_str() || (end && *end != '\0') || !std::isfinite(v)) {
        throw ConfigError(csv_path + ":" + std::to_string(lineno), "\"" + cell + "\"",
                          "a finite number");
      }
      row.push_back(v);
    }
    if (!rows.empty() && row.size() != rows.front().size()) {
      throw ConfigError(csv_path + ":" + std::to_string(lineno),
                        std::to_string(row.size()) + " columns",
                        std::to_string(rows.front().size()) + " columns like the first row");
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw ConfigError(csv_path, "no rows", "at least one row of values");
  const int w = static_cast<int>(rows.front().size()), h = static_cast<int>(rows.size());
  std::vector<double> values(static_cast<std::size_t>(w) * h);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) values[static_cast<std::size_t>(j) * w + i] = rows[h - 1 - j][i];
  }
  return std::make_unique<RasterField>(std::move(values), w, h, resolution, origin, csv_path);
}

}  // namespace saegt::sim
