// Runs the conformance suite on a real SocketCAN interface (inside the UML guest): vcan0, or
// $LAPROB_CAN_IFACE.

#include <cstdlib>

#include "conformance.hpp"

namespace laprob::can::test {

std::string conformance_spec() {
  const char* iface = std::getenv("LAPROB_CAN_IFACE");
  return std::string("socketcan:") + (iface != nullptr && *iface != '\0' ? iface : "vcan0");
}

}  // namespace laprob::can::test
