#include "laprob/can/candump_format.hpp"

#include <fmt/format.h>

namespace laprob::can {

namespace {
constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

void append_hex_byte(std::string& out, std::uint8_t b) {
  out += kHex[b >> 4];
  out += kHex[b & 0x0f];
}
}  // namespace

std::string format_frame(const Frame& frame) {
  std::string out;
  out.reserve(16 + 2 * frame.len);
  // The id as can-utils' lib.c prints it: 3 digits for 11-bit, 8 (with the error flag) otherwise.
  if (frame.is_error()) {
    out = fmt::format("{:08X}", frame.id & (kErrMask | kErrFlag));
  } else if (frame.is_extended()) {
    out = fmt::format("{:08X}", frame.id & kEffMask);
  } else {
    out = fmt::format("{:03X}", frame.id & kSffMask);
  }
  out += '#';
  const std::size_t len = frame.len > kFdMaxLen ? kFdMaxLen : frame.len;
  if (frame.is_fd()) {
    out += '#';
    out += kHex[frame.flags & 0x0f];
  } else if (frame.is_remote()) {
    out += 'R';
    if (frame.len != 0 && frame.len <= kClassicMaxLen) {
      out += kHex[frame.len];
    }
    return out;
  }
  for (std::size_t i = 0; i < len; ++i) {
    append_hex_byte(out, frame.data[i]);
  }
  if (!frame.is_fd() && frame.len == kClassicMaxLen && frame.len8_dlc > kClassicMaxLen &&
      frame.len8_dlc <= 15) {
    out += '_';
    out += kHex[frame.len8_dlc];
  }
  return out;
}

std::string format_log_line(std::int64_t timestamp_ns, std::string_view bus_name, const Frame& frame) {
  const std::int64_t sec = timestamp_ns / 1000000000;
  const std::int64_t usec = (timestamp_ns % 1000000000) / 1000;
  return fmt::format("({:010d}.{:06d}) {} {}", sec, usec, bus_name, format_frame(frame));
}

std::optional<Frame> parse_frame(std::string_view text) {
  const std::size_t hash = text.find('#');
  if (hash == std::string_view::npos || (hash != 3 && hash != 8)) {
    return std::nullopt;
  }
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = hex_value(text[i]);
    if (v < 0) return std::nullopt;
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  Frame frame;
  if (hash == 3) {
    if (id > kSffMask) return std::nullopt;
    frame.id = id;
  } else {
    if ((id & kErrFlag) != 0) {
      frame.id = id & (kErrFlag | kErrMask);
    } else {
      frame.id = (id & kEffMask) | kEffFlag;
    }
  }
  std::string_view rest = text.substr(hash + 1);
  std::size_t max_len = kClassicMaxLen;
  if (!rest.empty() && rest.front() == '#') {
    if (rest.size() < 2 || (frame.id & kErrFlag) != 0) return std::nullopt;
    const int flags = hex_value(rest[1]);
    if (flags < 0) return std::nullopt;
    frame.flags = static_cast<std::uint8_t>((flags & (kFdBrs | kFdEsi)) | kFdFdf);
    max_len = kFdMaxLen;
    rest = rest.substr(2);
  } else if (!rest.empty() && (rest.front() == 'R' || rest.front() == 'r')) {
    frame.id |= kRtrFlag;
    if (rest.size() == 2) {
      const int len = hex_value(rest[1]);
      if (len < 0 || len > 8) return std::nullopt;
      frame.len = static_cast<std::uint8_t>(len);
    } else if (rest.size() > 2) {
      return std::nullopt;
    }
    return frame;
  }
  std::size_t n = 0;
  std::size_t i = 0;
  while (i < rest.size()) {
    if (rest[i] == '.') {
      ++i;
      continue;
    }
    if (rest[i] == '_' && max_len == kClassicMaxLen && n == kClassicMaxLen && i + 2 == rest.size()) {
      const int dlc = hex_value(rest[i + 1]);
      if (dlc < 9 || dlc > 15) return std::nullopt;
      frame.len8_dlc = static_cast<std::uint8_t>(dlc);
      break;
    }
    if (i + 1 >= rest.size() || n >= max_len) return std::nullopt;
    const int hi = hex_value(rest[i]);
    const int lo = hex_value(rest[i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    frame.data[n++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  if (frame.is_fd() && !is_valid_fd_len(n)) {
    return std::nullopt;  // cansend pads to the next valid FD length; we refuse instead of guessing
  }
  frame.len = static_cast<std::uint8_t>(n);
  return frame;
}

}  // namespace laprob::can
