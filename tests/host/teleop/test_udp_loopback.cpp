// The master link over 127.0.0.1: sender -> receiver, malformed and foreign datagrams, status back,
// the whole default script in lockstep over real sockets, and the operator executable. Driven by
// poll timeouts, never by sleeps.

#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <cstring>
#include <string>
#include <vector>

#include "laprob/teleop/auth.hpp"
#include "laprob/teleop/master_link.hpp"
#include "laprob/teleop/pipeline.hpp"
#include "laprob/teleop/scripted_operator.hpp"
#include "teleop_rig.hpp"

extern char** environ;

namespace laprob::teleop {
namespace {

constexpr std::uint32_t kLoopback = 0x7f000001u;

ReceiverConfig ephemeral_receiver() {
  ReceiverConfig c;
  c.bind = Endpoint{kLoopback, 0};
  return c;
}

/// Polls the receiver until `want` datagrams were accepted or 2 s of poll timeouts passed.
std::size_t receive(MasterReceiver& rx, std::size_t want, double now_s) {
  std::size_t got = 0;
  for (int i = 0; i < 200 && got < want; ++i) {
    if (!wait_readable(rx.fd(), 10)) continue;
    got += rx.poll(now_s);
  }
  return got;
}

/// The start-up handshake: the sender's first datagram (no session nonce yet) is refused and
/// answered with `status`, which gives the sender the receiver's nonce.
void handshake(MasterReceiver& rx, MasterSender& tx, const wire::StatusPacket& status = {}) {
  MasterReading r;
  ASSERT_EQ(tx.send(r, 0), NetStatus::kOk);
  for (int i = 0; i < 200 && rx.decoder_state().received < 1; ++i) {
    if (wait_readable(rx.fd(), 10)) rx.poll(0.0);
  }
  ASSERT_EQ(rx.decoder_state().count(wire::DecodeStatus::kWrongSession), 1u);
  ASSERT_EQ(rx.send_status(status, 0), NetStatus::kOk);
  ASSERT_TRUE(wait_readable(tx.fd(), 1000));
  ASSERT_EQ(tx.poll_status(), 1u);
  ASSERT_EQ(tx.session(), rx.session());
}

TEST(TeleopUdp, ParseEndpoint) {
  Endpoint e;
  ASSERT_TRUE(parse_endpoint("127.0.0.1:47110", e));
  EXPECT_EQ(e.address, kLoopback);
  EXPECT_EQ(e.port, 47110);
  EXPECT_EQ(to_string(e), "127.0.0.1:47110");
  for (const char* bad : {"", "127.0.0.1", "127.0.0.1:", "127.0.0.1:65536", "localhost:1", "1.2.3:4", "1.2.3.4:x"}) {
    EXPECT_FALSE(parse_endpoint(bad, e)) << bad;
  }
}

TEST(TeleopUdp, SenderToReceiverOnLoopback) {
  MasterReceiver rx(ephemeral_receiver());
  ASSERT_TRUE(rx.open()) << rx.error();
  SenderConfig sc;
  sc.target = rx.local();
  MasterSender tx(sc);
  ASSERT_TRUE(tx.open()) << tx.error();
  handshake(rx, tx);  // sequence 0
  MasterReading r;
  r.buttons = buttons::kOperatorPresent;
  for (int i = 0; i < 100; ++i) {
    r.p_master_handle_m = Eigen::Vector3d(0.001 * i, 0, 0);
    ASSERT_EQ(tx.send(r, static_cast<std::uint64_t>(i + 1)), NetStatus::kOk);
  }
  EXPECT_EQ(receive(rx, 100, 1.25), 100u);
  ASSERT_TRUE(rx.latest().has_value());
  EXPECT_EQ(rx.latest()->sequence, 100u);
  EXPECT_EQ(rx.latest()->reading.p_master_handle_m.x(), 0.099);
  EXPECT_EQ(rx.latest()->rx_time_s, 1.25);
  EXPECT_EQ(rx.decoder_state().accepted(), 100u);
  EXPECT_EQ(rx.decoder_state().dropped(), 1u);  // the handshake's
  ASSERT_TRUE(rx.peer().has_value());
  EXPECT_EQ(*rx.peer(), tx.local());

  // Status goes back to the sender.
  wire::StatusPacket st;
  st.state = static_cast<std::uint8_t>(TeleopState::kFollowing);
  st.following = true;
  st.echo_sequence = rx.latest()->sequence;
  ASSERT_EQ(rx.send_status(st, 5), NetStatus::kOk);
  ASSERT_TRUE(wait_readable(tx.fd(), 1000));
  EXPECT_EQ(tx.poll_status(), 1u);
  ASSERT_TRUE(tx.latest_status().has_value());
  EXPECT_EQ(tx.latest_status()->echo_sequence, 100u);
  EXPECT_EQ(tx.latest_status()->session, rx.session());
  EXPECT_TRUE(tx.latest_status()->following);
}

TEST(TeleopUdp, OversizedShortAndForeignDatagramsAreCounted) {
  ReceiverConfig c = ephemeral_receiver();
  MasterReceiver rx(c);
  ASSERT_TRUE(rx.open());
  UdpSocket raw;
  ASSERT_TRUE(raw.open(Endpoint{kLoopback, 0}));
  std::vector<std::uint8_t> big(2000, 0x4C), small(10, 0);
  ASSERT_EQ(raw.send_to(big.data(), big.size(), rx.local()), NetStatus::kOk);
  ASSERT_EQ(raw.send_to(small.data(), small.size(), rx.local()), NetStatus::kOk);
  // A valid datagram truncated into the receive buffer would be a disaster: it is refused by size.
  MasterEncoder enc;
  const wire::MasterDatagram d = enc.encode(MasterReading{}, 1);
  std::vector<std::uint8_t> padded(d.begin(), d.end());
  padded.resize(wire::kMaxDatagramSize + 50, 0);
  ASSERT_EQ(raw.send_to(padded.data(), padded.size(), rx.local()), NetStatus::kOk);
  for (int i = 0; i < 100 && rx.decoder_state().received < 3; ++i) {
    if (wait_readable(rx.fd(), 10)) rx.poll(0.0);
  }
  EXPECT_EQ(rx.decoder_state().count(wire::DecodeStatus::kWrongSize), 3u);
  EXPECT_FALSE(rx.latest().has_value());

  // Only the configured peer is accepted.
  c.allowed_source = Endpoint{kLoopback, static_cast<std::uint16_t>(raw.local().port + 1)};
  MasterReceiver strict(c);
  ASSERT_TRUE(strict.open());
  ASSERT_EQ(raw.send_to(d.data(), d.size(), strict.local()), NetStatus::kOk);
  for (int i = 0; i < 100 && strict.decoder_state().received < 1; ++i) {
    if (wait_readable(strict.fd(), 10)) strict.poll(0.0);
  }
  EXPECT_EQ(strict.decoder_state().count(wire::DecodeStatus::kWrongSource), 1u);
  EXPECT_FALSE(strict.latest().has_value());
}

TEST(TeleopUdp, DefaultScriptInLockstepOverLoopback) {
  // Operator -> sender -> 127.0.0.1 -> receiver -> pipeline -> status -> 127.0.0.1 -> operator,
  // in simulated time; the perfect robot reports tool = target.
  MasterReceiver rx(ephemeral_receiver());
  ASSERT_TRUE(rx.open());
  SenderConfig sc;
  sc.target = rx.local();
  MasterSender tx(sc);
  ASSERT_TRUE(tx.open());
  OperatorConfig oc;
  oc.seed = 11;
  ScriptedOperator op(oc, default_script());
  Pipeline pipeline;
  Eigen::Isometry3d tool = test::home_tool();
  {
    wire::StatusPacket idle;  // the daemon's status at start: idle, the tool at home
    idle.p_trocar_tool_m = tool.translation();
    idle.q_trocar_tool = Eigen::Quaterniond(tool.linear());
    handshake(rx, tx, idle);
  }
  const double duration_s = nominal_duration_s(default_script()) + 3.0;
  const int n = static_cast<int>(duration_s * 1000);
  bool followed = false, clutched = false;
  int missing = 0;
  Output out;
  for (int k = 0; k < n; ++k) {
    const double t = k * 1e-3;
    OperatorInput oi;
    oi.t_s = t;
    if (tx.poll_status() > 0) {
      const wire::StatusPacket& s = *tx.latest_status();
      Observation o;
      o.t_s = t;
      o.state = static_cast<TeleopState>(s.state);
      o.T_trocar_tool.linear() = s.q_trocar_tool.toRotationMatrix();
      o.T_trocar_tool.translation() = s.p_trocar_tool_m;
      o.misalignment_rad = s.misalignment_rad;
      o.misalignment_rotvec_master_rad = s.misalignment_rotvec_master_rad;
      oi.observation = o;
    }
    OperatorOutput oo;
    op.update(oi, oo);
    ASSERT_EQ(tx.send(oo.reading, static_cast<std::uint64_t>(k) * 1000000u), NetStatus::kOk);
    if (receive(rx, 1, t) != 1) ++missing;
    Input in;
    in.t_s = t;
    in.master = rx.latest();
    in.T_trocar_tool_measured = tool;
    ASSERT_EQ(pipeline.update(in, out), Result::kOk);
    if (out.target_valid) tool = out.T_trocar_tip_target;
    followed |= out.following;
    clutched |= out.state == TeleopState::kClutched;
    wire::StatusPacket st;
    st.state = static_cast<std::uint8_t>(out.state);
    st.following = out.following;
    st.reasons = out.reasons.bits;
    st.echo_sequence = rx.latest() ? rx.latest()->sequence : 0;
    st.misalignment_rad = out.misalignment_rad;
    st.misalignment_rotvec_master_rad = out.misalignment_rotvec_master_rad;
    st.p_trocar_tool_m = tool.translation();
    st.q_trocar_tool = Eigen::Quaterniond(tool.linear());
    ASSERT_EQ(rx.send_status(st, static_cast<std::uint64_t>(k)), NetStatus::kOk);
    wait_readable(tx.fd(), 100);
  }
  EXPECT_EQ(missing, 0);
  EXPECT_TRUE(followed);
  EXPECT_TRUE(clutched);
  EXPECT_TRUE(op.finished());
  EXPECT_EQ(pipeline.state().clutch_count, 1u);
  EXPECT_EQ(pipeline.state().engage_count, 2u);
  EXPECT_EQ(pipeline.state().link_lost_count, 0u);
  EXPECT_EQ(out.state, TeleopState::kIdle);
  EXPECT_EQ(rx.decoder_state().accepted(), static_cast<std::uint64_t>(n));
  EXPECT_EQ(rx.decoder_state().dropped(), 1u);  // the handshake's
}

/// Runs a program to its end (10 s at most); its exit status, -1 if it had to be killed.
int run_program(std::vector<std::string> args, MasterReceiver* rx = nullptr) {
  static std::uint64_t status_time_ns = 0;
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -2;
  int status = -1;
  bool exited = false;
  const auto start = std::chrono::steady_clock::now();
  while (!exited && std::chrono::steady_clock::now() - start < std::chrono::seconds(10)) {
    if (rx != nullptr && wait_readable(rx->fd(), 20)) {
      rx->poll(0.0);
      // As laprobd: status back (to a sender without the session nonce too), so it learns it.
      if (rx->has_status_peer()) rx->send_status(wire::StatusPacket{}, ++status_time_ns);
    }
    if (rx == nullptr) {
      exited = waitpid(pid, &status, 0) == pid;
      break;
    }
    exited = waitpid(pid, &status, WNOHANG) == pid;
  }
  if (!exited) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    return -1;
  }
  if (rx != nullptr) {
    while (wait_readable(rx->fd(), 0)) rx->poll(0.0);
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(TeleopUdp, OperatorExecutableSendsPacedSignedDatagrams) {
  char dir_template[] = "/tmp/laprob-op-XXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::string dir = dir_template;
  const std::string key_file = dir + "/master.key";
  std::string msg;
  ASSERT_EQ(create_key_file(key_file, msg), KeyFileError::kOk) << msg;
  AuthConfig ac;
  ac.key_file = key_file;
  std::unique_ptr<wire::Authenticator> auth;
  ASSERT_TRUE(make_authenticator(ac, auth, msg)) << msg;

  MasterReceiver rx(ephemeral_receiver(), auth.get());
  ASSERT_TRUE(rx.open());
  const std::string target = to_string(rx.local());
  EXPECT_EQ(run_program({LAPROB_SCRIPTED_OPERATOR_EXE, "--target", target, "--key-file", key_file, "--seed", "3",
                         "--duration-s", "0.3", "--no-feedback", "--quiet"},
                        &rx),
            0);
  // 0.3 s at 1 kHz: 301 datagrams, all valid and signed with the key; the first few (before the
  // operator had the status) without the session nonce: refused, no motion.
  const std::uint64_t no_nonce = rx.decoder_state().count(wire::DecodeStatus::kWrongSession);
  EXPECT_GE(no_nonce, 1u);
  EXPECT_LT(no_nonce, 100u);
  const std::uint64_t accepted = rx.decoder_state().accepted();
  EXPECT_EQ(accepted + no_nonce, 301u);
  EXPECT_EQ(rx.decoder_state().dropped(), no_nonce);
  ASSERT_TRUE(rx.latest().has_value());
  EXPECT_TRUE(rx.latest()->reading.pressed(buttons::kOperatorPresent));

  // --no-auth: unsigned datagrams, which a receiver requiring the key refuses (and counts).
  EXPECT_EQ(run_program({LAPROB_SCRIPTED_OPERATOR_EXE, "--target", target, "--no-auth", "--seed", "3",
                         "--duration-s", "0.05", "--no-feedback", "--quiet"},
                        &rx),
            0);
  EXPECT_EQ(rx.decoder_state().accepted(), accepted);
  EXPECT_EQ(rx.decoder_state().count(wire::DecodeStatus::kAuthKindMismatch), 51u);

  // Exit status 2: bad arguments, neither --key-file nor --no-auth, a key file others may read.
  EXPECT_EQ(run_program({LAPROB_SCRIPTED_OPERATOR_EXE, "--target", "nowhere", "--no-auth"}), 2);
  EXPECT_EQ(run_program({LAPROB_SCRIPTED_OPERATOR_EXE, "--target", target, "--duration-s", "0.01"}), 2);
  EXPECT_EQ(run_program({LAPROB_SCRIPTED_OPERATOR_EXE, "--target", target, "--key-file", key_file, "--no-auth"}), 2);
  ASSERT_EQ(chmod(key_file.c_str(), 0644), 0);
  EXPECT_EQ(run_program({LAPROB_SCRIPTED_OPERATOR_EXE, "--target", target, "--key-file", key_file, "--duration-s", "0.01"}), 2);
  EXPECT_EQ(rx.decoder_state().accepted(), accepted);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace laprob::teleop
