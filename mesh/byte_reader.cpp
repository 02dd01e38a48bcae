#include "mesh/byte_reader.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <fstream>
#include <sstream>

namespace hexshape::mesh {

ByteReader::ByteReader(std::string label, std::string data, int first_line)
    : label_(std::move(label)), data_(std::move(data)), line_(first_line), first_line_(first_line) {}

void ByteReader::seek(std::size_t pos) {
  if (pos < pos_) {
    pos_ = 0;
    line_ = first_line_;
  }
  pos = std::min(pos, data_.size());
  for (; pos_ < pos; ++pos_)
    if (data_[pos_] == '\n') ++line_;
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
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path.string() + ": read error");
  std::string data = std::move(buffer).str();
  if (data.empty()) throw InputError(path.string() + ": empty file");
  return data;
}

ByteReader ByteReader::from_file(const std::filesystem::path& path) {
  return ByteReader(path.string(), read_file(path));
}

void ByteReader::skip_whitespace() {
  while (pos_ < data_.size()) {
    const char c = data_[pos_];
    if (c == '\n') {
      ++line_;
    } else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v') {
      break;
    }
    ++pos_;
  }
}

bool ByteReader::at_end() {
  skip_whitespace();
  return pos_ >= data_.size();
}

std::string_view ByteReader::line() {
  const std::size_t begin = pos_;
  while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
  std::size_t end = pos_;
  if (pos_ < data_.size()) {
    ++pos_;
    ++line_;
  }
  while (end > begin && (data_[end - 1] == '\r' || data_[end - 1] == ' ')) --end;
  return std::string_view(data_).substr(begin, end - begin);
}

std::string_view ByteReader::token() {
  skip_whitespace();
  if (pos_ >= data_.size()) fail("unexpected end of file");
  const std::size_t begin = pos_;
  while (pos_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
  return std::string_view(data_).substr(begin, pos_ - begin);
}

std::string_view ByteReader::peek_token() {
  const std::size_t saved_pos = pos_;
  const int saved_line = line_;
  skip_whitespace();
  std::string_view result;
  if (pos_ < data_.size()) result = token();
  pos_ = saved_pos;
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
  pos_ += n;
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
  return label_ + ":" + std::to_string(line_);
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
