#include <cpsm/geometry/limits.hpp>

#include <fmt/format.h>
#include <filesystem>
#include <fstream>

namespace cpsm::limits {

namespace {

/// The code point of the UTF-8 sequence at name[i] and its length, or length 0 where the bytes
/// are not valid UTF-8 (RFC 3629: no overlong forms, no surrogates, nothing above U+10FFFF).
std::pair<char32_t, std::size_t> decode(std::string_view name, std::size_t i) {
  const auto c = static_cast<unsigned char>(name[i]);
  std::size_t len = 0;
  char32_t code = 0;
  if (c < 0x80) return {c, 1};
  if (c >= 0xC2 && c <= 0xDF) {
    len = 2;
    code = c & 0x1F;
  } else if (c >= 0xE0 && c <= 0xEF) {
    len = 3;
    code = c & 0x0F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    len = 4;
    code = c & 0x07;
  } else {
    return {0, 0};
  }
  if (i + len > name.size()) return {0, 0};
  for (std::size_t k = 1; k < len; ++k) {
    const auto cc = static_cast<unsigned char>(name[i + k]);
    if ((cc & 0xC0) != 0x80) return {0, 0};
    code = (code << 6) | (cc & 0x3F);
  }
  const bool overlong = (len == 3 && code < 0x800) || (len == 4 && code < 0x10000);
  if (overlong || (code >= 0xD800 && code <= 0xDFFF) || code > 0x10FFFF) return {0, 0};
  return {code, len};
}

bool is_control(char32_t code) { return code < 0x20 || (code >= 0x7F && code <= 0x9F); }

}  // namespace

std::string name_problem(std::string_view name) {
  if (name.empty()) return "the name is empty";
  if (name.size() > kMaxNameBytes) return fmt::format("the name is longer than {} bytes", kMaxNameBytes);
  for (std::size_t i = 0; i < name.size();) {
    const auto [code, len] = decode(name, i);
    if (len == 0) return fmt::format("the name is not valid UTF-8 (byte {})", i);
    if (is_control(code)) {
      return fmt::format("the name holds a control character (U+{:04X} at byte {})", static_cast<unsigned>(code), i);
    }
    i += len;
  }
  return "";
}

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const auto [code, len] = decode(text, i);
    if (len == 0 || is_control(code)) {
      out += "\xEF\xBF\xBD";  // U+FFFD REPLACEMENT CHARACTER
      i += len == 0 ? 1 : len;
    } else {
      out.append(text.substr(i, len));
      i += len;
    }
  }
  return out;
}

bool read_input(const std::string& path, std::string& text, std::string& why) {
  // Only regular files: a FIFO without a writer would block for ever (the time limit included),
  // a device or a directory is no input.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    why = "cannot open the file (no such file)";
    return false;
  }
  if (!std::filesystem::is_regular_file(status)) {
    why = std::filesystem::is_directory(status) ? "a directory, not a file"
                                                : "not a regular file (a FIFO, socket or device): cpsm reads files only";
    return false;
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    why = "cannot open the file";
    return false;
  }
  text.clear();
  char chunk[1 << 16];
  while (file.read(chunk, sizeof chunk) || file.gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(file.gcount()));
    if (text.size() > kMaxInputBytes) {
      why = fmt::format("the file is larger than {} MiB, the most cpsm reads", kMaxInputBytes >> 20);
      text.clear();
      return false;
    }
  }
  return true;
}

}  // namespace cpsm::limits
