#pragma once
// The transport conformance suite (transport_conformance.cpp) runs against whichever bus a test
// binary names here: local:<unique> on the host, socketcan:vcan0 inside the UML guest.

#include <string>

namespace laprob::can::test {

/// The spec all endpoints of the current test open (the same within one test).
std::string conformance_spec();

}  // namespace laprob::can::test
