#pragma once
/// @file
/// Binary masks, their run-length encoding as detectors send it (COCO RLE), and the pixel to
/// raycast: the centroid when it lies well inside the mask, otherwise the mask pixel farthest from
/// the mask's border (an exact Euclidean distance transform), so rings, handles and L-shapes still
/// land on the object. Empty and tiny masks are rejected with a reason.
///
/// COCO RLE: `{"size": [height, width], "counts": [...]}`. The runs scan the image column by column
/// (column-major: down the first column, then the second, ...), alternate background / mask and start
/// with a background run (0 when the first pixel is in the mask). `counts` is either an array of run
/// lengths (uncompressed RLE) or COCO's compressed string (as `pycocotools.mask.encode` writes it).

#include <bimanual/error.hpp>
#include <bimanual/grounding/image.hpp>
#include <bimanual/io/detail/reader.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual {

/// An axis-aligned box in pixel coordinates: [x0, x1] x [y0, y1] (corners, x0 <= x1, y0 <= y1).
struct Box {
  double x0 = 0.0; ///< left
  double y0 = 0.0; ///< top
  double x1 = 0.0; ///< right
  double y1 = 0.0; ///< bottom
  /// Width times height.
  [[nodiscard]] double area() const noexcept { return std::max(0.0, x1 - x0) * std::max(0.0, y1 - y0); }
  friend bool operator==(const Box&, const Box&) = default;
};

/// A binary mask over an image: one byte per pixel, 1 inside, 0 outside.
class Mask {
 public:
  /// An empty mask (no pixels).
  Mask() = default;
  /// A `size` mask with every pixel outside.
  explicit Mask(ImageSize size) : size_(size) {
    grounding_detail::check_image_size(size, size.pixels(), 1, "mask");
    data_.assign(size.pixels(), 0);
  }
  /// A mask over `data` (width x height bytes, row-major; any non-zero byte counts as inside).
  /// Any other length is a bimanual::error.
  Mask(ImageSize size, std::vector<std::uint8_t> data) : size_(size), data_(std::move(data)) {
    grounding_detail::check_image_size(size, data_.size(), 1, "mask");
    for (auto& v : data_) v = v ? 1 : 0;
  }

  /// The size.
  [[nodiscard]] ImageSize size() const noexcept { return size_; }
  /// Columns.
  [[nodiscard]] int width() const noexcept { return size_.width; }
  /// Rows.
  [[nodiscard]] int height() const noexcept { return size_.height; }
  /// True when (x, y) lies inside the image and inside the mask.
  [[nodiscard]] bool contains(int x, int y) const noexcept { return size_.contains(x, y) && data_[index(x, y)] != 0; }
  /// True when (x, y), which must lie inside the image, is inside the mask.
  [[nodiscard]] bool at(int x, int y) const noexcept { return data_[index(x, y)] != 0; }
  /// Sets whether (x, y), which must lie inside the image, is inside the mask.
  void set(int x, int y, bool inside = true) noexcept { data_[index(x, y)] = inside ? 1 : 0; }
  /// The bytes (0 or 1), row-major.
  [[nodiscard]] const std::vector<std::uint8_t>& data() const noexcept { return data_; }

  /// Number of pixels inside.
  [[nodiscard]] std::size_t area() const noexcept {
    std::size_t n = 0;
    for (auto v : data_) n += v;
    return n;
  }
  /// The mean of the inside pixels' centres, or nothing for an empty mask.
  [[nodiscard]] std::optional<std::pair<double, double>> centroid() const noexcept {
    double sx = 0.0, sy = 0.0;
    std::size_t n = 0;
    for (int y = 0; y < size_.height; ++y)
      for (int x = 0; x < size_.width; ++x)
        if (at(x, y)) {
          sx += x;
          sy += y;
          ++n;
        }
    if (n == 0) return std::nullopt;
    return std::pair{sx / static_cast<double>(n), sy / static_cast<double>(n)};
  }
  /// The box around the inside pixels (pixel edges: a single pixel (x, y) gives [x - 0.5, x + 0.5]), or nothing when empty.
  [[nodiscard]] std::optional<Box> bounding_box() const noexcept {
    int x0 = size_.width, y0 = size_.height, x1 = -1, y1 = -1;
    for (int y = 0; y < size_.height; ++y)
      for (int x = 0; x < size_.width; ++x)
        if (at(x, y)) {
          x0 = std::min(x0, x);
          y0 = std::min(y0, y);
          x1 = std::max(x1, x);
          y1 = std::max(y1, y);
        }
    if (x1 < 0) return std::nullopt;
    return Box{x0 - 0.5, y0 - 0.5, x1 + 0.5, y1 + 0.5};
  }
  /// True when (x, y) is inside and has a 4-neighbour outside the mask or the image.
  [[nodiscard]] bool on_border(int x, int y) const noexcept {
    if (!contains(x, y)) return false;
    return !contains(x - 1, y) || !contains(x + 1, y) || !contains(x, y - 1) || !contains(x, y + 1);
  }
  friend bool operator==(const Mask&, const Mask&) = default;

