#include "laprob/can/event.hpp"

#include <cstring>

#include <fmt/format.h>

namespace laprob::can {

const char* to_string(EventKind kind) {
  switch (kind) {
    case EventKind::kTxTimeout: return "tx-timeout";
    case EventKind::kLostArbitration: return "lost-arbitration";
    case EventKind::kControllerProblem: return "controller-problem";
    case EventKind::kErrorWarning: return "error-warning";
    case EventKind::kErrorPassive: return "error-passive";
    case EventKind::kErrorActive: return "error-active";
    case EventKind::kProtocolViolation: return "protocol-violation";
    case EventKind::kTransceiver: return "transceiver";
    case EventKind::kNoAck: return "no-ack";
    case EventKind::kBusOff: return "bus-off";
    case EventKind::kBusError: return "bus-error";
    case EventKind::kRestarted: return "restarted";
    case EventKind::kRxOverflow: return "rx-overflow";
    case EventKind::kInterfaceDown: return "interface-down";
    case EventKind::kInterfaceGone: return "interface-gone";
    case EventKind::kSystemError: return "system-error";
  }
  return "unknown";
}

std::string describe(const Event& event) {
  std::string text = to_string(event.kind);
  switch (event.kind) {
    case EventKind::kLostArbitration:
      text += fmt::format(" bit={}", event.detail);
      break;
    case EventKind::kControllerProblem:
    case EventKind::kErrorWarning:
    case EventKind::kErrorPassive:
    case EventKind::kErrorActive:
    case EventKind::kTransceiver:
      text += fmt::format(" detail=0x{:02x}", event.detail);
      break;
    case EventKind::kProtocolViolation:
      text += fmt::format(" type=0x{:02x} location=0x{:02x}", event.detail, event.location);
      break;
    case EventKind::kRxOverflow:
      text += fmt::format(" lost={}", event.count);
      break;
    case EventKind::kInterfaceDown:
    case EventKind::kInterfaceGone:
    case EventKind::kSystemError:
      if (event.sys_errno != 0) {
        text += fmt::format(" errno={} ({})", event.sys_errno, std::strerror(event.sys_errno));
      }
      break;
    default:
      break;
  }
  if (event.has_counters) {
    text += fmt::format(" tec={} rec={}", event.tx_errors, event.rx_errors);
  }
  return text;
}

std::size_t decode_error_frame(const Frame& frame, std::int64_t timestamp_ns,
                               Event (&out)[kMaxEventsPerErrorFrame]) {
  if (!frame.is_error()) {
    return 0;
  }
  const std::uint32_t classes = frame.id & kErrMask;
  // Error frames are classic frames of CAN_ERR_DLC (8) bytes; read only what is there.
  std::uint8_t data[8] = {};
  std::memcpy(data, frame.data, frame.len < 8 ? frame.len : 8);

  Event base;
  base.timestamp_ns = timestamp_ns;
  if ((classes & err::kCnt) != 0) {
    base.has_counters = true;
    base.tx_errors = data[6];
    base.rx_errors = data[7];
  }
  std::size_t n = 0;
  auto add = [&](EventKind kind, std::uint8_t detail) {
    if (n < kMaxEventsPerErrorFrame) {
      Event e = base;
      e.kind = kind;
      e.detail = detail;
      out[n++] = e;
    }
  };

  // Most severe first, so a consumer that acts on the first event acts on bus-off.
  if ((classes & err::kBusOff) != 0) {
    add(EventKind::kBusOff, 0);
  }
  if ((classes & err::kCrtl) != 0) {
    const std::uint8_t crtl = data[1];
    const auto passive = static_cast<std::uint8_t>(crtl & (err::kCrtlRxPassive | err::kCrtlTxPassive));
    const auto warning = static_cast<std::uint8_t>(crtl & (err::kCrtlRxWarning | err::kCrtlTxWarning));
    const auto overflow = static_cast<std::uint8_t>(crtl & (err::kCrtlRxOverflow | err::kCrtlTxOverflow));
    if (passive != 0) {
      add(EventKind::kErrorPassive, passive);
    }
    if (warning != 0) {
      add(EventKind::kErrorWarning, warning);
    }
    if ((crtl & err::kCrtlActive) != 0) {
      add(EventKind::kErrorActive, err::kCrtlActive);
    }
    if (overflow != 0 || crtl == 0) {
      add(EventKind::kControllerProblem, overflow);
    }
  }
  if ((classes & err::kTxTimeout) != 0) {
    add(EventKind::kTxTimeout, 0);
  }
  if ((classes & err::kAck) != 0) {
    add(EventKind::kNoAck, 0);
  }
  if ((classes & err::kProt) != 0) {
    add(EventKind::kProtocolViolation, data[2]);
    out[n - 1].location = data[3];
  }
  if ((classes & err::kTrx) != 0) {
    add(EventKind::kTransceiver, data[4]);
  }
  if ((classes & err::kLostArb) != 0) {
    add(EventKind::kLostArbitration, data[0]);
  }
  if ((classes & err::kBusError) != 0) {
    add(EventKind::kBusError, 0);
  }
  if ((classes & err::kRestarted) != 0) {
    add(EventKind::kRestarted, 0);
  }
  // CAN_ERR_CNT alone (counters only, e.g. periodic berr reporting) still tells the state.
  if (n == 0 && base.has_counters) {
    const std::uint8_t worst = base.tx_errors > base.rx_errors ? base.tx_errors : base.rx_errors;
    if (worst >= 128) {
      add(EventKind::kErrorPassive, 0);
    } else if (worst >= 96) {
      add(EventKind::kErrorWarning, 0);
    } else {
      add(EventKind::kErrorActive, 0);
    }
  }
  if (n == 0) {
    add(EventKind::kControllerProblem, 0);  // an error frame with no class we know
  }
  return n;
}

Frame make_error_frame(std::uint32_t classes, std::uint8_t crtl, std::uint8_t tx_errors,
                       std::uint8_t rx_errors) {
  Frame frame;
  frame.id = kErrFlag | (classes & kErrMask);
  frame.len = 8;
  frame.data[1] = crtl;
  frame.data[6] = tx_errors;
  frame.data[7] = rx_errors;
  return frame;
}

}  // namespace laprob::can
