#include "mixsup/render/bev.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "mixsup/render/text.hpp"

namespace mixsup::render {
namespace {

constexpr Rgb kBackground{12, 12, 16};
constexpr Rgb kGroundTruth{255, 255, 255};  // white: clear of every point colour
constexpr Rgb kRing{45, 45, 55};
constexpr Rgb kGrid{255, 150, 40};
constexpr Rgb kPanel{28, 28, 36};
constexpr Rgb kText{225, 225, 225};
constexpr int kTextScale = 2;

Rgb brighten(Rgb c, int by) {
  const auto up = [by](std::uint8_t v) { return static_cast<std::uint8_t>(std::min(255, v + by)); };
  return {up(c.r), up(c.g), up(c.b)};
}

struct Projector {
  const BevView& view;
  // Pixel centre of a LiDAR-frame point; +x maps to the top, +y to the left.
  [[nodiscard]] double col(double y) const { return (view.y_max - y) * view.pixels_per_metre; }
  [[nodiscard]] double row(double x) const { return (view.x_max - x) * view.pixels_per_metre; }
};

void draw_line(Image& img, double x0, double y0, double x1, double y1, Rgb c) {
  const double steps = std::ceil(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0)));
  if (!(steps < 1e5)) {
    return;  // a line off to infinity: nothing sensible to draw
  }
  const int n = std::max(1, static_cast<int>(steps));
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    img.set(static_cast<int>(std::lround(x0 + t * (x1 - x0))),
            static_cast<int>(std::lround(y0 + t * (y1 - y0))), c);
  }
}

void draw_box(Image& img, const Projector& p, const geometry::Box& box, Rgb c) {
  const auto corners = geometry::bev_corners(box);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& a = corners[i];
    const auto& b = corners[(i + 1) % 4];
    draw_line(img, p.col(a.y), p.row(a.x), p.col(b.y), p.row(b.x), c);
  }
  // A tick from the centre to the front edge shows the heading.
  const double fx = box.x + 0.5 * box.l * std::cos(box.yaw);
  const double fy = box.y + 0.5 * box.l * std::sin(box.yaw);
  draw_line(img, p.col(box.y), p.row(box.x), p.col(fy), p.row(fx), c);
}

void draw_circle(Image& img, double cx, double cy, double r, Rgb c) {
  const int n = std::clamp(static_cast<int>(2.0 * 3.14159 * r), 16, 4096);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * 3.141592653589793 * i / n;
    img.set(static_cast<int>(std::lround(cx + r * std::cos(a))),
            static_cast<int>(std::lround(cy + r * std::sin(a))), c);
  }
}

// A perceptual-ish ramp from dark blue through green to yellow for a value in [0, 1].
Rgb ramp(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const auto u8 = [](double v) {
    return static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(v, 0.0, 1.0)));
  };
  return {u8(1.6 * t - 0.4), u8(0.15 + 0.85 * std::sin(t * 3.14159 * 0.75)), u8(0.8 - 0.9 * t)};
}

void fill_rect(Image& img, int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      img.set(x, y, c);
    }
  }
}

struct LegendEntry {
  Rgb colour;
  std::string label;
  bool swatch_is_box;  // a box outline, else a filled square (points)
};

std::vector<LegendEntry> legend_entries(const BevView& view, Colouring colouring, bool by_class,
                                        const Overlays& overlays) {
  constexpr std::array<const char*, io::kNumObjectClasses> kNames{"car", "pedestrian", "cyclist"};
  std::vector<LegendEntry> entries;
  const char* points = by_class                            ? "points: by class"
                       : colouring == Colouring::by_height ? "points: by height (-2 to 2 m)"
                                                           : "points: by intensity";
  entries.push_back({kText, points, false});
  bool any_truth = false;
  for (const io::Object& o : overlays.ground_truth) {
    any_truth = any_truth || o.type != io::ObjectType::dont_care;
  }
  if (any_truth) {
    entries.push_back({kGroundTruth, view.truth_name, true});
  }
  std::array<bool, io::kNumObjectClasses> cluster_of{};
  bool own_colours = false;
  for (const ClusterOverlay& c : overlays.clusters) {
    if (c.colour) {
      own_colours = true;
    } else {
      cluster_of[static_cast<std::size_t>(c.cls)] = true;
    }
  }
  std::array<bool, io::kNumObjectClasses> predicted{};
  for (const io::Object& o : overlays.predictions) {
    if (const std::optional<io::ObjectClass> cls = io::label_class(o.type)) {
      predicted[static_cast<std::size_t>(*cls)] = true;
    }
  }
  for (std::size_t k = 0; k < kNames.size(); ++k) {
    const auto cls = static_cast<io::ObjectClass>(k);
    if (cluster_of[k]) {
      entries.push_back({cluster_colour(cls), std::string(kNames[k]) + " cluster", false});
    }
  }
  if (own_colours) {
    entries.push_back({kText, "clusters: a colour each", false});
  }
  for (std::size_t k = 0; k < kNames.size(); ++k) {
    const auto cls = static_cast<io::ObjectClass>(k);
    if (predicted[k]) {
      entries.push_back({prediction_colour(cls), std::string(kNames[k]) + " prediction", true});
    }
  }
  if (overlays.detector_grid) {
    entries.push_back({kGrid, "detector grid", true});
  }
  return entries;
}

