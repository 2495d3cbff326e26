#pragma once
// A candump -L log (what candump -L and laprob_can_dump print) read into frames with timestamps,
// and the exact on-wire length of a classic CAN frame (bit stuffing computed, not bounded).

#include <cstdint>
#include <string>
#include <vector>

#include "laprob/can/frame.hpp"

namespace laprob::hil {

/// One line of the log.
struct LogFrame {
  std::int64_t t_ns = 0;  ///< the timestamp in parentheses (CLOCK_REALTIME)
  can::Frame frame;       ///< the frame
  std::size_t line = 0;   ///< 1-based line number
};

/// A parsed log.
struct CanLog {
  std::vector<LogFrame> frames;
  std::vector<std::string> bad_lines;  ///< lines that are not "(sec.usec) bus frame"
};

/// Reads `path` and sorts the frames by timestamp (stable); false (and `error`) if it cannot be
/// opened.
bool read_can_log(const std::string& path, CanLog& out, std::string& error);

/// Exact bits a classic standard-ID data frame occupies on the bus: SOF..CRC with the stuff bits
/// this frame's ID and data produce, plus CRC delimiter, ACK, EOF and the 3-bit intermission.
/// (The protocol's budget uses the worst case, bus_load.hpp.)
std::uint32_t exact_frame_bits(const can::Frame& frame);

}  // namespace laprob::hil
