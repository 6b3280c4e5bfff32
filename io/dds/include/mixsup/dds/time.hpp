#pragma once
// builtin_interfaces/Time <-> nanoseconds. sec is the floor of ns / 1e9 and nanosec the
// non-negative remainder, as ROS 2's rclcpp::Time does, negative times included.

#include <cstdint>

#include "mixsup/dds/types.hpp"

namespace mixsup::dds {

[[nodiscard]] std::int64_t to_ns(const builtin_interfaces_msg_dds__Time_& time) noexcept;
// Saturates at the int32 range of sec (years 1901..2038 around the epoch).
void from_ns(std::int64_t ns, builtin_interfaces_msg_dds__Time_& time) noexcept;

}  // namespace mixsup::dds
