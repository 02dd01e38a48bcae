#pragma once
// A cursor over a whole file held in memory, for the text and binary mesh readers. It knows the
// file name and the current line (or byte offset, once binary data has been read), so every
// error it raises is one line naming the place in the file.
#include "mesh/error.hpp"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>

namespace hexshape::mesh {

class ByteReader {
 public:
  ByteReader(std::string label, std::string data, int first_line = 1);
  // Reads the whole file; fails with "<path>: cannot open", "<path>: empty file", or when the
  // path is a folder or not a regular file (a device or pipe could be endless).
  static ByteReader from_file(const std::filesystem::path& path);
  // The whole content of a file, with the same checks as from_file.
  static std::string read_file(const std::filesystem::path& path);

  // Skips blanks, tabs, CR and LF (counting lines).
  void skip_whitespace();
  bool at_end();
  // The rest of the current line (CR stripped); the cursor moves to the next line.
  std::string_view line();
  // The next whitespace-separated token; fails at the end of the file.
  std::string_view token();
  // The next token without consuming it (empty at the end of the file).
  std::string_view peek_token();
  double real();
  long long integer();
  template <class T>
  T big_endian();
  template <class T>
  T little_endian();
  void skip_bytes(std::size_t n);
  // Skips `count` tokens, failing like token() when the file ends first.
  void skip_tokens(std::size_t count);

  // Fast paths for long runs of numbers: the next `count` tokens, parsed in parallel blocks into
  // out[0, count), the cursor moved past them. Only tokens that begin before `end` count; with
  // `exact`, nothing but whitespace may follow them before `end`. A token is taken exactly as
  // real() / integer() would take it, and must also pass the check: reals finite (and, with
  // `integral`, whole numbers in (-2^63, 2^63)); integers within [lo, hi]. Returns false, with
  // the cursor left where it was, when any of this fails: the caller then reads the values one
  // by one and so raises the error (and names the place) that the file deserves.
  bool parse_reals(std::size_t count, double* out, bool integral = false, std::size_t end = SIZE_MAX,
                   bool exact = false);
  template <class Int>  // int or long long
  bool parse_integers(std::size_t count, Int* out, long long lo, long long hi, std::size_t end = SIZE_MAX,
                      bool exact = false);
  // Where the token `index` tokens after the one at (or after) `from` begins, for errors found
  // after a fast read about a value inside it.
  std::size_t token_position(std::size_t from, std::size_t index) const;
  std::size_t remaining() const { return data_.size() - pos_; }
  std::size_t position() const { return pos_; }
  // Moves the cursor, keeping the line count right (counted when next needed: a reader that
  // seeks over long bodies and never fails counts nothing).
  void seek(std::size_t pos);
  int line_number() const {
    sync_line();
    return line_;
  }
  const std::string& data() const { return data_; }
  const std::string& label() const { return label_; }

  // Fails unless `count` items of at least `bytes_each` bytes can still follow: a header that
  // announces more than the file can hold is rejected before anything is allocated.
  void require_room(std::size_t count, std::size_t bytes_each, std::string_view what);
  // The same for `count` whitespace-separated text tokens, which need at least 2 count - 1 bytes.
  void require_tokens(std::size_t count, std::string_view what);
  bool has_room(std::size_t count, std::size_t bytes_each) const {
    return bytes_each == 0 || count <= remaining() / bytes_each;
  }
  bool has_tokens(std::size_t count) const { return count <= (remaining() + 1) / 2; }
  static std::string too_short(std::string_view what, std::size_t count);
  // a * b, failing (instead of wrapping) when the product does not fit.
  std::size_t product(std::size_t a, std::size_t b, std::string_view what) const;
  std::string where() const;
  [[noreturn]] void fail(std::string_view what) const;
  // Fails naming an earlier place in the file (a position() taken while reading).
  [[noreturn]] void fail_at(std::size_t position, std::string_view what) const;

 private:
  std::string label_;
  std::string data_;
  // The text newlines up to `line_at_` put the cursor on line `line_`; sync_line() brings that up
  // to the cursor. Binary reads move both (newline bytes in binary data are no text lines).
  void sync_line() const;
  std::size_t pos_ = 0;
  mutable std::size_t line_at_ = 0;
  mutable int line_ = 1;
  int first_line_ = 1;
  bool binary_seen_ = false;
};

template <class T>
T ByteReader::big_endian() {
  if (remaining() < sizeof(T)) fail("unexpected end of file in binary data");
  sync_line();
  unsigned char bytes[sizeof(T)];
  for (std::size_t i = 0; i < sizeof(T); ++i)
    bytes[i] = static_cast<unsigned char>(data_[pos_ + sizeof(T) - 1 - i]);
  pos_ += sizeof(T);
  line_at_ = pos_;
  binary_seen_ = true;
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

template <class T>
T ByteReader::little_endian() {
  if (remaining() < sizeof(T)) fail("unexpected end of file in binary data");
  sync_line();
  T value;
  std::memcpy(&value, data_.data() + pos_, sizeof(T));
  pos_ += sizeof(T);
  line_at_ = pos_;
  binary_seen_ = true;
  return value;
}

// The blanks token() and skip_whitespace() separate tokens with (std::isspace in the C locale).
constexpr bool is_blank(char c) { return c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

bool iequals(std::string_view a, std::string_view b);

// Text from a file, fit to be quoted in a one-line message: at most `max` characters (then
// "..."), control characters shown as '?'.
std::string printable(std::string_view text, std::size_t max = 40);

// Fails with "<path>: ..." unless the path names an existing regular file (after symlinks).
void require_regular_file(const std::filesystem::path& path);

}  // namespace hexshape::mesh
