#include "laprob/telemetry/channels.hpp"

namespace laprob::telemetry {

std::optional<Channel> channel_from_string(std::string_view s) noexcept {
  for (Channel c : kAllChannels) {
    if (s == channel_key(c) || s == default_channel_name(c)) return c;
  }
  return std::nullopt;
}

}  // namespace laprob::telemetry
