#pragma once
/// @file
/// PNG encoding (for the detector and the model: RGB 8-bit, compressed with fixed Huffman codes) and
/// decoding (non-interlaced, 8- or 16-bit grey, grey + alpha, RGB, RGBA and 8-bit palette), plus the
/// base64 data URL a vision model reads. No external library.

#include <bimanual/error.hpp>
#include <bimanual/grounding/detail/deflate.hpp>
#include <bimanual/grounding/image.hpp>
#include <bimanual/model/data_url.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual {

namespace grounding_detail {

inline void put_u32(std::string& s, std::uint32_t v) {
  for (int k = 24; k >= 0; k -= 8) s += static_cast<char>((v >> k) & 0xFFu);
}

inline std::uint32_t get_u32(std::string_view s, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(s[at + k]);
  return v;
}

inline void put_chunk(std::string& png, std::string_view type, std::string_view data) {
  put_u32(png, static_cast<std::uint32_t>(data.size()));
  std::string body(type);
  body += data;
  png += body;
  put_u32(png, crc32(body));
}

inline constexpr std::string_view png_signature{"\x89PNG\r\n\x1a\n", 8};

/// A PNG of `rows` (filter bytes included) with the given header fields.
inline std::string assemble_png(ImageSize size, int bit_depth, int colour_type, std::string_view rows) {
  std::string png(png_signature);
  std::string ihdr;
  put_u32(ihdr, static_cast<std::uint32_t>(size.width));
  put_u32(ihdr, static_cast<std::uint32_t>(size.height));
  ihdr += static_cast<char>(bit_depth);
  ihdr += static_cast<char>(colour_type);
  ihdr += '\0'; // deflate
  ihdr += '\0'; // adaptive filtering
  ihdr += '\0'; // no interlace
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "IDAT", zlib_compress(rows));
  put_chunk(png, "IEND", {});
  return png;
}

} // namespace grounding_detail

/// The PNG file bytes of `image` (8-bit RGB; each row filtered by "Sub").
[[nodiscard]] inline std::string encode_png(const RgbImage& image) {
  if (image.empty()) throw error("PNG: cannot encode an empty image");
  const std::size_t stride = static_cast<std::size_t>(image.width()) * 3;
  std::string rows;
  rows.reserve((stride + 1) * static_cast<std::size_t>(image.height()));
  const auto& d = image.data();
  for (std::size_t y = 0; y < static_cast<std::size_t>(image.height()); ++y) {
    rows += '\x01'; // Sub: each byte minus the byte one pixel to the left
    const std::size_t row = y * stride;
    for (std::size_t i = 0; i < stride; ++i) {
      const unsigned left = i >= 3 ? d[row + i - 3] : 0u;
      rows += static_cast<char>((d[row + i] - left) & 0xFFu);
    }
  }
  return grounding_detail::assemble_png(image.size(), 8, 2, rows);
}

/// The PNG file bytes of 16-bit grey samples (`samples.size()` must be width x height), e.g. depth in millimetres.
[[nodiscard]] inline std::string encode_png_gray16(ImageSize size, const std::vector<std::uint16_t>& samples) {
  grounding_detail::check_image_size(size, samples.size(), 1, "PNG: 16-bit grey image");
  std::string rows;
  for (int y = 0; y < size.height; ++y) {
    rows += '\0';
    for (int x = 0; x < size.width; ++x) {
      const std::uint16_t v = samples[static_cast<std::size_t>(y) * static_cast<std::size_t>(size.width) + static_cast<std::size_t>(x)];
      rows += static_cast<char>(v >> 8);
      rows += static_cast<char>(v & 0xFFu);
    }
  }
  return grounding_detail::assemble_png(size, 16, 0, rows);
}

/// A decoded PNG: `channels` samples per pixel (1 grey, 2 grey + alpha, 3 RGB, 4 RGBA) of `bit_depth`
/// bits (8 or 16), rows top first. Palette images are expanded to RGB (or RGBA with a tRNS chunk).
struct PngImage {
  ImageSize size;                     ///< width and height
  int channels = 0;                   ///< samples per pixel
  int bit_depth = 8;                  ///< 8 or 16
  std::vector<std::uint16_t> samples; ///< width x height x channels values

  /// Sample `c` of pixel (x, y).
  [[nodiscard]] std::uint16_t sample(int x, int y, int c) const noexcept {
    return samples[(static_cast<std::size_t>(y) * static_cast<std::size_t>(size.width) + static_cast<std::size_t>(x)) *
                       static_cast<std::size_t>(channels) + static_cast<std::size_t>(c)];
  }
  /// The image as 8-bit RGB: grey is replicated, alpha dropped, 16-bit samples scaled down.
  [[nodiscard]] RgbImage to_rgb() const {
    RgbImage out(size);
    const auto eight = [&](std::uint16_t v) { return static_cast<std::uint8_t>(bit_depth == 16 ? v >> 8 : v); };
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        if (channels >= 3)
          out.set(x, y, {eight(sample(x, y, 0)), eight(sample(x, y, 1)), eight(sample(x, y, 2))});
        else {
          const std::uint8_t g = eight(sample(x, y, 0));
          out.set(x, y, {g, g, g});
        }
      }
    return out;
  }
};

