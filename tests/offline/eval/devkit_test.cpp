// The devkit-exact evaluator: its reading and overlap rules on constructed rows, and every
// committed oracle case (devkit_oracle/README.md) against the precision arrays that KITTI's
// own evaluate_object.cpp wrote for it.

#include "mixsup/eval/devkit.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/eval/devkit_files.hpp"

namespace mixsup::eval::devkit {
namespace {

namespace fs = std::filesystem;

TEST(DevkitRows, GroundTruthReadsFifteenFields) {
  const auto rows = parse_ground_truth(
      "Car 0.00 0 -1.58 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 46.70 -1.59\n"
      "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10\n");
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[0].type, "Car");
  EXPECT_DOUBLE_EQ(rows[0].y2, 200.12);
  EXPECT_DOUBLE_EQ(rows[0].t3, 46.70);
  EXPECT_DOUBLE_EQ(rows[1].t1, -1000.0);
}

TEST(DevkitRows, DetectionWithoutScoreIsSkippedAndTheNextLineRead) {
  const auto rows = parse_detections(
      "Car -1 -1 0.1 10 20 30 60 1.5 1.6 3.9 1 1.6 20 0.1\n"
      "Pedestrian -1 -1 0.2 10 20 30 60 1.7 0.6 0.8 2 1.6 15 0.3 0.75\n");
  ASSERT_EQ(rows.size(), 1U);
  EXPECT_EQ(rows[0].type, "Pedestrian");
  EXPECT_DOUBLE_EQ(rows[0].score, 0.75);
}

TEST(DevkitRows, FractionalOcclusionShiftsTheFieldsAsFscanfDoes) {
  // %d takes "0" of "0.00" and %lf then reads ".00" as alpha: every later field moves by one.
  const auto rows = parse_ground_truth(
      "Car 0.00 0.00 -1.58 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 46.70 -1.59\n"
      "Van 0.00 0 0.5 1 2 3 4 2 2 5 1 1.7 30 0.2\n");
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[0].occlusion, 0);
  EXPECT_DOUBLE_EQ(rows[0].alpha, 0.0);
  EXPECT_DOUBLE_EQ(rows[0].x1, -1.58);
  EXPECT_DOUBLE_EQ(rows[0].ry, 46.70);
  EXPECT_EQ(rows[1].type, "Van");  // "-1.59" starts a record that fails, then "Van" reads
}

