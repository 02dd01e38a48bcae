#include "mesh/byte_reader.hpp"

#include <omp.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <vector>

namespace hexshape::mesh {
namespace {

// Parallel number runs are cut into blocks of about this many bytes; shorter runs are parsed by
// the calling thread alone.
constexpr std::size_t kBlockBytes = std::size_t{1} << 20;

// The text of one number as real() / integer() take it: an optional '+' (not followed by '-'),
// then what std::from_chars reads, then a blank or `limit`. Returns the end of the number, or
// nullptr.
template <class T>
const char* number_at(const char* p, const char* limit, T& value) {
  if (*p == '+') {
    ++p;
    if (p == limit || *p == '-') return nullptr;
  }
  const auto [ptr, ec] = std::from_chars(p, limit, value);
  if (ec != std::errc() || (ptr != limit && !is_blank(*ptr))) return nullptr;
  return ptr;
}

struct Block {
  std::size_t from = 0;    // where its first token may begin
  std::size_t parsed = 0;  // tokens parsed
  std::size_t stop = 0;    // just past the last of them (`from` when none)
  bool bad = false;        // token number `parsed` was refused
};

// Parses the tokens that begin in [from, to) (each may run on up to `limit`) into dst, at most
// `max` of them, stopping at the first that `one` refuses. With a `grow` buffer, dst is its
// data and grows as needed.
template <class T, class One>
Block parse_block(const char* base, std::size_t from, std::size_t to, std::size_t limit, std::size_t max, T* dst,
                  const One& one, std::vector<T>* grow = nullptr) {
  Block b;
  b.from = b.stop = from;
  std::size_t p = from;
  while (b.parsed < max) {
    while (p < to && is_blank(base[p])) ++p;
    if (p >= to) break;
    if (grow && b.parsed == grow->size()) {
      grow->resize(2 * grow->size() + 1024);
      dst = grow->data();
    }
    const char* end = one(base + p, base + limit, dst[b.parsed]);
    if (!end) {
      b.bad = true;
      break;
    }
    p = static_cast<std::size_t>(end - base);
    b.stop = p;
    ++b.parsed;
  }
  return b;
}

// Just past the `n`-th token at or after `from`, when n > 0 tokens are known to be there.
std::size_t after_tokens(const std::string& d, std::size_t from, std::size_t n) {
  std::size_t p = from;
  for (std::size_t i = 0; i < n; ++i) {
    while (is_blank(d[p])) ++p;
    while (p < d.size() && !is_blank(d[p])) ++p;
  }
  return p;
}

// The run is read in rounds of up to 4 blocks per thread, each block parsed into its own buffer
// (kept from round to round) and the buffers copied out in order; after the first round a round
// is sized from the bytes per token seen so far, so the tokens parsed past the run's end (and
// then dropped) are few.
template <class T, class One>
bool parse_run(ByteReader& in, std::size_t count, T* out, std::size_t end, bool exact, const One& one) {
  const std::string& d = in.data();
  const char* base = d.data();
  const std::size_t limit = std::min(end, d.size());
  const std::size_t start = in.position();
  std::size_t pos = start, done = 0;
  const int threads = std::max(1, omp_get_max_threads());
  const std::size_t slots = 4 * static_cast<std::size_t>(threads);
  std::vector<std::vector<T>> buffers;
  std::vector<Block> blocks;
  while (done < count) {
    while (pos < limit && is_blank(base[pos])) ++pos;
    if (pos >= limit) return false;
    const std::size_t want = count - done;
    // A first guess of 32 bytes a token, then what the tokens so far took, with 5% to spare; a
    // round that falls short is followed by another.
    const double per_token = done > 0 ? 1.05 * static_cast<double>(pos - start) / static_cast<double>(done) : 32.0;
    const double guess = per_token * static_cast<double>(want) + 4096.0;
    std::size_t bytes = std::min(limit - pos, slots * kBlockBytes);
    if (guess < static_cast<double>(bytes)) bytes = static_cast<std::size_t>(guess);
    if (bytes <= kBlockBytes || threads == 1) {
      const Block b = parse_block(base, pos, pos + bytes, limit, want, out + done, one);
      if (b.bad) return false;
      done += b.parsed;
      pos = done == count ? b.stop : std::max(b.stop, pos + bytes);
      continue;
    }
    const std::size_t n = (bytes + kBlockBytes - 1) / kBlockBytes;
    if (buffers.size() < n) buffers.resize(n);
    blocks.assign(n, Block{});
    const std::size_t round = pos;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (std::size_t k = 0; k < n; ++k) {
      std::size_t from = round + bytes * k / n;
      const std::size_t to = round + bytes * (k + 1) / n;
      // A token that straddles the cut belongs to the block where it begins.
      if (k > 0 && !is_blank(base[from - 1]))
        while (from < limit && !is_blank(base[from])) ++from;
      std::vector<T>& buffer = buffers[k];
      blocks[k] = parse_block(base, from, std::max(from, to), limit, want, buffer.data(), one, &buffer);
    }
    bool finished = false;
    for (std::size_t k = 0; k < n && !finished; ++k) {
      const Block& b = blocks[k];
      const std::size_t take = std::min(b.parsed, count - done);
      std::copy_n(buffers[k].data(), take, out + done);
      done += take;
      if (done == count) {
        pos = take == b.parsed ? b.stop : after_tokens(d, b.from, take);
        finished = true;
      } else if (b.bad) {
        return false;
      }
    }
    if (!finished) pos = std::max(blocks[n - 1].stop, round + bytes);
  }
  if (exact)
    for (std::size_t p = pos; p < limit; ++p)
      if (!is_blank(base[p])) return false;
  in.seek(pos);
  return true;
}

}  // namespace

bool ByteReader::parse_reals(std::size_t count, double* out, bool integral, std::size_t end, bool exact) {
  return parse_run(*this, count, out, end, exact, [integral](const char* p, const char* limit, double& v) -> const char* {
    const char* e = number_at(p, limit, v);
    if (!e || !std::isfinite(v)) return nullptr;
    if (integral && !(v >= -0x1p63 && v < 0x1p63 && v == std::trunc(v))) return nullptr;
    return e;
  });
}

template <class Int>
bool ByteReader::parse_integers(std::size_t count, Int* out, long long lo, long long hi, std::size_t end, bool exact) {
  return parse_run(*this, count, out, end, exact, [lo, hi](const char* p, const char* limit, Int& v) -> const char* {
    long long x = 0;
    const char* e = number_at(p, limit, x);
    if (!e || x < lo || x > hi) return nullptr;
    v = static_cast<Int>(x);
    return e;
  });
}

template bool ByteReader::parse_integers(std::size_t, int*, long long, long long, std::size_t, bool);
template bool ByteReader::parse_integers(std::size_t, long long*, long long, long long, std::size_t, bool);

std::size_t ByteReader::token_position(std::size_t from, std::size_t index) const {
  std::size_t p = index == 0 ? from : after_tokens(data_, from, index);
  while (p < data_.size() && is_blank(data_[p])) ++p;
  return p;
}

void ByteReader::skip_tokens(std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    skip_whitespace();
    if (pos_ >= data_.size()) fail("unexpected end of file");
    while (pos_ < data_.size() && !is_blank(data_[pos_])) ++pos_;
  }
}

