// The JSON layout of one frame's masks: row-major run lengths per mask (README.md).

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "mixsup/autolabel/masks.hpp"

#include "mask_files.hpp"

namespace mixsup::autolabel {
namespace {

using Json = nlohmann::ordered_json;
constexpr const char* kFormat = "mixsup-masks";

const Json& key(const Json& obj, const std::string& where, const char* k,
                const std::filesystem::path& file) {
  if (!obj.is_object() || !obj.contains(k)) {
    throw MaskError(file.string() + ": missing key '" + where + k + "'");
  }
  return obj.at(k);
}

std::uint64_t unsigned_key(const Json& obj, const std::string& where, const char* k,
                           const std::filesystem::path& file, std::uint64_t max) {
  const Json& v = key(obj, where, k, file);
  if (!v.is_number_unsigned() || v.get<std::uint64_t>() > max) {
    throw MaskError(file.string() + ": key '" + where + k + "' must be an unsigned integer up to " +
                    std::to_string(max));
  }
  return v.get<std::uint64_t>();
}

}  // namespace

MaskImage read_mask_json(const std::filesystem::path& file) {
  const std::vector<std::uint8_t> bytes = detail::read_bytes(file);
  Json root;
  try {
    root = Json::parse(bytes.begin(), bytes.end());
  } catch (const Json::parse_error& e) {
    throw MaskError(file.string() + ": not valid JSON: " + e.what());
  }
  const Json& format = key(root, "", "format", file);
  if (!format.is_string() || format.get<std::string>() != kFormat) {
    throw MaskError(file.string() + ": key 'format' must be '" + kFormat + "'");
  }
  if (unsigned_key(root, "", "version", file, 1000) != 1) {
    throw MaskError(file.string() + ": key 'version' must be 1");
  }
  const auto w = static_cast<int>(unsigned_key(root, "", "width", file, 1U << 15));
  const auto h = static_cast<int>(unsigned_key(root, "", "height", file, 1U << 15));
  if (w == 0 || h == 0) {
    throw MaskError(file.string() + ": width and height must be positive");
  }
  MaskImage m(w, h);
  const Json& masks = key(root, "", "masks", file);
  if (!masks.is_array()) {
    throw MaskError(file.string() + ": key 'masks' must be an array");
  }
  std::map<std::uint64_t, std::size_t> seen;
  for (std::size_t i = 0; i < masks.size(); ++i) {
    const std::string where = "masks[" + std::to_string(i) + "].";
    const std::uint64_t id = unsigned_key(masks[i], where, "id", file, 65535);
    if (id == 0) {
      throw MaskError(file.string() + ": key '" + where + "id' must be 1-65535 (0 is no mask)");
    }
    if (!seen.emplace(id, i).second) {
      throw MaskError(file.string() + ": '" + where + "id' " + std::to_string(id) +
                      " repeats masks[" + std::to_string(seen[id]) + "]");
    }
    const Json& cname = key(masks[i], where, "class", file);
    const auto type = cname.is_string() ? io::parse_object_type(cname.get<std::string>())
                                        : std::optional<io::ObjectType>{};
    const std::uint8_t code = type ? mask_class_code(*type) : 0;
    if (code == 0) {
      throw MaskError(file.string() + ": '" + where + "class' " + cname.dump() +
                      " is not a thing class (Car, Pedestrian, Cyclist, Van, Truck, "
                      "Person_sitting, Tram)");
    }
    const Json& counts = key(masks[i], where, "counts", file);
    if (!counts.is_array()) {
      throw MaskError(file.string() + ": key '" + where + "counts' must be an array");
    }
    std::size_t pos = 0;
    for (std::size_t k = 0; k < counts.size(); ++k) {
      if (!counts[k].is_number_unsigned()) {
        throw MaskError(file.string() + ": '" + where + "counts[" + std::to_string(k) +
                        "]' must be an unsigned integer");
      }
      const auto run = counts[k].get<std::uint64_t>();
      if (run > m.mask.size() - pos) {
        throw MaskError(file.string() + ": '" + where + "counts' run past the image's " +
                        std::to_string(m.mask.size()) + " pixels");
      }
      if (k % 2 == 1) {  // runs alternate: outside the mask, inside, outside...
        for (std::size_t p = pos; p < pos + run; ++p) {
          m.mask[p] = static_cast<std::uint16_t>(id);
          m.cls[p] = code;
        }
      }
      pos += run;
    }
  }
  return m;
}

namespace detail {

void write_mask_json(const std::filesystem::path& file, const MaskImage& masks) {
  // Per mask id: its class and its runs, collected in one row-major pass.
  struct Acc {
    std::uint8_t code = 0;
    std::vector<std::uint64_t> counts;
    std::size_t end = 0;  // pixel after the last run written
  };
  std::map<std::uint16_t, Acc> acc;
  for (std::size_t p = 0; p < masks.mask.size(); ++p) {
    const std::uint16_t id = masks.mask[p];
    if (id == 0) {
      if (masks.cls[p] != 0) {
        throw MaskError(file.string() + ": pixel " + std::to_string(p) +
                        " has a class but no mask, which the JSON layout cannot hold (use PNG)");
      }
      continue;
    }
    Acc& a = acc[id];
    if (a.counts.empty()) {
      a.code = masks.cls[p];
    } else if (a.code != masks.cls[p]) {
      throw MaskError(file.string() + ": mask " + std::to_string(id) +
                      " has no single class (use PNG)");
    }
    if (!a.counts.empty() && a.end == p) {
      ++a.counts.back();
    } else {
      a.counts.push_back(p - a.end);
      a.counts.push_back(1);
    }
    a.end = p + 1;
  }
  Json list = Json::array();
  for (const auto& [id, a] : acc) {
    const auto type = class_of_code(a.code);
    if (!type) {
      throw MaskError(file.string() + ": mask " + std::to_string(id) + " has no thing class");
    }
    list.push_back(
        {{"id", id}, {"class", std::string(io::kitti_name(*type))}, {"counts", a.counts}});
  }
  const Json root = {{"format", kFormat},
                     {"version", 1},
                     {"width", masks.width},
                     {"height", masks.height},
                     {"masks", std::move(list)}};
  const std::string text = root.dump() + "\n";
  write_bytes(file, std::vector<std::uint8_t>(text.begin(), text.end()));
}

}  // namespace detail
}  // namespace mixsup::autolabel
