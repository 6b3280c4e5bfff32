#include "mixsup/eval/report.hpp"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>

#include "mixsup/kitti/format_error.hpp"

namespace mixsup::eval {
namespace {

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string ap_cell(const std::optional<double>& ap) {
  return ap ? fixed(*ap, 2) : "-";
}

std::string_view difficulty_name(DifficultySource s) {
  return s == DifficultySource::given ? "given" : "kitti_2d";
}

std::string_view dont_care_name(DontCareRule r) {
  return r == DontCareRule::image_box ? "image_box" : "none";
}

std::string thresholds_text(const IouThresholds& t, Metric m) {
  std::string out;
  for (int c = 0; c < io::kNumObjectClasses; ++c) {
    const auto cls = static_cast<io::ObjectClass>(c);
    out += (c > 0 ? " " : "") + std::string(io::name(cls)) + " " + fixed(t.at(m, cls), 2);
  }
  return out;
}

nlohmann::json ap_json(const Curve& c, Interpolation i) {
  return c.defined() ? nlohmann::json(c.ap(i)) : nlohmann::json(nullptr);
}

nlohmann::json curve_json(const Curve& c) {
  nlohmann::json j;
  j["num_gt"] = c.num_gt;
  j["num_ignored_gt"] = c.num_ignored_gt;
  j["ap_r40"] = ap_json(c, Interpolation::r40);
  j["ap_r11"] = ap_json(c, Interpolation::r11);
  j["thresholds"] = c.thresholds;
  nlohmann::json tp = nlohmann::json::array();
  nlohmann::json fp = nlohmann::json::array();
  nlohmann::json fn = nlohmann::json::array();
  for (const Counts& k : c.counts) {
    tp.push_back(k.tp);
    fp.push_back(k.fp);
    fn.push_back(k.fn);
  }
  j["tp"] = tp;
  j["fp"] = fp;
  j["fn"] = fn;
  j["recall"] = c.recall;
  j["precision"] = c.precision;
  j["aos_r40"] = c.defined() ? nlohmann::json(c.aos_r40) : nlohmann::json(nullptr);
  j["aos_r11"] = c.defined() ? nlohmann::json(c.aos_r11) : nlohmann::json(nullptr);
  j["aos"] = c.aos;
  return j;
}

}  // namespace

std::string format_table(const EvalResult& r) {
  const EvalConfig& cfg = r.config;
  std::string out = "KITTI-style AP: " + std::to_string(r.num_frames) + " frames, " +
                    std::to_string(r.num_predictions) + " predictions\n";
  out += "IoU 3D: " + thresholds_text(cfg.iou, Metric::box3d) +
         "; IoU BEV: " + thresholds_text(cfg.iou, Metric::bev) + "\n";
  out += "difficulty " + std::string(difficulty_name(cfg.difficulty)) + ", detection min height " +
         (cfg.detection_min_height ? "on" : "off") + ", DontCare " +
         std::string(dont_care_name(cfg.dont_care)) + "\n\n";
  out +=
      "| class | metric | Easy R40 | Moderate R40 | Hard R40 | Easy R11 | Moderate R11 | Hard R11 "
      "| GT Easy/Mod/Hard |\n|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const ClassResult& c : r.classes) {
    for (int m = 0; m < kNumMetrics; ++m) {
      const auto metric = static_cast<Metric>(m);
      out += "| " + std::string(io::name(c.cls)) + " | " + std::string(name(metric)) + " |";
      std::string gt;
      for (const Interpolation i : {Interpolation::r40, Interpolation::r11}) {
        for (const io::Difficulty level : kLevels) {
          const Curve& curve = c.curve(metric, level);
          out += " " + ap_cell(curve.defined() ? std::optional(curve.ap(i)) : std::nullopt) + " |";
        }
      }
      for (const io::Difficulty level : kLevels) {
        gt += (gt.empty() ? "" : "/") + std::to_string(c.curve(metric, level).num_gt);
      }
      out += " " + gt + " |\n";
    }
    // AOS on the BEV matches: the heading's sign counts here, not in AP.
    out += "| " + std::string(io::name(c.cls)) + " | AOS BEV |";
    for (const Interpolation i : {Interpolation::r40, Interpolation::r11}) {
      for (const io::Difficulty level : kLevels) {
        const Curve& curve = c.curve(Metric::bev, level);
        out += " " +
               ap_cell(curve.defined()
                           ? std::optional(i == Interpolation::r40 ? curve.aos_r40 : curve.aos_r11)
                           : std::nullopt) +
               " |";
      }
    }
    out += " |\n";
  }
  for (int m = 0; m < kNumMetrics; ++m) {
    const auto metric = static_cast<Metric>(m);
    out += "| mean | " + std::string(name(metric)) + " |";
    for (const Interpolation i : {Interpolation::r40, Interpolation::r11}) {
      for (const io::Difficulty level : kLevels) {
        out += " " + ap_cell(r.mean_ap(metric, level, i)) + " |";
      }
    }
    out += " |\n";
  }
  return out;
}

std::string to_json(const EvalResult& r) {
  nlohmann::json j;
  const EvalConfig& cfg = r.config;
  nlohmann::json config;
  for (int m = 0; m < kNumMetrics; ++m) {
    const auto metric = static_cast<Metric>(m);
    nlohmann::json t;
    for (int c = 0; c < io::kNumObjectClasses; ++c) {
      const auto cls = static_cast<io::ObjectClass>(c);
      t[std::string(io::name(cls))] = cfg.iou.at(metric, cls);
    }
    config["iou"][std::string(name(metric))] = t;
  }
  config["difficulty"] = difficulty_name(cfg.difficulty);
  config["detection_min_height"] = cfg.detection_min_height;
  config["dont_care"] = dont_care_name(cfg.dont_care);
  j["config"] = config;
  j["num_frames"] = r.num_frames;
  j["num_predictions"] = r.num_predictions;
  nlohmann::json classes;
  for (const ClassResult& c : r.classes) {
    nlohmann::json cj;
    for (int m = 0; m < kNumMetrics; ++m) {
      const auto metric = static_cast<Metric>(m);
      for (const io::Difficulty level : kLevels) {
        cj[std::string(name(metric))][std::string(io::name(level))] =
            curve_json(c.curve(metric, level));
      }
    }
    classes[std::string(io::name(c.cls))] = cj;
  }
  j["classes"] = classes;
  nlohmann::json mean;
  for (int m = 0; m < kNumMetrics; ++m) {
    const auto metric = static_cast<Metric>(m);
    for (const io::Difficulty level : kLevels) {
      for (const Interpolation i : {Interpolation::r40, Interpolation::r11}) {
        const std::optional<double> v = r.mean_ap(metric, level, i);
        mean[std::string(name(metric))][std::string(io::name(level))]
            [i == Interpolation::r40 ? "ap_r40" : "ap_r11"] =
                v ? nlohmann::json(*v) : nlohmann::json(nullptr);
      }
    }
  }
  j["mean"] = mean;
  return j.dump(2) + "\n";
}

void write_json(const std::filesystem::path& file, const EvalResult& result) {
  write_text(file, to_json(result));
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  if (!out) {
    throw kitti::FileError(file, "cannot open for writing");
  }
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out) {
    throw kitti::FileError(file, "write failed");
  }
}

}  // namespace mixsup::eval
