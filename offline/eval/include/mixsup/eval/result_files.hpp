#pragma once
// Predictions on disk as KITTI result files: one label_2-style file per frame,
//   RESULTS/NNNNNN.txt   type truncated occluded alpha left top right bottom h w l x y z ry score
// so KITTI's devkit and its ports read ours and we read theirs. Boxes go through the frame's
// calib (io/kitti/README.md); a frame without detections has an empty file, and when reading, a
// missing file means no detections. Errors are kitti::FileError / FormatError naming the file.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mixsup/io/frame.hpp"

namespace mixsup::eval {

// What evaluation needs of a data set: every frame's label rows and calib, without points.
struct GroundTruth {
  std::vector<std::string> ids;
  std::vector<std::optional<io::Calib>> calibs;
  std::vector<std::vector<io::Object>> objects;  // as kitti::read_frame fills them
};

// Every frame of DIR (kitti::list_frames order), or the first `limit` (0: all). Points are
// read (read_frame needs them for num_points and synthetic difficulty) and dropped at once.
[[nodiscard]] GroundTruth load_ground_truth(const std::filesystem::path& dir,
                                            std::size_t limit = 0);

struct ResultFolder {
  std::vector<std::vector<io::Object>> predictions;  // aligned with the ids asked for
  std::size_t missing_files = 0;                     // frames read as "no detections"
  std::vector<std::string> unmatched_files;          // *.txt stems that are not among the ids
};

// Reads RESULTS/<id>.txt for each id. Throws FileError if RESULTS is not a directory, and
// FormatError for a bad row or for rows in a file whose frame has no calib. A row without the
// score column reads with score 1.
[[nodiscard]] ResultFolder read_result_folder(const std::filesystem::path& results,
                                              std::span<const std::string> ids,
                                              std::span<const std::optional<io::Calib>> calibs);

struct ResultWriteOptions {
  // Fill bbox2d, truncation and alpha by projecting each box through P2, as KITTI's evaluator
  // scores nothing without a 2-D box. Off: write them as the objects hold them.
  bool fill_image_fields = true;
  int image_width = 1242;
  int image_height = 375;
};

// Camera 2's 2-D box, truncation and alpha of each detection (kitti::project_box).
void fill_image_fields(std::span<io::Object> detections, const io::Calib& calib,
                       int image_width = 1242, int image_height = 375);

void write_result_file(const std::filesystem::path& file, std::span<const io::Object> detections,
                       const io::Calib& calib, const ResultWriteOptions& options = {});

// Creates RESULTS if needed and writes one file per id. Throws std::invalid_argument when the
// spans differ in length or a frame with detections has no calib.
void write_result_folder(const std::filesystem::path& results, std::span<const std::string> ids,
                         std::span<const std::optional<io::Calib>> calibs,
                         std::span<const std::vector<io::Object>> predictions,
                         const ResultWriteOptions& options = {});

}  // namespace mixsup::eval
