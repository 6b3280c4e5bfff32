#include "mixsup/kitti/label.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "mixsup/kitti/calib.hpp"
#include "mixsup/kitti/format_error.hpp"

#include "text.hpp"

namespace mixsup::kitti {
namespace {

constexpr double kPi = std::numbers::pi;

// The transforms' rounding leaves about 1e-14 of a true zero (a box at y = 0 would read back
// at y = 3e-18): below this, a coordinate (metres) or angle (radians) is zero.
constexpr double kZero = 1e-12;

double snap(double v) {
  return std::fabs(v) < kZero ? 0.0 : v;
}

// (-pi, pi] in double, before the one rounding to float, so angles near the wrap stay exact.
double wrap_angle(double a) {
  double r = std::remainder(a, 2.0 * kPi);
  if (r <= -kPi) {
    r += 2.0 * kPi;
  }
  return r;
}

// The float yaw nearest to angle a, in the contract's float range (-pi_f, pi_f]. Just above
// -pi the nearest float angle is pi_f (a hair above pi), not the next float above -pi: wrap
// those angles before rounding, so a yaw of pi_f written and read back stays pi_f.
float yaw_from(double a) {
  double r = snap(wrap_angle(a));
  if (r < 0.0 && static_cast<float>(r + 2.0 * kPi) <= std::numbers::pi_v<float>) {
    r += 2.0 * kPi;
  }
  return geometry::normalize_yaw(static_cast<float>(r));
}

// The two conversions with the transforms computed once per file.
struct Transforms {
  Eigen::Matrix4d velo_to_rect;
  Eigen::Matrix4d rect_to_velo;

  explicit Transforms(const io::Calib& calib)
      : velo_to_rect(velo_to_rect_matrix(calib)), rect_to_velo(rect_to_velo_matrix(calib)) {}

  [[nodiscard]] Eigen::Vector3f centre(double x, double y, double z, float h) const {
    Eigen::Vector3d p = (rect_to_velo * Eigen::Vector4d(x, y, z, 1.0)).head<3>();
    p.z() += 0.5 * static_cast<double>(h);
    return Eigen::Vector3d(snap(p.x()), snap(p.y()), snap(p.z())).cast<float>();
  }

  [[nodiscard]] geometry::Box to_lidar(const CameraBox& c) const {
    const Eigen::Vector3f p = centre(c.x, c.y, c.z, c.h);
    const float yaw = yaw_from(-c.rotation_y - kPi / 2);
    return {p.x(), p.y(), p.z(), c.l, c.w, c.h, yaw};
  }

  [[nodiscard]] CameraBox to_camera(const geometry::Box& b) const {
    const Eigen::Vector4d bottom(b.x, b.y,
                                 static_cast<double>(b.z) - 0.5 * static_cast<double>(b.h), 1.0);
    const Eigen::Vector3d r = (velo_to_rect * bottom).head<3>();
    CameraBox c;
    c.x = r.x();
    c.y = r.y();
    c.z = r.z();
    c.h = b.h;
    c.w = b.w;
    c.l = b.l;
    c.rotation_y = wrap_angle(-static_cast<double>(b.yaw) - kPi / 2);
    return c;
  }
};

bool same_bits(float a, float b) {
  return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}

constexpr std::array<std::string_view, 16> kColumnNames{
    "type", "truncated", "occluded", "alpha", "left", "top", "right",      "bottom",
    "h",    "w",         "l",        "x",     "y",    "z",   "rotation_y", "score"};

class RowParser {
 public:
  RowParser(const std::filesystem::path& file, std::size_t line,
            const std::vector<std::string_view>& fields)
      : file_(file), line_(line), fields_(fields) {}

  [[nodiscard]] float f32(std::size_t col) const {
    const std::optional<float> v = detail::parse_float(fields_[col]);
    if (!v) {
      fail(col, "float");
    }
    return *v;
  }
  [[nodiscard]] double f64(std::size_t col) const {
    const std::optional<double> v = detail::parse_double(fields_[col]);
    if (!v) {
      fail(col, "float");
    }
    return *v;
  }
  [[nodiscard]] int i32(std::size_t col) const {
    const std::optional<int> v = detail::parse_int(fields_[col]);
    if (!v) {
      fail(col, "integer");
    }
    return *v;
  }

 private:
  [[noreturn]] void fail(std::size_t col, std::string_view kind) const {
    throw FormatError(file_, line_,
                      "column " + std::to_string(col + 1) + " (" + std::string(kColumnNames[col]) +
                          "): bad " + std::string(kind) + " '" + std::string(fields_[col]) + "'");
  }

