#include "mesh/base64.hpp"

#include <algorithm>
#include <array>
#include <cstdint>

namespace hexshape::mesh {
namespace {
constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

constexpr std::array<int, 256> make_table() {
  std::array<int, 256> t{};
  for (int& v : t) v = -1;
  for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(kAlphabet[i])] = i;
  return t;
}
constexpr std::array<int, 256> kTable = make_table();
}  // namespace

void base64_encode(std::string_view bytes, std::string& out) {
  const std::size_t at = out.size();
  out.resize(at + (bytes.size() + 2) / 3 * 4);
  char* o = out.data() + at;
  const auto byte = [&](std::size_t i) { return std::uint32_t(static_cast<unsigned char>(bytes[i])); };
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3, o += 4) {
    const std::uint32_t v = (byte(i) << 16) | (byte(i + 1) << 8) | byte(i + 2);
    o[0] = kAlphabet[(v >> 18) & 63];
    o[1] = kAlphabet[(v >> 12) & 63];
    o[2] = kAlphabet[(v >> 6) & 63];
    o[3] = kAlphabet[v & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest == 0) return;
  std::uint32_t v = byte(i) << 16;
  if (rest == 2) v |= byte(i + 1) << 8;
  o[0] = kAlphabet[(v >> 18) & 63];
  o[1] = kAlphabet[(v >> 12) & 63];
  o[2] = rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
  o[3] = '=';
}

namespace {

// Decodes whole groups of four valid characters from s into o until one is not; returns the
// number of groups decoded.
std::size_t decode_groups(const unsigned char* s, std::size_t groups, char* o) {
  for (std::size_t g = 0; g < groups; ++g, s += 4, o += 3) {
    const int a = kTable[s[0]], b = kTable[s[1]], c = kTable[s[2]], d = kTable[s[3]];
    if ((a | b | c | d) < 0) return g;
    const auto v = static_cast<std::uint32_t>((a << 18) | (b << 12) | (c << 6) | d);
    o[0] = static_cast<char>(v >> 16);
    o[1] = static_cast<char>((v >> 8) & 0xFF);
    o[2] = static_cast<char>(v & 0xFF);
  }
  return groups;
}

// Groups of four from s, as decode_groups, in parallel pieces: each piece decodes to where it
// would go if every group before it decoded. A piece after one that stops short wrote beyond
// what is kept (the caller's loop overwrites it), so the work wasted must stay bounded: the run
// is first probed for one piece on this thread, and each window of pieces is decoded only after
// the one before it decoded whole, so at most as much is wasted as was decoded.
std::size_t decode_groups_parallel(const unsigned char* s, std::size_t groups, char* o) {
  constexpr std::size_t kPiece = std::size_t{1} << 15;  // groups
  constexpr std::size_t kWindow = 16 * kPiece;
  std::size_t total = decode_groups(s, std::min(groups, kPiece), o);
  if (total < std::min(groups, kPiece)) return total;
  std::size_t done[kWindow / kPiece];
  while (total < groups) {
    const std::size_t window = std::min(groups - total, kWindow);
    const auto pieces = static_cast<std::ptrdiff_t>((window + kPiece - 1) / kPiece);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < pieces; ++k) {
      const std::size_t first = total + static_cast<std::size_t>(k) * kPiece, n = std::min(kPiece, groups - first);
      done[k] = decode_groups(s + 4 * first, n, o + 3 * first);
    }
    for (std::ptrdiff_t k = 0; k < pieces; ++k) {
      const std::size_t n = std::min(kPiece, groups - total);
      total += done[k];
      if (done[k] < n) return total;
    }
  }
  return total;
}

}  // namespace

// Character by character: whitespace skipped, '=' ends a block, each character adds 6 bits and
// every 8 bits make a byte. Whenever the bits left over are none (after every whole group of four
// characters), runs of four valid characters are decoded as groups of three bytes at once (in
// parallel pieces for long runs).
std::optional<std::string> base64_decode(std::string_view text) {
  std::string out(text.size() / 4 * 3 + 3, '\0');  // every 4 characters give at most 3 bytes
  char* o = out.data();
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::uint32_t buffer = 0;
  int bits = 0;
  int padding = 0;
  std::size_t i = 0;
  while (i < n) {
    if (bits == 0 && padding == 0) {
      const std::size_t groups = (n - i) / 4;
      const std::size_t done = groups > (std::size_t{1} << 17) ? decode_groups_parallel(s + i, groups, o)
                                                               : decode_groups(s + i, groups, o);
      i += 4 * done;
      o += 3 * done;
      if (i >= n) break;
    }
    const unsigned char c = s[i++];
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    if (c == '=') {
      ++padding;
      continue;
    }
    if (padding > 0) {
      // A new block may start after padding (header and data encoded separately).
      padding = 0;
      bits = 0;
      buffer = 0;
    }
    const int v = kTable[c];
    if (v < 0) return std::nullopt;
    buffer = (buffer << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      *o++ = static_cast<char>((buffer >> bits) & 0xFF);
    }
  }
  out.resize(static_cast<std::size_t>(o - out.data()));
  return out;
}

}  // namespace hexshape::mesh
