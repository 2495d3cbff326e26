#pragma once
// Constructors of the concrete transports, for open().

#include <string>

#include "laprob/can/transport.hpp"

namespace laprob::can::detail {

/// Opens a raw CAN socket on `ifname`; on failure returns a null transport and sets `error`.
std::unique_ptr<Transport> open_socketcan(const std::string& ifname, const OpenOptions& options,
                                          std::string& error);

/// Current CLOCK_REALTIME in ns, for events without a kernel timestamp.
std::int64_t realtime_now_ns();

}  // namespace laprob::can::detail
