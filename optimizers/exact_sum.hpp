#pragma once
// Sums of doubles that do not depend on the order of the terms: every term is added exactly to a
// wide fixed-point integer (limbs of 32 bits covering every double's exponent, with room for
// 2^62 terms), and the total is rounded to a double once. A distributed run's sums (F, the dot
// products of the minimizer) then give the single process's bits for any partition and thread
// count, because integer addition is associative: the processes add their limbs (Reduction::
// sum_words) and round the same integer. Without it the last-digit differences of another order
// grow by about x10 per iteration in long runs and jump where a sliding node's closest triangle
// changes (bench/README.md, "--boundary slide, distributed").
//
// A term x = m 2^(e-1075) (m the 53-bit significand with its sign, e the biased exponent; e = 1
// for subnormals) lands at bit e-1 of the integer counted from 2^-1074, i.e. at limb (e-1)/32,
// shifted by (e-1)%32: 84 bits, three limbs, each receiving less than 2^32 in magnitude, so a
// limb (int64) takes 2^31 additions before the carries must be propagated (normalize()).
// Infinities and NaNs are counted apart, so +inf + finite = +inf and +inf + -inf = NaN as in
// floating point.
#include <cmath>
#include <cstdint>
#include <cstring>

namespace hexshape::optimizers {

class ExactSum {
 public:
  static constexpr int kLimbs = 68;           // 2046 exponent bits + 84 for a term + 62 of carries
  static constexpr int kWords = kLimbs + 3;   // + the counts of NaNs, +infinities, -infinities

  ExactSum() { std::memset(words_, 0, sizeof words_); }

  void add(double x) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    const int e = static_cast<int>((bits >> 52) & 0x7ff);
    if (e == 0x7ff) {
      const bool nan = (bits & ((std::uint64_t{1} << 52) - 1)) != 0;
      ++words_[kLimbs + (nan ? 0 : (bits >> 63) ? 2 : 1)];
      return;
    }
    std::int64_t m = static_cast<std::int64_t>(bits & ((std::uint64_t{1} << 52) - 1));
    if (e != 0) m |= std::int64_t{1} << 52;
    if (bits >> 63) m = -m;
    const int position = (e == 0 ? 1 : e) - 1;
    const int limb = position >> 5;
    const __int128 v = static_cast<__int128>(m) << (position & 31);
    words_[limb] += static_cast<std::int64_t>(v & 0xffffffff);
    words_[limb + 1] += static_cast<std::int64_t>((v >> 32) & 0xffffffff);
    words_[limb + 2] += static_cast<std::int64_t>(v >> 64);
    if (++pending_ == kNormalizeEvery) normalize();
  }

  // sum_i a_i b_i (each product rounded to a double first, as a.dot(b) would). Long vectors go
  // through one 128-bit bin per exponent first (one add per term instead of three limbs; no
  // overflow below 2^74 terms), folded into the limbs at the end: the same integer, faster.
  void add_products(const double* a, const double* b, long n) {
    if (n < kBinnedFrom) {
      for (long i = 0; i < n; ++i) add(a[i] * b[i]);
      return;
    }
    thread_local __int128 bins[2048];
    std::memset(bins, 0, sizeof bins);
    for (long i = 0; i < n; ++i) {
      const double x = a[i] * b[i];
      std::uint64_t bits;
      std::memcpy(&bits, &x, sizeof bits);
      const int e = static_cast<int>((bits >> 52) & 0x7ff);
      if (e == 0x7ff) [[unlikely]] {
        add(x);
        continue;
      }
      std::int64_t m = static_cast<std::int64_t>(bits & ((std::uint64_t{1} << 52) - 1)) | (static_cast<std::int64_t>(e != 0) << 52);
      const std::int64_t sign = -static_cast<std::int64_t>(bits >> 63);  // 0 or -1
      m = (m ^ sign) - sign;
      bins[e == 0 ? 1 : e] += m;
    }
    for (int e = 1; e < 2047; ++e)
      if (bins[e] != 0) add_wide(bins[e], e - 1);
  }

