// Grey PNGs of masks. Reading goes through stb_image (Debian's libstb-dev), compiled here with
// static linkage so it cannot clash with another copy; writing is our own minimal encoder
// because stb_image_write has no 16-bit PNG: zlib "stored" blocks, which every decoder reads.

#include <array>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>

#include "mixsup/autolabel/masks.hpp"

#include "mask_files.hpp"

#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_NO_STDIO
#include <stb/stb_image.h>

namespace mixsup::autolabel {
namespace {

constexpr std::array<std::uint8_t, 8> kSignature{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
constexpr std::array<std::uint8_t, 12> kIend{0,   0,   0,    0,    'I',  'E',
                                             'N', 'D', 0xAE, 0x42, 0x60, 0x82};

std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc = 0) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) {
        c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      }
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) {
    crc = table[(crc ^ data[i]) & 0xFFU] ^ (crc >> 8);
  }
  return ~crc;
}

void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) {
    out.push_back(static_cast<std::uint8_t>(v >> s));
  }
}

void chunk(std::vector<std::uint8_t>& out, const char* type,
           const std::vector<std::uint8_t>& data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  put32(out, crc32(out.data() + start, out.size() - start));
}

// raw: the filtered scanlines (a 0 filter byte before each row).
std::vector<std::uint8_t> encode(int width, int height, int depth,
                                 const std::vector<std::uint8_t>& raw) {
  std::vector<std::uint8_t> out(kSignature.begin(), kSignature.end());
  std::vector<std::uint8_t> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(width));
  put32(ihdr, static_cast<std::uint32_t>(height));
  ihdr.insert(ihdr.end(), {static_cast<std::uint8_t>(depth), 0, 0, 0, 0});  // grey, no interlace
  chunk(out, "IHDR", ihdr);
  std::vector<std::uint8_t> z{0x78, 0x01};
  std::uint32_t a = 1;
  std::uint32_t b = 0;
  for (const std::uint8_t v : raw) {
    a = (a + v) % 65521U;
    b = (b + a) % 65521U;
  }
  std::size_t pos = 0;
  do {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
    const bool last = pos + n == raw.size();
    z.push_back(last ? 1 : 0);
    z.push_back(static_cast<std::uint8_t>(n & 0xFFU));
    z.push_back(static_cast<std::uint8_t>(n >> 8));
    z.push_back(static_cast<std::uint8_t>(~n & 0xFFU));
    z.push_back(static_cast<std::uint8_t>((~n >> 8) & 0xFFU));
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(pos),
             raw.begin() + static_cast<std::ptrdiff_t>(pos + n));
    pos += n;
  } while (pos < raw.size());
  put32(z, (b << 16) | a);
  chunk(out, "IDAT", z);
  out.insert(out.end(), kIend.begin(), kIend.end());
  return out;
}

void check_size(int width, int height, std::size_t pixels) {
  if (width <= 0 || height <= 0 ||
      pixels != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    throw MaskError("PNG: " + std::to_string(pixels) + " pixels for " + std::to_string(width) +
                    " x " + std::to_string(height));
  }
}

void check_complete(const std::filesystem::path& file, const std::vector<std::uint8_t>& bytes) {
  if (bytes.size() < kSignature.size() + kIend.size() ||
      !std::equal(kSignature.begin(), kSignature.end(), bytes.begin())) {
    throw MaskError(file.string() + ": not a PNG file");
  }
  if (!std::equal(kIend.begin(), kIend.end(),
                  bytes.end() - static_cast<std::ptrdiff_t>(kIend.size()))) {
    throw MaskError(file.string() + ": truncated PNG (no IEND chunk at its end)");
  }
}

struct Decoded {
  int width = 0;
  int height = 0;
  std::unique_ptr<void, void (*)(void*)> pixels{nullptr, stbi_image_free};
};