TEST(DevkitRows, DirectoryIsAClearError) {
  const fs::path dir = fs::temp_directory_path() / "mixsup_devkit_dir_test";
  fs::create_directories(dir / "000000.txt");
  try {
    (void)read_text(dir / "000000.txt");
    FAIL() << "read a directory";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(DevkitRows, ResultsWithBothLayoutsAreRefused) {
  const fs::path d = fs::temp_directory_path() / "mixsup_devkit_layout_test";
  fs::remove_all(d);
  fs::create_directories(d / "data" / "label_2");
  fs::create_directories(d / "res" / "data");
  std::ofstream(d / "data" / "label_2" / "000000.txt") << "";
  std::ofstream(d / "res" / "data" / "000000.txt") << "";
  EXPECT_TRUE(load_frames(d / "data", d / "res").devkit_layout);
  std::ofstream(d / "res" / "000000.txt") << "";
  EXPECT_THROW((void)load_frames(d / "data", d / "res"), std::runtime_error);
  fs::remove_all(d);
}

Row box(double x, double z, double l, double w, double ry, double y = 1.6, double h = 1.5) {
  Row r;
  r.type = "Car";
  r.t1 = x;
  r.t2 = y;
  r.t3 = z;
  r.l = l;
  r.w = w;
  r.h = h;
  r.ry = ry;
  return r;
}

TEST(DevkitOverlap, GroundIsInTheCameraXZPlaneWithLengthAlongXAtZeroYaw) {
  // 4 x 2 m, shifted 1 m along x: intersection 3 x 2 = 6, union 10.
  EXPECT_NEAR(ground_overlap(box(1, 0, 4, 2, 0), box(0, 0, 4, 2, 0), -1), 0.6, 1e-12);
  // The same shift along z cuts the 2 m width: 4 x 1 = 4, union 12.
  EXPECT_NEAR(ground_overlap(box(0, 1, 4, 2, 0), box(0, 0, 4, 2, 0), -1), 1.0 / 3.0, 1e-12);
  // A quarter turn of a square changes nothing; of the 4 x 2 box it leaves a 2 x 2 core.
  EXPECT_NEAR(ground_overlap(box(0, 0, 2, 2, M_PI / 2), box(0, 0, 2, 2, 0), -1), 1.0, 1e-12);
  EXPECT_NEAR(ground_overlap(box(0, 0, 4, 2, M_PI / 2), box(0, 0, 4, 2, 0), -1), 4.0 / 12.0, 1e-12);
  EXPECT_EQ(ground_overlap(box(10, 0, 4, 2, 0), box(0, 0, 4, 2, 0), -1), 0.0);
}

TEST(DevkitOverlap, ThreeDUsesTheCameraYExtentAboveTheBottom) {
  // Bottoms at y = 1.6 and 2.1 (camera y points down), 1.5 m tall: 1.0 m shared.
  const double v = box3d_overlap(box(0, 0, 4, 2, 0, 2.1), box(0, 0, 4, 2, 0, 1.6), -1);
  EXPECT_NEAR(v, 8.0 / (12.0 + 12.0 - 8.0), 1e-12);
  // Criterion 0: the share of the first box.
  EXPECT_NEAR(box3d_overlap(box(0, 0, 4, 2, 0, 2.1), box(0, 0, 4, 2, 0, 1.6), 0), 8.0 / 12.0,
              1e-12);
}

// --- oracle cases -------------------------------------------------------------------------

std::vector<std::vector<double>> read_stats(const fs::path& file) {
  std::vector<std::vector<double>> lines;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::vector<double> v;
    double x = 0;
    while (s >> x) {
      v.push_back(x);
    }
    if (!v.empty()) {
      lines.push_back(v);
    }
  }
  return lines;
}

constexpr std::array<const char*, 3> kFileClass{"car", "pedestrian", "cyclist"};

// Compares one metric of one class with the devkit's stats file; returns the number of values.
std::size_t expect_matches(const fs::path& file, const MetricResult& m, bool aos,
                           const std::string& what) {
  const bool present = fs::exists(file);
  EXPECT_EQ(present, aos ? m.has_aos : m.evaluated) << what << ": " << file;
  if (!present) {
    return 0;
  }
  const auto lines = read_stats(file);
  EXPECT_EQ(lines.size(), 3U) << file;
  std::size_t n = 0;
  for (std::size_t level = 0; level < std::min<std::size_t>(3, lines.size()); ++level) {
    const PrecisionSamples& ours = aos ? m.levels[level].aos : m.levels[level].precision;
    EXPECT_EQ(lines[level].size(), ours.size()) << file;
    for (std::size_t i = 0; i < std::min(ours.size(), lines[level].size()); ++i) {
      EXPECT_NEAR(ours[i], lines[level][i], 1e-4)
          << what << " level " << level << " sample " << i << " (" << file << ")";
      ++n;
    }
  }
  return n;
}

TEST(DevkitOracle, EveryCommittedCaseMatchesTheDevkit) {
  const fs::path cases = MIXSUP_DEVKIT_CASES;
  std::size_t compared = 0;
  std::size_t num_cases = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(cases)) {
    const fs::path dir = e.path();
    fs::path labels_root = dir;
    if (!fs::exists(dir / "label_2")) {
      labels_root = MIXSUP_KITTI_DATA_DIR;  // the real-frames case: labels stay in shared/
      if (!fs::exists(labels_root / "label_2")) {
        std::cerr << "skipping " << dir << ": " << labels_root << " is missing\n";
        continue;
      }
    }
    const LoadedFrames loaded = load_frames(labels_root, dir / "results");
    EXPECT_TRUE(loaded.devkit_layout);
    const Result r = evaluate(loaded.frames);
    ++num_cases;
    for (std::size_t c = 0; c < 3; ++c) {
      const ClassResult& cr = r.classes[c];
      const std::string stem = std::string("stats_") + kFileClass[c];
      const std::string what = dir.filename().string() + " " + kFileClass[c];
      compared += expect_matches(dir / "expected" / (stem + "_detection.txt"), cr.of(Metric::image),
                                 false, what + " 2D");
      compared += expect_matches(dir / "expected" / (stem + "_orientation.txt"),
                                 cr.of(Metric::image), true, what + " AOS");
      compared += expect_matches(dir / "expected" / (stem + "_detection_ground.txt"),
                                 cr.of(Metric::ground), false, what + " BEV");
      compared += expect_matches(dir / "expected" / (stem + "_detection_3d.txt"),
                                 cr.of(Metric::box3d), false, what + " 3D");
    }
  }
  EXPECT_GE(num_cases, 5U);
  EXPECT_GT(compared, 1000U);
  std::cout << "compared " << compared << " precision / AOS samples over " << num_cases
            << " cases\n";
}

TEST(DevkitOracle, TheBoundaryCaseIsNotTrivial) {
  // Guards the oracle itself: the boundary case must have ignored and valid objects on both
  // sides of 25 px and IoU 0.7, so the precision it checks is neither all 1 nor all 0.
  const fs::path dir = fs::path(MIXSUP_DEVKIT_CASES) / "boundaries";
  const Result r = evaluate(load_frames(dir, dir / "results").frames);
  const LevelResult& mod = r.of(io::ObjectClass::car).of(Metric::box3d).levels[1];
  EXPECT_GT(mod.num_gt, 0U);
  EXPECT_GT(mod.ap_r40, 0.0);
  EXPECT_LT(mod.ap_r40, 100.0);
}

}  // namespace
}  // namespace mixsup::eval::devkit
