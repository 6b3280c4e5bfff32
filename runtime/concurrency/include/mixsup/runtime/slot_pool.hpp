#pragma once
// A pool of fixed-size slots (a header plus room for `capacity` items) that move by index from
// a producer thread to a consumer thread and back, without locks or allocation:
//
//   free ring --acquire--> producer fills --submit--> ready queue --take--> consumer works
//      ^                                                                        |
//      +----------------------------------release-------------------------------+
//
// The frame pool (a DDS reader thread produces point clouds, the worker consumes) and the
// detection pool (the worker produces detections, a DDS writer thread consumes) are both
// SlotPools. Latest wins: the ready queue is a LatestQueue, so when it is full (the consumer is
// busy) submit() takes the OLDEST waiting slot back (counted dropped_queue_full) and the new
// one is queued; with newest_only, take() also skips every waiting slot but the newest
// (dropped_superseded); a slot whose stamp is older than the deadline when dequeued is dropped
// (dropped_stale). Items beyond a slot's capacity are cut off and counted (items_truncated).
//
// All memory (headers, items, rings) is carved from the arena: call plan() while building the
// MemoryPlan, then bind() once the arena is allocated, before the two threads start. Slot
// ownership: the thread that holds a slot owns its header and items; handing the index through
// a ring (release / acquire) hands them over. With slots >= queue_depth + 2 (checked), the
// producer always finds a free slot when it holds none: at most queue_depth wait and one is
// being worked on (one more with newest_only on a deep queue: see validate()).

#include <bit>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

#include "mixsup/runtime/arena.hpp"
#include "mixsup/runtime/doorbell.hpp"
#include "mixsup/runtime/latest_queue.hpp"
#include "mixsup/runtime/memory_plan.hpp"
#include "mixsup/runtime/runtime_stats.hpp"
#include "mixsup/runtime/spsc_ring.hpp"
#include "mixsup/runtime/status.hpp"

namespace mixsup::runtime {

// One line per slot header, so the producer filling one slot and the consumer reading another
// never share a cache line.
struct alignas(kCacheLine) SlotHeader {
  std::uint64_t id = 0;              // frame id; a detection slot carries its frame's id
  std::int64_t stamp_ns = 0;         // acquisition time (steady clock); the deadline counts from it
  std::int64_t sensor_stamp_ns = 0;  // the sensor's own stamp (e.g. a cloud's header.stamp,
                                     // system clock), carried unchanged to its detections
  std::int64_t submit_ns = 0;        // set by submit(): queue_wait starts here
  std::uint32_t count = 0;           // items held
  std::uint32_t truncated = 0;       // items offered beyond capacity (cut off)
};

struct SlotPoolConfig {
  std::uint32_t slots = 4;        // >= queue_depth + 2 (+ 1 with newest_only and depth > 1)
  std::uint32_t capacity = 1;     // items per slot, >= 1
  std::uint32_t queue_depth = 1;  // waiting slots, a power of two; 1 is a mailbox
  std::int64_t deadline_ns = 0;   // > 0: take() drops slots older than this (stamp to now)
  bool newest_only = true;        // take() skips to the newest waiting slot (depth > 1; a
                                  // mailbox holds only the newest anyway)
};

[[nodiscard]] constexpr Status validate(const SlotPoolConfig& c) noexcept {
  const bool depth_ok = c.queue_depth != 0 && (c.queue_depth & (c.queue_depth - 1)) == 0 &&
                        c.queue_depth <= (1U << 20);
  // Skipping to the newest on a deep queue holds two slots for a moment (the one being skipped
  // and the next), so it needs one more for the producer to always find a free one.
  const std::uint32_t needed = c.queue_depth + (c.newest_only && c.queue_depth > 1 ? 3U : 2U);
  if (!depth_ok || c.capacity == 0 || c.slots > (1U << 24) || c.deadline_ns < 0 ||
      c.slots < needed) {
    return Status::invalid_argument;
  }
  return Status::ok;
}

template <typename Item>
class SlotPool;

// A held slot: a view of its header and item storage. Move-only, so exactly one handle names a
// held slot: a stale copy cannot release or submit it a second time (after it went round the
// pool and was handed out again). submit / abandon / release reset the handle passed to them;
// a moved-from handle is empty.
template <typename Item>
class SlotRef {
 public:
  SlotRef() = default;
  SlotRef(const SlotRef&) = delete;
  SlotRef& operator=(const SlotRef&) = delete;
  SlotRef(SlotRef&& other) noexcept { take_from(other); }
  SlotRef& operator=(SlotRef&& other) noexcept {
    if (this != &other) {
      take_from(other);
    }
    return *this;
  }
  ~SlotRef() = default;