Decoded decode(const std::filesystem::path& file, bool sixteen) {
  const std::vector<std::uint8_t> bytes = detail::read_bytes(file);
  check_complete(file, bytes);
  const int len = static_cast<int>(bytes.size());
  if ((stbi_is_16_bit_from_memory(bytes.data(), len) != 0) != sixteen) {
    throw MaskError(file.string() + ": must be a " + (sixteen ? "16" : "8") + "-bit PNG");
  }
  Decoded d;
  int channels = 0;
  void* p = sixteen ? static_cast<void*>(stbi_load_16_from_memory(bytes.data(), len, &d.width,
                                                                  &d.height, &channels, 1))
                    : static_cast<void*>(stbi_load_from_memory(bytes.data(), len, &d.width,
                                                               &d.height, &channels, 1));
  if (p == nullptr) {
    throw MaskError(file.string() + ": cannot decode PNG (" + stbi_failure_reason() + ")");
  }
  d.pixels.reset(p);
  if (channels != 1) {
    throw MaskError(file.string() + ": must be a grey PNG with one channel, has " +
                    std::to_string(channels));
  }
  return d;
}

}  // namespace

std::vector<std::uint8_t> encode_png16(int width, int height,
                                       const std::vector<std::uint16_t>& pixels) {
  check_size(width, height, pixels.size());
  std::vector<std::uint8_t> raw;
  raw.reserve(pixels.size() * 2 + static_cast<std::size_t>(height));
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    if (i % static_cast<std::size_t>(width) == 0) {
      raw.push_back(0);
    }
    raw.push_back(static_cast<std::uint8_t>(pixels[i] >> 8));
    raw.push_back(static_cast<std::uint8_t>(pixels[i] & 0xFFU));
  }
  return encode(width, height, 16, raw);
}

std::vector<std::uint8_t> encode_png8(int width, int height,
                                      const std::vector<std::uint8_t>& pixels) {
  check_size(width, height, pixels.size());
  std::vector<std::uint8_t> raw;
  raw.reserve(pixels.size() + static_cast<std::size_t>(height));
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    if (i % static_cast<std::size_t>(width) == 0) {
      raw.push_back(0);
    }
    raw.push_back(pixels[i]);
  }
  return encode(width, height, 8, raw);
}

MaskImage read_mask_pngs(const std::filesystem::path& instance_png,
                         const std::filesystem::path& class_png) {
  const Decoded inst = decode(instance_png, true);
  const Decoded cls = decode(class_png, false);
  if (inst.width != cls.width || inst.height != cls.height) {
    throw MaskError(class_png.string() + ": " + std::to_string(cls.width) + " x " +
                    std::to_string(cls.height) + " pixels, but " + instance_png.string() + " has " +
                    std::to_string(inst.width) + " x " + std::to_string(inst.height));
  }
  MaskImage m(inst.width, inst.height);
  const auto* ip = static_cast<const std::uint16_t*>(inst.pixels.get());
  const auto* cp = static_cast<const std::uint8_t*>(cls.pixels.get());
  std::memcpy(m.mask.data(), ip, m.mask.size() * sizeof(std::uint16_t));
  for (std::size_t i = 0; i < m.cls.size(); ++i) {
    if (cp[i] != 0 && !class_of_code(cp[i])) {
      throw MaskError(class_png.string() + ": unknown class code " + std::to_string(cp[i]) +
                      " at pixel (" + std::to_string(i % static_cast<std::size_t>(m.width)) + ", " +
                      std::to_string(i / static_cast<std::size_t>(m.width)) +
                      "); codes are 0 (background) and 1-7 (Car, Pedestrian, Cyclist, Van, "
                      "Truck, Person_sitting, Tram)");
    }
    m.cls[i] = cp[i];
  }
  return m;
}

std::optional<std::pair<int, int>> png_size(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    return std::nullopt;
  }
  const std::vector<std::uint8_t> bytes = detail::read_bytes(file);
  int w = 0;
  int h = 0;
  int c = 0;
  if (stbi_info_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &c) == 0) {
    return std::nullopt;
  }
  return std::make_pair(w, h);
}

namespace detail {

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw MaskError(file.string() + ": cannot open");
  }
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) {
    throw MaskError(file.string() + ": read failed");
  }
  return bytes;
}

void write_bytes(const std::filesystem::path& file, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    throw MaskError(file.string() + ": cannot write");
  }
}

void write_mask_pngs(const std::filesystem::path& instance_png,
                     const std::filesystem::path& class_png, const MaskImage& masks) {
  write_bytes(instance_png, encode_png16(masks.width, masks.height, masks.mask));
  write_bytes(class_png, encode_png8(masks.width, masks.height, masks.cls));
}

}  // namespace detail
}  // namespace mixsup::autolabel
