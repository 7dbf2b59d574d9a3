#pragma once
/// @file
/// Images of the grounding pipeline: 8-bit RGB colour, float depth in metres, and their sizes.
/// Pixels are addressed (x, y) = (column, row) from the top-left corner; rows are stored top first.

#include <bimanual/error.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace bimanual {

/// The width and height of an image in pixels.
struct ImageSize {
  int width = 0;  ///< columns
  int height = 0; ///< rows

  /// Number of pixels.
  [[nodiscard]] constexpr std::size_t pixels() const noexcept {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
  /// True when (x, y) lies inside the image.
  [[nodiscard]] constexpr bool contains(int x, int y) const noexcept { return x >= 0 && y >= 0 && x < width && y < height; }
  /// "320x240".
  [[nodiscard]] std::string to_string() const { return std::to_string(width) + "x" + std::to_string(height); }
  friend constexpr bool operator==(ImageSize, ImageSize) noexcept = default;
};

/// An integer pixel position (column x, row y).
struct PixelIndex {
  int x = 0; ///< column
  int y = 0; ///< row
  friend constexpr bool operator==(PixelIndex, PixelIndex) noexcept = default;
};

/// One RGB colour.
struct Rgb {
  std::uint8_t r = 0; ///< red
  std::uint8_t g = 0; ///< green
  std::uint8_t b = 0; ///< blue
  friend constexpr bool operator==(Rgb, Rgb) noexcept = default;
};

namespace grounding_detail {

/// Throws a bimanual::error unless `size` is positive and `values` equals size x channels.
inline void check_image_size(ImageSize size, std::size_t values, std::size_t channels, const char* what) {
  if (size.width <= 0 || size.height <= 0)
    throw error(std::string(what) + ": expected a width and height above 0, got " + size.to_string());
  if (size.width > 65535 || size.height > 65535)
    throw error(std::string(what) + ": expected a width and height of at most 65535, got " + size.to_string());
  const std::size_t expected = size.pixels() * channels;
  if (values != expected)
    throw error(std::string(what) + ": the data holds " + std::to_string(values) + " values, expected " +
                size.to_string() + " x " + std::to_string(channels) + " = " + std::to_string(expected));
}

} // namespace grounding_detail

/// An 8-bit RGB image, interleaved r, g, b per pixel.
class RgbImage {
 public:
  /// An empty image (no pixels).
  RgbImage() = default;
  /// A `size` image filled with `fill`. A size that is not positive is a bimanual::error.
  explicit RgbImage(ImageSize size, Rgb fill = {}) : size_(size) {
    grounding_detail::check_image_size(size, size.pixels() * 3, 3, "RGB image");
    data_.resize(size.pixels() * 3);
    for (std::size_t i = 0; i < size.pixels(); ++i) {
      data_[3 * i] = fill.r;
      data_[3 * i + 1] = fill.g;
      data_[3 * i + 2] = fill.b;
    }
  }
  /// An image over `data` (width x height x 3 bytes); any other length is a bimanual::error.
  RgbImage(ImageSize size, std::vector<std::uint8_t> data) : size_(size), data_(std::move(data)) {
    grounding_detail::check_image_size(size, data_.size(), 3, "RGB image");
  }

  /// The size.
  [[nodiscard]] ImageSize size() const noexcept { return size_; }
  /// Columns.
  [[nodiscard]] int width() const noexcept { return size_.width; }
  /// Rows.
  [[nodiscard]] int height() const noexcept { return size_.height; }
  /// True when the image has no pixels.
  [[nodiscard]] bool empty() const noexcept { return data_.empty(); }
  /// The pixel at (x, y), which must lie inside.
  [[nodiscard]] Rgb at(int x, int y) const noexcept {
    const std::size_t i = index(x, y);
    return {data_[i], data_[i + 1], data_[i + 2]};
  }
  /// Sets the pixel at (x, y), which must lie inside.
  void set(int x, int y, Rgb c) noexcept {
    const std::size_t i = index(x, y);
    data_[i] = c.r;
    data_[i + 1] = c.g;
    data_[i + 2] = c.b;
  }
  /// Sets the pixel at (x, y) when it lies inside; ignores it otherwise.
  void set_clipped(int x, int y, Rgb c) noexcept {
    if (size_.contains(x, y)) set(x, y, c);
  }
  /// The interleaved bytes, rows top first.
  [[nodiscard]] const std::vector<std::uint8_t>& data() const noexcept { return data_; }

 private:
  [[nodiscard]] std::size_t index(int x, int y) const noexcept {
    return 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(size_.width) + static_cast<std::size_t>(x));
  }
  ImageSize size_{};
  std::vector<std::uint8_t> data_;
};

/// A depth image in metres, one float per pixel. What a value measures (distance along the optical
/// axis or along the ray) is the depth raycaster's `DepthKind`. 0, NaN and infinity mean "no depth".
class DepthImage {
 public:
  /// An empty image (no pixels).
  DepthImage() = default;
  /// A `size` image filled with `fill` metres.
  explicit DepthImage(ImageSize size, float fill = 0.0f) : size_(size) {
    grounding_detail::check_image_size(size, size.pixels(), 1, "depth image");
    data_.assign(size.pixels(), fill);
  }
  /// An image over `data` (width x height floats); any other length is a bimanual::error.
  DepthImage(ImageSize size, std::vector<float> data) : size_(size), data_(std::move(data)) {
    grounding_detail::check_image_size(size, data_.size(), 1, "depth image");
  }

  /// The size.
  [[nodiscard]] ImageSize size() const noexcept { return size_; }
  /// Columns.
  [[nodiscard]] int width() const noexcept { return size_.width; }
  /// Rows.
  [[nodiscard]] int height() const noexcept { return size_.height; }
  /// True when the image has no pixels.
  [[nodiscard]] bool empty() const noexcept { return data_.empty(); }
  /// The depth at (x, y), which must lie inside.
  [[nodiscard]] float at(int x, int y) const noexcept { return data_[index(x, y)]; }
  /// Sets the depth at (x, y), which must lie inside.
  void set(int x, int y, float metres) noexcept { data_[index(x, y)] = metres; }
  /// The values, rows top first.
  [[nodiscard]] const std::vector<float>& data() const noexcept { return data_; }

 private:
  [[nodiscard]] std::size_t index(int x, int y) const noexcept {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(size_.width) + static_cast<std::size_t>(x);
  }
  ImageSize size_{};
  std::vector<float> data_;
};

/// Throws a bimanual::error naming `what` unless `got` equals `expected`.
inline void require_image_size(ImageSize expected, ImageSize got, const std::string& what) {
  if (expected != got) throw error(what + ": expected an image of " + expected.to_string() + ", got " + got.to_string());
}

} // namespace bimanual
