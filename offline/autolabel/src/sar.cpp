#include "mixsup/autolabel/sar.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>
#include <utility>

namespace mixsup::autolabel {
namespace {

constexpr std::uint64_t kEmptyKey = ~std::uint64_t{0};
constexpr int kCellBias = 1 << 20;  // cell coordinates as 21-bit unsigned fields

std::uint64_t cell_key(int cx, int cy, int cz) noexcept {
  const auto f = [](int c) { return static_cast<std::uint64_t>(c + kCellBias) & 0x1FFFFFU; };
  return (f(cx) << 42) | (f(cy) << 21) | f(cz);
}

std::size_t slot_of(std::uint64_t key, std::size_t mask) noexcept {
  return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> 20) & mask;
}

// Vehicle kinds share a link group; every other class is a group of its own.
int link_group(std::uint8_t code) noexcept {
  const auto type = class_of_code(code);
  return type && is_vehicle(*type) ? 0 : code;
}

std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t a) noexcept {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];
    a = parent[a];
  }
  return a;
}

void unite(std::vector<std::uint32_t>& parent, std::uint32_t a, std::uint32_t b) noexcept {
  a = find(parent, a);
  b = find(parent, b);
  if (a != b) {
    // The lower root wins, so a component is named by its first point whatever the order.
    parent[std::max(a, b)] = std::min(a, b);
  }
}

// For each key of `pairs` (sorted), the value with the highest count; ties to the lower value.
template <typename F>
void majority(std::vector<std::pair<std::int64_t, std::int64_t>>& pairs, F&& take) {
  std::sort(pairs.begin(), pairs.end());
  std::size_t i = 0;
  while (i < pairs.size()) {
    const std::int64_t key = pairs[i].first;
    std::int64_t best = pairs[i].second;
    std::size_t best_n = 0;
    while (i < pairs.size() && pairs[i].first == key) {
      const std::int64_t value = pairs[i].second;
      std::size_t n = 0;
      while (i < pairs.size() && pairs[i].first == key && pairs[i].second == value) {
        ++n;
        ++i;
      }
      if (n > best_n) {
        best_n = n;
        best = value;
      }
    }
    take(key, best);
  }
}

}  // namespace

std::vector<std::int32_t> connected_components(std::span<const geometry::Point> points,
                                               std::span<const std::uint8_t> cls,
                                               const SarConfig& config, SarScratch& s) {
  const float cell = std::max(config.tau_vehicle, config.tau_other);
  const float inv = 1.0F / cell;
  s.fg.clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (cls[i] != 0) {
      s.fg.push_back(static_cast<std::uint32_t>(i));
    }
  }
  const std::size_t n = s.fg.size();
  s.keys.resize(n);
  s.reach.resize(n);
  s.parent.resize(n);
  s.order.resize(n);
  std::vector<int> coords(3 * n);
  for (std::size_t k = 0; k < n; ++k) {
    const geometry::Point& p = points[s.fg[k]];
    const float range = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    const auto type = class_of_code(cls[s.fg[k]]);
    const float tau = type && is_vehicle(*type) ? config.tau_vehicle : config.tau_other;
    s.reach[k] = std::max(config.range_factor * range, tau);
    const int cx = static_cast<int>(std::floor(p.x * inv));
    const int cy = static_cast<int>(std::floor(p.y * inv));
    const int cz = static_cast<int>(std::floor(p.z * inv));
    coords[3 * k] = cx;
    coords[3 * k + 1] = cy;
    coords[3 * k + 2] = cz;
    s.keys[k] = cell_key(cx, cy, cz);
    s.parent[k] = static_cast<std::uint32_t>(k);
  }
  std::iota(s.order.begin(), s.order.end(), 0U);
  std::sort(s.order.begin(), s.order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return s.keys[a] != s.keys[b] ? s.keys[a] < s.keys[b] : a < b;
  });
  const std::size_t capacity = std::bit_ceil(std::max<std::size_t>(16, 2 * n));
  s.table_key.assign(capacity, kEmptyKey);
  s.table_start.assign(capacity, 0);
  s.table_count.assign(capacity, 0);
  const std::size_t mask = capacity - 1;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t key = s.keys[s.order[i]];
    std::size_t h = slot_of(key, mask);
    while (s.table_key[h] != kEmptyKey && s.table_key[h] != key) {
      h = (h + 1) & mask;
    }
    if (s.table_key[h] == kEmptyKey) {
      s.table_key[h] = key;
      s.table_start[h] = static_cast<std::uint32_t>(i);
    }
    ++s.table_count[h];
  }
  // A partner b with a larger reach than a lies within reach_b = max(tau, f (r_a + d)), d <
  // reach_b, so searching max(tau, f r_a / (1 - f)) around a finds it; each pair is then
  // visited from one side only (the half of the neighbourhood after a's cell, and later slots
  // within it).
  const float tau_max = cell;
  const float f = config.range_factor;
  for (std::size_t k = 0; k < n; ++k) {
    const geometry::Point& p = points[s.fg[k]];
    const float range = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    const float search = std::max(tau_max, f < 1.0F ? f * range / (1.0F - f) : range);
    const int reach_cells = static_cast<int>(std::ceil(search * inv));
    const int group = link_group(cls[s.fg[k]]);
    const int cx = coords[3 * k];
    const int cy = coords[3 * k + 1];
    const int cz = coords[3 * k + 2];
    for (int dx = 0; dx <= reach_cells; ++dx) {
      for (int dy = dx == 0 ? 0 : -reach_cells; dy <= reach_cells; ++dy) {
        for (int dz = (dx == 0 && dy == 0) ? 0 : -reach_cells; dz <= reach_cells; ++dz) {
          // Nearest distance from p to the cell: skip cells out of reach.
          const auto gap = [&](float v, int c) {
            const float lo = static_cast<float>(c) * cell;
            return v < lo ? lo - v : (v > lo + cell ? v - lo - cell : 0.0F);
          };
          const float gx = gap(p.x, cx + dx);
          const float gy = gap(p.y, cy + dy);
          const float gz = gap(p.z, cz + dz);
          if (gx * gx + gy * gy + gz * gz >= search * search) {
            continue;
          }
          const std::uint64_t key = cell_key(cx + dx, cy + dy, cz + dz);
          std::size_t h = slot_of(key, mask);
          while (s.table_key[h] != kEmptyKey && s.table_key[h] != key) {
            h = (h + 1) & mask;
          }
          if (s.table_key[h] == kEmptyKey) {
            continue;
          }
          const bool same_cell = dx == 0 && dy == 0 && dz == 0;
          const std::uint32_t end = s.table_start[h] + s.table_count[h];
          for (std::uint32_t j = s.table_start[h]; j < end; ++j) {
            const std::uint32_t b = s.order[j];
            if (same_cell && b <= k) {
              continue;
            }
            if (link_group(cls[s.fg[b]]) != group) {
              continue;
            }
            const geometry::Point& q = points[s.fg[b]];
            const float ddx = p.x - q.x;
            const float ddy = p.y - q.y;
            const float ddz = p.z - q.z;
            const float r = std::max(s.reach[k], s.reach[b]);
            if (ddx * ddx + ddy * ddy + ddz * ddz < r * r) {
              unite(s.parent, static_cast<std::uint32_t>(k), b);
            }
          }
        }
      }
    }
  }
  std::vector<std::int32_t> comp(points.size(), -1);
  for (std::size_t k = 0; k < n; ++k) {
    comp[s.fg[k]] = static_cast<std::int32_t>(s.fg[find(s.parent, static_cast<std::uint32_t>(k))]);
  }
  return comp;
}

