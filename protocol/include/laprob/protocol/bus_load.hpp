#pragma once
/// @file
/// Bus-load budget of the message set, computed from the table.
///
/// Worst-case classic-CAN frame length with bit stuffing (design.md section 6), n data bytes:
/// standard ID `47 + 8n + floor((34 + 8n - 1) / 4)` bits (135 for n = 8), extended ID
/// `67 + 8n + floor((54 + 8n - 1) / 4)`. The default schedule is the table's periods; event messages
/// are budgeted at the smallest spacing their sender keeps. The budget is per node: at 1 kHz one
/// wrist per 1 Mbit/s classic-CAN bus fits under 50 %; a second one needs lower rates or CAN FD.

#include <array>
#include <cstdint>

#include "laprob/protocol/message_table.hpp"

namespace laprob::protocol {

/// Nominal bit rate, bit/s.
inline constexpr std::uint32_t kDefaultBitrate = 1000000;
/// Control cycle the budget is expressed in, microseconds (1 kHz).
inline constexpr std::uint32_t kControlCycleUs = 1000;
/// Largest bus load the default schedule may use (fraction of the bit rate).
inline constexpr double kMaxBusLoad = 0.5;

/// Worst-case length of a standard-ID data frame with `dlc` bytes, bits (stuffing included).
constexpr std::uint32_t worst_case_frame_bits(std::uint8_t dlc) noexcept {
  const std::uint32_t n = dlc;
  return 47u + 8u * n + (34u + 8u * n - 1u) / 4u;
}

/// Worst-case length of an extended-ID data frame with `dlc` bytes, bits (stuffing included).
constexpr std::uint32_t worst_case_frame_bits_extended(std::uint8_t dlc) noexcept {
  const std::uint32_t n = dlc;
  return 67u + 8u * n + (54u + 8u * n - 1u) / 4u;
}

/// Period of each message (index as kMessages) for one node, microseconds; 0 = not sent.
struct Schedule {
  std::array<std::uint32_t, kMessageCount> period_us{};  ///< per message
};

/// The default schedule: every message at its table period.
constexpr Schedule default_schedule() noexcept {
  Schedule s;
  for (std::uint8_t i = 0; i < kMessageCount; ++i) {
    s.period_us[i] = kMessages[i].period_us;
  }
  return s;
}

/// Bus-load figures of a schedule.
struct BusLoad {
  double frames_per_cycle = 0.0;  ///< frames per control cycle, all nodes
  double bits_per_cycle = 0.0;    ///< worst-case bits per control cycle, all nodes
  double load = 0.0;              ///< fraction of the bit rate (0.5 = 50 %)
};

/// Worst-case bits per control cycle of message `index` under `schedule`, one node.
constexpr double message_bits_per_cycle(const Schedule& schedule, std::uint8_t index,
                                        std::uint32_t cycle_us = kControlCycleUs) noexcept {
  const std::uint32_t p = schedule.period_us[index];
  return p == 0 ? 0.0
                : static_cast<double>(worst_case_frame_bits(kMessages[index].dlc)) *
                      static_cast<double>(cycle_us) / static_cast<double>(p);
}

/// Bus load of `node_count` nodes each running `schedule`, at `bitrate`.
constexpr BusLoad bus_load(const Schedule& schedule, std::uint8_t node_count = 1,
                           std::uint32_t bitrate = kDefaultBitrate,
                           std::uint32_t cycle_us = kControlCycleUs) noexcept {
  BusLoad b;
  for (std::uint8_t i = 0; i < kMessageCount; ++i) {
    const std::uint32_t p = schedule.period_us[i];
    if (p != 0) {
      b.frames_per_cycle += static_cast<double>(cycle_us) / static_cast<double>(p);
      b.bits_per_cycle += message_bits_per_cycle(schedule, i, cycle_us);
    }
  }
  b.frames_per_cycle *= node_count;
  b.bits_per_cycle *= node_count;
  const double bits_per_cycle_available =
      static_cast<double>(bitrate) * static_cast<double>(cycle_us) / 1e6;
  b.load = b.bits_per_cycle / bits_per_cycle_available;
  return b;
}

/// Bus load of one node on the default schedule at 1 Mbit/s.
inline constexpr BusLoad kDefaultBusLoad = bus_load(default_schedule());

static_assert(worst_case_frame_bits(8) == 135, "design.md section 6");
static_assert(kDefaultBusLoad.load < kMaxBusLoad, "the default schedule must stay under 50 % load");

}  // namespace laprob::protocol
