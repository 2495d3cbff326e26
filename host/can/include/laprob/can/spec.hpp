#pragma once
/// @file The interface string every tool and the daemon take: "socketcan:<ifname>" or "local:<name>".

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace laprob::can {

/// Which transport a spec names.
enum class TransportKind : std::uint8_t {
  kSocketCan,  ///< "socketcan:<ifname>": raw CAN socket on a Linux CAN interface
  kLocal,      ///< "local:<name>": userspace bus between processes of this machine
};

/// A parsed spec.
struct Spec {
  TransportKind kind = TransportKind::kLocal;
  std::string name;  ///< interface or bus name
};

/// parse_spec()'s result: a spec, or a message saying what is wrong and what is expected.
struct SpecResult {
  std::optional<Spec> spec;
  std::string error;
};

/// Parses and validates a spec. Interface names: 1..15 characters (IFNAMSIZ - 1), no '/', ':' or
/// white space. Bus names: 1..64 of [A-Za-z0-9_.-], not starting with '.'.
SpecResult parse_spec(std::string_view text);

/// "socketcan:vcan0" / "local:bus0".
std::string to_string(const Spec& spec);

}  // namespace laprob::can
