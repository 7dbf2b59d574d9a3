#pragma once
/// @file
/// Internal: zlib streams for PNG: CRC-32, Adler-32, a small deflate encoder (fixed Huffman codes,
/// greedy LZ77 over a 32 KiB window) and a complete inflate (stored, fixed and dynamic blocks).
/// Not part of the public API.

#include <bimanual/error.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual::grounding_detail {

/// The CRC-32 (ISO 3309, as PNG uses it) of `bytes`, continuing from `crc`.
[[nodiscard]] inline std::uint32_t crc32(std::string_view bytes, std::uint32_t crc = 0) noexcept {
  static constexpr auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (char ch : bytes) crc = table[(crc ^ static_cast<unsigned char>(ch)) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

/// The Adler-32 checksum of `bytes`.
[[nodiscard]] inline std::uint32_t adler32(std::string_view bytes) noexcept {
  std::uint32_t a = 1, b = 0;
  std::size_t i = 0;
  while (i < bytes.size()) {
    const std::size_t end = std::min(bytes.size(), i + 5552);
    for (; i < end; ++i) {
      a += static_cast<unsigned char>(bytes[i]);
      b += a;
    }
    a %= 65521u;
    b %= 65521u;
  }
  return (b << 16) | a;
}

inline constexpr std::array<std::uint16_t, 29> length_base{3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                                           31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
inline constexpr std::array<std::uint8_t, 29> length_extra{0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                                           2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
inline constexpr std::array<std::uint16_t, 30> dist_base{1,   2,   3,   4,   5,   7,    9,    13,   17,   25,
                                                         33,  49,  65,  97,  129, 193,  257,  385,  513,  769,
                                                         1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
inline constexpr std::array<std::uint8_t, 30> dist_extra{0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6,
                                                         6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};

/// Writes bits least significant first, as deflate does.
class bit_writer {
 public:
  /// Appends the low `n` bits of `v`.
  void put(std::uint32_t v, int n) {
    acc_ |= static_cast<std::uint64_t>(v) << bits_;
    bits_ += n;
    while (bits_ >= 8) {
      out_ += static_cast<char>(acc_ & 0xFFu);
      acc_ >>= 8;
      bits_ -= 8;
    }
  }
  /// Appends a Huffman code of `n` bits (sent most significant bit first).
  void put_code(std::uint32_t code, int n) {
    std::uint32_t r = 0;
    for (int i = 0; i < n; ++i) r |= ((code >> i) & 1u) << (n - 1 - i);
    put(r, n);
  }
  /// Pads to a byte and returns the bytes.
  std::string finish() {
    if (bits_ > 0) put(0, 8 - bits_);
    return std::move(out_);
  }

 private:
  std::string out_;
  std::uint64_t acc_ = 0;
  int bits_ = 0;
};

/// The fixed-code symbol `sym` (0..287) of the literal/length alphabet.
inline void put_fixed_literal(bit_writer& w, unsigned sym) {
  if (sym < 144)
    w.put_code(0x30 + sym, 8);
  else if (sym < 256)
    w.put_code(0x190 + (sym - 144), 9);
  else if (sym < 280)
    w.put_code(sym - 256, 7);
  else
    w.put_code(0xC0 + (sym - 280), 8);
}

/// A zlib stream (RFC 1950) of `data`: one fixed-Huffman deflate block with greedy LZ77 matches.
[[nodiscard]] inline std::string zlib_compress(std::string_view data) {
  bit_writer w;
  w.put(1, 1); // final block
  w.put(1, 2); // fixed Huffman codes
  constexpr std::size_t window = 32768, hash_size = 1u << 15;
  constexpr int max_chain = 32;
  std::vector<std::int64_t> head(hash_size, -1), prev(window, -1);
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(data[i]); };
  const auto hash = [&](std::size_t i) {
    return ((static_cast<std::size_t>(byte(i)) << 10) ^ (static_cast<std::size_t>(byte(i + 1)) << 5) ^ byte(i + 2)) & (hash_size - 1);
  };
  const auto insert = [&](std::size_t i) {
    if (i + 2 >= data.size()) return;
    const std::size_t h = hash(i);
    prev[i % window] = head[h];
    head[h] = static_cast<std::int64_t>(i);
  };
  std::size_t i = 0;
  while (i < data.size()) {
    std::size_t best_len = 0, best_dist = 0;
    if (i + 2 < data.size()) {
      std::int64_t cand = head[hash(i)];
      int chain = 0;
      const std::size_t max_len = std::min<std::size_t>(258, data.size() - i);
      while (cand >= 0 && chain++ < max_chain) {
        const auto c = static_cast<std::size_t>(cand);
        if (i - c > window - 1) break;
        std::size_t len = 0;
        while (len < max_len && data[c + len] == data[i + len]) ++len;
        if (len > best_len) {
          best_len = len;
          best_dist = i - c;
          if (len == max_len) break;
        }
        const std::int64_t next = prev[c % window];
        if (next >= cand) break;
        cand = next;
      }
    }
    if (best_len >= 3) {
      std::size_t code = 0;
      while (code + 1 < length_base.size() && length_base[code + 1] <= best_len) ++code;
      put_fixed_literal(w, static_cast<unsigned>(257 + code));
      w.put(static_cast<std::uint32_t>(best_len - length_base[code]), length_extra[code]);
      std::size_t dcode = 0;
      while (dcode + 1 < dist_base.size() && dist_base[dcode + 1] <= best_dist) ++dcode;
      w.put_code(static_cast<std::uint32_t>(dcode), 5);
      w.put(static_cast<std::uint32_t>(best_dist - dist_base[dcode]), dist_extra[dcode]);
      for (std::size_t k = 0; k < best_len; ++k) insert(i + k);
      i += best_len;
    } else {
      put_fixed_literal(w, byte(i));
      insert(i);
      ++i;
    }
  }
  put_fixed_literal(w, 256);
  std::string out;
  out += static_cast<char>(0x78);
  out += static_cast<char>(0x01);
  out += w.finish();
  const std::uint32_t a = adler32(data);
  for (int s = 24; s >= 0; s -= 8) out += static_cast<char>((a >> s) & 0xFFu);
  return out;
}

/// Inflates raw deflate data (RFC 1951). Malformed data is a bimanual::error saying `what` and why.
class inflater {
 public:
  /// Reads from `in`; errors start with `what`.
  inflater(std::string_view in, std::string what) : in_(in), what_(std::move(what)) {}

  /// The decompressed bytes; stops after the final block. `limit` bounds the output size.
  std::string run(std::size_t limit) {
    limit_ = limit;
    bool last = false;
    while (!last) {
      last = bits(1) != 0;
      const unsigned type = bits(2);
      if (type == 0)
        stored();
      else if (type == 1)
        fixed();
      else if (type == 2)
        dynamic();
      else
        fail("a deflate block of an invalid type");
    }
    return std::move(out_);
  }
  /// Bytes of input consumed (whole bytes, after the final block).
  [[nodiscard]] std::size_t consumed() const noexcept { return pos_; }

 private:
  struct huffman {
    std::array<std::uint16_t, 16> count{};
    std::vector<std::uint16_t> symbol;
  };

  [[noreturn]] void fail(const std::string& why) const { throw error(what_ + ": " + why); }

  unsigned bits(int need) {
    std::uint32_t v = bitbuf_;
    while (bitcnt_ < need) {
      if (pos_ >= in_.size()) fail("compressed data ends early");
      v |= static_cast<std::uint32_t>(static_cast<unsigned char>(in_[pos_++])) << bitcnt_;
      bitcnt_ += 8;
    }
    bitbuf_ = v >> need;
    bitcnt_ -= need;
    return v & ((1u << need) - 1u);
  }

  void emit(char c) {
    if (out_.size() >= limit_) fail("decompressed data is larger than expected");
    out_ += c;
  }

  void stored() {
    bitbuf_ = 0;
    bitcnt_ = 0;
    if (pos_ + 4 > in_.size()) fail("compressed data ends early");
    const unsigned len = static_cast<unsigned char>(in_[pos_]) | (static_cast<unsigned>(static_cast<unsigned char>(in_[pos_ + 1])) << 8);
    const unsigned nlen = static_cast<unsigned char>(in_[pos_ + 2]) | (static_cast<unsigned>(static_cast<unsigned char>(in_[pos_ + 3])) << 8);
    pos_ += 4;
    if (len != (~nlen & 0xFFFFu)) fail("a stored block whose length check fails");
    if (pos_ + len > in_.size()) fail("compressed data ends early");
    for (unsigned k = 0; k < len; ++k) emit(in_[pos_ + k]);
    pos_ += len;
  }

  void build(huffman& h, const std::uint8_t* lengths, std::size_t n) {
    h.count.fill(0);
    for (std::size_t s = 0; s < n; ++s) ++h.count[lengths[s]];
    if (static_cast<std::size_t>(h.count[0]) == n) {
      h.symbol.clear();
      return;
    }
    int left = 1;
    for (int len = 1; len < 16; ++len) {
      left <<= 1;
      left -= h.count[static_cast<std::size_t>(len)];
      if (left < 0) fail("an over-subscribed Huffman code");
    }
    std::array<std::uint16_t, 16> offs{};
    for (std::size_t len = 1; len < 15; ++len) offs[len + 1] = static_cast<std::uint16_t>(offs[len] + h.count[len]);
    h.symbol.assign(n, 0);
    for (std::size_t s = 0; s < n; ++s)
      if (lengths[s] != 0) h.symbol[offs[lengths[s]]++] = static_cast<std::uint16_t>(s);
  }

  unsigned decode(const huffman& h) {
    int code = 0, first = 0, index = 0;
    for (std::size_t len = 1; len < 16; ++len) {
      code |= static_cast<int>(bits(1));
      const int count = h.count[len];
      if (code - count < first) return h.symbol[static_cast<std::size_t>(index + (code - first))];
      index += count;
      first += count;
      first <<= 1;
      code <<= 1;
    }
    fail("an invalid Huffman code");
  }

  void codes(const huffman& lit, const huffman& dist) {
    while (true) {
      unsigned sym = decode(lit);
      if (sym < 256) {
        emit(static_cast<char>(sym));
      } else if (sym == 256) {
        return;
      } else {
        sym -= 257;
        if (sym >= 29) fail("an invalid length code");
        const std::size_t len = length_base[sym] + bits(length_extra[sym]);
        const unsigned ds = decode(dist);
        if (ds >= 30) fail("an invalid distance code");
        const std::size_t d = dist_base[ds] + bits(dist_extra[ds]);
        if (d > out_.size()) fail("a distance back past the start of the data");
        for (std::size_t k = 0; k < len; ++k) emit(out_[out_.size() - d]);
      }
    }
  }

  void fixed() {
    std::array<std::uint8_t, 288> l{};
    for (std::size_t s = 0; s < 144; ++s) l[s] = 8;
    for (std::size_t s = 144; s < 256; ++s) l[s] = 9;
    for (std::size_t s = 256; s < 280; ++s) l[s] = 7;
    for (std::size_t s = 280; s < 288; ++s) l[s] = 8;
    std::array<std::uint8_t, 30> d{};
    d.fill(5);
    huffman lit, dist;
    build(lit, l.data(), l.size());
    build(dist, d.data(), d.size());
    codes(lit, dist);
  }

  void dynamic() {
    static constexpr std::array<std::uint8_t, 19> order{16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
    const unsigned nlen = bits(5) + 257, ndist = bits(5) + 1, ncode = bits(4) + 4;
    if (nlen > 286 || ndist > 30) fail("a dynamic block with too many codes");
    std::array<std::uint8_t, 320> lengths{};
    for (unsigned k = 0; k < ncode; ++k) lengths[order[k]] = static_cast<std::uint8_t>(bits(3));
    huffman lencode;
    build(lencode, lengths.data(), 19);
    lengths.fill(0);
    unsigned index = 0;
    while (index < nlen + ndist) {
      unsigned sym = decode(lencode);
      if (sym < 16) {
        lengths[index++] = static_cast<std::uint8_t>(sym);
      } else {
        std::uint8_t len = 0;
        unsigned rep = 0;
        if (sym == 16) {
          if (index == 0) fail("a repeat with no previous length");
          len = lengths[index - 1];
          rep = 3 + bits(2);
        } else if (sym == 17) {
          rep = 3 + bits(3);
        } else {
          rep = 11 + bits(7);
        }
        if (index + rep > nlen + ndist) fail("too many code lengths");
        while (rep--) lengths[index++] = len;
      }
    }
    if (lengths[256] == 0) fail("a dynamic block without an end code");
    huffman lit, dist;
    build(lit, lengths.data(), nlen);
    build(dist, lengths.data() + nlen, ndist);
    codes(lit, dist);
  }

  std::string_view in_;
  std::string what_;
  std::string out_;
  std::size_t limit_ = 0;
  std::size_t pos_ = 0;
  std::uint32_t bitbuf_ = 0;
  int bitcnt_ = 0;
};

/// The bytes of zlib stream `in` (header, deflate data, Adler-32 checked); at most `limit` bytes.
/// Malformed streams are a bimanual::error starting with `what`.
[[nodiscard]] inline std::string zlib_decompress(std::string_view in, std::size_t limit, const std::string& what) {
  if (in.size() < 6) throw error(what + ": the compressed data is too short");
  const unsigned cmf = static_cast<unsigned char>(in[0]), flg = static_cast<unsigned char>(in[1]);
  if ((cmf & 0x0Fu) != 8 || ((cmf << 8) | flg) % 31 != 0) throw error(what + ": not a zlib stream");
  if (flg & 0x20u) throw error(what + ": a zlib stream with a preset dictionary");
  inflater inf(in.substr(2), what);
  std::string out = inf.run(limit);
  const std::size_t end = 2 + inf.consumed();
  if (end + 4 > in.size()) throw error(what + ": the zlib checksum is missing");
  std::uint32_t a = 0;
  for (std::size_t k = 0; k < 4; ++k) a = (a << 8) | static_cast<unsigned char>(in[end + k]);
  if (a != adler32(out)) throw error(what + ": the zlib checksum does not match");
  return out;
}

} // namespace bimanual::grounding_detail
