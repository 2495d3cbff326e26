#include "can_log.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "laprob/can/candump_format.hpp"

namespace laprob::hil {

bool read_can_log(const std::string& path, CanLog& out, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = "cannot open " + path;
    return false;
  }
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    long long sec = 0;
    long long usec = 0;
    char bus[32] = {};
    char text[200] = {};
    if (line.size() > 190 || std::sscanf(line.c_str(), "(%lld.%6lld) %31s %199s", &sec, &usec, bus, text) != 4) {
      out.bad_lines.push_back(line);
      continue;
    }
    const std::optional<can::Frame> f = can::parse_frame(text);
    if (!f) {
      out.bad_lines.push_back(line);
      continue;
    }
    out.frames.push_back(LogFrame{sec * 1000000000LL + usec * 1000LL, *f, n});
  }
  // Bus order is time order. A vcan delivers to every socket in bus order already; a local: bus
  // reader takes its peers' connections in turn, so frames of different senders may be printed out
  // of order (their kernel timestamps are right, but for the frames a new peer sent before the
  // reader accepted its connection: those are stamped when read; per-sender checks such as the E2E
  // counters use the line order, LogFrame::line).
  std::stable_sort(out.frames.begin(), out.frames.end(),
                   [](const LogFrame& a, const LogFrame& b) { return a.t_ns < b.t_ns; });
  return true;
}

std::uint32_t exact_frame_bits(const can::Frame& frame) {
  // The stuffed part: SOF, 11-bit ID, RTR, IDE, r0, DLC, data, CRC-15.
  std::vector<int> bits;
  auto put = [&](std::uint32_t v, int n) {
    for (int i = n - 1; i >= 0; --i) bits.push_back(static_cast<int>((v >> i) & 1U));
  };
  const std::uint32_t n = frame.len > 8 ? 8 : frame.len;
  put(0, 1);
  put(frame.id & can::kSffMask, 11);
  put(frame.is_remote() ? 1 : 0, 1);
  put(0, 1);
  put(0, 1);
  put(frame.len8_dlc > 8 ? frame.len8_dlc : n, 4);
  if (!frame.is_remote()) {
    for (std::uint32_t i = 0; i < n; ++i) put(frame.data[i], 8);
  }
  // CRC-15/CAN (x^15 + x^14 + x^10 + x^8 + x^7 + x^4 + x^3 + 1), over every bit so far.
  std::uint32_t crc = 0;
  for (int b : bits) {
    const std::uint32_t top = ((crc >> 14) & 1U) ^ static_cast<std::uint32_t>(b);
    crc = (crc << 1) & 0x7FFFU;
    if (top != 0) crc ^= 0x4599U;
  }
  put(crc, 15);
  std::uint32_t stuff = 0;
  int run_value = -1;
  int run = 0;
  for (int b : bits) {
    if (b == run_value) {
      ++run;
    } else {
      run_value = b;
      run = 1;
    }
    if (run == 5) {  // a stuff bit of the other value follows and starts a new run
      ++stuff;
      run_value = 1 - b;
      run = 1;
    }
  }
  return static_cast<std::uint32_t>(bits.size()) + stuff + 13U;
}

}  // namespace laprob::hil
