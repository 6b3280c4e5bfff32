#pragma once

#include <cstdint>
#include <string_view>

namespace mixsup::runtime {

// The runtime reports every failure as a value: after start-up it never throws and never aborts
// (docs/design.md, "Contracts": Errors). Start-up code returns the same values so a host can print
// one message.
enum class Status : std::uint8_t {
  ok,
  invalid_argument,   // zero size, alignment not a power of two, capacity not a power of two
  duplicate_region,   // a plan names a region twice
  unknown_region,     // no region of that name in the plan
  size_overflow,      // a size or offset does not fit in std::size_t
  out_of_memory,      // the arena's one allocation failed
  already_allocated,  // the arena is allocated once; nothing is ever reallocated
  not_allocated,      // carving from an arena that has no memory
  misaligned,         // the region's alignment is weaker than the element type needs
  out_of_bounds,      // a request beyond the region the plan gave it
  no_free_slot,       // every slot of a pool is in flight
  bad_slot,           // a slot index that is out of range or not held by the caller
  empty,              // nothing to take
};

[[nodiscard]] constexpr std::string_view describe(Status status) noexcept {
  switch (status) {
    case Status::ok:
      return "ok";
    case Status::invalid_argument:
      return "invalid argument";
    case Status::duplicate_region:
      return "a region of that name is already in the plan";
    case Status::unknown_region:
      return "no region of that name in the plan";
    case Status::size_overflow:
      return "size overflows std::size_t";
    case Status::out_of_memory:
      return "the arena allocation failed";
    case Status::already_allocated:
      return "the arena is already allocated (it is allocated once)";
    case Status::not_allocated:
      return "the arena is not allocated";
    case Status::misaligned:
      return "region alignment is weaker than the element type needs";
    case Status::out_of_bounds:
      return "request beyond the planned region";
    case Status::no_free_slot:
      return "no free slot in the pool";
    case Status::bad_slot:
      return "slot index out of range or not held";
    case Status::empty:
      return "nothing to take";
  }
  return "unknown status";
}

}  // namespace mixsup::runtime
