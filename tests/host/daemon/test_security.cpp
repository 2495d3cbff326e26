// Authenticated teleoperation, end to end: the whole robot in lockstep (rig.hpp) with the master
// link going through real signed datagrams on loopback UDP and the daemon's MasterReceiver, as in
// laprobd. Tens of thousands of forged and replayed datagrams: none accepted, none moves the
// robot, every refusal counted under its reason (and in lcmt_link_stats); a control run shows the
// same content, correctly signed, does move it. Plus the configuration keys, laprobd's start-up
// refusals and warning, and the host guard on wrist parameter writes.
#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "laprob/config/reader.hpp"
#include "laprob/daemon/master_link_stats.hpp"
#include "laprob/teleop/auth.hpp"
#include "laprob/teleop/master_link.hpp"
#include "laprob/wrist_link/wrist_link.hpp"
#include "rig.hpp"

extern char** environ;

namespace laprob::daemon::test {
namespace {

namespace fs = std::filesystem;
using teleop::wire::DecodeStatus;
constexpr std::uint32_t kLoopback = 0x7f000001u;

teleop::AuthKey seeded_key(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  teleop::AuthKey k;
  for (std::uint8_t& b : k.bytes) b = static_cast<std::uint8_t>(rng());
  return k;
}

/// A scratch directory, removed at the end.
class TempDir {
 public:
  TempDir() {
    std::string t = (fs::temp_directory_path() / "laprob-sec-XXXXXX").string();
    if (::mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp");
    path_ = t;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string write(const std::string& name, const std::string& content, mode_t mode = 0600) const {
    const fs::path p = path_ / name;
    fs::create_directories(p.parent_path());
    {
      std::ofstream f(p, std::ios::binary);
      f << content;
    }
    EXPECT_EQ(::chmod(p.c_str(), mode), 0);
    return p.string();
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// The master link of laprobd on loopback: the daemon's receiver (sim.yaml's master section, the
/// key), the console's socket and encoder (the key) and an attacker's socket. install() makes it
/// the rig's master path: every cycle the console sends the operator's reading (unless told not
/// to), the attack adds its datagrams, the receiver is drained and the core gets the newest
/// accepted sample, exactly as laprobd's loop does.
/// Session nonce: with `handshake` the console starts without one and learns it as the real one
/// does: the daemon's status (every 10th cycle, as laprobd, to the peer and to an authentic sender
/// without the nonce) verified by a StatusDecoder on the console's socket. Without, the console is
/// given the receiver's nonce at the start (the handshake done).
class SignedMasterLink {
 public:
  using Attack = std::function<void(const teleop::OperatorOutput& op, std::int64_t now_ns)>;

  explicit SignedMasterLink(const teleop::AuthKey& key, bool handshake = false)
      : key_(key), rx_(std::make_unique<teleop::MasterReceiver>(receiver_config(), &key_)), handshake_(handshake),
        status_decoder_({}, &key_) {
    EXPECT_TRUE(rx_->open()) << rx_->error();
    EXPECT_TRUE(console_socket_.open(teleop::Endpoint{kLoopback, 0}));
    EXPECT_TRUE(attacker_.open(teleop::Endpoint{kLoopback, 0}));
    if (!handshake_) console_.set_session(rx_->session());
  }

  void install(Rig& rig, Attack attack, bool console_sends) {
    console_sends_ = console_sends;
    rig.set_master_path([this, &rig, attack](const teleop::OperatorOutput* op, std::int64_t now_ns, Input& in) {
      if (handshake_) take_status();
      if (op != nullptr && console_sends_) send_console(op->reading, now_ns);
      if (op != nullptr && attack) attack(*op, now_ns);
      while (teleop::wait_readable(rx_->fd(), 0)) rx_->poll(static_cast<double>(now_ns) * 1e-9);
      if (handshake_ && cycle_++ % 10 == 0 && rx_->has_status_peer()) {
        rx_->send_status(rig.out().status, static_cast<std::uint64_t>(now_ns));
      }
      in.master = rx_->latest();
      in.master_fresh = in.master.has_value() && (!have_seq_ || in.master->sequence != last_seq_);
      if (in.master) {
        last_seq_ = in.master->sequence;
        have_seq_ = true;
      }
    });
  }

  /// The console: numbers, signs and sends one reading; a datagram `hold_` picks arrives after its
  /// successor (network reordering).
  void send_console(const teleop::MasterReading& r, std::int64_t now_ns) {
    sent_.push_back(console_.encode(r, static_cast<std::uint64_t>(now_ns)));
    const auto seq = static_cast<std::uint32_t>(sent_.size() - 1);
    if (hold_ && hold_(seq)) {
      held_.push_back(seq);
      return;
    }
    send_to_daemon(console_socket_, sent_[seq].data(), sent_[seq].size());
    ++console_sent_;
    newest_ = seq;
    for (std::uint32_t h : held_) {
      send_to_daemon(console_socket_, sent_[h].data(), sent_[h].size());
      ++late_sent_;
    }
    held_.clear();
  }
  /// The attacker sends raw bytes to the daemon's port.
  void attack(const std::uint8_t* d, std::size_t n) {
    send_to_daemon(attacker_, d, n);
    ++attacker_sent_;
  }
  /// laprobd restarted: a new receiver (a new session nonce) on the same port, the same key; the
  /// console goes on as it was (its encoder, socket, status decoder, the old nonce).
  void restart_daemon() {
    const teleop::Endpoint port = rx_->local();
    rx_.reset();  // closes the socket
    teleop::ReceiverConfig c = receiver_config();
    c.bind = port;
    rx_ = std::make_unique<teleop::MasterReceiver>(c, &key_);
    EXPECT_TRUE(rx_->open()) << rx_->error();
    have_seq_ = false;
  }
  void set_console_sends(bool on) { console_sends_ = on; }
  /// The session nonce the console's datagrams carry.
  std::uint64_t console_session() const { return console_.session(); }
  const teleop::StatusDecoder& console_status() const { return status_decoder_; }

  teleop::MasterReceiver& rx() { return *rx_; }
  const teleop::wire::Authenticator& key() const { return key_; }
  /// Every console datagram so far, by sequence number.
  const std::vector<teleop::wire::MasterDatagram>& sent() const { return sent_; }
  std::uint32_t newest() const { return newest_; }
  bool holding() const { return !held_.empty(); }
  std::uint64_t console_sent() const { return console_sent_; }
  std::uint64_t late_sent() const { return late_sent_; }
  std::uint64_t attacker_sent() const { return attacker_sent_; }
  void set_hold(std::function<bool(std::uint32_t)> f) { hold_ = std::move(f); }

 private:
  static teleop::ReceiverConfig receiver_config() {
    teleop::ReceiverConfig c = sim_config().master;  // what laprobd binds, on an ephemeral port
    c.bind.port = 0;
    return c;
  }
  void send_to_daemon(teleop::UdpSocket& s, const std::uint8_t* d, std::size_t n) {
    ASSERT_EQ(s.send_to(d, n, rx_->local()), teleop::NetStatus::kOk) << s.error();
  }
  /// The console's status path (MasterSender::poll_status): verified status gives the nonce.
  void take_status() {
    std::array<std::uint8_t, teleop::wire::kMaxDatagramSize + 1> b{};
    std::size_t n = 0;
    teleop::Endpoint from;
    while (console_socket_.receive(b.data(), b.size(), n, from) == teleop::NetStatus::kOk) {
      teleop::wire::StatusPacket p;
      if (from == rx_->local() && status_decoder_.decode(b.data(), n, p) == DecodeStatus::kOk) {
        console_.set_session(p.session);
      }
    }
  }

  teleop::HmacSha512_256 key_;
  std::unique_ptr<teleop::MasterReceiver> rx_;
  bool handshake_;
  teleop::StatusDecoder status_decoder_;
  bool console_sends_ = true;
  std::uint64_t cycle_ = 0;
  teleop::UdpSocket console_socket_;
  teleop::UdpSocket attacker_;
  teleop::MasterEncoder console_{0, 0, &key_};
  std::vector<teleop::wire::MasterDatagram> sent_;
  std::vector<std::uint32_t> held_;
  std::function<bool(std::uint32_t)> hold_;
  std::uint32_t newest_ = 0;
  std::uint64_t console_sent_ = 0, late_sent_ = 0, attacker_sent_ = 0;
  bool have_seq_ = false;
  std::uint32_t last_seq_ = 0;
};

Eigen::Vector3d tip_meas(const Output& o) {
  return {o.robot_state.tip_pos_meas_m[0], o.robot_state.tip_pos_meas_m[1], o.robot_state.tip_pos_meas_m[2]};
}
Eigen::Vector3d tip_cmd(const Output& o) {
  return {o.robot_state.tip_pos_cmd_m[0], o.robot_state.tip_pos_cmd_m[1], o.robot_state.tip_pos_cmd_m[2]};
}

/// What one run under attack (or the control run) did to the robot.
struct Motion {
  bool ever_following = false;
  double max_tip_meas_travel_m = 0.0;  ///< largest distance of the measured tip from where it started
  double max_arm_cmd_change_rad = 0.0; ///< largest change of a commanded arm joint
  double max_wrist_cmd_change = 0.0;   ///< largest change of the wrist setpoint (rad / m)
};

void track(const Output& o, const Output& start, Motion& m) {
  m.ever_following = m.ever_following || o.state == DaemonState::kFollowing || o.teleop.following;
  m.max_tip_meas_travel_m = std::max(m.max_tip_meas_travel_m, (tip_meas(o) - tip_meas(start)).norm());
  m.max_arm_cmd_change_rad =
      std::max(m.max_arm_cmd_change_rad, (o.arm_q_cmd_rad - start.arm_q_cmd_rad).cwiseAbs().maxCoeff());
  const double dw = std::max({std::abs(o.wrist_cmd.pitch_rad - start.wrist_cmd.pitch_rad),
                              std::abs(o.wrist_cmd.yaw_rad - start.wrist_cmd.yaw_rad),
                              std::abs(o.wrist_cmd.thrust_m - start.wrist_cmd.thrust_m),
                              std::abs(o.wrist_cmd.grip_rad - start.wrist_cmd.grip_rad)});
  m.max_wrist_cmd_change = std::max(m.max_wrist_cmd_change, dw);
}

/// Expected refusals, counted as the datagrams are made.
struct Expected {
  std::uint64_t auth_failed = 0, unauthenticated = 0, format = 0, replayed = 0, out_of_window = 0;
};

/// One datagram of each forgery, made from what a skilled attacker would send (the operator's own
/// reading, which the control run shows moves the robot), numbered ahead as a console would.
void forge(SignedMasterLink& link, teleop::MasterEncoder& signer, teleop::MasterEncoder& other_key,
           teleop::MasterEncoder& unsigned_enc, const teleop::MasterReading& r, std::uint64_t t_ns, std::mt19937_64& rng,
           Expected& ex) {
  namespace wire = teleop::wire;
  // Random tag.
  wire::MasterDatagram d = signer.encode(r, t_ns);
  for (std::size_t i = 0; i < wire::kMacSize; ++i) d[wire::offset::kMasterMac + i] = static_cast<std::uint8_t>(rng());
  link.attack(d.data(), d.size());
  ++ex.auth_failed;
  // A valid datagram (as captured) with one bit flipped anywhere.
  d = signer.encode(r, t_ns);
  const std::size_t byte = static_cast<std::size_t>(rng() % d.size());
  d[byte] = static_cast<std::uint8_t>(d[byte] ^ (1u << (rng() % 8)));
  link.attack(d.data(), d.size());
  if (byte == wire::offset::kAuthKind) ++ex.unauthenticated;
  else if (byte < wire::offset::kSequence) ++ex.format;  // magic, version, payload size
  else ++ex.auth_failed;
  // Another key.
  const wire::MasterDatagram& w = other_key.encode(r, t_ns);
  link.attack(w.data(), w.size());
  ++ex.auth_failed;
  // Unsigned.
  const wire::MasterDatagram& u = unsigned_enc.encode(r, t_ns);
  link.attack(u.data(), u.size());
  ++ex.unauthenticated;
  // Claims HMAC, zero tag.
  d = signer.encode(r, t_ns);
  std::memset(d.data() + wire::offset::kMasterMac, 0, wire::kMacSize);
  link.attack(d.data(), d.size());
  ++ex.auth_failed;
  // A genuine tag on altered content: the gripper and the position changed.
  wire::MasterPacket p;
  p.header.sequence = signer.next_sequence();
  p.header.timestamp_ns = t_ns;
  p.reading = r;
  wire::MasterDatagram genuine{}, altered{};
  wire::encode_master(p, &link.key(), genuine);
  p.reading.p_master_handle_m.x() += 0.02;
  p.reading.gripper_rad = 1.0;
  wire::encode_master(p, &link.key(), altered);
  std::memcpy(altered.data() + wire::offset::kMasterMac, genuine.data() + wire::offset::kMasterMac, wire::kMacSize);
  link.attack(altered.data(), altered.size());
  ++ex.auth_failed;
}

void expect_link_stats(const teleop::MasterReceiver& rx, const Expected& ex, std::uint64_t accepted,
                       std::uint64_t out_of_order) {
  lcmt_link_stats ls{};
  fill_master_link_stats(rx.decoder_state(), rx.auth_kind(), ls);
  EXPECT_EQ(ls.master_auth, static_cast<std::int8_t>(teleop::wire::AuthKind::kHmacSha512_256));
  EXPECT_EQ(ls.master_accepted, static_cast<std::int64_t>(accepted));
  EXPECT_EQ(ls.master_reject_auth_failed, static_cast<std::int64_t>(ex.auth_failed));
  EXPECT_EQ(ls.master_reject_unauthenticated, static_cast<std::int64_t>(ex.unauthenticated));
  EXPECT_EQ(ls.master_reject_format, static_cast<std::int64_t>(ex.format));
  EXPECT_EQ(ls.master_reject_replayed, static_cast<std::int64_t>(ex.replayed));
  EXPECT_EQ(ls.master_reject_out_of_window, static_cast<std::int64_t>(ex.out_of_window));
  EXPECT_EQ(ls.master_reject_out_of_order, static_cast<std::int64_t>(out_of_order));
  EXPECT_EQ(ls.master_reject_sequence, 0);
  EXPECT_EQ(ls.master_reject_source, 0);
  EXPECT_EQ(ls.master_reject_session, 0);
  EXPECT_EQ(ls.master_rejects, static_cast<std::int64_t>(ex.auth_failed + ex.unauthenticated + ex.format + ex.replayed +
                                                          ex.out_of_window + out_of_order));
  EXPECT_EQ(ls.master_rx, ls.master_accepted + ls.master_rejects);
}

constexpr int kAttackMs = 8000;  // after bring-up: the default script aligns and starts pivoting

/// Brings the robot up, starts the operator, and runs kAttackMs with the master link as given.
/// forged = true: only the attacker sends (the operator's readings, forged); false: the control
/// run, the same readings correctly signed by the console.
Motion run_forgery(bool forged, Expected& ex, std::uint64_t& forged_sent, std::uint64_t& accepted) {
  Rig rig;
  SignedMasterLink link(seeded_key(1));
  EXPECT_TRUE(rig.bring_up()) << to_string(rig.core().state());
  const Output start = rig.out();
  const teleop::HmacSha512_256 other(seeded_key(2));
  // The attacker knows the session nonce (it is no secret: every status carries it).
  teleop::MasterEncoder signer(0, 0, &link.key(), link.rx().session()), other_key(0, 0, &other, link.rx().session()),
      unsigned_enc(0, 0, nullptr, link.rx().session());
  std::mt19937_64 rng(42);
  link.install(
      rig,
      forged ? SignedMasterLink::Attack([&](const teleop::OperatorOutput& op, std::int64_t now_ns) {
        forge(link, signer, other_key, unsigned_enc, op.reading, static_cast<std::uint64_t>(now_ns), rng, ex);
      })
             : SignedMasterLink::Attack(),
      !forged);
  rig.start_operator(1);
  Motion m;
  for (int k = 0; k < kAttackMs; ++k) {
    const Output& o = rig.cycle();
    EXPECT_NE(o.state, DaemonState::kFault) << to_string(o.fault);
    if (forged) {
      EXPECT_EQ(o.state, DaemonState::kReady) << "cycle " << k;
      EXPECT_FALSE(o.teleop.following);
    }
    track(o, start, m);
  }
  forged_sent = link.attacker_sent();
  accepted = link.rx().decoder_state().accepted();
  if (forged) expect_link_stats(link.rx(), ex, 0, 0);
  return m;
}

TEST(DaemonSecurity, ForgedMasterDatagramsNeverMoveTheRobotWhileTheSameContentSignedDoes) {
  // Control: the operator's readings, correctly signed: the robot follows and moves.
  Expected none;
  std::uint64_t sent = 0, accepted = 0;
  const Motion control = run_forgery(false, none, sent, accepted);
  EXPECT_TRUE(control.ever_following);
  EXPECT_GT(control.max_tip_meas_travel_m, 5e-3);
  EXPECT_GT(control.max_arm_cmd_change_rad, 1e-3);
  EXPECT_EQ(accepted, static_cast<std::uint64_t>(kAttackMs));

  // Attack: the same readings as random tags, bit flips, another key, unsigned, zero tags, genuine
  // tags on altered content; six per millisecond for 8 s.
  Expected ex;
  const Motion attack = run_forgery(true, ex, sent, accepted);
  EXPECT_EQ(sent, 6u * kAttackMs);
  EXPECT_EQ(accepted, 0u);
  EXPECT_FALSE(attack.ever_following);
  EXPECT_EQ(attack.max_arm_cmd_change_rad, 0.0);
  EXPECT_EQ(attack.max_wrist_cmd_change, 0.0);
  // Commands bit for bit unchanged; the measured tip only settles (the simulated servos after
  // bring-up: 3 um), against 19 mm in the control run.
  EXPECT_LT(attack.max_tip_meas_travel_m, 0.02e-3);
  std::printf("[ figures  ] forged master datagrams into the daemon: %llu tried, %llu accepted (auth failed %llu, "
              "unauthenticated %llu, format %llu); measured tip travel %.3g mm (control run: %.1f mm)\n",
              static_cast<unsigned long long>(sent), static_cast<unsigned long long>(accepted),
              static_cast<unsigned long long>(ex.auth_failed), static_cast<unsigned long long>(ex.unauthenticated),
              static_cast<unsigned long long>(ex.format), attack.max_tip_meas_travel_m * 1e3,
              control.max_tip_meas_travel_m * 1e3);
}

TEST(DaemonSecurity, ReplayedMasterDatagramsNeverMoveAFollowingRobot) {
  // The operator aligns, pivots 10 deg about the trocar, then holds still for 5 s while every
  // millisecond the attacker replays the newest datagram, one inside the replay window and one of
  // the pivot or before it (the tool 17 mm away); the network delays every 100th datagram past its
  // successor.
  Rig rig;
  SignedMasterLink link(seeded_key(3));
  ASSERT_TRUE(rig.bring_up()) << to_string(rig.core().state());
  link.set_hold([](std::uint32_t seq) { return seq % 100 == 50; });
  std::mt19937_64 rng(7);
  Expected ex;
  bool attacking = false;
  link.install(
      rig,
      [&](const teleop::OperatorOutput&, std::int64_t) {
        if (!attacking || link.holding()) return;  // (a held datagram has not arrived: not seen yet)
        const std::uint32_t n = link.newest();
        auto replay = [&](std::uint32_t seq) {
          link.attack(link.sent()[seq].data(), link.sent()[seq].size());
          if (n - seq >= teleop::kSequenceWindowSize) ++ex.out_of_window;
          else ++ex.replayed;  // every sequence inside the window has arrived
        };
        replay(n);
        replay(n - 1 - static_cast<std::uint32_t>(rng() % 63));
        replay(static_cast<std::uint32_t>(rng() % (n - 2000)));  // the pivot and before
      },
      true);
  const double deg = 3.14159265358979323846 / 180.0;
  teleop::Script script = {teleop::Segment::presence(true), teleop::Segment::hold(0.5, "settle"),
                           teleop::Segment::align_to_tool(6.0), teleop::Segment::hold(0.5, "steady"),
                           teleop::Segment::pivot(Eigen::Vector3d::UnitX(), 10.0 * deg, 1.5),
                           teleop::Segment::hold(5.5, "hold still"), teleop::Segment::presence(false)};
  rig.start_operator(2, script);
  Eigen::Vector3d before_pivot = Eigen::Vector3d::Zero();
  Output hold_start;
  bool in_hold = false;
  double max_meas = 0.0, max_cmd = 0.0;
  int attack_cycles = 0;
  for (int k = 0; k < 30000 && !rig.op()->finished(); ++k) {
    const Output& o = rig.cycle();
    ASSERT_NE(o.state, DaemonState::kFault) << to_string(o.fault);
    const std::string seg = rig.op_out().segment_label;
    if (seg == "steady") before_pivot = tip_meas(o);
    if (seg == "hold still") {
      if (!in_hold) {
        in_hold = true;
        rig.run_ms(300);  // the pivot's last millimetres through the tremor filter
        hold_start = rig.out();
        attacking = true;
        continue;
      }
      ++attack_cycles;
      EXPECT_EQ(o.state, DaemonState::kFollowing) << "cycle " << k;
      max_meas = std::max(max_meas, (tip_meas(o) - tip_meas(hold_start)).norm());
      max_cmd = std::max(max_cmd, (tip_cmd(o) - tip_cmd(hold_start)).norm());
    } else if (in_hold) {
      attacking = false;
    }
  }
  ASSERT_TRUE(in_hold);
  EXPECT_GT(attack_cycles, 4500);
  EXPECT_GT((tip_meas(hold_start) - before_pivot).norm(), 10e-3) << "the replayed poses are far from the hold";
  EXPECT_LT(max_cmd, 0.3e-3);   // tremor only (filtered): the replays moved nothing
  EXPECT_LT(max_meas, 0.3e-3);
  const teleop::DecoderState& st = link.rx().decoder_state();
  EXPECT_EQ(st.accepted(), link.console_sent());
  EXPECT_EQ(st.count(DecodeStatus::kOutOfOrder), link.late_sent());
  EXPECT_GT(link.late_sent(), 50u);
  EXPECT_EQ(link.attacker_sent(), ex.replayed + ex.out_of_window);
  EXPECT_GT(link.attacker_sent(), 13000u);
  expect_link_stats(link.rx(), ex, link.console_sent(), link.late_sent());
  std::printf("[ figures  ] replayed master datagrams into the following daemon: %llu tried, %lld accepted (replayed "
              "%llu, out of window %llu); %llu reordered datagrams passed the window once (out of order); tip moved "
              "%.3f mm while held (replayed poses %.1f mm away)\n",
              static_cast<unsigned long long>(link.attacker_sent()),
              static_cast<long long>(st.accepted()) - static_cast<long long>(link.console_sent()),
              static_cast<unsigned long long>(st.count(DecodeStatus::kReplayed)),
              static_cast<unsigned long long>(st.count(DecodeStatus::kOutOfWindow)),
              static_cast<unsigned long long>(st.count(DecodeStatus::kOutOfOrder)), max_meas * 1e3,
              (tip_meas(hold_start) - before_pivot).norm() * 1e3);
}

TEST(DaemonSecurity, ARestartedDaemonRefusesTheLastSessionsDatagramsAndTheConsoleResyncs) {
  // Session 1: the console starts without the session nonce, learns it from laprobd's status and
  // the operator aligns and pivots: the robot follows and moves. Every datagram is recorded.
  // laprobd restarts (a new receiver on the same port, the same key: a new nonce; the same clock).
  // Session 2: the console is silent and an attacker replays the whole recording of session 1 into
  // the fresh receiver, whose replay window is empty: all refused as wrong session, nothing moves.
  // Then the console speaks again with the old nonce: refused, answered with a status, it takes
  // the new nonce and the operator aligns and pivots again: the robot follows and moves.
  Rig rig;
  SignedMasterLink link(seeded_key(5), /*handshake=*/true);
  ASSERT_TRUE(rig.bring_up()) << to_string(rig.core().state());
  bool replaying = false;
  std::vector<teleop::wire::MasterDatagram> recording;
  std::size_t next_replay = 0;
  link.install(
      rig,
      [&](const teleop::OperatorOutput&, std::int64_t) {
        if (!replaying) return;
        for (int i = 0; i < 3; ++i) {  // three per millisecond, in the recorded order, over and over
          const teleop::wire::MasterDatagram& d = recording[next_replay++ % recording.size()];
          link.attack(d.data(), d.size());
        }
      },
      true);
  const double deg = 3.14159265358979323846 / 180.0;
  const teleop::Script follow = {teleop::Segment::presence(true), teleop::Segment::hold(0.5, "settle"),
                                 teleop::Segment::align_to_tool(6.0), teleop::Segment::hold(0.5, "steady"),
                                 teleop::Segment::pivot(Eigen::Vector3d::UnitX(), 10.0 * deg, 1.5),
                                 teleop::Segment::hold(1.0, "hold")};
  auto run_session = [&](std::uint64_t seed, Motion& m) {
    const Output start = rig.out();
    rig.start_operator(seed, follow);
    for (int k = 0; k < 20000 && !rig.op()->finished(); ++k) {
      const Output& o = rig.cycle();
      ASSERT_NE(o.state, DaemonState::kFault) << to_string(o.fault);
      track(o, start, m);
    }
  };

  Motion first;
  run_session(1, first);
  EXPECT_TRUE(first.ever_following);
  EXPECT_GT(first.max_tip_meas_travel_m, 5e-3);
  const std::uint64_t session1 = link.rx().session();
  EXPECT_EQ(link.console_session(), session1);
  const teleop::DecoderState st1 = link.rx().decoder_state();
  // Start-up: only the datagrams before the first status (10 ms at most) carried no nonce.
  EXPECT_GE(st1.count(DecodeStatus::kWrongSession), 1u);
  EXPECT_LE(st1.count(DecodeStatus::kWrongSession), 10u);
  EXPECT_EQ(st1.accepted(), link.console_sent() - st1.count(DecodeStatus::kWrongSession));
  EXPECT_EQ(st1.dropped(), st1.count(DecodeStatus::kWrongSession));
  recording = link.sent();
  ASSERT_GT(recording.size(), 3000u);

  // The restart.
  rig.kill_core();
  link.restart_daemon();
  rig.restart_core(sim_config());
  EXPECT_NE(link.rx().session(), session1);
  EXPECT_NE(link.rx().session(), teleop::wire::kNoSession);
  link.set_console_sends(false);
  replaying = true;
  ASSERT_TRUE(rig.bring_up()) << to_string(rig.core().state());
  rig.start_operator(2, {teleop::Segment::presence(true), teleop::Segment::hold(4.0, "replays")});
  const Output before = rig.out();
  Motion replayed;
  for (int k = 0; k < 4000; ++k) {
    const Output& o = rig.cycle();
    ASSERT_NE(o.state, DaemonState::kFault) << to_string(o.fault);
    EXPECT_EQ(o.state, DaemonState::kReady) << "cycle " << k;
    track(o, before, replayed);
  }
  replaying = false;
  const teleop::DecoderState& st2 = link.rx().decoder_state();
  EXPECT_GE(link.attacker_sent(), recording.size());
  EXPECT_EQ(st2.accepted(), 0u);
  EXPECT_EQ(st2.count(DecodeStatus::kWrongSession), link.attacker_sent());
  EXPECT_EQ(st2.dropped(), link.attacker_sent());
  EXPECT_FALSE(link.rx().latest().has_value());
  EXPECT_FALSE(replayed.ever_following);
  EXPECT_EQ(replayed.max_arm_cmd_change_rad, 0.0);
  EXPECT_EQ(replayed.max_wrist_cmd_change, 0.0);
  {
    lcmt_link_stats ls{};
    fill_master_link_stats(st2, link.rx().auth_kind(), ls);
    EXPECT_EQ(ls.master_reject_session, static_cast<std::int64_t>(link.attacker_sent()));
    EXPECT_EQ(ls.master_rejects, ls.master_reject_session);
    EXPECT_EQ(ls.master_reject_format, 0);
  }
  EXPECT_EQ(link.console_session(), session1) << "the console heard nothing of the new session yet";

  // The console again: it follows the restarted daemon to its new nonce, the robot moves again.
  link.set_console_sends(true);
  const std::uint64_t refused_before = st2.count(DecodeStatus::kWrongSession);
  const std::uint64_t console_before = link.console_sent();
  Motion second;
  run_session(3, second);
  EXPECT_EQ(link.console_session(), link.rx().session());
  EXPECT_TRUE(second.ever_following);
  EXPECT_GT(second.max_tip_meas_travel_m, 5e-3);
  const std::uint64_t resync_refused = link.rx().decoder_state().count(DecodeStatus::kWrongSession) - refused_before;
  EXPECT_GE(resync_refused, 1u);
  EXPECT_LE(resync_refused, 10u);
  EXPECT_EQ(link.rx().decoder_state().accepted(), link.console_sent() - console_before - resync_refused);
  std::printf("[ figures  ] daemon restart: %zu datagrams recorded in session 1 replayed %llu times into session 2: "
              "0 accepted (wrong session %llu); the console resynced after %llu refused datagrams; tip moved %.1f mm "
              "(session 1) and %.1f mm (after the resync)\n",
              recording.size(), static_cast<unsigned long long>(link.attacker_sent()),
              static_cast<unsigned long long>(refused_before), static_cast<unsigned long long>(resync_refused), first.max_tip_meas_travel_m * 1e3,
              second.max_tip_meas_travel_m * 1e3);
}

TEST(DaemonSecurity, AConsoleWithoutTheSessionNonceNeverMovesTheRobot) {
  // The console's datagrams, correctly signed, but it never hears the daemon's status (no nonce):
  // the operator's whole alignment and pivot for 8 s, every datagram refused as wrong session.
  Rig rig;
  SignedMasterLink link(seeded_key(6), /*handshake=*/true);
  ASSERT_TRUE(rig.bring_up()) << to_string(rig.core().state());
  // No status reaches the console (none is sent; the receiver would answer hello_peer()).
  teleop::MasterReceiver& rx = link.rx();
  rig.set_master_path([&](const teleop::OperatorOutput* op, std::int64_t now_ns, Input& in) {
    if (op != nullptr) link.send_console(op->reading, now_ns);
    while (teleop::wait_readable(rx.fd(), 0)) rx.poll(static_cast<double>(now_ns) * 1e-9);
    in.master = rx.latest();
    in.master_fresh = in.master.has_value();
  });
  const Output start = rig.out();
  rig.start_operator(1);
  Motion m;
  for (int k = 0; k < kAttackMs; ++k) {
    const Output& o = rig.cycle();
    ASSERT_NE(o.state, DaemonState::kFault) << to_string(o.fault);
    EXPECT_EQ(o.state, DaemonState::kReady) << "cycle " << k;
    track(o, start, m);
  }
  EXPECT_EQ(link.console_session(), teleop::wire::kNoSession);
  EXPECT_EQ(link.console_sent(), static_cast<std::uint64_t>(kAttackMs));
  EXPECT_EQ(rx.decoder_state().accepted(), 0u);
  EXPECT_EQ(rx.decoder_state().count(DecodeStatus::kWrongSession), link.console_sent());
  EXPECT_FALSE(rx.latest().has_value());
  EXPECT_TRUE(rx.hello_peer().has_value());
  EXPECT_FALSE(m.ever_following);
  EXPECT_EQ(m.max_arm_cmd_change_rad, 0.0);
  EXPECT_EQ(m.max_wrist_cmd_change, 0.0);
}

TEST(DaemonSecurity, TheWristWatchdogIsWrittenWhileTheNodeIsDisabledAndAcknowledged) {
  Rig rig;
  ASSERT_TRUE(rig.bring_up());
  const wrist_link::LinkStats& ls = rig.core().wrist_link().stats();
  EXPECT_EQ(ls.param_writes_sent, 1u);
  EXPECT_TRUE(rig.has_event("param-response write WatchdogTimeout: Ok (value 0.2)"));
  EXPECT_FALSE(rig.has_event("NotDisabled"));
}

// --- configuration -----------------------------------------------------------------------------

Config load(const std::string& text) { return load_config_string(text, "sec.yaml"); }

void expect_error(const std::string& text, const std::string& key, int line) {
  try {
    load(text);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const config::Error& e) {
    EXPECT_EQ(e.file(), "sec.yaml");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(e.key_path().find(key), std::string::npos) << e.key_path();
  }
}

TEST(DaemonSecurityConfig, AuthenticationIsOnByDefaultAndInTheShippedFiles) {
  const Config d = load("{}");
  EXPECT_EQ(d.master.auth.kind, teleop::wire::AuthKind::kHmacSha512_256);
  EXPECT_TRUE(d.master.auth.key_file.empty());
  EXPECT_EQ(d.master.bind, (teleop::Endpoint{kLoopback, teleop::kDefaultMasterPort}));
  EXPECT_EQ(sim_config().master.auth.kind, teleop::wire::AuthKind::kHmacSha512_256);
  const Config hw = load_config(source_path("config/real-hardware.yaml"));
  EXPECT_EQ(hw.master.auth.kind, teleop::wire::AuthKind::kHmacSha512_256);
  EXPECT_EQ(hw.master.auth.key_file, "/etc/laprob/master.key");
}

TEST(DaemonSecurityConfig, TheNewKeysAreCheckedAndNamedInErrors) {
  EXPECT_EQ(load("master:\n  authentication: none\n").master.auth.kind, teleop::wire::AuthKind::kNone);
  const Config hmac = load("master:\n  authentication: hmac-sha512-256\n  key_file: /k/master.key\n");
  EXPECT_EQ(hmac.master.auth.key_file, "/k/master.key");
  // Another address than loopback only with authentication; the wildcard never.
  EXPECT_EQ(load("master:\n  bind: 10.1.2.3:47110\n  key_file: /k\n").master.bind.address, 0x0A010203u);
  expect_error("master:\n  authentication: none\n  bind: 10.1.2.3:47110\n", "master.bind", 3);
  expect_error("master:\n  bind: 0.0.0.0:47110\n  key_file: /k\n", "master.bind", 2);
  expect_error("master:\n  authentication: hmac\n", "master.authentication", 2);
  expect_error("master:\n  authentication: none\n  key_file: /k\n", "master.key_file", 3);
  expect_error("master:\n  key_file: \"\"\n", "master.key_file", 2);
  expect_error("master:\n  key_fil: /k\n", "master.key_fil", 2);
}

TEST(DaemonSecurityConfig, ARelativeKeyFileIsTheConfigurationFilesNeighbour) {
  TempDir dir;
  const std::string conf = dir.write("conf/robot.yaml", "master:\n  key_file: keys/master.key\n");
  EXPECT_EQ(load_config(conf).master.auth.key_file, (dir.path() / "conf" / "keys" / "master.key").string());
  const std::string abs = dir.write("conf/abs.yaml", "master:\n  key_file: /etc/laprob/m.key\n");
  EXPECT_EQ(load_config(abs).master.auth.key_file, "/etc/laprob/m.key");
}

// --- laprobd start-up ---------------------------------------------------------------------------

/// Runs laprobd with `args` (its output to a file) to its end; exit status and output.
std::pair<int, std::string> run_laprobd(const TempDir& dir, std::vector<std::string> args) {
  args.insert(args.begin(), LAPROBD_EXE);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string out = (dir.path() / "laprobd.out").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return {-2, "spawn failed"};
  int status = 0;
  waitpid(pid, &status, 0);
  std::ifstream f(out);
  std::stringstream ss;
  ss << f.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

/// A free UDP port on 127.0.0.1 (bound and released).
int free_port() {
  teleop::UdpSocket s;
  EXPECT_TRUE(s.open(teleop::Endpoint{kLoopback, 0}));
  return s.local().port;
}

TEST(DaemonSecurityStart, LaprobdRefusesAKeyFileOthersMayReadAndAMissingKey) {
  TempDir dir;
  const std::string key = dir.write("master.key", std::string(32, 'k'), 0644);
  const std::string conf = dir.write("robot.yaml", "master:\n  key_file: master.key\n");
  auto [rc, out] = run_laprobd(dir, {"--config", conf, "--no-realtime", "--duration-s", "0.01"});
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find(key + " has mode 0644"), std::string::npos) << out;
  EXPECT_NE(out.find("chmod 600"), std::string::npos) << out;
  // The same through --master-key-file.
  std::tie(rc, out) = run_laprobd(dir, {"--config", dir.write("plain.yaml", "{}\n"), "--master-key-file", key,
                                        "--no-realtime", "--duration-s", "0.01"});
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("mode 0644"), std::string::npos) << out;
  // No key at all (authentication is on by default).
  std::tie(rc, out) = run_laprobd(dir, {"--config", dir.write("nokey.yaml", "{}\n"), "--no-realtime", "--duration-s", "0.01"});
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("master.key_file"), std::string::npos) << out;
  EXPECT_NE(out.find("laprob_keygen"), std::string::npos) << out;
  // A key with the wrong size, and one that does not exist.
  std::tie(rc, out) = run_laprobd(dir, {"--config", conf, "--master-key-file", dir.write("short.key", "abc"),
                                        "--no-realtime", "--duration-s", "0.01"});
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("3 bytes"), std::string::npos) << out;
  std::tie(rc, out) = run_laprobd(dir, {"--config", conf, "--master-key-file", (dir.path() / "none.key").string(),
                                        "--no-realtime", "--duration-s", "0.01"});
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("none.key: No such file"), std::string::npos) << out;
  // --master-key-file with authentication none is a contradiction.
  std::tie(rc, out) = run_laprobd(dir, {"--config", dir.write("off.yaml", "master:\n  authentication: none\n"),
                                        "--master-key-file", key, "--no-realtime", "--duration-s", "0.01"});
  EXPECT_EQ(rc, 2) << out;
}

TEST(DaemonSecurityStart, LaprobdWarnsAtStartWhenAuthenticationIsOff) {
  TempDir dir;
  ::setenv("LAPROB_CAN_LOCAL_DIR", (dir.path() / "can").c_str(), 1);
  fs::create_directories(dir.path() / "can");
  const std::string conf = dir.write("off.yaml", "master:\n  authentication: none\n");
  auto [rc, out] = run_laprobd(dir, {"--config", conf, "--no-realtime", "--duration-s", "0.05", "--can",
                                     "local:sec-" + std::to_string(::getpid()), "--arm-port",
                                     std::to_string(free_port()), "--master-port", std::to_string(free_port()),
                                     "--lcm-url", "file://" + (dir.path() / "run.lcmlog").string() + "?mode=w"});
  ::unsetenv("LAPROB_CAN_LOCAL_DIR");
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("[warning] master link authentication is OFF (master.authentication: none in " + conf),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("master link (none): 0 datagrams"), std::string::npos) << out;
  // With a key: no warning; the start line names the authentication.
  std::string msg;
  const std::string key = (dir.path() / "master.key").string();
  ASSERT_EQ(teleop::create_key_file(key, msg), teleop::KeyFileError::kOk) << msg;
  ::setenv("LAPROB_CAN_LOCAL_DIR", (dir.path() / "can").c_str(), 1);
  std::tie(rc, out) = run_laprobd(dir, {"--config", dir.write("on.yaml", "{}\n"), "--master-key-file", key,
                                        "--no-realtime", "--duration-s", "0.05", "--can",
                                        "local:sec2-" + std::to_string(::getpid()), "--arm-port",
                                        std::to_string(free_port()), "--master-port", std::to_string(free_port()),
                                        "--lcm-url", "file://" + (dir.path() / "run2.lcmlog").string() + "?mode=w"});
  ::unsetenv("LAPROB_CAN_LOCAL_DIR");
  EXPECT_EQ(rc, 0) << out;
  EXPECT_EQ(out.find("authentication is OFF"), std::string::npos) << out;
  EXPECT_NE(out.find("(hmac-sha512-256, key " + key + ")"), std::string::npos) << out;
}

}  // namespace
}  // namespace laprob::daemon::test
