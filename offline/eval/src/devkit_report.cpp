#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "mixsup/eval/devkit_files.hpp"

namespace mixsup::eval::devkit {
namespace {

constexpr std::array<const char*, 3> kLevelNames{"Easy", "Moderate", "Hard"};

std::string cell(const std::optional<double>& v) {
  if (!v) {
    return "-";
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", *v);
  return buf;
}

// "-": the devkit did not evaluate this class and metric (no detection of it) or there is no
// ground truth at the level.
std::optional<double> level_value(const MetricResult& m, const LevelResult& l, bool aos,
                                  Interpolation i) {
  if (!m.evaluated || l.num_gt == 0 || (aos && !m.has_aos)) {
    return std::nullopt;
  }
  const bool r40 = i == Interpolation::r40;
  return aos ? (r40 ? l.aos_r40 : l.aos_r11) : (r40 ? l.ap_r40 : l.ap_r11);
}

nlohmann::json value_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

std::string format_table(const Result& r) {
  std::string out = "KITTI devkit (evaluate_object.cpp rules): " + std::to_string(r.num_frames) +
                    " frames, " + std::to_string(r.num_detections) + " detections\n";
  out += "min overlap 2D: Car " + cell(r.options.min_overlap[0][0]) + " Ped " +
         cell(r.options.min_overlap[0][1]) + " Cyc " + cell(r.options.min_overlap[0][2]) +
         "; BEV/3D: Car " + cell(r.options.min_overlap[2][0]) + " Ped " +
         cell(r.options.min_overlap[2][1]) + " Cyc " + cell(r.options.min_overlap[2][2]) + "\n";
  out += std::string("AOS ") +
         (r.compute_aos ? "computed" : "not computed (a detection has alpha -10)") +
         "; DontCare in BEV/3D: " +
         (r.options.dont_care_2d_in_3d ? "2-D regions (not the devkit)" : "as the devkit") + "\n\n";
  out +=
      "| class | metric | Easy R40 | Moderate R40 | Hard R40 | Easy R11 | Moderate R11 | Hard R11 "
      "| GT Easy/Mod/Hard |\n|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
  struct Line {
    Metric metric;
    bool aos;
    const char* label;
  };
  const std::array<Line, 4> lines{{{Metric::image, false, "2D"},
                                   {Metric::image, true, "AOS"},
                                   {Metric::ground, false, "BEV"},
                                   {Metric::box3d, false, "3D"}}};
  for (const ClassResult& c : r.classes) {
    for (const Line& line : lines) {
      const MetricResult& m = c.of(line.metric);
      out += "| " + std::string(io::name(c.cls)) + " | " + line.label + " |";
      for (const Interpolation i : {Interpolation::r40, Interpolation::r11}) {
        for (const LevelResult& l : m.levels) {
          out += " " + cell(level_value(m, l, line.aos, i)) + " |";
        }
      }
      out += " " + std::to_string(m.levels[0].num_gt) + "/" + std::to_string(m.levels[1].num_gt) +
             "/" + std::to_string(m.levels[2].num_gt) + " |\n";
    }
  }
  for (const Line& line : lines) {
    out += std::string("| mean | ") + line.label + " |";
    for (const Interpolation i : {Interpolation::r40, Interpolation::r11}) {
      for (std::size_t level = 0; level < 3; ++level) {
        out +=
            " " + cell(line.aos ? r.mean_aos(level, i) : r.mean_ap(line.metric, level, i)) + " |";
      }
    }
    out += " |\n";
  }
  return out;
}

std::string to_json_text(const Result& r) {
  nlohmann::json j;
  j["protocol"] = "kitti";
  j["evaluator"] = "devkit (evaluate_object.cpp, 41 recall points)";
  j["num_frames"] = r.num_frames;
  j["num_detections"] = r.num_detections;
  j["compute_aos"] = r.compute_aos;
  j["options"]["min_overlap"] = r.options.min_overlap;
  j["options"]["dont_care_2d_in_3d"] = r.options.dont_care_2d_in_3d;
  for (const ClassResult& c : r.classes) {
    nlohmann::json cj;
    for (int mi = 0; mi < kNumMetrics; ++mi) {
      const MetricResult& m = c.metrics[static_cast<std::size_t>(mi)];
      nlohmann::json mj;
      mj["evaluated"] = m.evaluated;
      for (std::size_t level = 0; level < 3; ++level) {
        const LevelResult& l = m.levels[level];
        nlohmann::json lj;
        lj["num_gt"] = l.num_gt;
        lj["thresholds"] = l.thresholds;
        lj["ap_r40"] = value_json(level_value(m, l, false, Interpolation::r40));
        lj["ap_r11"] = value_json(level_value(m, l, false, Interpolation::r11));
        lj["precision"] = l.precision;
        if (m.has_aos) {
          lj["aos_r40"] = value_json(level_value(m, l, true, Interpolation::r40));
          lj["aos_r11"] = value_json(level_value(m, l, true, Interpolation::r11));
          lj["aos"] = l.aos;
        }
        mj[kLevelNames[level]] = lj;
      }
      cj[std::string(name(static_cast<Metric>(mi)))] = mj;
    }
    j["classes"][std::string(io::name(c.cls))] = cj;
  }
  for (int mi = 0; mi < kNumMetrics; ++mi) {
    const auto metric = static_cast<Metric>(mi);
    for (std::size_t level = 0; level < 3; ++level) {
      j["mean"][std::string(name(metric))][kLevelNames[level]]["ap_r40"] =
          value_json(r.mean_ap(metric, level, Interpolation::r40));
      j["mean"][std::string(name(metric))][kLevelNames[level]]["ap_r11"] =
          value_json(r.mean_ap(metric, level, Interpolation::r11));
    }
  }
  for (std::size_t level = 0; level < 3; ++level) {
    j["mean"]["AOS"][kLevelNames[level]]["aos_r40"] =
        value_json(r.mean_aos(level, Interpolation::r40));
    j["mean"]["AOS"][kLevelNames[level]]["aos_r11"] =
        value_json(r.mean_aos(level, Interpolation::r11));
  }
  return j.dump(2) + "\n";
}

void write_json(const std::filesystem::path& file, const Result& r) {
  write_text(file, to_json_text(r));
}

}  // namespace mixsup::eval::devkit