  [[nodiscard]] bool valid() const noexcept { return header_ != nullptr; }
  [[nodiscard]] std::uint32_t index() const noexcept { return index_; }
  [[nodiscard]] SlotHeader& header() const noexcept { return *header_; }
  [[nodiscard]] std::uint32_t capacity() const noexcept { return capacity_; }
  // The items held.
  [[nodiscard]] std::span<Item> items() const noexcept { return {items_, header_->count}; }
  // All the slot's room, for code that writes items in place and then calls set_count().
  [[nodiscard]] std::span<Item> storage() const noexcept { return {items_, capacity_}; }

  // Appends one item; when full, counts it as truncated and returns false.
  bool push_back(const Item& item) const noexcept {
    if (header_->count == capacity_) {
      ++header_->truncated;
      return false;
    }
    items_[header_->count++] = item;
    return true;
  }
  // Appends what fits, counts the rest as truncated; returns the number appended.
  std::uint32_t append(std::span<const Item> items) const noexcept {
    const std::size_t room = capacity_ - header_->count;
    const std::size_t n = items.size() < room ? items.size() : room;
    for (std::size_t i = 0; i < n; ++i) {
      items_[header_->count + i] = items[i];
    }
    header_->count += static_cast<std::uint32_t>(n);
    add_truncated(items.size() - n);
    return static_cast<std::uint32_t>(n);
  }
  // After writing storage() directly: `offered` items were produced, the first ones that fit
  // are kept, the rest counted as truncated.
  void set_count(std::size_t offered) const noexcept {
    header_->count = offered < capacity_ ? static_cast<std::uint32_t>(offered) : capacity_;
    add_truncated(offered - header_->count);
  }

 private:
  friend class SlotPool<Item>;
  SlotRef(std::uint32_t index, SlotHeader* header, Item* items, std::uint32_t capacity) noexcept
      : header_(header), items_(items), index_(index), capacity_(capacity) {}

  void take_from(SlotRef& other) noexcept {
    header_ = other.header_;
    items_ = other.items_;
    index_ = other.index_;
    capacity_ = other.capacity_;
    other.header_ = nullptr;
    other.items_ = nullptr;
    other.index_ = 0;
    other.capacity_ = 0;
  }

  void add_truncated(std::size_t n) const noexcept {
    const std::size_t sum = header_->truncated + n;
    header_->truncated = sum > 0xFFFFFFFFU ? 0xFFFFFFFFU : static_cast<std::uint32_t>(sum);
  }

  SlotHeader* header_ = nullptr;
  Item* items_ = nullptr;
  std::uint32_t index_ = 0;
  std::uint32_t capacity_ = 0;
};

template <typename Item>
class SlotPool {
  static_assert(std::is_trivially_copyable_v<Item> && std::is_trivially_destructible_v<Item>,
                "slot items live in the arena as plain bytes");

 public:
  SlotPool() = default;
  SlotPool(const SlotPool&) = delete;
  SlotPool& operator=(const SlotPool&) = delete;

  // Items per slot rounded up so every slot starts on a cache line.
  [[nodiscard]] static constexpr std::size_t stride(std::uint32_t capacity) noexcept {
    constexpr std::size_t step = kCacheLine / std::gcd(sizeof(Item), kCacheLine);
    return (static_cast<std::size_t>(capacity) + step - 1) / step * step;
  }

  // Adds the pool's regions, named "<name>.headers", ".items", ".free", ".ready", ".spare",
  // ".state". Start-up only.
  [[nodiscard]] static Status plan(MemoryPlan& plan, std::string_view name,
                                   const SlotPoolConfig& config) {
    if (const Status s = validate(config); s != Status::ok) {
      return s;
    }
    const std::string n(name);
    const std::size_t slots = config.slots;
    Status s = plan.add_array<SlotHeader>(n + ".headers", slots);
    if (s == Status::ok) {
      s = plan.add_array<Item>(n + ".items", slots * stride(config.capacity));
    }
    if (s == Status::ok) {
      s = plan.add_array<std::uint32_t>(n + ".free", std::bit_ceil(slots));
    }
    if (s == Status::ok) {
      s = plan.add_array<LatestQueue::Cell>(n + ".ready", config.queue_depth);
    }
    if (s == Status::ok) {
      s = plan.add_array<std::uint32_t>(n + ".spare", slots);
    }
    if (s == Status::ok) {
      s = plan.add_array<std::uint8_t>(n + ".state", slots);
    }
    return s;
  }

