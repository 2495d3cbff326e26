#include "laprob/can/filter.hpp"

namespace laprob::can {

std::vector<Filter> pass_all_filters() { return {Filter{0, 0}}; }

bool filter_matches(const Filter& filter, std::uint32_t frame_id) {
  // As af_can.c: the filter id is taken under its mask; kInvFilter selects the inverted list. A
  // filter whose mask has kErrFlag subscribes error frames in the kernel; here error frames go by
  // the error mask only, so that bit is ignored.
  const std::uint32_t mask = filter.mask & ~kErrFlag;
  const bool inverted = (filter.id & kInvFilter) != 0;
  const bool match = ((frame_id ^ filter.id) & mask) == 0;
  return inverted ? !match : match;
}

bool frame_passes(const std::vector<Filter>& filters, std::uint32_t error_mask, const Frame& frame) {
  if (frame.is_error()) {
    return (frame.id & error_mask & kErrMask) != 0;
  }
  for (const Filter& filter : filters) {
    if (filter_matches(filter, frame.id)) {
      return true;
    }
  }
  return false;
}

}  // namespace laprob::can
