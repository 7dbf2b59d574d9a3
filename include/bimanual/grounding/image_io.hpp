#pragma once
/// @file
/// Image files for the grounding tools: colour images from PNG or binary PPM (P6), depth images from
/// 16-bit grey PNG or PGM (P5, values times `DepthSettings::scale` metres) or PFM (Pf, float metres
/// times `scale`), and writing PNG. Every failure names the file.

#include <bimanual/error.hpp>
#include <bimanual/grounding/image.hpp>
#include <bimanual/grounding/png.hpp>
#include <bimanual/grounding/raycaster.hpp>
#include <bimanual/io/detail/reader.hpp>

#include <cctype>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual {

namespace grounding_detail {

/// Reads the header of a Netpbm-style file: magic, then `fields` whitespace-separated tokens (comments
/// after '#' skipped) and one whitespace byte; advances `pos` to the pixel data.
inline std::vector<std::string> netpbm_header(std::string_view data, std::size_t& pos, int fields, const std::string& path) {
  std::vector<std::string> out;
  pos = 2;
  while (static_cast<int>(out.size()) < fields) {
    while (pos < data.size() && (std::isspace(static_cast<unsigned char>(data[pos])) || data[pos] == '#')) {
      if (data[pos] == '#')
        while (pos < data.size() && data[pos] != '\n') ++pos;
      else
        ++pos;
    }
    std::string tok;
    while (pos < data.size() && !std::isspace(static_cast<unsigned char>(data[pos]))) tok += data[pos++];
    if (tok.empty()) throw error(path + ": the image header ends early");
    out.push_back(tok);
  }
  if (pos >= data.size()) throw error(path + ": the image has no pixel data");
  ++pos; // the single whitespace byte before the data
  return out;
}

inline int netpbm_int(const std::string& tok, const std::string& path, const char* what, long lo, long hi) {
  char* end = nullptr;
  const long v = std::strtol(tok.c_str(), &end, 10);
  if (end == tok.c_str() || *end != '\0' || v < lo || v > hi)
    throw error(path + ": expected " + what + " from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got \"" + tok + "\"");
  return static_cast<int>(v);
}

inline bool ends_with_ci(std::string_view s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

} // namespace grounding_detail

/// Decodes colour image bytes (PNG or P6 PPM, told apart by their first bytes); `path` names errors.
[[nodiscard]] inline RgbImage decode_rgb_image(std::string_view data, const std::string& path) {
  if (data.size() >= 8 && data.substr(0, 8) == grounding_detail::png_signature) return decode_png(data, path).to_rgb();
  if (data.size() >= 2 && data.substr(0, 2) == "P6") {
    std::size_t pos = 0;
    const auto h = grounding_detail::netpbm_header(data, pos, 3, path);
    const int w = grounding_detail::netpbm_int(h[0], path, "a width", 1, 65535);
    const int ht = grounding_detail::netpbm_int(h[1], path, "a height", 1, 65535);
    const int maxval = grounding_detail::netpbm_int(h[2], path, "a maximum value", 255, 255);
    (void)maxval;
    const std::size_t need = static_cast<std::size_t>(w) * static_cast<std::size_t>(ht) * 3;
    if (data.size() - pos < need)
      throw error(path + ": the image data holds " + std::to_string(data.size() - pos) + " bytes, expected " + std::to_string(need));
    std::vector<std::uint8_t> px(need);
    std::memcpy(px.data(), data.data() + pos, need);
    return RgbImage({w, ht}, std::move(px));
  }
  throw error(path + ": not a PNG or binary PPM (P6) image");
}

/// Reads a colour image file (PNG or P6 PPM).
[[nodiscard]] inline RgbImage load_rgb_image(const std::string& path) { return decode_rgb_image(io::detail::read_text_file(path), path); }

/// Decodes depth image bytes: 16-bit (or 8-bit) grey PNG and P5 PGM are read as integers times
/// `settings.scale` metres (0 stays "no depth"); PFM (Pf, one channel) as floats times `settings.scale`.
[[nodiscard]] inline DepthImage decode_depth_image(std::string_view data, const std::string& path, const DepthSettings& settings) {
  const float scale = static_cast<float>(settings.scale);
  if (data.size() >= 8 && data.substr(0, 8) == grounding_detail::png_signature) {
    const PngImage png = decode_png(data, path);
    if (png.channels != 1) throw error(path + ": a depth PNG must be a single grey channel, got " + std::to_string(png.channels) + " channels");
    std::vector<float> v(png.samples.size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(png.samples[i]) * scale;
    return DepthImage(png.size, std::move(v));
  }
  if (data.size() >= 2 && (data.substr(0, 2) == "P5" || data.substr(0, 2) == "Pf")) {
    const bool pfm = data[1] == 'f';
    std::size_t pos = 0;
    const auto h = grounding_detail::netpbm_header(data, pos, 3, path);
    const int w = grounding_detail::netpbm_int(h[0], path, "a width", 1, 65535);
    const int ht = grounding_detail::netpbm_int(h[1], path, "a height", 1, 65535);
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(ht);
    std::vector<float> v(n);
    if (pfm) {
      const double endian = std::strtod(h[2].c_str(), nullptr);
      if (!(endian != 0.0)) throw error(path + ": a PFM scale of 0");
      if (data.size() - pos < n * 4) throw error(path + ": the image data holds " + std::to_string(data.size() - pos) + " bytes, expected " + std::to_string(n * 4));
      const bool little = endian < 0.0;
      for (int y = 0; y < ht; ++y)
        for (int x = 0; x < w; ++x) {
          const std::size_t at = pos + 4 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x));
          std::uint32_t bits = 0;
          for (int k = 0; k < 4; ++k) {
            const std::uint32_t b = static_cast<unsigned char>(data[at + static_cast<std::size_t>(k)]);
            bits |= little ? b << (8 * k) : b << (8 * (3 - k));
          }
          float f = 0.0f;
          std::memcpy(&f, &bits, 4);
          // PFM stores rows bottom first.
          v[static_cast<std::size_t>(ht - 1 - y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] = f * scale;
        }
    } else {
      const int maxval = grounding_detail::netpbm_int(h[2], path, "a maximum value", 1, 65535);
      const std::size_t bytes = maxval > 255 ? 2 : 1;
      if (data.size() - pos < n * bytes) throw error(path + ": the image data holds " + std::to_string(data.size() - pos) + " bytes, expected " + std::to_string(n * bytes));
      for (std::size_t i = 0; i < n; ++i) {
        const unsigned raw = bytes == 2 ? (static_cast<unsigned>(static_cast<unsigned char>(data[pos + 2 * i])) << 8) |
                                              static_cast<unsigned char>(data[pos + 2 * i + 1])
                                        : static_cast<unsigned char>(data[pos + i]);
        v[i] = static_cast<float>(raw) * scale;
      }
    }
    return DepthImage({w, ht}, std::move(v));
  }
  throw error(path + ": not a depth image (16-bit grey PNG, P5 PGM or PFM)");
}

/// Reads a depth image file (see `decode_depth_image`).
[[nodiscard]] inline DepthImage load_depth_image(const std::string& path, const DepthSettings& settings) {
  return decode_depth_image(io::detail::read_text_file(path), path, settings);
}

/// The bytes of a PFM file (little-endian) holding `depth` in metres.
[[nodiscard]] inline std::string encode_pfm(const DepthImage& depth) {
  std::string out = "Pf\n" + std::to_string(depth.width()) + " " + std::to_string(depth.height()) + "\n-1.0\n";
  for (int y = depth.height() - 1; y >= 0; --y)
    for (int x = 0; x < depth.width(); ++x) {
      const float f = depth.at(x, y);
      std::uint32_t bits = 0;
      std::memcpy(&bits, &f, 4);
      for (int k = 0; k < 4; ++k) out += static_cast<char>((bits >> (8 * k)) & 0xFFu);
    }
  return out;
}

/// Writes `image` as a PNG file at `path` (through a temporary file).
inline void save_png(const std::string& path, const RgbImage& image) { io::detail::write_text_file_atomically(path, encode_png(image)); }

} // namespace bimanual
