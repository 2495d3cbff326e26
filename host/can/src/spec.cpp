#include "laprob/can/spec.hpp"

#include <fmt/format.h>

#include "laprob/can/transport.hpp"

namespace laprob::can {

namespace {
constexpr std::size_t kMaxIfnameLen = 15;  // IFNAMSIZ - 1
constexpr std::size_t kMaxBusNameLen = 64;

bool valid_ifname_char(char c) {
  return c > ' ' && c < 0x7f && c != '/' && c != ':';
}

bool valid_bus_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-' || c == '.';
}

SpecResult fail(std::string message) { return SpecResult{std::nullopt, std::move(message)}; }
}  // namespace

SpecResult parse_spec(std::string_view text) {
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos) {
    return fail(fmt::format("CAN interface '{}' has no transport prefix; expected {}", text, kSpecHelp));
  }
  const std::string_view kind = text.substr(0, colon);
  const std::string_view name = text.substr(colon + 1);
  Spec spec;
  if (kind == "socketcan") {
    spec.kind = TransportKind::kSocketCan;
    if (name.empty() || name.size() > kMaxIfnameLen || name == "." || name == "..") {
      return fail(fmt::format("CAN interface '{}': interface name must be 1..{} characters", text,
                              kMaxIfnameLen));
    }
    for (char c : name) {
      if (!valid_ifname_char(c)) {
        return fail(fmt::format("CAN interface '{}': bad character in interface name", text));
      }
    }
  } else if (kind == "local") {
    spec.kind = TransportKind::kLocal;
    if (name.empty() || name.size() > kMaxBusNameLen || name.front() == '.') {
      return fail(fmt::format(
          "CAN interface '{}': bus name must be 1..{} characters, not starting with '.'", text,
          kMaxBusNameLen));
    }
    for (char c : name) {
      if (!valid_bus_char(c)) {
        return fail(fmt::format("CAN interface '{}': bus names use only [A-Za-z0-9_.-]", text));
      }
    }
  } else {
    return fail(fmt::format("CAN interface '{}': unknown transport '{}'; expected {}", text, kind,
                            kSpecHelp));
  }
  spec.name = std::string(name);
  return SpecResult{std::move(spec), {}};
}

std::string to_string(const Spec& spec) {
  return (spec.kind == TransportKind::kSocketCan ? "socketcan:" : "local:") + spec.name;
}

}  // namespace laprob::can
