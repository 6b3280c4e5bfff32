#include "mixsup/labels/budget.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "mixsup/labels/error.hpp"
#include "mixsup/labels/random.hpp"
#include "mixsup/labels/truth.hpp"

namespace mixsup::labels {
namespace {

void check_share(double share, const std::string& what) {
  if (!(share >= 0.0 && share <= 1.0)) {  // also rejects NaN
    throw LabelError(what + " must be in [0, 1], got " + std::to_string(share));
  }
}

}  // namespace

std::vector<ObjectRef> labellable_objects(const io::Frame& frame, std::uint32_t frame_index) {
  return labellable_objects(frame, FrameTruth(frame), frame_index);
}

std::vector<ObjectRef> labellable_objects(const io::Frame& frame, const FrameTruth& truth,
                                          std::uint32_t frame_index) {
  std::vector<ObjectRef> out;
  for (std::size_t o = 0; o < frame.objects.size(); ++o) {
    const auto cls = io::label_class(frame.objects[o].type);
    if (cls && truth.count(o) > 0) {
      out.push_back({frame_index, static_cast<std::uint32_t>(o), *cls});
    }
  }
  return out;
}

std::size_t share_count(double share, std::size_t n) noexcept {
  const double k = std::round(share * static_cast<double>(n));
  if (!(k > 0.0)) {
    return 0;
  }
  return std::min(n, static_cast<std::size_t>(k));
}

std::vector<std::uint8_t> select_box_objects(
    std::span<const ObjectRef> objects, double share,
    const std::array<std::optional<double>, io::kNumObjectClasses>& boost, std::uint64_t seed) {
  check_share(share, "box share");
  std::array<std::vector<std::size_t>, io::kNumObjectClasses> by_class;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    by_class[static_cast<std::size_t>(objects[i].cls)].push_back(i);
  }
  std::vector<std::uint8_t> selected(objects.size(), 0);

  std::vector<std::size_t> rest;  // objects of classes without a boost
  std::size_t rest_classes = 0;
  for (std::size_t c = 0; c < by_class.size(); ++c) {
    const auto& members = by_class[c];
    if (boost[c]) {
      check_share(*boost[c], "boost of " + std::string(io::name(static_cast<io::ObjectClass>(c))));
      if (members.empty()) {
        continue;
      }
      // Each boosted class draws from a stream of its own: boosting one class leaves the
      // others' draws as they were.
      Rng rng = make_rng(seed, Stream::object_budget, 1 + c);
      const std::size_t k = std::max<std::size_t>(share_count(*boost[c], members.size()), 1);
      for (const std::size_t j : sample_without_replacement(members.size(), k, rng)) {
        selected[members[j]] = 1;
      }
    } else if (!members.empty()) {
      rest.insert(rest.end(), members.begin(), members.end());
      ++rest_classes;
    }
  }
  std::sort(rest.begin(), rest.end());  // object order, independent of the class grouping

  Rng rng = make_rng(seed, Stream::object_budget, 0);
  const std::size_t k =
      std::min(rest.size(), std::max(share_count(share, rest.size()), rest_classes));
  std::array<std::size_t, io::kNumObjectClasses> chosen{};
  for (const std::size_t j : sample_without_replacement(rest.size(), k, rng)) {
    selected[rest[j]] = 1;
    ++chosen[static_cast<std::size_t>(objects[rest[j]].cls)];
  }
  // Every class keeps a box: a class the draw missed takes one from a class with two or more.
  // k >= the number of classes, so such a donor exists whenever a class has none.
  for (std::size_t c = 0; c < by_class.size(); ++c) {
    if (boost[c] || by_class[c].empty() || chosen[c] > 0) {
      continue;
    }
    const auto& members = by_class[c];
    selected[members[static_cast<std::size_t>(uniform_index(rng, members.size()))]] = 1;
    chosen[c] = 1;
    std::vector<std::size_t> donors;
    for (const std::size_t i : rest) {
      if (selected[i] != 0 && chosen[static_cast<std::size_t>(objects[i].cls)] >= 2) {
        donors.push_back(i);
      }
    }
    if (donors.empty()) {
      throw LabelError("box budget: no class can give up a box (internal error)");
    }
    const std::size_t give = donors[static_cast<std::size_t>(uniform_index(rng, donors.size()))];
    selected[give] = 0;
    --chosen[static_cast<std::size_t>(objects[give].cls)];
  }
  return selected;
}

std::vector<std::uint8_t> select_frames(std::size_t num_frames, double share, std::uint64_t seed) {
  check_share(share, "frame share");
  Rng rng = make_rng(seed, Stream::frame_budget, 0);
  std::vector<std::uint8_t> selected(num_frames, 0);
  for (const std::size_t f :
       sample_without_replacement(num_frames, share_count(share, num_frames), rng)) {
    selected[f] = 1;
  }
  return selected;
}

}  // namespace mixsup::labels