 private:
  [[nodiscard]] std::size_t index(int x, int y) const noexcept {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(size_.width) + static_cast<std::size_t>(x);
  }
  ImageSize size_{};
  std::vector<std::uint8_t> data_;
};

/// Intersection over union of two masks of one size (0 when both are empty). Masks of different
/// sizes are a bimanual::error.
[[nodiscard]] inline double iou(const Mask& a, const Mask& b) {
  require_image_size(a.size(), b.size(), "iou: the second mask");
  std::size_t inter = 0, uni = 0;
  for (std::size_t i = 0; i < a.data().size(); ++i) {
    inter += static_cast<std::size_t>(a.data()[i] & b.data()[i]);
    uni += static_cast<std::size_t>(a.data()[i] | b.data()[i]);
  }
  return uni == 0 ? 0.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

// ---------------------------------------------------------------------------------------------
// Run-length encoding (COCO)

/// A mask as COCO run lengths (column-major, background run first).
struct RunLengthMask {
  ImageSize size;                    ///< the image size ("size" is written [height, width])
  std::vector<std::uint32_t> counts; ///< run lengths, alternating background / mask
  friend bool operator==(const RunLengthMask&, const RunLengthMask&) = default;
};

/// The COCO run lengths of `m`.
[[nodiscard]] inline RunLengthMask encode_rle(const Mask& m) {
  RunLengthMask r{m.size(), {}};
  std::uint8_t current = 0;
  std::uint32_t run = 0;
  for (int x = 0; x < m.width(); ++x)
    for (int y = 0; y < m.height(); ++y) {
      const std::uint8_t v = m.at(x, y) ? 1 : 0;
      if (v != current) {
        r.counts.push_back(run);
        run = 0;
        current = v;
      }
      ++run;
    }
  r.counts.push_back(run);
  return r;
}

/// The mask of COCO run lengths `r`. Run lengths that do not add up to height x width are a
/// bimanual::error.
[[nodiscard]] inline Mask decode_rle(const RunLengthMask& r) {
  Mask m(r.size);
  const std::size_t total = r.size.pixels();
  std::size_t pos = 0;
  bool inside = false;
  for (std::uint32_t run : r.counts) {
    if (run > total - pos)
      throw error("RLE mask: the run lengths add up to more than " + r.size.to_string() + " = " + std::to_string(total) + " pixels");
    if (inside)
      for (std::size_t k = pos; k < pos + run; ++k) {
        const auto h = static_cast<std::size_t>(r.size.height);
        m.set(static_cast<int>(k / h), static_cast<int>(k % h));
      }
    pos += run;
    inside = !inside;
  }
  if (pos != total)
    throw error("RLE mask: the run lengths add up to " + std::to_string(pos) + " pixels, expected " + r.size.to_string() +
                " = " + std::to_string(total));
  return m;
}

/// The run lengths of COCO's compressed counts string (pycocotools' LEB128-like form, runs after the
/// third stored as differences), or nothing when `s` is not such a string.
[[nodiscard]] inline std::optional<std::vector<std::uint32_t>> decode_coco_counts(std::string_view s) {
  std::vector<std::int64_t> cnts;
  std::size_t p = 0;
  while (p < s.size()) {
    std::int64_t x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= s.size() || k > 60) return std::nullopt;
      const int c = static_cast<int>(static_cast<unsigned char>(s[p])) - 48;
      if (c < 0 || c > 63) return std::nullopt;
      x |= static_cast<std::int64_t>(c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      ++p;
      ++k;
      if (!more && (c & 0x10)) x |= -(std::int64_t{1} << (5 * k));
    }
    if (cnts.size() > 2) x += cnts[cnts.size() - 2];
    cnts.push_back(x);
  }
  std::vector<std::uint32_t> out;
  out.reserve(cnts.size());
  for (std::int64_t v : cnts) {
    if (v < 0 || v > std::numeric_limits<std::uint32_t>::max()) return std::nullopt;
    out.push_back(static_cast<std::uint32_t>(v));
  }
  return out;
}