  // Binds the pool to its regions in `arena` (planned with the same name and config) and puts
  // every slot in the free ring. Start-up only, before either side runs.
  [[nodiscard]] Status bind(Arena& arena, std::string_view name, const SlotPoolConfig& config,
                            QueueCounters& counters) {
    if (const Status s = validate(config); s != Status::ok) {
      return s;
    }
    const std::string n(name);
    const std::size_t slots = config.slots;
    const std::size_t step = stride(config.capacity);
    std::span<std::uint32_t> free_cells;
    std::span<LatestQueue::Cell> ready_cells;
    Status s = arena.view(n + ".headers", headers_, 0, slots);
    if (s == Status::ok) {
      s = arena.view(n + ".items", items_, 0, slots * step);
    }
    if (s == Status::ok) {
      s = arena.view(n + ".free", free_cells, 0, std::bit_ceil(slots));
    }
    if (s == Status::ok) {
      s = arena.construct(n + ".ready", ready_cells, 0, config.queue_depth);
    }
    if (s == Status::ok) {
      s = arena.view(n + ".spare", spare_, 0, slots);
    }
    if (s == Status::ok) {
      s = arena.view(n + ".state", state_, 0, slots);
    }
    if (s == Status::ok) {
      s = free_.bind(free_cells);
    }
    if (s == Status::ok) {
      s = ready_.bind(ready_cells);
    }
    if (s != Status::ok) {
      headers_ = {};
      return s;
    }
    config_ = config;
    stride_ = step;
    counters_ = &counters;
    spare_count_ = 0;
    for (std::uint32_t i = 0; i < config.slots; ++i) {
      headers_[i] = SlotHeader{};
      state_[i] = kFree;
      recycle(i);
    }
    return Status::ok;
  }

  [[nodiscard]] bool bound() const noexcept { return counters_ != nullptr; }
  [[nodiscard]] const SlotPoolConfig& config() const noexcept { return config_; }

  // ---- producer side

  // A cleared slot to fill (count and truncated 0; id and stamp are the caller's to set).
  // no_free_slot (counted dropped_no_slot) when every slot is in flight.
  [[nodiscard]] Status acquire(SlotRef<Item>& out) noexcept {
    if (!bound()) {
      return Status::not_allocated;
    }
    std::uint32_t index = 0;
    if (spare_count_ > 0) {
      index = spare_[--spare_count_];
    } else if (!free_.try_pop(index)) {
      counters_->dropped_no_slot.add();
      return Status::no_free_slot;
    }
    state_[index] = kProducer;
    SlotHeader& h = headers_[index];
    h.count = 0;
    h.truncated = 0;
    h.sensor_stamp_ns = 0;
    out = ref(index);
    return Status::ok;
  }

  // Queues a filled slot for the consumer; the handle is reset. If the queue was full, its
  // oldest slot comes back to the producer's spares (dropped_queue_full).
  [[nodiscard]] Status submit(SlotRef<Item>& slot, std::int64_t now_ns) noexcept {
    if (!holds(slot, kProducer)) {
      return Status::bad_slot;
    }
    const std::uint32_t index = slot.index();
    SlotHeader& h = headers_[index];
    h.submit_ns = now_ns;
    counters_->submitted.add();
    if (h.truncated != 0) {
      counters_->items_truncated.add(h.truncated);
    }
    state_[index] = kQueued;
    std::uint32_t reclaimed = 0;
    if (ready_.push(index, reclaimed)) {
      state_[reclaimed] = kFree;
      spare_[spare_count_++] = reclaimed;
      counters_->dropped_queue_full.add();
    }
    slot = {};
    bell_.ring();
    return Status::ok;
  }

  // Gives a held slot back unsubmitted (e.g. a frame the producer found unusable).
  [[nodiscard]] Status abandon(SlotRef<Item>& slot) noexcept {
    if (!holds(slot, kProducer)) {
      return Status::bad_slot;
    }
    state_[slot.index()] = kFree;
    spare_[spare_count_++] = slot.index();
    slot = {};
    return Status::ok;
  }

  // ---- consumer side