Segments refine(std::span<const geometry::Point> points, const PointMasks& lifted,
                const SarConfig& config, SarScratch& scratch) {
  const std::vector<std::int32_t> comp = connected_components(points, lifted.cls, config, scratch);
  std::vector<std::uint8_t> class_of_mask(65536, 0);
  std::vector<std::pair<std::int64_t, std::int64_t>> pairs;
  for (const std::uint32_t i : scratch.fg) {
    if (lifted.mask[i] != 0) {
      pairs.emplace_back(lifted.mask[i], comp[i]);
      class_of_mask[lifted.mask[i]] = lifted.cls[i];
    }
  }
  // Split: the component holding most of each mask's points (ties: the lower component id).
  std::vector<std::int32_t> kept(65536, -1);
  majority(pairs, [&](std::int64_t m, std::int64_t c) {
    kept[static_cast<std::size_t>(m)] = static_cast<std::int32_t>(c);
  });
  // Merge: each component's most frequent mask after the split, "none" (0) included.
  pairs.clear();
  for (const std::uint32_t i : scratch.fg) {
    const std::uint16_t m = lifted.mask[i];
    pairs.emplace_back(comp[i], m != 0 && kept[m] == comp[i] ? m : 0);
  }
  std::vector<std::pair<std::int32_t, std::int32_t>> winner;  // (component, mask)
  majority(pairs, [&](std::int64_t c, std::int64_t m) {
    winner.emplace_back(static_cast<std::int32_t>(c), static_cast<std::int32_t>(m));
  });
  Segments out;
  out.instance.assign(points.size(), -1);
  out.cls.assign(points.size(), 0);
  // winner is sorted by component id; look each point's component up by binary search.
  for (const std::uint32_t i : scratch.fg) {
    const auto it =
        std::lower_bound(winner.begin(), winner.end(), std::make_pair(comp[i], 0),
                         [](const auto& a, const auto& b) { return a.first < b.first; });
    if (it != winner.end() && it->first == comp[i] && it->second != 0) {
      out.instance[i] = it->second;
      out.cls[i] = class_of_mask[static_cast<std::size_t>(it->second)];
    }
  }
  return out;
}

Segments refine(std::span<const geometry::Point> points, const PointMasks& lifted,
                const SarConfig& config) {
  SarScratch scratch;
  return refine(points, lifted, config, scratch);
}

}  // namespace mixsup::autolabel
