#pragma once
// The detector config as a file (JSON, io/model's format), for train --config and run folders.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "mixsup/detectors/config.hpp"
#include "mixsup/model/config_json.hpp"

namespace mixsup::cli {

inline detectors::Config read_model_config(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error("cannot read " + path.string());
  }
  std::stringstream text;
  text << in.rdbuf();
  detectors::Config c;
  if (const std::string problem = model::config_from_json(text.str(), c); !problem.empty()) {
    throw std::runtime_error(path.string() + ": " + problem);
  }
  return c;
}

inline void write_model_config(const std::filesystem::path& path, const detectors::Config& c) {
  std::ofstream out(path);
  out << model::config_to_json(c) << '\n';
  if (!out) {
    throw std::runtime_error("cannot write " + path.string());
  }
}

}  // namespace mixsup::cli