  // Blocking without polling (see Doorbell): read ready_sequence() before take(); when take()
  // finds nothing, wait_ready() sleeps until a submit() or wake_consumer() moves it, or for at
  // most timeout_ns. wake_consumer() (any thread) ends a wait, e.g. for a stop request.
  [[nodiscard]] std::uint32_t ready_sequence() const noexcept { return bell_.sequence(); }
  bool wait_ready(std::uint32_t seen, std::int64_t timeout_ns) noexcept {
    return bell_.wait(seen, timeout_ns);
  }
  void wake_consumer() noexcept { bell_.ring(); }
  [[nodiscard]] const Doorbell& doorbell() const noexcept { return bell_; }

  // The next slot to work on (the newest waiting one with newest_only, else the oldest), after
  // dropping stale ones. empty when there is none. now_ns is on the stamps' clock.
  [[nodiscard]] Status take(std::int64_t now_ns, SlotRef<Item>& out) noexcept {
    if (!bound()) {
      return Status::not_allocated;
    }
    bool have = false;
    std::uint32_t chosen = 0;
    // Bounded even while the producer keeps submitting: after this many the newest seen wins.
    const std::uint32_t rounds = 2 * config_.queue_depth + 2;
    for (std::uint32_t i = 0; i < rounds; ++i) {
      std::uint32_t next = 0;
      if (!ready_.pop(next)) {
        break;
      }
      if (have) {
        drop(chosen, counters_->dropped_superseded);
      }
      chosen = next;
      have = true;
      if (config_.deadline_ns > 0 && now_ns - headers_[chosen].stamp_ns > config_.deadline_ns) {
        drop(chosen, counters_->dropped_stale);
        have = false;
        continue;
      }
      if (!config_.newest_only || config_.queue_depth == 1) {
        break;
      }
    }
    if (!have) {
      return Status::empty;
    }
    state_[chosen] = kConsumer;
    counters_->taken.add();
    out = ref(chosen);
    return Status::ok;
  }

  // Returns a slot the consumer has finished with to the free ring; the handle is reset.
  [[nodiscard]] Status release(SlotRef<Item>& slot) noexcept {
    if (!holds(slot, kConsumer)) {
      return Status::bad_slot;
    }
    state_[slot.index()] = kFree;
    recycle(slot.index());
    slot = {};
    return Status::ok;
  }

  // Slots in the free ring and the producer's spares. Exact only while both sides are idle
  // (the spare count belongs to the producer thread): for tests and start-up checks.
  [[nodiscard]] std::size_t idle_slots() const noexcept { return free_.size() + spare_count_; }
  [[nodiscard]] std::size_t waiting() const noexcept { return ready_.size(); }

 private:
  static constexpr std::uint8_t kFree = 0;
  static constexpr std::uint8_t kProducer = 1;
  static constexpr std::uint8_t kQueued = 2;
  static constexpr std::uint8_t kConsumer = 3;

  [[nodiscard]] SlotRef<Item> ref(std::uint32_t index) noexcept {
    return SlotRef<Item>(index, &headers_[index], items_.data() + index * stride_,
                         config_.capacity);
  }

  // The caller's thread holds `slot` in `state` (only the holder reads or writes a slot's
  // state, so this plain byte is race-free for correct callers).
  [[nodiscard]] bool holds(const SlotRef<Item>& slot, std::uint8_t state) const noexcept {
    return bound() && slot.valid() && slot.index() < config_.slots &&
           slot.header_ == &headers_[slot.index()] && state_[slot.index()] == state;
  }

  // Consumer side: the free ring holds at most `slots` indices and has room for all of them,
  // so a failed push means the pool's state is broken; it is counted (the slot is lost to the
  // pool), never asserted, so release builds report it too.
  void recycle(std::uint32_t index) noexcept {
    if (!free_.try_push(index)) {
      counters_->recycle_failed.add();
    }
  }
  void drop(std::uint32_t index, Counter& reason) noexcept {
    state_[index] = kFree;
    recycle(index);
    reason.add();
  }

  SpscRing<std::uint32_t> free_;  // consumer -> producer
  LatestQueue ready_;             // producer -> consumer
  std::span<SlotHeader> headers_;
  std::span<Item> items_;
  std::span<std::uint32_t> spare_;  // producer-only stack of reclaimed / abandoned slots
  std::span<std::uint8_t> state_;
  SlotPoolConfig config_{};
  std::size_t stride_ = 0;
  std::uint32_t spare_count_ = 0;
  QueueCounters* counters_ = nullptr;
  Doorbell bell_;  // rung by submit(): the consumer's wake-up
};

}  // namespace mixsup::runtime
