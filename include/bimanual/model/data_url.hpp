#pragma once
/// @file
/// Images for vision models as base64 data URLs (`data:image/png;base64,...`).

#include <bimanual/error.hpp>

#include <cstddef>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>

namespace bimanual {

/// Standard base64 (RFC 4648, with '=' padding) of the bytes in `bytes`.
[[nodiscard]] inline std::string base64_encode(std::string_view bytes) {
  static constexpr std::string_view alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  const auto byte = [&](std::size_t k) { return static_cast<unsigned>(static_cast<unsigned char>(bytes[k])); };
  for (; i + 3 <= bytes.size(); i += 3) {
    const unsigned v = (byte(i) << 16) | (byte(i + 1) << 8) | byte(i + 2);
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += alphabet[(v >> 6) & 63];
    out += alphabet[v & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest == 1) {
    const unsigned v = byte(i) << 16;
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += "==";
  } else if (rest == 2) {
    const unsigned v = (byte(i) << 16) | (byte(i + 1) << 8);
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += alphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

/// The bytes encoded by standard base64 `text` (padding optional), or nothing when `text` is not base64.
[[nodiscard]] inline std::optional<std::string> base64_decode(std::string_view text) {
  const auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  while (!text.empty() && text.back() == '=') text.remove_suffix(1);
  if (text.size() % 4 == 1) return std::nullopt;
  std::string out;
  out.reserve(text.size() * 3 / 4);
  unsigned acc = 0;
  int bits = 0;
  for (char c : text) {
    const int v = value(c);
    if (v < 0) return std::nullopt;
    acc = (acc << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((acc >> bits) & 0xFFu);
    }
  }
  return out;
}

/// A data URL `data:<mime>;base64,<bytes in base64>`.
[[nodiscard]] inline std::string data_url(std::string_view mime, std::string_view bytes) {
  std::string out = "data:";
  out += mime;
  out += ";base64,";
  out += base64_encode(bytes);
  return out;
}

/// The image MIME type for a file name's extension (png, jpg/jpeg, webp, gif), or nothing.
[[nodiscard]] inline std::optional<std::string_view> image_mime_type(std::string_view file_name) noexcept {
  const auto dot = file_name.rfind('.');
  if (dot == std::string_view::npos) return std::nullopt;
  std::string_view ext = file_name.substr(dot + 1);
  const auto is = [&](std::string_view e) {
    if (ext.size() != e.size()) return false;
    for (std::size_t i = 0; i < e.size(); ++i) {
      char c = ext[i];
      if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
      if (c != e[i]) return false;
    }
    return true;
  };
  if (is("png")) return "image/png";
  if (is("jpg") || is("jpeg")) return "image/jpeg";
  if (is("webp")) return "image/webp";
  if (is("gif")) return "image/gif";
  return std::nullopt;
}

/// The data URL of the image file at `path`; its type comes from the extension. A file that cannot
/// be read or has no image extension is a `file_error`.
[[nodiscard]] inline std::string image_data_url_from_file(const std::string& path) {
  const auto mime = image_mime_type(path);
  if (!mime) throw file_error(path, "not an image file name (expected .png, .jpg, .jpeg, .webp or .gif)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(path, "cannot open for reading");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw file_error(path, "read failed");
  return data_url(*mime, bytes);
}

} // namespace bimanual
