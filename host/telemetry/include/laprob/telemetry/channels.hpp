#pragma once
/// @file
/// The telemetry channels: one LCM channel per laprob type, with its default name and decimation.
///
/// | Channel      | default name         | type                  | default decimation (1 kHz loop) |
/// |--------------|----------------------|-----------------------|---------------------------------|
/// | kRobotState  | LAPROB_ROBOT_STATE   | lcmt_robot_state      | 1   (1 kHz)                     |
/// | kWrench      | LAPROB_WRENCH        | lcmt_wrench_estimate  | 1   (1 kHz)                     |
/// | kLoopStats   | LAPROB_LOOP_STATS    | lcmt_loop_stats       | 100 (10 Hz)                     |
/// | kLinkStats   | LAPROB_LINK_STATS    | lcmt_link_stats       | 100 (10 Hz)                     |
/// | kMaster      | LAPROB_MASTER        | lcmt_master_state     | 1   (1 kHz)                     |
/// | kEvent       | LAPROB_EVENT         | lcmt_event            | 1   (every event)               |

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace laprob {
class lcmt_robot_state;
class lcmt_wrench_estimate;
class lcmt_loop_stats;
class lcmt_link_stats;
class lcmt_master_state;
class lcmt_event;
}  // namespace laprob

namespace laprob::telemetry {

/// The telemetry channels.
enum class Channel : std::uint8_t {
  kRobotState = 0,  ///< lcmt_robot_state
  kWrench = 1,      ///< lcmt_wrench_estimate
  kLoopStats = 2,   ///< lcmt_loop_stats
  kLinkStats = 3,   ///< lcmt_link_stats
  kMaster = 4,      ///< lcmt_master_state
  kEvent = 5,       ///< lcmt_event
};

/// Number of channels.
inline constexpr std::size_t kChannelCount = 6;

/// Every channel, in enum order.
inline constexpr std::array<Channel, kChannelCount> kAllChannels = {
    Channel::kRobotState, Channel::kWrench, Channel::kLoopStats,
    Channel::kLinkStats,  Channel::kMaster, Channel::kEvent};

/// Index of a channel in per-channel arrays.
constexpr std::size_t index(Channel c) noexcept { return static_cast<std::size_t>(c); }

/// Default LCM channel name, e.g. "LAPROB_ROBOT_STATE".
constexpr std::string_view default_channel_name(Channel c) noexcept {
  switch (c) {
    case Channel::kRobotState: return "LAPROB_ROBOT_STATE";
    case Channel::kWrench: return "LAPROB_WRENCH";
    case Channel::kLoopStats: return "LAPROB_LOOP_STATS";
    case Channel::kLinkStats: return "LAPROB_LINK_STATS";
    case Channel::kMaster: return "LAPROB_MASTER";
    case Channel::kEvent: return "LAPROB_EVENT";
  }
  return "LAPROB_UNKNOWN";
}

/// Default decimation: publish one of every N messages offered (1 kHz loop: 1 -> 1 kHz, 100 -> 10 Hz).
constexpr std::uint32_t default_decimation(Channel c) noexcept {
  switch (c) {
    case Channel::kLoopStats:
    case Channel::kLinkStats: return 100;
    default: return 1;
  }
}

/// LCM type name of a channel's messages ("lcmt_robot_state", ...).
constexpr std::string_view type_name(Channel c) noexcept {
  switch (c) {
    case Channel::kRobotState: return "lcmt_robot_state";
    case Channel::kWrench: return "lcmt_wrench_estimate";
    case Channel::kLoopStats: return "lcmt_loop_stats";
    case Channel::kLinkStats: return "lcmt_link_stats";
    case Channel::kMaster: return "lcmt_master_state";
    case Channel::kEvent: return "lcmt_event";
  }
  return "";
}

/// Short lower-case key of a channel ("robot_state", "wrench", "loop_stats", "link_stats", "master",
/// "event"), as configuration files and command lines name it.
constexpr std::string_view channel_key(Channel c) noexcept {
  switch (c) {
    case Channel::kRobotState: return "robot_state";
    case Channel::kWrench: return "wrench";
    case Channel::kLoopStats: return "loop_stats";
    case Channel::kLinkStats: return "link_stats";
    case Channel::kMaster: return "master";
    case Channel::kEvent: return "event";
  }
  return "";
}

/// The channel whose key (channel_key) or default name (default_channel_name) is `s`.
std::optional<Channel> channel_from_string(std::string_view s) noexcept;

/// The channel of a message type.
template <typename Msg>
struct ChannelOf;
template <>
struct ChannelOf<lcmt_robot_state> {
  static constexpr Channel value = Channel::kRobotState;
};
template <>
struct ChannelOf<lcmt_wrench_estimate> {
  static constexpr Channel value = Channel::kWrench;
};
template <>
struct ChannelOf<lcmt_loop_stats> {
  static constexpr Channel value = Channel::kLoopStats;
};
template <>
struct ChannelOf<lcmt_link_stats> {
  static constexpr Channel value = Channel::kLinkStats;
};
template <>
struct ChannelOf<lcmt_master_state> {
  static constexpr Channel value = Channel::kMaster;
};
template <>
struct ChannelOf<lcmt_event> {
  static constexpr Channel value = Channel::kEvent;
};

}  // namespace laprob::telemetry
