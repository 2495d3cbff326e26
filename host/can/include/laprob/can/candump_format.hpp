#pragma once
/// @file Text forms of frames as can-utils writes and reads them (cansend argument, candump -L line).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "laprob/can/frame.hpp"

namespace laprob::can {

/// "123#DEADBEEF", "12345678#01", "123#R", "123##1AABB" (FD, flags nibble), as candump -L prints.
std::string format_frame(const Frame& frame);

/// "(1700000000.123456) vcan0 123#DEADBEEF": one candump -L / canplayer log line, no newline.
std::string format_log_line(std::int64_t timestamp_ns, std::string_view bus_name, const Frame& frame);

/// Parses cansend's frame syntax: <id>#<data>, <id>#R[<len>], <id>##<flags><data>; data bytes may be
/// separated by '.'. A 3-digit id is 11-bit, 8 digits 29-bit. Returns nullopt if malformed.
std::optional<Frame> parse_frame(std::string_view text);

}  // namespace laprob::can
