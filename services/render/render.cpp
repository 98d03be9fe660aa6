#include "render.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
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

// A perceptual dark-blue to yellow ramp (viridis' end points and three stops between), t in [0, 1].
Rgb ramp(double t) {
  static const Rgb stops[] = {{0.267, 0.005, 0.329},
                              {0.231, 0.322, 0.545},
                              {0.129, 0.569, 0.549},
                              {0.369, 0.788, 0.384},
                              {0.993, 0.906, 0.144}};
  t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
  const double u = t * 4.0;
  const int i = std::min(3, static_cast<int>(u));
  const double w = u - i;
  return {stops[i].r + w * (stops[i + 1].r - stops[i].r),
          stops[i].g + w * (stops[i + 1].g - stops[i].g),
          stops[i].b + w * (stops[i + 1].b - stops[i].b)};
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
  const std::size_t cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  const bool field = pic.truth_field.size() == cells;
  float f_lo = 0.0f, f_hi = 1.0f;
  if (field) {
    bool any = false;
    for (float v : pic.truth_field) {
      if (!std::isfinite(v)) continue;
      f_lo = any ? std::min(f_lo, v) : v;
      f_hi = any ? std::max(f_hi, v) : v;
      any = true;
    }
    if (!(f_hi > f_lo)) f_hi = f_lo + 1.0f;
  }
  const bool has_safe = pic.safe.size() == cells &&
                        std::any_of(pic.safe.begin(), pic.safe.end(), [](auto v) { return v; });
  const bool has_frontier =
      pic.frontier.size() == cells &&
      std::any_of(pic.frontier.begin(), pic.frontier.end(), [](auto v) { return v; });
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const auto k = static_cast<std::size_t>(grid.index(ix, iy));
      Rgb c = kWhite;
      if (field) {
        c = ramp((pic.truth_field[k] - f_lo) / (f_hi - f_lo));
      } else if (pic.truth_safe.size() == cells && !pic.truth_safe[k]) {
        c = kGray;
      }
      fill_cell(ix, iy, c);
      if (has_safe && pic.safe[k]) {
        cairo_set_source_rgba(cr, kLightBlue.r, kLightBlue.g, kLightBlue.b, field ? 0.7 : 1.0);
        cairo_rectangle(cr, x0 + ix * cell, y0 + map_h - (iy + 1) * cell, cell, cell);
        cairo_fill(cr);
      }
      if (has_frontier && pic.frontier[k]) fill_cell(ix, iy, kRed);
    }
  }
  // Boundaries between cells of a mask and the rest: the h contour, the outline of S_t.
  auto outline = [&](const std::vector<std::uint8_t>& mask, Rgb c, double w) {
    if (mask.size() != cells) return;
    set(cr, c);
    cairo_set_line_width(cr, w);
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        const bool in = mask[static_cast<std::size_t>(grid.index(ix, iy))] != 0;
        const double cx = x0 + ix * cell, cy = y0 + map_h - (iy + 1) * cell;
        if (ix + 1 < nx && in != (mask[static_cast<std::size_t>(grid.index(ix + 1, iy))] != 0)) {
          cairo_move_to(cr, cx + cell, cy);
          cairo_line_to(cr, cx + cell, cy + cell);
        }
        if (iy + 1 < ny && in != (mask[static_cast<std::size_t>(grid.index(ix, iy + 1))] != 0)) {
          cairo_move_to(cr, cx, cy);
          cairo_line_to(cr, cx + cell, cy);
        }
      }
    }
    cairo_stroke(cr);
  };
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
  if (has_safe) outline(pic.safe, {0.1, 0.35, 0.75}, 1.2);
  if (field) outline(pic.truth_safe, kBlack, 2.0);
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
  // Map frame.
  set(cr, kPath);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, x0, y0, map_w, map_h);
  cairo_stroke(cr);
  // The cairo path through `pts` (closed for rings).
  auto trace = [&](const std::vector<core::Vec2>& pts, bool closed) {
    const auto [sx, sy] = px(pts.front());
    cairo_move_to(cr, sx, sy);
    for (std::size_t i = 1; i < pts.size(); ++i) {
      const auto [qx, qy] = px(pts[i]);
      cairo_line_to(cr, qx, qy);
    }
    if (closed) cairo_close_path(cr);
  };
  auto polyline = [&](const std::vector<core::Vec2>& pts, Rgb c, double w) {
    if (pts.size() < 2) return;
    set(cr, c);
    cairo_set_line_width(cr, w);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    trace(pts, false);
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
    trace(ring, true);
    cairo_fill(cr);
  };
  auto stroke_ring = [&](const std::vector<core::Vec2>& ring, Rgb c, double w) {
    if (ring.size() < 3) return;
    set(cr, c);
    cairo_set_line_width(cr, w);
    trace(ring, true);
    cairo_stroke(cr);
  };
  // Only outlined: shading everything uncertified would paint unknown ground as if unsafe.
  for (const auto& o : pic.obstacles) stroke_ring(o, {0.25, 0.25, 0.25}, 1.0);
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
  for (const auto& a : pic.more_scouts) {
    polyline(a.plan, kPlan, 1.5);
    polyline(a.driven, kPath, 1.8);
    if (a.subgoal) dot(*a.subgoal, kPurple, mark);
    if (a.goal) {
      dot(*a.goal, kDarkBlue, mark * 1.2);
      dot(*a.goal, kWhite, mark * 0.45);
    }
    dot(a.position, kPath, mark * 0.8);
    dot(a.position, kPlan, mark * 0.45);
  }
  const auto rover = [&](core::Vec2 at, double radius, const std::vector<core::Vec2>& plan,
                         const std::vector<core::Vec2>& driven) {
    polyline(plan, kRoverPlan, 1.5);
    polyline(driven, kRover, 2.2);
    // The footprint to scale (at least a visible mark).
    const double r_px = std::max(mark * 0.6, radius / res * cell);
    const auto [rx, ry] = px(at);
    cairo_set_source_rgba(cr, kRover.r, kRover.g, kRover.b, 0.55);
    cairo_arc(cr, rx, ry, r_px, 0, 2 * M_PI);
    cairo_fill(cr);
  };
  if (pic.rover) {
    rover(*pic.rover, pic.rover_radius, pic.rover_plan, pic.rover_driven);
  } else {
    polyline(pic.rover_plan, kRoverPlan, 1.5);
    polyline(pic.rover_driven, kRover, 2.2);
  }
  for (const auto& a : pic.more_rovers) rover(a.position, a.radius, a.plan, a.driven);

  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  if (!pic.title.empty()) {
    set(cr, kPath);
    cairo_set_font_size(cr, 15);
    cairo_move_to(cr, x0, margin + 16);
    cairo_show_text(cr, pic.title.c_str());
  }
  // Legend box: exactly what is drawn.
  const double lx = x0 + map_w + 15, ly = y0;
  enum class Mark { kBox, kDot, kLine, kRamp };
  struct Entry {
    Rgb c;
    std::string label;
    Mark mark;
  };
  std::vector<Entry> entries;
  if (field) {
    char range[96];
    std::snprintf(range, sizeof(range), "true f (%.3g to %.3g)", static_cast<double>(f_lo),
                  static_cast<double>(f_hi));
    entries.push_back({kWhite, range, Mark::kRamp});
    entries.push_back({kBlack, "h contour (f = h)", Mark::kLine});
  } else if (pic.truth_safe.size() == cells) {
    entries.push_back({kWhite, "true f >= h", Mark::kBox});
    entries.push_back({kGray, "true f < h", Mark::kBox});
  }
  if (has_safe) entries.push_back({kLightBlue, "certified set S_t", Mark::kBox});
  if (has_frontier) entries.push_back({kRed, "frontier G_t", Mark::kBox});
  if (pic.subgoal) entries.push_back({kPurple, "subgoal", Mark::kDot});
  if (pic.goal) entries.push_back({kDarkBlue, "goal", Mark::kDot});
  if (!pic.obstacles.empty())
    entries.push_back({{0.25, 0.25, 0.25}, "polygon obstacles", Mark::kLine});
  if (pic.local_free_space.size() >= 3) {
    entries.push_back({kGreen, pic.local_free_space_label, Mark::kBox});
  }
  if (pic.driven_path.size() >= 2) entries.push_back({kPath, "scout path", Mark::kLine});
  if (pic.planned_path.size() >= 2) entries.push_back({kPlan, "planned path", Mark::kLine});
  if (pic.rover) entries.push_back({kRover, "rover (footprint, path)", Mark::kLine});
  if (pic.rover_plan.size() >= 2) entries.push_back({kRoverPlan, "rover plan", Mark::kLine});
  const double lh = 22, box_h = lh * static_cast<double>(entries.size()) + 14;
  set(cr, kWhite);
  cairo_rectangle(cr, lx, ly, panel - 25, box_h);
  cairo_fill_preserve(cr);
  set(cr, kPath);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
  cairo_set_font_size(cr, 12);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double ey = ly + 10 + static_cast<double>(i) * lh;
    const Entry& e = entries[i];
    set(cr, e.c);
    switch (e.mark) {
      case Mark::kDot:
        cairo_arc(cr, lx + 17, ey + 7, 6, 0, 2 * M_PI);
        cairo_fill(cr);
        break;
      case Mark::kLine:
        cairo_set_line_width(cr, 2.0);
        cairo_move_to(cr, lx + 8, ey + 7);
        cairo_line_to(cr, lx + 26, ey + 7);
        cairo_stroke(cr);
        break;
      case Mark::kRamp:
        for (int j = 0; j < 16; ++j) {
          set(cr, ramp(j / 15.0));
          cairo_rectangle(cr, lx + 9 + j, ey, 1.5, 14);
          cairo_fill(cr);
        }
        break;
      case Mark::kBox:
        cairo_rectangle(cr, lx + 9, ey, 16, 14);
        cairo_fill_preserve(cr);
        set(cr, kPath);
        cairo_set_line_width(cr, 0.5);
        cairo_stroke(cr);
        break;
    }
    set(cr, kPath);
    cairo_move_to(cr, lx + 34, ey + 11);
    cairo_show_text(cr, e.label.c_str());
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

