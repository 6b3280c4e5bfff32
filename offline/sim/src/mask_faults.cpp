// The segmenter model: true instance maps in, masks with seeded, documented mistakes out. Every
// draw comes from one stream per (seed, fault, object or primitive), so turning one fault off
// leaves the draws of the others as they were.

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "mixsup/sim/camera.hpp"
#include "mixsup/sim/rng.hpp"

namespace mixsup::sim {
namespace {

enum Stream : std::uint64_t { kMiss = 1, kSplit = 2, kConfuse = 3, kFalse = 4, kBleed = 5 };

Rng stream(std::uint64_t seed, Stream s, std::uint64_t index) {
  return Rng(mix_seed(mix_seed(seed, s), index));
}

std::int8_t confused(std::int8_t cls, Rng& rng) {
  const int other = rng.uniform_int(1, io::kNumObjectClasses - 1);
  return static_cast<std::int8_t>((cls + other) % io::kNumObjectClasses);
}

}  // namespace

MaskFaults no_mask_faults() noexcept {
  MaskFaults f;
  f.over_segment = 0.0;
  f.bleed = 0.0;
  f.miss_far = 0.0;
  f.miss_small = 0.0;
  f.false_mask = 0.0;
  f.confusion = 0.0;
  return f;
}

void validate(const MaskFaults& f) {
  const std::pair<const char*, double> probs[] = {
      {"over_segment", f.over_segment}, {"bleed", f.bleed},           {"miss_far", f.miss_far},
      {"miss_small", f.miss_small},     {"false_mask", f.false_mask}, {"confusion", f.confusion},
  };
  for (const auto& [name, p] : probs) {
    if (!(p >= 0.0 && p <= 1.0)) {
      throw std::invalid_argument(std::string("mask fault ") + name + " = " + std::to_string(p) +
                                  " must be a probability in [0, 1]");
    }
  }
  if (f.bleed_pixels < 0 || f.miss_small_pixels < 0 || !(f.bleed_depth >= 0.0) ||
      !(f.miss_far_m >= 0.0)) {
    throw std::invalid_argument(
        "mask fault sizes (bleed pixels and depth, miss distances) must be >= 0");
  }
}

SegmenterMasks segment(const Scene& scene, const CameraMaps& maps, const MaskFaults& faults,
                       std::uint64_t seed) {
  validate(faults);
  SegmenterMasks out;
  out.width = maps.width;
  out.height = maps.height;
  const std::size_t n = maps.instance.size();
  out.mask.assign(n, 0);
  out.cls.assign(n, -1);
  std::map<std::int32_t, std::size_t> pixels;  // per instance id
  for (const std::int32_t id : maps.instance) {
    if (id >= 0) {
      ++pixels[id];
    }
  }
  // Which mask each visible primitive of an object goes to, and the class of each mask.
  std::map<std::int32_t, std::uint16_t> mask_of_primitive;
  std::vector<std::int8_t> mask_class{-1};
  for (const SceneObject& obj : scene.objects) {
    const auto it = pixels.find(obj.instance_id);
    const auto cls = io::label_class(obj.type);
    if (it == pixels.end() || !cls || mask_class.size() >= 65535) {
      continue;
    }
    const auto index = static_cast<std::uint64_t>(obj.instance_id);
    Rng miss = stream(seed, kMiss, index);
    const bool far = std::hypot(obj.box.x, obj.box.y) > faults.miss_far_m;
    const bool small = it->second < static_cast<std::size_t>(faults.miss_small_pixels);
    const bool miss_far = miss.bernoulli(faults.miss_far);
    const bool miss_small = miss.bernoulli(faults.miss_small);
    if ((far && miss_far) || (small && miss_small)) {
      continue;
    }
    Rng confuse = stream(seed, kConfuse, index);
    std::int8_t c = static_cast<std::int8_t>(*cls);
    if (confuse.bernoulli(faults.confusion)) {
      c = confused(c, confuse);
    }
    const auto first = static_cast<std::uint16_t>(mask_class.size());
    mask_class.push_back(c);
    Rng split = stream(seed, kSplit, index);
    const bool parts = split.bernoulli(faults.over_segment) && obj.count >= 2;
    if (parts) {
      mask_class.push_back(c);
    }
    // Over-segmentation cuts along the object's own parts, as an image segmenter does (a car's
    // wheels and cabin, a rider and the bicycle); the first part stays with the first mask.
    for (std::uint32_t k = 0; k < obj.count; ++k) {
      const bool second = parts && k > 0 && split.bernoulli(0.5);
      mask_of_primitive[static_cast<std::int32_t>(obj.first + k)] =
          static_cast<std::uint16_t>(first + (second ? 1 : 0));
    }
  }
  // False masks on clutter large enough for a segmenter to notice.
  std::map<std::int32_t, std::size_t> clutter_pixels;
  for (std::size_t p = 0; p < n; ++p) {
    if (maps.cls[p] == io::PointClass::clutter && maps.primitive[p] >= 0) {
      ++clutter_pixels[maps.primitive[p]];
    }
  }
  for (const auto& [prim, count] : clutter_pixels) {
    Rng rng = stream(seed, kFalse, static_cast<std::uint64_t>(prim));
    if (count < 100 || !rng.bernoulli(faults.false_mask) || mask_class.size() >= 65535) {
      continue;
    }
    const Primitive& p = scene.primitives[static_cast<std::size_t>(prim)];
    const float footprint = (p.hi.x() - p.lo.x()) * (p.hi.y() - p.lo.y());
    mask_of_primitive[prim] = static_cast<std::uint16_t>(mask_class.size());
    mask_class.push_back(static_cast<std::int8_t>(footprint > 2.0F ? io::ObjectClass::car
                                                                   : io::ObjectClass::pedestrian));
  }
  for (std::size_t p = 0; p < n; ++p) {
    const auto it = mask_of_primitive.find(maps.primitive[p]);
    if (maps.primitive[p] >= 0 && it != mask_of_primitive.end()) {
      out.mask[p] = it->second;
      out.cls[p] = mask_class[it->second];
    }
  }
  // Bleeding, mask by mask in id order: pixels next to the mask (within bleed_pixels) that are
  // farther than its own pixel by more than bleed_depth join it.
  const int r = faults.bleed_pixels;
  const SegmenterMasks before = out;
  for (std::uint16_t m = 1; m < mask_class.size(); ++m) {
    Rng rng = stream(seed, kBleed, m);
    if (!rng.bernoulli(faults.bleed) || r == 0) {
      continue;
    }
    for (int v = 0; v < maps.height; ++v) {
      for (int u = 0; u < maps.width; ++u) {
        const std::size_t p = static_cast<std::size_t>(v * maps.width + u);
        if (before.mask[p] != m) {
          continue;
        }
        for (int dv = -r; dv <= r; ++dv) {
          for (int du = -r; du <= r; ++du) {
            const int uu = u + du;
            const int vv = v + dv;
            if (uu < 0 || vv < 0 || uu >= maps.width || vv >= maps.height) {
              continue;
            }
            const std::size_t q = static_cast<std::size_t>(vv * maps.width + uu);
            if (before.mask[q] != m &&
                static_cast<double>(maps.range[q]) > maps.range[p] + faults.bleed_depth) {
              out.mask[q] = m;
              out.cls[q] = mask_class[m];
            }
          }
        }
      }
    }
  }
  return out;
}

}  // namespace mixsup::sim
