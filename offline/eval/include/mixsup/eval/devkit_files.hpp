#pragma once
// A data set's label_2 files and a folder of result files read as devkit rows, with the
// checks a user needs before any number is printed.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "mixsup/eval/devkit.hpp"
#include "mixsup/eval/report.hpp"

namespace mixsup::eval::devkit {

struct LoadedFrames {
  std::vector<FrameRows> frames;             // label_2 order (file names sorted)
  std::filesystem::path results_dir;         // where the result files were read
  bool devkit_layout = false;                // RESULTS/data/*.txt, the devkit's own layout
  std::size_t missing_files = 0;             // frames without a result file: no detections
  std::vector<std::string> unmatched_files;  // result stems that are no frame of the data set
};

// DATA/label_2/*.txt (the first `limit`, 0: all) and RESULTS/<id>.txt. RESULTS may be in the
// devkit's layout (only a data/ folder of .txt files inside): then RESULTS/data is read and
// devkit_layout says so. Throws std::runtime_error for: no label_2 folder, RESULTS holding
// both .txt files and a data/ folder, a directory where a result file should be, an
// unreadable file.
[[nodiscard]] LoadedFrames load_frames(const std::filesystem::path& data,
                                       const std::filesystem::path& results, std::size_t limit = 0);

// The table (Markdown) of every class, metric and level, AP R40 and R11, AOS where computed.
[[nodiscard]] std::string format_table(const Result& r);
[[nodiscard]] std::string to_json_text(const Result& r);
// Throws kitti::FileError when the file cannot be written.
void write_json(const std::filesystem::path& file, const Result& r);

}  // namespace mixsup::eval::devkit
