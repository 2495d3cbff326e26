#pragma once
/// @file Receive filters with the semantics of CAN_RAW_FILTER (`struct can_filter`).

#include <cstdint>
#include <vector>

#include "laprob/can/frame.hpp"

namespace laprob::can {

/// CAN_INV_FILTER: in Filter::id, inverts the filter (pass frames that do NOT match).
inline constexpr std::uint32_t kInvFilter = 0x20000000U;

/// One receive filter, byte for byte `struct can_filter`: a frame passes if
/// `(frame.id & mask) == (id & mask)`; with kInvFilter in `id`, if it does not.
/// `id` and `mask` include kEffFlag and kRtrFlag, so a filter can tell 11- from 29-bit ids.
struct Filter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;

  /// Exactly this 11-bit data frame id (not a 29-bit id with the same value, not a remote frame).
  static Filter standard(std::uint32_t id11) {
    return {id11 & kSffMask, kSffMask | kEffFlag | kRtrFlag};
  }
  /// Exactly this 29-bit data frame id.
  static Filter extended(std::uint32_t id29) {
    return {(id29 & kEffMask) | kEffFlag, kEffMask | kEffFlag | kRtrFlag};
  }
  /// All frames whose id has the bits of `id` under `mask` (mask given without flags: any frame format).
  static Filter masked(std::uint32_t id, std::uint32_t mask) { return {id, mask}; }
  /// This filter inverted.
  Filter inverted() const { return {id | kInvFilter, mask}; }
};
static_assert(sizeof(Filter) == 8, "Filter must be laid out as struct can_filter");

/// The filter set a socket starts with: one filter passing every frame (SocketCAN's default).
std::vector<Filter> pass_all_filters();

/// True if a data or remote frame id passes `filter` (CAN_RAW semantics; error frames never do).
bool filter_matches(const Filter& filter, std::uint32_t frame_id);

/// True if `frame` passes a filter list as a raw socket would deliver it: data/remote frames if any
/// filter matches (an empty list passes nothing); error frames if their class bits meet `error_mask`.
bool frame_passes(const std::vector<Filter>& filters, std::uint32_t error_mask, const Frame& frame);

}  // namespace laprob::can
