#pragma once
// Shortest text that reads back to the same double (std::to_chars), for exact ASCII round trips,
// and the block writer the mesh writers format large arrays with: blocks of items formatted in
// parallel, written in order.
#include <omp.h>

#include <algorithm>
#include <charconv>
#include <ostream>
#include <string>

namespace hexshape::mesh {

// Formats into the string's own storage (no temporary buffer to copy from).
template <class T>
void append_number(std::string& out, T value, char separator) {
  const std::size_t at = out.size();
  out.resize(at + 32);  // the longest double is 24 characters, the longest long long 20
  char* end = std::to_chars(out.data() + at, out.data() + out.size(), value).ptr;
  *end++ = separator;
  out.resize(static_cast<std::size_t>(end - out.data()));
}

inline void append_real(std::string& out, double value, char separator) { append_number(out, value, separator); }

inline void append_integer(std::string& out, long long value, char separator) { append_number(out, value, separator); }

// For formatting many numbers into a buffer sized beforehand: each takes at most this many
// characters with its separator.
constexpr std::size_t kNumberRoom = 32;

template <class T>
char* put_number(char* p, T value, char separator) {
  p = std::to_chars(p, p + kNumberRoom - 1, value).ptr;
  *p++ = separator;
  return p;
}

// Appends `n` numbers to `out` through put(p) -> p, which writes one and returns its end.
template <class Put>
void append_numbers(std::string& out, std::size_t n, const Put& put) {
  const std::size_t at = out.size();
  out.resize(at + n * kNumberRoom);
  char* p = out.data() + at;
  for (std::size_t i = 0; i < n; ++i) p = put(p, i);
  out.resize(static_cast<std::size_t>(p - out.data()));
}

// Writes items [0, count) to `out`: format_block(first, last, text) appends the text (or bytes)
// of items [first, last) to `text`. Blocks of items are formatted in parallel, each thread into
// its own buffer, and written in order as soon as their turn comes, so formatting overlaps
// writing and the memory held is one block per thread. A block holds about an eighth of a
// thread's share, at least 1024 and at most `most` items (so that threads seldom wait for each
// other's turn), and a multiple of `granule` items. The output is the same as formatting every item in one pass.
template <class FormatBlock>
void write_in_blocks(std::ostream& out, std::size_t count, std::size_t most, std::size_t granule,
                     const FormatBlock& format_block) {
  const int max_threads = std::max(1, omp_get_max_threads());
  std::size_t block = std::min(most, std::max(1024 * granule, count / (8 * static_cast<std::size_t>(max_threads))));
  block -= block % granule;
  const std::size_t blocks = (count + block - 1) / block;
  const int threads = blocks > 1 ? max_threads : 1;
#pragma omp parallel num_threads(threads)
  {
    std::string text;
#pragma omp for ordered schedule(dynamic, 1)
    for (std::size_t b = 0; b < blocks; ++b) {
      text.clear();
      format_block(b * block, std::min(count, (b + 1) * block), text);
#pragma omp ordered
      out.write(text.data(), static_cast<std::streamsize>(text.size()));
    }
  }
}

}  // namespace hexshape::mesh