  // Adds another accumulator that has been normalized (normalize(); words() and value() do it).
  void add_normalized(const ExactSum& other) {
    for (int k = 0; k < kWords; ++k) words_[k] += other.words_[k];
    if (++pending_ == kNormalizeEvery) normalize();
  }

  // Propagates the carries: every limb below the top one in [0, 2^32).
  void normalize() {
    carry(words_);
    pending_ = 0;
  }

  // The words to add across processes (element-wise sums of normalized words stay exact for up to
  // 2^31 processes): limbs in [0, 2^32) below the top one, which carries the sign.
  void words(std::int64_t* out) {
    normalize();
    std::memcpy(out, words_, sizeof words_);
  }
  static double value_of(const std::int64_t* words) {
    ExactSum s;
    std::memcpy(s.words_, words, sizeof s.words_);
    return s.value();
  }

  // The total, rounded once (to nearest, ties by the bits below).
  double value() {
    normalize();
    const std::int64_t nans = words_[kLimbs], plus = words_[kLimbs + 1], minus = words_[kLimbs + 2];
    if (nans > 0 || (plus > 0 && minus > 0)) return std::nan("");
    if (plus > 0) return HUGE_VAL;
    if (minus > 0) return -HUGE_VAL;
    std::int64_t limbs[kLimbs];
    std::memcpy(limbs, words_, sizeof limbs);
    const bool negative = limbs[kLimbs - 1] < 0;
    if (negative) {
      for (auto& l : limbs) l = -l;
      carry(limbs);
    }
    int top = kLimbs - 1;
    while (top >= 0 && limbs[top] == 0) --top;
    if (top < 0) return 0.0;
    // The top three limbs (at most 96 bits), the bits below folded into the lowest as a sticky bit.
    unsigned __int128 head = 0;
    int low = top - 2 < 0 ? 0 : top - 2;
    for (int k = top; k >= low; --k) head = (head << 32) | static_cast<std::uint64_t>(limbs[k]);
    bool sticky = false;
    for (int k = 0; k < low; ++k) sticky |= limbs[k] != 0;
    head = (head << 1) | (sticky ? 1 : 0);
    const double magnitude = std::ldexp(static_cast<double>(head), 32 * low - 1074 - 1);
    return negative ? -magnitude : magnitude;
  }

 private:
  static constexpr int kNormalizeEvery = 1 << 30;
  static constexpr long kBinnedFrom = 512;

  // v 2^(position - 1074), |v| < 2^93: four limbs from (position / 32).
  void add_wide(__int128 v, int position) {
    const int limb = position >> 5;
    const int shift = position & 31;
    // Split before shifting, so that nothing overflows: v = hi 2^64 + lo, lo in [0, 2^64).
    const unsigned __int128 lo = static_cast<unsigned __int128>(static_cast<std::uint64_t>(v)) << shift;  // < 2^95
    const __int128 hi = (v >> 64) * (static_cast<__int128>(1) << shift);  // |hi| < 2^60
    words_[limb] += static_cast<std::int64_t>(lo & 0xffffffff);
    words_[limb + 1] += static_cast<std::int64_t>((lo >> 32) & 0xffffffff);
    words_[limb + 2] += static_cast<std::int64_t>((lo >> 64) & 0xffffffff) + static_cast<std::int64_t>(hi & 0xffffffff);
    words_[limb + 3] += static_cast<std::int64_t>(hi >> 32);
    if (++pending_ == kNormalizeEvery) normalize();  // each limb took less than 2^32, as add() does
  }

  static void carry(std::int64_t* limbs) {
    for (int k = 0; k + 1 < kLimbs; ++k) {
      const std::int64_t c = limbs[k] >> 32;  // arithmetic: floor(limb / 2^32)
      limbs[k] -= c * (std::int64_t{1} << 32);
      limbs[k + 1] += c;
    }
  }
  std::int64_t words_[kWords];
  int pending_ = 0;
};

}  // namespace hexshape::optimizers