void write_series_png(const std::string& title, const std::vector<double>& iteration,
                      const std::vector<double>& certified_area,
                      const std::vector<double>& distance_to_goal, const std::string& png_path) {
  const bool goal = !distance_to_goal.empty();
  const int width = 900, panel_h = 260, margin_l = 80, margin_r = 30, top = 40, gap = 50;
  const int panels = goal ? 2 : 1;
  const int height = top + panels * panel_h + (panels - 1) * gap + 50;
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cairo_t* cr = cairo_create(surface);
  set(cr, kWhite);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  set(cr, kPath);
  cairo_set_font_size(cr, 15);
  cairo_move_to(cr, margin_l, 24);
  cairo_show_text(cr, title.c_str());
  double x_max = 1.0;
  for (double x : iteration) x_max = std::max(x_max, x);
  auto plot = [&](int y0, const std::vector<double>& v, const char* label, Rgb c) {
    double v_max = 0.0;
    for (double y : v) v_max = std::max(v_max, y);
    if (v_max <= 0.0) v_max = 1.0;
    const double ticks = nice_length(v_max / 3.0);
    v_max = std::ceil(v_max / ticks) * ticks;
    const double w = width - margin_l - margin_r, h = panel_h;
    auto px = [&](double x, double y) {
      return std::pair<double, double>{margin_l + x / x_max * w, y0 + h - y / v_max * h};
    };
    cairo_set_font_size(cr, 11);
    for (double y = 0; y <= v_max + 1e-9; y += ticks) {
      const auto [gx, gy] = px(0, y);
      cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
      cairo_set_line_width(cr, 1.0);
      cairo_move_to(cr, gx, gy);
      cairo_line_to(cr, gx + w, gy);
      cairo_stroke(cr);
      char t[32];
      std::snprintf(t, sizeof(t), "%g", y);
      set(cr, kPath);
      cairo_move_to(cr, margin_l - 8 - 6.0 * static_cast<double>(std::strlen(t)), gy + 4);
      cairo_show_text(cr, t);
    }
    set(cr, kPath);
    cairo_rectangle(cr, margin_l, y0, w, h);
    cairo_stroke(cr);
    cairo_set_font_size(cr, 13);
    cairo_move_to(cr, margin_l + 30, y0 + 20);
    cairo_show_text(cr, label);
    if (v.size() >= 2) {
      set(cr, c);
      cairo_set_line_width(cr, 2.0);
      const auto [sx, sy] = px(iteration[0], v[0]);
      cairo_move_to(cr, sx, sy);
      for (std::size_t i = 1; i < v.size() && i < iteration.size(); ++i) {
        const auto [qx, qy] = px(iteration[i], v[i]);
        cairo_line_to(cr, qx, qy);
      }
      cairo_stroke(cr);
    }
  };
  plot(top, certified_area, "certified area |S_t| (m^2)", kDarkBlue);
  if (goal) plot(top + panel_h + gap, distance_to_goal, "distance to goal (m)", kRed);
  set(cr, kPath);
  cairo_set_font_size(cr, 12);
  const double axis_y = top + panels * panel_h + (panels - 1) * gap + 20;
  for (int k = 0; k <= 4; ++k) {
    char t[32];
    std::snprintf(t, sizeof(t), "%g", std::round(x_max * k / 4.0));
    cairo_move_to(cr, margin_l + (width - margin_l - margin_r) * k / 4.0 - 8, axis_y);
    cairo_show_text(cr, t);
  }
  cairo_move_to(cr, width / 2.0 - 30, axis_y + 20);
  cairo_show_text(cr, "iteration");
  cairo_destroy(cr);
  const cairo_status_t st = cairo_surface_write_to_png(surface, png_path.c_str());
  cairo_surface_destroy(surface);
  if (st != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(png_path + ": cannot write PNG (" + cairo_status_to_string(st) + ")");
  }
}

}  // namespace saegt::render
