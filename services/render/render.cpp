#include "render.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <stdexcept>

namespace saegt::render {

namespace {

struct Rgb {
  double r, g, b;
};
constexpr Rgb kWhite{1, 1, 1}, kGray{0.62, 0.62, 0.62}, kLightBlue{0.62, 0.81, 0.97},
    kRed{0.86, 0.16, 0.16}, kPurple{0.58, 0.2, 0.78}, kDarkBlue{0.05, 0.15, 0.55},
    kPath{0.1, 0.1, 0.1}, kPlan{0.95, 0.55, 0.05}, kBlack{0.0, 0.0, 0.0}, kGreen{0.1, 0.75, 0.2},
    kRoverPlan{0.85, 0.1, 0.75}, kRover{0.55, 0.0, 0.45};

void set(cairo_t* cr, Rgb c) {
  cairo_set_source_rgb(cr, c.r, c.g, c.b);
}

double nice_length(double target) {
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * p <= target) return m * p;
  }
  return p;
}

}  // namespace

void write_png(const core::Grid& grid, const MapPicture& pic, const std::string& png_path) {
  const int nx = grid.nx(), ny = grid.ny();
  // Whole pixels per cell: fills then meet without antialiasing seams.
  const double cell = std::clamp(std::floor(900.0 / std::max(nx, ny)), 1.0, 24.0);
  const int margin = 20, panel = 210, title_h = pic.title.empty() ? 0 : 26;
  const int map_w = static_cast<int>(std::ceil(nx * cell)),
            map_h = static_cast<int>(std::ceil(ny * cell));
  const int width = map_w + 2 * margin + panel, height = map_h + 2 * margin + title_h + 30;
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cairo_t* cr = cairo_create(surface);
  set(cr, kWhite);
  cairo_paint(cr);
  const double x0 = margin, y0 = margin + title_h;
  // World to pixels: y up.
  const double res = grid.resolution();
  auto px = [&](core::Vec2 p) {
    return std::pair<double, double>{x0 + (p.x - grid.origin().x) / res * cell,
                                     y0 + map_h - (p.y - grid.origin().y) / res * cell};
  };
  auto fill_cell = [&](int ix, int iy, Rgb c) {
    set(cr, c);
    cairo_rectangle(cr, x0 + ix * cell, y0 + map_h - (iy + 1) * cell, cell, cell);
    cairo_fill(cr);
  };
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const auto k = static_cast<std::size_t>(grid.index(ix, iy));
      Rgb c = (!pic.truth_safe.empty() && !pic.truth_safe[k]) ? kGray : kWhite;
      if (!pic.safe.empty() && pic.safe[k]) c = kLightBlue;
      if (!pic.frontier.empty() && pic.frontier[k]) c = kRed;
      fill_cell(ix, iy, c);
    }
  }
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
  // Map frame.
  set(cr, kPath);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, x0, y0, map_w, map_h);
  cairo_stroke(cr);
  auto polyline = [&](const std::vector<core::Vec2>& pts, Rgb c, double w) {
    if (pts.size() < 2) return;
    set(cr, c);
    cairo_set_line_width(cr, w);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    const auto [sx, sy] = px(pts.front());
    cairo_move_to(cr, sx, sy);
    for (std::size_t i = 1; i < pts.size(); ++i) {
      const auto [qx, qy] = px(pts[i]);
      cairo_line_to(cr, qx, qy);
    }
    cairo_stroke(cr);
  };
  auto dot = [&](core::Vec2 p, Rgb c, double r) {
    const auto [qx, qy] = px(p);
    set(cr, c);
    cairo_arc(cr, qx, qy, r, 0, 2 * M_PI);
    cairo_fill(cr);
  };
  auto fill_ring = [&](const std::vector<core::Vec2>& ring, Rgb c, double alpha) {
    if (ring.size() < 3) return;
    cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
    const auto [sx, sy] = px(ring.front());
    cairo_move_to(cr, sx, sy);
    for (std::size_t i = 1; i < ring.size(); ++i) {
      const auto [qx, qy] = px(ring[i]);
      cairo_line_to(cr, qx, qy);
    }
    cairo_close_path(cr);
    cairo_fill(cr);
  };
  for (const auto& o : pic.obstacles) fill_ring(o, kBlack, 0.55);
  fill_ring(pic.local_free_space, kGreen, 0.45);
  for (const core::Vec2& m : pic.measurements) dot(m, {0.3, 0.3, 0.3}, std::max(1.0, cell * 0.12));
  polyline(pic.planned_path, kPlan, 1.5);
  polyline(pic.driven_path, kPath, 1.8);
  const double mark = std::max(4.0, cell * 0.6);
  if (pic.subgoal) dot(*pic.subgoal, kPurple, mark);
  if (pic.goal) {
    dot(*pic.goal, kDarkBlue, mark * 1.2);
    dot(*pic.goal, kWhite, mark * 0.45);
  }
  if (pic.scout) {
    dot(*pic.scout, kPath, mark * 0.8);
    dot(*pic.scout, kPlan, mark * 0.45);
  }
  polyline(pic.rover_plan, kRoverPlan, 1.5);
  polyline(pic.rover_driven, kRover, 2.2);
  if (pic.rover) {
    // The footprint to scale (at least a visible mark).
    const double r_px = std::max(mark * 0.6, pic.rover_radius / res * cell);
    const auto [rx, ry] = px(*pic.rover);
    cairo_set_source_rgba(cr, kRover.r, kRover.g, kRover.b, 0.55);
    cairo_arc(cr, rx, ry, r_px, 0, 2 * M_PI);
    cairo_fill(cr);
  }

  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  if (!pic.title.empty()) {
    set(cr, kPath);
    cairo_set_font_size(cr, 15);
    cairo_move_to(cr, x0, margin + 16);
    cairo_show_text(cr, pic.title.c_str());
  }
  // Legend box.
  const double lx = x0 + map_w + 15, ly = y0;
  struct Entry {
    Rgb c;
    const char* label;
    bool round;
  };
  const Entry entries[] = {
      {kWhite, "true f >= h", false},      {kGray, "true f < h", false},
      {kLightBlue, "safe set S_t", false}, {kRed, "frontier G_t", false},
      {kPurple, "subgoal", true},          {kDarkBlue, "goal", true},
      {kBlack, "obstacles", false},        {kGreen, pic.local_free_space_label.c_str(), false},
      {kPath, "scout path", false},        {kPlan, "planned path", false},
      {kRover, "rover path", false},       {kRoverPlan, "rover plan", false}};
  const double lh = 22, box_h = lh * static_cast<double>(std::size(entries)) + 14;
  set(cr, kWhite);
  cairo_rectangle(cr, lx, ly, panel - 25, box_h);
  cairo_fill_preserve(cr);
  set(cr, kPath);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
  cairo_set_font_size(cr, 12);
  for (std::size_t i = 0; i < sizeof(entries) / sizeof(entries[0]); ++i) {
    const double ey = ly + 10 + static_cast<double>(i) * lh;
    set(cr, entries[i].c);
    if (entries[i].round) {
      cairo_arc(cr, lx + 17, ey + 7, 6, 0, 2 * M_PI);
      cairo_fill(cr);
    } else if (i >= 8) {
      cairo_set_line_width(cr, 2.0);
      cairo_move_to(cr, lx + 8, ey + 7);
      cairo_line_to(cr, lx + 26, ey + 7);
      cairo_stroke(cr);
    } else {
      cairo_rectangle(cr, lx + 9, ey, 16, 14);
      cairo_fill_preserve(cr);
      set(cr, kPath);
      cairo_set_line_width(cr, 0.5);
      cairo_stroke(cr);
    }
    set(cr, kPath);
    cairo_move_to(cr, lx + 34, ey + 11);
    cairo_show_text(cr, entries[i].label);
  }
  // Scale bar under the map.
  const double span_m = nx * res;
  const double bar_m = nice_length(span_m / 4.0);
  const double bar_px = bar_m / res * cell;
  const double by = y0 + map_h + 18;
  set(cr, kPath);
  cairo_set_line_width(cr, 3.0);
  cairo_move_to(cr, x0, by);
  cairo_line_to(cr, x0 + bar_px, by);
  cairo_stroke(cr);
  char label[64];
  std::snprintf(label, sizeof(label), "%g m", bar_m);
  cairo_set_font_size(cr, 12);
  cairo_move_to(cr, x0 + bar_px + 8, by + 4);
  cairo_show_text(cr, label);

  cairo_destroy(cr);
  const cairo_status_t st = cairo_surface_write_to_png(surface, png_path.c_str());
  cairo_surface_destroy(surface);
  if (st != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(png_path + ": cannot write PNG (" + cairo_status_to_string(st) + ")");
  }
}

}  // namespace saegt::render