void draw_legend(Image& img, const BevView& view, Colouring colouring, bool by_class,
                 const Overlays& overlays) {
  const std::vector<LegendEntry> entries = legend_entries(view, colouring, by_class, overlays);
  constexpr int kMargin = 8;
  constexpr int kLine = (kGlyphHeight + 4) * kTextScale;
  constexpr int kSwatch = kGlyphHeight * kTextScale;
  int width = 0;
  for (const LegendEntry& e : entries) {
    width = std::max(width, text_width(e.label, kTextScale));
  }
  const int panel_w = kMargin * 3 + kSwatch + width;
  const int panel_h = kMargin * 2 + kLine * static_cast<int>(entries.size());
  fill_rect(img, kMargin, kMargin, kMargin + panel_w, kMargin + panel_h, kPanel);
  int y = kMargin * 2;
  for (const LegendEntry& e : entries) {
    const int sx = kMargin * 2;
    if (e.swatch_is_box) {
      draw_line(img, sx, y, sx + kSwatch - 1, y, e.colour);
      draw_line(img, sx + kSwatch - 1, y, sx + kSwatch - 1, y + kSwatch - 1, e.colour);
      draw_line(img, sx + kSwatch - 1, y + kSwatch - 1, sx, y + kSwatch - 1, e.colour);
      draw_line(img, sx, y + kSwatch - 1, sx, y, e.colour);
    } else {
      fill_rect(img, sx + 3, y + 3, sx + kSwatch - 3, y + kSwatch - 3, e.colour);
    }
    draw_text(img, sx + kSwatch + kMargin, y, e.label, kText, kTextScale);
    y += kLine;
  }
}

// The longest of 1-2-5 steps of metres that fits a fifth of the picture's width.
void draw_scale_bar(Image& img, double pixels_per_metre) {
  double metres = 1.0;
  for (const double m : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0}) {
    if (m * pixels_per_metre <= 0.2 * img.width) {
      metres = m;
    }
  }
  const int length = static_cast<int>(std::lround(metres * pixels_per_metre));
  constexpr int kMargin = 16;
  const int x0 = kMargin;
  const int y0 = img.height - kMargin;
  fill_rect(img, x0, y0 - 2, x0 + length, y0 + 1, kText);
  fill_rect(img, x0, y0 - 8, x0 + 2, y0 + 1, kText);
  fill_rect(img, x0 + length - 2, y0 - 8, x0 + length, y0 + 1, kText);
  char label[16];
  std::snprintf(label, sizeof label, "%d m", static_cast<int>(metres));
  draw_text(img, x0, y0 - 10 - kGlyphHeight * kTextScale, label, kText, kTextScale);
}

}  // namespace

Image::Image(int w, int h, Rgb background) : width(w), height(h) {
  rgb.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3U);
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = background.r;
    rgb[i + 1] = background.g;
    rgb[i + 2] = background.b;
  }
}

Rgb Image::at(int x, int y) const {
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                         static_cast<std::size_t>(x)) *
                        3U;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

void Image::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width || y >= height) {
    return;
  }
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                         static_cast<std::size_t>(x)) *
                        3U;
  rgb[i] = c.r;
  rgb[i + 1] = c.g;
  rgb[i + 2] = c.b;
}

