#pragma once
/// @file
/// Everything of the laprob CAN protocol: include this one header.

#include "laprob/protocol/bus_load.hpp"      // IWYU pragma: export
#include "laprob/protocol/can_frame.hpp"     // IWYU pragma: export
#include "laprob/protocol/codec.hpp"         // IWYU pragma: export
#include "laprob/protocol/crc8.hpp"          // IWYU pragma: export
#include "laprob/protocol/e2e.hpp"           // IWYU pragma: export
#include "laprob/protocol/enums.hpp"         // IWYU pragma: export
#include "laprob/protocol/ids.hpp"           // IWYU pragma: export
#include "laprob/protocol/message_table.hpp" // IWYU pragma: export
#include "laprob/protocol/messages.hpp"      // IWYU pragma: export
#include "laprob/protocol/parameters.hpp"    // IWYU pragma: export
#include "laprob/protocol/receiver.hpp"      // IWYU pragma: export
#include "laprob/protocol/signal_def.hpp"    // IWYU pragma: export
#include "laprob/protocol/transmitter.hpp"   // IWYU pragma: export
#include "laprob/protocol/version.hpp"       // IWYU pragma: export
