// Client and simulator over real UDP sockets on 127.0.0.1 (ephemeral ports), driven in lockstep by
// the test: each side waits for the other's datagram with poll() and a timeout, never sleeps.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "laprob/fri/client.hpp"
#include "laprob/fri/transport.hpp"
#include "laprob/iiwa_sim/simulator.hpp"

namespace {

using namespace laprob;
using fri::SessionState;
using iiwa7::Joints;

constexpr std::int64_t kStartNs = 1'000'000'000;
constexpr std::int64_t kWaitNs = 2'000'000'000;  // generous: the machine is shared

std::unique_ptr<fri::UdpTransport> open_loopback() {
  fri::UdpConfig config;
  config.bind_address = "127.0.0.1";
  config.bind_port = 0;  // ephemeral: tests run in parallel with other suites
  std::string error;
  auto t = fri::UdpTransport::open(config, &error);
  EXPECT_TRUE(t) << error;
  return t;
}

struct LoopbackRig {
  LoopbackRig()
      : client_socket(open_loopback()),
        sim_socket(open_loopback()),
        sim(make_config(), sim_socket.get(), kStartNs),
        client(fri::ClientConfig{}, client_socket.get()) {}

  iiwa_sim::Config make_config() {
    iiwa_sim::Config c;
    c.client = client_socket->local();
    return c;
  }

  // One period: the simulator sends; the client waits for it, answers; the simulator waits for
  // the answer (when one is due) and takes it.
  fri::CycleResult cycle(const fri::Command& command) {
    sim.step(t);
    fri::CycleResult r;
    if (sim.statistics().monitoring_sent > sent) {
      sent = sim.statistics().monitoring_sent;
      EXPECT_TRUE(fri::wait_readable(client.poll_fd(), kWaitNs)) << "no monitoring message";
    }
    r = client.update(command, t + 100'000);
    if (r.tx == fri::TxResult::kSent) {
      EXPECT_TRUE(fri::wait_readable(sim_socket->poll_fd(), kWaitNs)) << "no answer";
    }
    sim.step(t + 200'000);
    t += 1'000'000;
    return r;
  }

  fri::Command hold() const {
    fri::Command c;
    if (client.commanding()) {
      c.joint_position_rad = client.last_command_rad();
    }
    return c;
  }

  std::unique_ptr<fri::UdpTransport> client_socket;
  std::unique_ptr<fri::UdpTransport> sim_socket;
  iiwa_sim::Simulator sim;
  fri::Client client;
  std::int64_t t = kStartNs;
  std::uint64_t sent = 0;
};

TEST(FriLoopback, SessionAndTrajectoryOverRealUdp) {
  LoopbackRig rig;
  ASSERT_TRUE(rig.client_socket && rig.sim_socket);
  ASSERT_TRUE(rig.sim.open_session());
  int n = 0;
  while (rig.client.session_state() != SessionState::kMonitoringReady && n++ < 200) {
    rig.cycle(rig.hold());
  }
  ASSERT_EQ(rig.client.session_state(), SessionState::kMonitoringReady);
  // The client answers to the sender: the simulator's socket.
  EXPECT_EQ(rig.client.robot_endpoint(), rig.sim_socket->local());
  EXPECT_EQ(rig.client.robot_endpoint().address, fri::kLoopbackAddress);

  ASSERT_TRUE(rig.sim.start_commanding());
  n = 0;
  while (!rig.client.commanding() && n++ < 100) {
    rig.cycle(rig.hold());
  }
  ASSERT_TRUE(rig.client.commanding());

  const Joints q0 = rig.client.last_command_rad();
  for (int k = 0; k < 500; ++k) {
    fri::Command c;
    c.joint_position_rad = q0 + Joints::Constant(0.05 * (1.0 - std::cos(2 * M_PI * 2.0 * k * 1e-3)));
    rig.cycle(c);
  }
  EXPECT_TRUE(rig.client.commanding());
  const auto& st = rig.sim.statistics();
  EXPECT_EQ(st.answers_missing, 0u);
  EXPECT_EQ(st.safety_stops, 0u);
  EXPECT_EQ(st.decode.errors(), 0u);
  EXPECT_EQ(rig.client.decode_counters().errors(), 0u);
  EXPECT_EQ(rig.client.statistics().lost, 0u);
  EXPECT_GT(st.active_commands, 490u);
  // Every answer reflected a monitoring message that had been sent.
  for (std::size_t i = 0; i < rig.sim.record_count(); ++i) {
    EXPECT_LE(rig.sim.record(i).reflected, rig.sim.state().sequence);
  }
  // The arm followed (the target ends back at q0 + 0.05 * (1 - cos(2 pi)) = q0 ... up to the lag).
  EXPECT_LT((rig.sim.state().q_rad - q0).cwiseAbs().maxCoeff(), 0.02);
}

}  // namespace
