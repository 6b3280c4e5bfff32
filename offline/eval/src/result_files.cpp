#include "mixsup/eval/result_files.hpp"

#include <algorithm>
#include <stdexcept>
#include <system_error>
#include <unordered_set>

#include "mixsup/kitti/dataset.hpp"
#include "mixsup/kitti/format_error.hpp"
#include "mixsup/kitti/image.hpp"
#include "mixsup/kitti/label.hpp"

namespace mixsup::eval {
namespace {

// For a frame without a calib: lets the reader and writer run on files without rows (which is
// all such a frame may have) without inverting a zero matrix.
io::Calib stand_in_calib() {
  io::Calib c;
  c.tr_velo_to_cam.leftCols<3>().setIdentity();
  return c;
}

}  // namespace

GroundTruth load_ground_truth(const std::filesystem::path& dir, std::size_t limit) {
  std::vector<std::string> ids = kitti::list_frames(dir);
  if (limit > 0 && ids.size() > limit) {
    ids.resize(limit);
  }
  GroundTruth gt;
  gt.calibs.reserve(ids.size());
  gt.objects.reserve(ids.size());
  for (const std::string& id : ids) {
    io::Frame f = kitti::read_frame(dir, id);
    gt.calibs.push_back(f.calib);
    gt.objects.push_back(std::move(f.objects));
  }
  gt.ids = std::move(ids);
  return gt;
}

ResultFolder read_result_folder(const std::filesystem::path& results,
                                std::span<const std::string> ids,
                                std::span<const std::optional<io::Calib>> calibs) {
  if (ids.size() != calibs.size()) {
    throw std::invalid_argument("read_result_folder: " + std::to_string(ids.size()) + " ids but " +
                                std::to_string(calibs.size()) + " calibs");
  }
  std::error_code ec;
  if (!std::filesystem::is_directory(results, ec)) {
    throw kitti::FileError(results, "not a directory of KITTI result files");
  }
  ResultFolder out;
  out.predictions.resize(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const std::filesystem::path file = results / (ids[i] + ".txt");
    if (!std::filesystem::exists(file, ec)) {
      ++out.missing_files;
      continue;
    }
    // A calib-less frame may have an empty file; rows would land in no known frame.
    std::vector<io::Object> rows =
        kitti::read_label_file(file, calibs[i].value_or(stand_in_calib()));
    if (!calibs[i] && !rows.empty()) {
      throw kitti::FormatError(file, "frame '" + ids[i] +
                                         "' has no calib: cannot place its detections in the "
                                         "LiDAR frame");
    }
    out.predictions[i] = std::move(rows);
  }
  const std::unordered_set<std::string> known(ids.begin(), ids.end());
  for (const auto& entry : std::filesystem::directory_iterator(results)) {
    if (entry.is_regular_file() && entry.path().extension() == ".txt" &&
        !known.contains(entry.path().stem().string())) {
      out.unmatched_files.push_back(entry.path().stem().string());
    }
  }
  std::sort(out.unmatched_files.begin(), out.unmatched_files.end());
  return out;
}

void fill_image_fields(std::span<io::Object> detections, const io::Calib& calib, int image_width,
                       int image_height) {
  const kitti::ImageSize size{image_width, image_height};
  for (io::Object& o : detections) {
    if (o.type == io::ObjectType::dont_care) {
      continue;
    }
    const kitti::ImageBox ib = kitti::project_box(o.box, calib, size);
    o.bbox2d = ib.bbox2d;
    o.truncation = ib.truncation;
    o.alpha = kitti::observation_angle(o.box, calib);
  }
}

void write_result_file(const std::filesystem::path& file, std::span<const io::Object> detections,
                       const io::Calib& calib, const ResultWriteOptions& options) {
  std::vector<io::Object> rows(detections.begin(), detections.end());
  if (options.fill_image_fields) {
    fill_image_fields(rows, calib, options.image_width, options.image_height);
  }
  kitti::write_label_file(file, rows, calib, {.with_score = true});
}

void write_result_folder(const std::filesystem::path& results, std::span<const std::string> ids,
                         std::span<const std::optional<io::Calib>> calibs,
                         std::span<const std::vector<io::Object>> predictions,
                         const ResultWriteOptions& options) {
  if (ids.size() != calibs.size() || ids.size() != predictions.size()) {
    throw std::invalid_argument("write_result_folder: " + std::to_string(ids.size()) + " ids, " +
                                std::to_string(calibs.size()) + " calibs, " +
                                std::to_string(predictions.size()) + " prediction lists");
  }
  std::error_code ec;
  std::filesystem::create_directories(results, ec);
  if (ec) {
    throw kitti::FileError(results, "cannot create directory: " + ec.message());
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (!calibs[i] && !predictions[i].empty()) {
      throw std::invalid_argument("write_result_folder: frame '" + ids[i] +
                                  "' has detections but no calib");
    }
    write_result_file(results / (ids[i] + ".txt"), predictions[i],
                      calibs[i].value_or(stand_in_calib()), options);
  }
}

}  // namespace mixsup::eval
