#pragma once
// Which objects get box labels. Only objects of a label class (io::label_class) with at least
// one true point (truth.hpp) can be labelled; they are the N of every share. An object with no
// point cannot be seen in the LiDAR data, so it gets no label and does not count in N.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "mixsup/io/frame.hpp"
#include "mixsup/labels/truth.hpp"

namespace mixsup::labels {

struct ObjectRef {
  std::uint32_t frame = 0;   // index into the frames
  std::uint32_t object = 0;  // index into that frame's objects
  io::ObjectClass cls = io::ObjectClass::car;
};

// The labellable objects of a frame (frame index `frame`), in object order.
[[nodiscard]] std::vector<ObjectRef> labellable_objects(const io::Frame& frame,
                                                        std::uint32_t frame_index);
[[nodiscard]] std::vector<ObjectRef> labellable_objects(const io::Frame& frame,
                                                        const FrameTruth& truth,
                                                        std::uint32_t frame_index);

// round(share * n), half away from zero; share in [0, 1].
[[nodiscard]] std::size_t share_count(double share, std::size_t n) noexcept;

// Box budget by share of objects (per object, not per frame). Returns one flag per entry of
// `objects`. Without boost: exactly max(round(share * N), C) objects, C = the number of classes
// present, drawn uniformly; a present class left without a box then takes one from a class with
// two or more (both picks uniform), so the count stays exact and every class keeps a box.
// A boosted class c instead gets exactly max(round(boost_c * N_c), 1) boxes of its own, and the
// other classes share round(share * N_rest) as above.
[[nodiscard]] std::vector<std::uint8_t> select_box_objects(
    std::span<const ObjectRef> objects, double share,
    const std::array<std::optional<double>, io::kNumObjectClasses>& boost, std::uint64_t seed);

// The 10 %-frames baseline: exactly round(share * num_frames) frames, uniformly. One flag per
// frame.
[[nodiscard]] std::vector<std::uint8_t> select_frames(std::size_t num_frames, double share,
                                                      std::uint64_t seed);

}  // namespace mixsup::labels
