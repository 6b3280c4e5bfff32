#pragma once
// Bird's-eye-view pictures of a frame: points coloured by class, intensity or height, with
// ground-truth boxes, cluster labels and predictions drawn over them. Image up is +x (forward),
// image left is +y (left), as a driver looking down on the scene from above would see it.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <vector>

#include "mixsup/geometry/box.hpp"
#include "mixsup/io/frame.hpp"

namespace mixsup::render {

struct Rgb {
  std::uint8_t r;
  std::uint8_t g;
  std::uint8_t b;
};

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes per pixel

  Image(int w, int h, Rgb background);
  [[nodiscard]] Rgb at(int x, int y) const;
  void set(int x, int y, Rgb c);  // ignores pixels outside the image
};

struct BevView {
  float x_min = -60.0F;
  float x_max = 60.0F;
  float y_min = -60.0F;
  float y_max = 60.0F;
  float pixels_per_metre = 10.0F;
  // A legend of what is drawn (top left) and a scale bar (bottom left).
  bool legend = true;
  bool scale_bar = true;
  // What the white boxes are, in the legend: "ground truth", or "box labels" of a label set.
  const char* truth_name = "ground truth";
};

// A rectangle of the ground plane in the LiDAR frame, metres.
struct Region {
  float x_min;
  float x_max;
  float y_min;
  float y_max;
};

enum class Colouring { by_class, by_intensity, by_height };

// A cluster label to draw: its points (indices into the frame) and its class.
struct ClusterOverlay {
  io::ObjectClass cls;
  std::span<const std::uint32_t> point_ids;
  // Drawn in this colour instead of the class's (e.g. one colour per instance); the legend
  // then says "clusters: a colour each" instead of naming the class's colour.
  std::optional<Rgb> colour{};
};

struct Overlays {
  std::span<const io::Object> ground_truth;  // DontCare rows are skipped
  std::span<const ClusterOverlay> clusters;
  std::span<const io::Object> predictions;  // drawn in their class's colour, brightened
  std::optional<Region> detector_grid;      // outlined: where the detector looks
};

[[nodiscard]] Rgb class_colour(io::PointClass cls) noexcept;
[[nodiscard]] Rgb class_colour(io::ObjectClass cls) noexcept;
// The colours of the overlays, for the legend and for tests.
[[nodiscard]] Rgb ground_truth_colour() noexcept;
[[nodiscard]] Rgb prediction_colour(io::ObjectClass cls) noexcept;
[[nodiscard]] Rgb cluster_colour(io::ObjectClass cls) noexcept;
[[nodiscard]] Rgb grid_colour() noexcept;

// Throws std::invalid_argument for an empty or inverted view, or one over 16k pixels a side.
[[nodiscard]] Image render_bev(const io::Frame& frame, const BevView& view, Colouring colouring,
                               const Overlays& overlays);

// Writes an 8-bit RGB PNG; throws std::runtime_error naming the path on failure.
void write_png(const std::filesystem::path& path, const Image& image);

}  // namespace mixsup::render