ByteReader::ByteReader(std::string label, std::string data, int first_line)
    : label_(std::move(label)), data_(std::move(data)), line_(first_line), first_line_(first_line) {}

// line_at_ <= pos_ always: it only ever takes the cursor's value, or 0.
void ByteReader::sync_line() const {
  const char* p = data_.data();
  int n = 0;
#pragma omp simd reduction(+ : n)
  for (std::size_t i = line_at_; i < pos_; ++i) n += p[i] == '\n';
  line_ += n;
  line_at_ = pos_;
}

// Forward, the newlines passed are counted later with the rest; back, the line is counted from
// the start again (so binary data before the cursor then counts as text, as it always did).
void ByteReader::seek(std::size_t pos) {
  pos = std::min(pos, data_.size());
  if (pos < pos_) {
    line_at_ = 0;
    line_ = first_line_;
  }
  pos_ = pos;
}

void require_regular_file(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found)
    throw InputError(path.string() + ": cannot open (no such file)");
  if (status.type() == std::filesystem::file_type::directory)
    throw InputError(path.string() + ": is a directory, not a mesh file");
  if (!ec && status.type() != std::filesystem::file_type::regular)
    throw InputError(path.string() + ": not a regular file");
}

std::string ByteReader::read_file(const std::filesystem::path& path) {
  require_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open (no permission?)");
  // One read of the size the file has now, then whatever it may have grown by since.
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  std::string data;
  if (!ec && size > 0 && size < data.max_size()) {
    data.resize(static_cast<std::size_t>(size));
    in.read(data.data(), static_cast<std::streamsize>(data.size()));
    data.resize(static_cast<std::size_t>(in.gcount()));
  }
  if (!in.bad() && in) {
    char buffer[1 << 16];
    while (in.read(buffer, sizeof buffer) || in.gcount() > 0) data.append(buffer, static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw InputError(path.string() + ": read error");
  if (data.empty()) throw InputError(path.string() + ": empty file");
  return data;
}

ByteReader ByteReader::from_file(const std::filesystem::path& path) {
  return ByteReader(path.string(), read_file(path));
}

void ByteReader::skip_whitespace() {
  sync_line();
  while (pos_ < data_.size()) {
    const char c = data_[pos_];
    if (c == '\n') {
      ++line_;
    } else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v') {
      break;
    }
    ++pos_;
  }
  line_at_ = pos_;
}

bool ByteReader::at_end() {
  skip_whitespace();
  return pos_ >= data_.size();
}

std::string_view ByteReader::line() {
  sync_line();
  const std::size_t begin = pos_;
  while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
  std::size_t end = pos_;
  if (pos_ < data_.size()) {
    ++pos_;
    ++line_;
  }
  line_at_ = pos_;
  while (end > begin && (data_[end - 1] == '\r' || data_[end - 1] == ' ')) --end;
  return std::string_view(data_).substr(begin, end - begin);
}

std::string_view ByteReader::token() {
  skip_whitespace();
  if (pos_ >= data_.size()) fail("unexpected end of file");
  const std::size_t begin = pos_;
  while (pos_ < data_.size() && !is_blank(data_[pos_])) ++pos_;
  return std::string_view(data_).substr(begin, pos_ - begin);
}

std::string_view ByteReader::peek_token() {
  const std::size_t saved_pos = pos_, saved_line_at = line_at_;
  const int saved_line = line_;
  skip_whitespace();
  std::string_view result;
  if (pos_ < data_.size()) result = token();
  pos_ = saved_pos;
  line_at_ = saved_line_at;
  line_ = saved_line;
  return result;
}

double ByteReader::real() {
  const std::string_view t = token();
  double value = 0.0;
  const char* first = t.data();
  if (!t.empty() && t[0] == '+') ++first;
  if (first != t.data() && first != t.data() + t.size() && *first == '-') first = t.data() + t.size();
  const auto [ptr, ec] = std::from_chars(first, t.data() + t.size(), value);
  if (ec == std::errc::result_out_of_range) fail("number out of range: '" + printable(t) + "'");
  if (ec != std::errc() || ptr != t.data() + t.size())
    fail("expected a number, found '" + printable(t) + "'");
  return value;
}

long long ByteReader::integer() {
  const std::string_view t = token();
  long long value = 0;
  const char* first = t.data();
  if (!t.empty() && t[0] == '+') ++first;
  if (first != t.data() && first != t.data() + t.size() && *first == '-') first = t.data() + t.size();
  const auto [ptr, ec] = std::from_chars(first, t.data() + t.size(), value);
  if (ec == std::errc::result_out_of_range) fail("integer out of range: '" + printable(t) + "'");
  if (ec != std::errc() || ptr != t.data() + t.size())
    fail("expected an integer, found '" + printable(t) + "'");
  return value;
}

void ByteReader::skip_bytes(std::size_t n) {
  if (remaining() < n) fail("unexpected end of file in binary data");
  sync_line();
  pos_ += n;
  line_at_ = pos_;
  binary_seen_ = true;
}

std::string ByteReader::too_short(std::string_view what, std::size_t count) {
  return std::string(what) + ": the header announces " + std::to_string(count) +
         " values but the file is too short to hold them";
}

void ByteReader::require_room(std::size_t count, std::size_t bytes_each, std::string_view what) {
  if (!has_room(count, bytes_each)) fail(too_short(what, count));
}

void ByteReader::require_tokens(std::size_t count, std::string_view what) {
  if (!has_tokens(count)) fail(too_short(what, count));
}

std::size_t ByteReader::product(std::size_t a, std::size_t b, std::string_view what) const {
  if (b != 0 && a > SIZE_MAX / b) fail(std::string(what) + ": size too large");
  return a * b;
}

void ByteReader::fail_at(std::size_t position, std::string_view what) const {
  position = std::min(position, data_.size());
  if (binary_seen_) throw InputError(label_ + ": byte " + std::to_string(position) + ": " + std::string(what));
  const auto newlines = std::count(data_.begin(), data_.begin() + static_cast<std::ptrdiff_t>(position), '\n');
  throw InputError(label_ + ":" + std::to_string(newlines + first_line_) + ": " + std::string(what));
}

std::string ByteReader::where() const {
  if (binary_seen_) return label_ + ": byte " + std::to_string(pos_);
  return label_ + ":" + std::to_string(line_number());
}

void ByteReader::fail(std::string_view what) const {
  throw InputError(where() + ": " + std::string(what));
}

std::string printable(std::string_view text, std::size_t max) {
  std::string out(text.substr(0, max));
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  if (text.size() > max) out += "...";
  return out;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

}  // namespace hexshape::mesh
