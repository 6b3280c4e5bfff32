#include "mixsup/kitti/calib.hpp"

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "mixsup/kitti/format_error.hpp"

#include "text.hpp"

namespace mixsup::kitti {
namespace {

enum class Key { p0, p1, p2, p3, r0_rect, tr_velo_to_cam, tr_imu_to_velo };

struct KeySpec {
  std::string_view name;
  std::string_view alias;  // KITTI tracking's spelling
  Key key;
  int values;
};

constexpr KeySpec kKeys[] = {
    {"P0", "", Key::p0, 12},
    {"P1", "", Key::p1, 12},
    {"P2", "", Key::p2, 12},
    {"P3", "", Key::p3, 12},
    {"R0_rect", "R_rect", Key::r0_rect, 9},
    {"Tr_velo_to_cam", "Tr_velo_cam", Key::tr_velo_to_cam, 12},
    {"Tr_imu_to_velo", "Tr_imu_velo", Key::tr_imu_to_velo, 12},
};
constexpr std::size_t kNumKeys = std::size(kKeys);

const KeySpec* find_key(std::string_view name) {
  for (const KeySpec& k : kKeys) {
    if (name == k.name || (!k.alias.empty() && name == k.alias)) {
      return &k;
    }
  }
  return nullptr;
}

// Row-major, as the file lists them.
template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> to_matrix(const std::vector<double>& v) {
  Eigen::Matrix<double, Rows, Cols> m;
  for (int r = 0; r < Rows; ++r) {
    for (int c = 0; c < Cols; ++c) {
      m(r, c) = v[static_cast<std::size_t>(r * Cols + c)];
    }
  }
  return m;
}

template <typename Matrix>
void append_row(std::string& out, std::string_view key, const Matrix& m) {
  out += key;
  out += ':';
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      out += ' ';
      detail::append_shortest_scientific(out, m(r, c));
    }
  }
  out += '\n';
}

Eigen::Matrix4d homogeneous(const Matrix34& m) {
  Eigen::Matrix4d h = Eigen::Matrix4d::Identity();
  h.topRows<3>() = m;
  return h;
}

}  // namespace

io::Calib CalibFile::calib() const {
  io::Calib c;
  c.p2 = p[2].value_or(Matrix34::Zero());
  c.r0_rect = r0_rect;
  c.tr_velo_to_cam = tr_velo_to_cam;
  return c;
}

CalibFile CalibFile::from(const io::Calib& calib) {
  CalibFile f;
  f.p = {calib.p2, calib.p2, calib.p2, calib.p2};
  f.r0_rect = calib.r0_rect;
  f.tr_velo_to_cam = calib.tr_velo_to_cam;
  return f;
}

CalibFile read_calib_file(const std::filesystem::path& file) {
  const std::string text = detail::read_text(file);
  const std::vector<std::string_view> lines = detail::split_lines(text);
  CalibFile out;
  std::array<std::size_t, kNumKeys> seen_on{};  // line number, 0 = not seen
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::size_t line_no = i + 1;
    const std::string_view line = lines[i];
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos) {
      if (detail::split_fields(line).empty()) {
        continue;  // blank line
      }
      throw FormatError(file, line_no, "expected 'KEY: values', found no ':'");
    }
    const std::vector<std::string_view> name_fields = detail::split_fields(line.substr(0, colon));
    if (name_fields.size() != 1) {
      throw FormatError(file, line_no, "expected one key before ':'");
    }
    const KeySpec* spec = find_key(name_fields[0]);
    if (spec == nullptr) {
      continue;  // raw KITTI calibrations carry more keys than the object benchmark needs
    }
    const auto k = static_cast<std::size_t>(spec->key);
    if (seen_on[k] != 0) {
      throw FormatError(
          file, line_no,
          "key " + std::string(spec->name) + " repeats line " + std::to_string(seen_on[k]));
    }
    seen_on[k] = line_no;
    const std::vector<std::string_view> fields = detail::split_fields(line.substr(colon + 1));
    if (fields.size() != static_cast<std::size_t>(spec->values)) {
      throw FormatError(file, line_no,
                        "key " + std::string(spec->name) + " needs " +
                            std::to_string(spec->values) + " values, found " +
                            std::to_string(fields.size()));
    }
    std::vector<double> values;
    values.reserve(fields.size());
    for (std::size_t f = 0; f < fields.size(); ++f) {
      const std::optional<double> v = detail::parse_double(fields[f]);
      if (!v) {
        throw FormatError(file, line_no,
                          "key " + std::string(spec->name) + " value " + std::to_string(f + 1) +
                              ": bad number '" + std::string(fields[f]) + "'");
      }
      values.push_back(*v);
    }
    switch (spec->key) {
      case Key::p0:
      case Key::p1:
      case Key::p2:
      case Key::p3:
        out.p[k] = to_matrix<3, 4>(values);
        break;
      case Key::r0_rect:
        out.r0_rect = to_matrix<3, 3>(values);
        break;
      case Key::tr_velo_to_cam:
        out.tr_velo_to_cam = to_matrix<3, 4>(values);
        break;
      case Key::tr_imu_to_velo:
        out.tr_imu_to_velo = to_matrix<3, 4>(values);
        break;
    }
  }
  for (const Key required : {Key::p2, Key::r0_rect, Key::tr_velo_to_cam}) {
    const auto k = static_cast<std::size_t>(required);
    if (seen_on[k] == 0) {
      throw FormatError(file, "missing required key " + std::string(kKeys[k].name));
    }
  }
  return out;
}

void write_calib_file(const std::filesystem::path& file, const CalibFile& calib) {
  if (!calib.p[2]) {
    throw FileError(file, "refusing to write a calib without P2");
  }
  std::string out;
  for (std::size_t i = 0; i < calib.p.size(); ++i) {
    if (calib.p[i]) {
      append_row(out, kKeys[i].name, *calib.p[i]);
    }
  }
  append_row(out, "R0_rect", calib.r0_rect);
  append_row(out, "Tr_velo_to_cam", calib.tr_velo_to_cam);
  if (calib.tr_imu_to_velo) {
    append_row(out, "Tr_imu_to_velo", *calib.tr_imu_to_velo);
  }
  detail::write_text(file, out);
}

Eigen::Matrix4d velo_to_rect_matrix(const io::Calib& calib) {
  Eigen::Matrix4d r0 = Eigen::Matrix4d::Identity();
  r0.topLeftCorner<3, 3>() = calib.r0_rect;
  return r0 * homogeneous(calib.tr_velo_to_cam);
}

Eigen::Matrix4d rect_to_velo_matrix(const io::Calib& calib) {
  // A general inverse: the published rotations are rounded and not exactly orthonormal.
  return velo_to_rect_matrix(calib).inverse();
}

Eigen::Vector3d velo_to_rect(const io::Calib& calib, const Eigen::Vector3d& velo) {
  return (velo_to_rect_matrix(calib) * velo.homogeneous()).head<3>();
}

Eigen::Vector3d rect_to_velo(const io::Calib& calib, const Eigen::Vector3d& rect) {
  return (rect_to_velo_matrix(calib) * rect.homogeneous()).head<3>();
}

Eigen::Vector2d project_to_image(const io::Calib& calib, const Eigen::Vector3d& rect) {
  const Eigen::Vector3d h = calib.p2 * rect.homogeneous();
  return h.head<2>() / h.z();
}

}  // namespace mixsup::kitti