/// Decodes PNG file bytes. Anything it cannot read (a bad signature or checksum, interlacing, bit
/// depths below 8, truncated data) is a bimanual::error starting with `source_label`.
[[nodiscard]] inline PngImage decode_png(std::string_view png, const std::string& source_label) {
  using namespace grounding_detail;
  const std::string what = source_label + ": PNG";
  if (png.size() < 8 || png.substr(0, 8) != png_signature) throw error(what + ": not a PNG file (bad signature)");
  std::size_t pos = 8;
  bool have_header = false, ended = false;
  std::uint32_t width = 0, height = 0;
  int depth = 0, colour = 0;
  std::string idat, palette, trns;
  while (pos < png.size() && !ended) {
    if (pos + 12 > png.size()) throw error(what + ": a chunk is cut short");
    const std::uint32_t len = get_u32(png, pos);
    if (len > png.size() - pos - 12) throw error(what + ": a chunk is cut short");
    const std::string_view type = png.substr(pos + 4, 4);
    const std::string_view data = png.substr(pos + 8, len);
    if (crc32(png.substr(pos + 4, 4 + static_cast<std::size_t>(len))) != get_u32(png, pos + 8 + len))
      throw error(what + ": the checksum of chunk \"" + std::string(type) + "\" does not match");
    if (type == "IHDR") {
      if (len != 13) throw error(what + ": an IHDR chunk of the wrong length");
      width = get_u32(data, 0);
      height = get_u32(data, 4);
      depth = static_cast<unsigned char>(data[8]);
      colour = static_cast<unsigned char>(data[9]);
      if (data[12] != 0) throw error(what + ": interlaced images are not supported");
      have_header = true;
    } else if (type == "PLTE") {
      palette = data;
    } else if (type == "tRNS") {
      trns = data;
    } else if (type == "IDAT") {
      idat += data;
    } else if (type == "IEND") {
      ended = true;
    } else if ((static_cast<unsigned char>(type[0]) & 0x20u) == 0) {
      throw error(what + ": an unknown critical chunk \"" + std::string(type) + "\"");
    }
    pos += 12 + static_cast<std::size_t>(len);
  }
  if (!have_header) throw error(what + ": no IHDR chunk");
  if (width == 0 || height == 0 || width > 65535 || height > 65535)
    throw error(what + ": expected a width and height from 1 to 65535");
  int channels = 0;
  switch (colour) {
    case 0: channels = 1; break;
    case 2: channels = 3; break;
    case 3: channels = 1; break;
    case 4: channels = 2; break;
    case 6: channels = 4; break;
    default: throw error(what + ": an invalid colour type " + std::to_string(colour));
  }
  if (depth != 8 && depth != 16) throw error(what + ": bit depth " + std::to_string(depth) + " is not supported (8 or 16)");
  if (colour == 3 && depth != 8) throw error(what + ": palette images must have bit depth 8");
  if (colour == 3 && (palette.empty() || palette.size() % 3 != 0)) throw error(what + ": a palette image without a valid PLTE chunk");

  const std::size_t bpp = static_cast<std::size_t>(channels) * static_cast<std::size_t>(depth / 8);
  const std::size_t stride = static_cast<std::size_t>(width) * bpp;
  const std::size_t expected = (stride + 1) * height;
  const std::string raw = zlib_decompress(idat, expected, what);
  if (raw.size() != expected)
    throw error(what + ": the image data holds " + std::to_string(raw.size()) + " bytes, expected " + std::to_string(expected));

  std::vector<std::uint8_t> cur(stride), prev(stride, 0);
  PngImage out;
  out.size = {static_cast<int>(width), static_cast<int>(height)};
  out.bit_depth = depth;
  out.channels = colour == 3 ? (trns.empty() ? 3 : 4) : channels;
  out.samples.reserve(static_cast<std::size_t>(width) * height * static_cast<std::size_t>(out.channels));
  for (std::size_t y = 0; y < height; ++y) {
    const std::size_t base = y * (stride + 1);
    const int filter = static_cast<unsigned char>(raw[base]);
    for (std::size_t i = 0; i < stride; ++i) {
      const int x = static_cast<unsigned char>(raw[base + 1 + i]);
      const int a = i >= bpp ? cur[i - bpp] : 0, b = prev[i], c = i >= bpp ? prev[i - bpp] : 0;
      int v = 0;
      switch (filter) {
        case 0: v = x; break;
        case 1: v = x + a; break;
        case 2: v = x + b; break;
        case 3: v = x + (a + b) / 2; break;
        case 4: {
          const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
          v = x + ((pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c));
          break;
        }
        default: throw error(what + ": row " + std::to_string(y) + " has an invalid filter type " + std::to_string(filter));
      }
      cur[i] = static_cast<std::uint8_t>(v & 0xFF);
    }
    for (std::size_t px = 0; px < width; ++px) {
      if (colour == 3) {
        const std::size_t idx = cur[px];
        if (idx * 3 + 2 >= palette.size()) throw error(what + ": a palette index past the palette");
        for (std::size_t k = 0; k < 3; ++k) out.samples.push_back(static_cast<unsigned char>(palette[idx * 3 + k]));
        if (!trns.empty()) out.samples.push_back(idx < trns.size() ? static_cast<unsigned char>(trns[idx]) : 255);
        continue;
      }
      for (std::size_t ch = 0; ch < static_cast<std::size_t>(channels); ++ch) {
        const std::size_t at = px * bpp + ch * static_cast<std::size_t>(depth / 8);
        out.samples.push_back(depth == 16 ? static_cast<std::uint16_t>((cur[at] << 8) | cur[at + 1]) : cur[at]);
      }
    }
    std::swap(cur, prev);
  }
  return out;
}

/// The data URL (`data:image/png;base64,...`) of `image` as PNG, for a vision model or a detector.
[[nodiscard]] inline std::string png_data_url(const RgbImage& image) { return data_url("image/png", encode_png(image)); }

} // namespace bimanual