/// COCO's compressed counts string of run lengths `counts`.
[[nodiscard]] inline std::string encode_coco_counts(const std::vector<std::uint32_t>& counts) {
  std::string s;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    std::int64_t x = counts[i];
    if (i > 2) x -= static_cast<std::int64_t>(counts[i - 2]);
    bool more = true;
    while (more) {
      std::int64_t c = x & 0x1f;
      x >>= 5;
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      s += static_cast<char>(c + 48);
    }
  }
  return s;
}

/// Reads `{"size": [height, width], "counts": [...] or "..."}`; errors name the JSON path. The mask
/// must also decode (run lengths adding up to the size).
[[nodiscard]] inline Mask rle_from_json(const io::detail::node& n) {
  n.require_object();
  const io::detail::node size = n.at("size");
  if (!size.json().is_array() || size.json().size() != 2) size.fail("[height, width]");
  const auto dim = [](const io::detail::node& d) {
    if (!d.json().is_number_integer() && !d.json().is_number_unsigned()) d.fail("a whole number of pixels (1 to 65535)");
    const std::int64_t v = d.integer();
    if (v < 1 || v > 65535) d.fail("a whole number of pixels (1 to 65535)");
    return static_cast<int>(v);
  };
  RunLengthMask r;
  r.size = {dim(size[1]), dim(size[0])};
  const io::detail::node counts = n.at("counts");
  if (counts.json().is_string()) {
    auto c = decode_coco_counts(counts.json().get_ref<const std::string&>());
    if (!c) counts.fail("COCO compressed RLE counts");
    r.counts = std::move(*c);
  } else {
    if (!counts.json().is_array()) counts.fail("an array of run lengths or a COCO compressed counts string");
    counts.each([&](const io::detail::node& c) {
      if (!c.json().is_number_integer() && !c.json().is_number_unsigned()) c.fail("a run length (a whole number of at least 0)");
      const std::int64_t v = c.integer();
      if (v < 0 || v > std::numeric_limits<std::uint32_t>::max()) c.fail("a run length (a whole number of at least 0)");
      r.counts.push_back(static_cast<std::uint32_t>(v));
    });
  }
  std::uint64_t sum = 0;
  for (auto c : r.counts) sum += c;
  if (sum != r.size.pixels())
    counts.fail("run lengths adding up to height x width = " + std::to_string(r.size.pixels()),
                "run lengths adding up to " + std::to_string(sum));
  return decode_rle(r);
}

/// `{"size": [height, width], "counts": [...]}` (uncompressed counts).
[[nodiscard]] inline nlohmann::json rle_to_json(const Mask& m) {
  const RunLengthMask r = encode_rle(m);
  return {{"size", {r.size.height, r.size.width}}, {"counts", r.counts}};
}

// ---------------------------------------------------------------------------------------------
// The pixel to raycast

/// Each inside pixel's Euclidean distance (in pixels) to the nearest pixel outside the mask, the
/// image's surroundings counting as outside; 0 outside the mask. Exact (Felzenszwalb-Huttenlocher),
/// O(width x height).
[[nodiscard]] inline std::vector<double> distance_to_border(const Mask& m) {
  const int w = m.width() + 2, h = m.height() + 2; // padded by one outside pixel all round
  // "Far" for inside pixels: larger than any squared distance in an image, small enough that the
  // parabola intersections below stay exact in double precision.
  constexpr double far = 1e12;
  std::vector<double> f(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0.0);
  const auto at = [&](int x, int y) -> double& {
    return f[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)];
  };
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x)
      if (m.at(x, y)) at(x + 1, y + 1) = far;

  // The 1-D squared distance transform of g[0..n) into d: the lower envelope of parabolas.
  std::vector<double> g(static_cast<std::size_t>(std::max(w, h))), d(g.size()), z(g.size() + 1);
  std::vector<std::size_t> v(g.size());
  const auto transform = [&](std::size_t n) {
    const auto cross = [&](std::size_t q, std::size_t p) {
      const double dq = static_cast<double>(q), dp = static_cast<double>(p);
      return ((g[q] + dq * dq) - (g[p] + dp * dp)) / (2.0 * dq - 2.0 * dp);
    };
    std::size_t k = 0;
    v[0] = 0;
    z[0] = -std::numeric_limits<double>::infinity();
    z[1] = std::numeric_limits<double>::infinity();
    for (std::size_t q = 1; q < n; ++q) {
      double s = cross(q, v[k]);
      while (k > 0 && s <= z[k]) {
        --k;
        s = cross(q, v[k]);
      }
      ++k;
      v[k] = q;
      z[k] = s;
      z[k + 1] = std::numeric_limits<double>::infinity();
    }
    k = 0;
    for (std::size_t q = 0; q < n; ++q) {
      while (z[k + 1] < static_cast<double>(q)) ++k;
      const double dqp = static_cast<double>(q) - static_cast<double>(v[k]);
      d[q] = dqp * dqp + g[v[k]];
    }
  };
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) g[static_cast<std::size_t>(y)] = at(x, y);
    transform(static_cast<std::size_t>(h));
    for (int y = 0; y < h; ++y) at(x, y) = d[static_cast<std::size_t>(y)];
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) g[static_cast<std::size_t>(x)] = at(x, y);
    transform(static_cast<std::size_t>(w));
    for (int x = 0; x < w; ++x) at(x, y) = d[static_cast<std::size_t>(x)];
  }
  std::vector<double> out(m.size().pixels(), 0.0);
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x)
      out[static_cast<std::size_t>(y) * static_cast<std::size_t>(m.width()) + static_cast<std::size_t>(x)] =
          m.at(x, y) ? std::sqrt(at(x + 1, y + 1)) : 0.0;
  return out;
}

