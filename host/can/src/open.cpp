#include "laprob/can/local_bus.hpp"
#include "laprob/can/spec.hpp"
#include "laprob/can/transport.hpp"
#include "transports.hpp"

namespace laprob::can {

OpenResult open(std::string_view spec, const OpenOptions& options) {
  OpenResult result;
  SpecResult parsed = parse_spec(spec);
  if (!parsed.spec) {
    result.error = std::move(parsed.error);
    return result;
  }
  switch (parsed.spec->kind) {
    case TransportKind::kSocketCan:
      result.transport = detail::open_socketcan(parsed.spec->name, options, result.error);
      break;
    case TransportKind::kLocal: {
      LocalOpenResult local = open_local(parsed.spec->name, options);
      result.transport = std::move(local.endpoint);
      result.error = std::move(local.error);
      break;
    }
  }
  return result;
}

}  // namespace laprob::can