Rgb class_colour(io::PointClass cls) noexcept {
  constexpr std::array<Rgb, io::kNumPointClasses> kColours{{
      {110, 110, 110},  // unknown
      {90, 75, 60},     // ground
      {70, 70, 80},     // road
      {130, 120, 110},  // sidewalk
      {170, 120, 90},   // building
      {200, 170, 60},   // fence
      {40, 140, 60},    // vegetation
      {180, 180, 230},  // pole
      {230, 140, 40},   // clutter
      {60, 140, 255},   // car
      {255, 70, 70},    // pedestrian
      {250, 230, 60},   // cyclist
  }};
  const auto i = static_cast<std::size_t>(cls);
  return i < kColours.size() ? kColours[i] : kColours[0];
}

Rgb class_colour(io::ObjectClass cls) noexcept {
  switch (cls) {
    case io::ObjectClass::car:
      return class_colour(io::PointClass::car);
    case io::ObjectClass::pedestrian:
      return class_colour(io::PointClass::pedestrian);
    case io::ObjectClass::cyclist:
      return class_colour(io::PointClass::cyclist);
  }
  return class_colour(io::PointClass::unknown);
}

Rgb ground_truth_colour() noexcept {
  return kGroundTruth;
}
Rgb prediction_colour(io::ObjectClass cls) noexcept {
  return brighten(class_colour(cls), 90);
}
Rgb cluster_colour(io::ObjectClass cls) noexcept {
  return brighten(class_colour(cls), 60);
}
Rgb grid_colour() noexcept {
  return kGrid;
}

Image render_bev(const io::Frame& frame, const BevView& view, Colouring colouring,
                 const Overlays& overlays) {
  const double w = (view.y_max - view.y_min) * view.pixels_per_metre;
  const double h = (view.x_max - view.x_min) * view.pixels_per_metre;
  if (!(w >= 1.0 && h >= 1.0 && w <= 16384.0 && h <= 16384.0)) {
    throw std::invalid_argument("render: the view must span 1 to 16384 pixels a side, got " +
                                std::to_string(w) + " x " + std::to_string(h));
  }
  Image img(static_cast<int>(w), static_cast<int>(h), kBackground);
  const Projector p{view};

  // Range rings every 10 m help judge distance.
  for (int r = 10; r <= 120; r += 10) {
    draw_circle(img, p.col(0.0), p.row(0.0), static_cast<double>(r) * view.pixels_per_metre, kRing);
  }

  const bool by_class = colouring == Colouring::by_class && frame.has_point_labels();
  for (std::size_t i = 0; i < frame.points.size(); ++i) {
    const auto& pt = frame.points[i];
    Rgb c;
    if (by_class) {
      c = class_colour(frame.point_class[i]);
    } else if (colouring == Colouring::by_height) {
      c = ramp((pt.z + 2.0) / 4.0);
    } else {
      c = ramp(std::sqrt(std::max(0.0F, pt.intensity)));
    }
    img.set(static_cast<int>(p.col(pt.y)), static_cast<int>(p.row(pt.x)), c);
  }

  for (const ClusterOverlay& cluster : overlays.clusters) {
    const Rgb bright = cluster.colour.value_or(cluster_colour(cluster.cls));
    for (const std::uint32_t id : cluster.point_ids) {
      if (id >= frame.points.size()) {
        continue;
      }
      const auto& pt = frame.points[id];
      const int cx = static_cast<int>(p.col(pt.y));
      const int cy = static_cast<int>(p.row(pt.x));
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          img.set(cx + dx, cy + dy, bright);
        }
      }
    }
  }
  for (const io::Object& o : overlays.ground_truth) {
    if (o.type != io::ObjectType::dont_care) {
      draw_box(img, p, o.box, kGroundTruth);
    }
  }
  for (const io::Object& o : overlays.predictions) {
    const std::optional<io::ObjectClass> cls = io::label_class(o.type);
    draw_box(img, p, o.box, cls ? prediction_colour(*cls) : brighten(kRing, 120));
  }
  if (overlays.detector_grid) {
    const Region& g = *overlays.detector_grid;
    const double left = p.col(g.y_max);
    const double right = p.col(g.y_min);
    const double top = p.row(g.x_max);
    const double bottom = p.row(g.x_min);
    draw_line(img, left, top, right, top, kGrid);
    draw_line(img, right, top, right, bottom, kGrid);
    draw_line(img, right, bottom, left, bottom, kGrid);
    draw_line(img, left, bottom, left, top, kGrid);
  }
  if (view.legend) {
    draw_legend(img, view, colouring, by_class, overlays);
  }
  if (view.scale_bar) {
    draw_scale_bar(img, view.pixels_per_metre);
  }
  return img;
}

}  // namespace mixsup::render
