// laprob_bus_load: prints the worst-case CAN bus-load budget of the default schedule, per message.
//
//   laprob_bus_load [--nodes N] [--bitrate BIT_PER_S]
//
// Exit status 0 if the load is under 50 %, 1 if not.

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "laprob/protocol/bus_load.hpp"
#include "laprob/protocol/message_table.hpp"

int main(int argc, char** argv) {
  using namespace laprob::protocol;
  long nodes = 1;
  long bitrate = kDefaultBitrate;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--nodes") == 0 && i + 1 < argc) {
      nodes = std::strtol(argv[++i], nullptr, 10);
    } else if (std::strcmp(argv[i], "--bitrate") == 0 && i + 1 < argc) {
      bitrate = std::strtol(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: %s [--nodes N] [--bitrate BIT_PER_S]\n", argv[0]);
      return 2;
    }
  }
  if (nodes < 1 || nodes > kMaxNodeId || bitrate < 10000 || bitrate > 1000000) {
    std::fprintf(stderr, "laprob_bus_load: nodes 1..%d, bitrate 10000..1000000\n", int{kMaxNodeId});
    return 2;
  }
  const Schedule schedule = default_schedule();
  const BusLoad load = bus_load(schedule, static_cast<std::uint8_t>(nodes),
                                static_cast<std::uint32_t>(bitrate));
  std::printf("laprob CAN bus-load budget: %ld node(s), %ld bit/s, %u us control cycle\n", nodes,
              bitrate, kControlCycleUs);
  std::printf("%-18s %-5s %-6s %4s %5s %10s %12s %8s\n", "message", "from", "kind", "dlc", "bits",
              "period_us", "bits/cycle", "share");
  const double available = static_cast<double>(bitrate) * kControlCycleUs / 1e6;
  for (std::uint8_t i = 0; i < kMessageCount; ++i) {
    const MessageDef& m = kMessages[i];
    const double bits = message_bits_per_cycle(schedule, i) * static_cast<double>(nodes);
    std::printf("%-18s %-5s %-6s %4u %5u %10u %12.3f %7.2f%%\n", m.name,
                m.sender == Role::kHost ? "host" : "node",
                m.tx == TxKind::kCyclic ? "cyclic" : "event", unsigned{m.dlc},
                worst_case_frame_bits(m.dlc), m.period_us, bits, 100.0 * bits / available);
  }
  std::printf("total: %.3f frames/cycle, %.3f bits/cycle, load %.2f %% (limit %.0f %%)\n",
              load.frames_per_cycle, load.bits_per_cycle, 100.0 * load.load, 100.0 * kMaxBusLoad);
  return load.load < kMaxBusLoad ? 0 : 1;
}
