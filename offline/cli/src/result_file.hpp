#pragma once
// Detections -> a KITTI result file (label_2 columns plus the score), shared by `mixsup detect`
// and `mixsup listen` so both write what `mixsup eval` and KITTI's own evaluator read.

#include <filesystem>
#include <span>

#include "mixsup/detectors/decode.hpp"
#include "mixsup/io/frame.hpp"
#include "mixsup/kitti/image.hpp"
#include "mixsup/kitti/label.hpp"

namespace mixsup::cli {

// Replaces frame.objects with the detections and writes them to path. With a calib, the 2-D
// image box and alpha are filled by projection: KITTI's evaluator scores nothing without them.
inline void write_result_file(const std::filesystem::path& path, io::Frame& frame,
                              std::span<const detectors::Detection> detections) {
  frame.objects.clear();
  for (const detectors::Detection& d : detections) {
    io::Object o;
    o.type = io::object_type(static_cast<io::ObjectClass>(d.cls));
    o.box = d.box;
    o.score = d.score;
    o.occlusion = 0;
    frame.objects.push_back(o);
  }
  const io::Calib calib = frame.calib.value_or(io::Calib{});
  if (frame.calib) {
    kitti::fill_image_fields(frame);
  }
  kitti::write_label_file(path, frame.objects, calib, {.with_score = true});
}

}  // namespace mixsup::cli