/// Why a mask gives no pixel to raycast.
enum class MaskRejection : unsigned char {
  empty,     ///< no pixel inside
  too_small, ///< fewer pixels inside than `InteriorOptions::min_area`
};

/// The rejection's name as in diagnostics ("empty", "too_small").
[[nodiscard]] constexpr std::string_view to_string(MaskRejection r) noexcept {
  return r == MaskRejection::empty ? "empty" : "too_small";
}

/// How the pixel to raycast is chosen.
struct InteriorOptions {
  std::size_t min_area = 12;       ///< masks with fewer inside pixels are rejected as too small
  double centroid_clearance = 2.0; ///< the centroid is used when it lies inside at least this far (pixels) from the border
};

/// The pixel chosen inside a mask.
struct InteriorPoint {
  PixelIndex pixel;          ///< the pixel to raycast
  bool at_centroid = false;  ///< true when it is the centroid's pixel, false when the farthest-from-border pixel
  double clearance = 0.0;    ///< its distance to the mask's border, pixels
  std::size_t area = 0;      ///< the mask's area, pixels
};

/// An interior point or the reason there is none.
struct InteriorResult {
  std::optional<InteriorPoint> point; ///< the pixel, when the mask is usable
  MaskRejection rejection = MaskRejection::empty; ///< why not, when `point` is empty
  /// True when there is a point.
  explicit operator bool() const noexcept { return point.has_value(); }
};

/// The pixel to raycast for `m`: the centroid's pixel when it lies inside the mask with at least
/// `centroid_clearance` pixels to the border; otherwise the inside pixel farthest from the border
/// (ties: nearest the centroid, then first in row order). Empty and tiny masks are rejected.
[[nodiscard]] inline InteriorResult interior_point(const Mask& m, const InteriorOptions& options = {}) {
  InteriorResult r;
  const std::size_t area = m.area();
  if (area == 0) return r;
  if (area < std::max<std::size_t>(options.min_area, 1)) {
    r.rejection = MaskRejection::too_small;
    return r;
  }
  const auto c = *m.centroid();
  const std::vector<double> dist = distance_to_border(m);
  const auto dist_at = [&](int x, int y) {
    return dist[static_cast<std::size_t>(y) * static_cast<std::size_t>(m.width()) + static_cast<std::size_t>(x)];
  };
  const int cx = static_cast<int>(std::lround(c.first)), cy = static_cast<int>(std::lround(c.second));
  double best = -1.0;
  if (m.contains(cx, cy)) {
    best = dist_at(cx, cy);
    const double best_anywhere = *std::max_element(dist.begin(), dist.end());
    if (best >= std::min(options.centroid_clearance, best_anywhere)) {
      r.point = InteriorPoint{{cx, cy}, true, best, area};
      return r;
    }
  }
  PixelIndex pick{};
  double pick_d = -1.0, pick_c = 0.0;
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x) {
      const double d = dist_at(x, y);
      if (d <= 0.0) continue;
      const double to_c = (x - c.first) * (x - c.first) + (y - c.second) * (y - c.second);
      if (d > pick_d + 1e-9 || (std::abs(d - pick_d) <= 1e-9 && to_c < pick_c)) {
        pick = {x, y};
        pick_d = d;
        pick_c = to_c;
      }
    }
  r.point = InteriorPoint{pick, false, pick_d, area};
  return r;
}

} // namespace bimanual