  const std::filesystem::path& file_;
  std::size_t line_;
  const std::vector<std::string_view>& fields_;
};

// The shortest spelling (of 17 significant digits at most) of the bottom centre that reads back
// to the box's exact centre; 17 digits in the rare case where none does.
void append_location(std::string& out, const Transforms& t, const CameraBox& c,
                     const geometry::Box& box) {
  for (int digits = 6; digits <= 17; ++digits) {
    std::array<std::string, 3> text;
    std::array<double, 3> back{};
    const std::array<double, 3> v{c.x, c.y, c.z};
    for (std::size_t i = 0; i < 3; ++i) {
      detail::append_precision(text[i], v[i], digits);
      back[i] = detail::parse_double(text[i]).value_or(v[i]);
    }
    const Eigen::Vector3f p = t.centre(back[0], back[1], back[2], c.h);
    if ((same_bits(p.x(), box.x) && same_bits(p.y(), box.y) && same_bits(p.z(), box.z)) ||
        digits == 17) {
      out += text[0] + ' ' + text[1] + ' ' + text[2];
      return;
    }
  }
}

void append_rotation(std::string& out, double rotation_y, float yaw) {
  for (int digits = 6; digits <= 17; ++digits) {
    std::string text;
    detail::append_precision(text, rotation_y, digits);
    const double back = detail::parse_double(text).value_or(rotation_y);
    const float y = yaw_from(-back - kPi / 2);
    if (same_bits(y, yaw) || digits == 17) {
      out += text;
      return;
    }
  }
}

}  // namespace

geometry::Box camera_to_lidar(const CameraBox& camera, const io::Calib& calib) {
  return Transforms(calib).to_lidar(camera);
}

CameraBox lidar_to_camera(const geometry::Box& box, const io::Calib& calib) {
  return Transforms(calib).to_camera(box);
}

std::vector<io::Object> read_label_file(const std::filesystem::path& file, const io::Calib& calib) {
  const std::string text = detail::read_text(file);
  const std::vector<std::string_view> lines = detail::split_lines(text);
  const Transforms t(calib);
  std::vector<io::Object> objects;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::size_t line_no = i + 1;
    const std::vector<std::string_view> fields = detail::split_fields(lines[i]);
    if (fields.empty()) {
      continue;
    }
    if (fields.size() != 15 && fields.size() != 16) {
      throw FormatError(
          file, line_no,
          "expected 15 columns (16 with a score), found " + std::to_string(fields.size()));
    }
    const std::optional<io::ObjectType> type = io::parse_object_type(fields[0]);
    if (!type) {
      throw FormatError(file, line_no,
                        "unknown object type '" + std::string(fields[0]) +
                            "' (Car, Van, Truck, Pedestrian, Person_sitting, Cyclist, Tram, Misc "
                            "or DontCare)");
    }
    const RowParser row(file, line_no, fields);
    io::Object o;
    o.type = *type;
    o.truncation = row.f32(1);
    o.occlusion = row.i32(2);
    o.alpha = row.f32(3);
    for (std::size_t k = 0; k < 4; ++k) {
      o.bbox2d[k] = row.f32(4 + k);
    }
    CameraBox c;
    c.h = row.f32(8);
    c.w = row.f32(9);
    c.l = row.f32(10);
    c.x = row.f64(11);
    c.y = row.f64(12);
    c.z = row.f64(13);
    c.rotation_y = row.f64(14);
    if (fields.size() == 16) {
      o.score = row.f32(15);
    }
    if (o.type != io::ObjectType::dont_care) {
      if (!(c.h > 0.0F && c.w > 0.0F && c.l > 0.0F)) {
        throw FormatError(
            file, line_no,
            "dimensions h w l must be positive for a " + std::string(fields[0]) + " row");
      }
      o.box = t.to_lidar(c);
    }
    objects.push_back(o);
  }
  return objects;
}

void write_label_file(const std::filesystem::path& file, std::span<const io::Object> objects,
                      const io::Calib& calib, LabelWriteOptions options) {
  const Transforms t(calib);
  std::string out;
  for (const io::Object& o : objects) {
    out += io::kitti_name(o.type);
    out += ' ';
    detail::append_shortest(out, o.truncation);
    out += ' ';
    out += std::to_string(o.occlusion);
    out += ' ';
    detail::append_shortest(out, o.alpha);
    for (const float v : o.bbox2d) {
      out += ' ';
      detail::append_shortest(out, v);
    }
    out += ' ';
    if (o.type == io::ObjectType::dont_care) {
      out += "-1 -1 -1 -1000 -1000 -1000 -10";
    } else {
      const CameraBox c = t.to_camera(o.box);
      detail::append_shortest(out, c.h);
      out += ' ';
      detail::append_shortest(out, c.w);
      out += ' ';
      detail::append_shortest(out, c.l);
      out += ' ';
      append_location(out, t, c, o.box);
      out += ' ';
      append_rotation(out, c.rotation_y, o.box.yaw);
    }
    if (options.with_score) {
      out += ' ';
      detail::append_shortest(out, o.score);
    }
    out += '\n';
  }
  detail::write_text(file, out);
}

}  // namespace mixsup::kitti
