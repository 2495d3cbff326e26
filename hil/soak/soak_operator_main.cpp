/// laprob_soak_operator: the scripted operator of the soak run (hil/soak/README.md). It takes the
/// command line of laprob_scripted_operator (scripts/run-sim starts it in its place) and
///  - repeats the default surgical script for the whole --duration-s (cycle k with seed + k; the
///    master link's sequence runs on across the cycles, one sender),
///  - carries out the master-link faults of a schedule file (--schedule FILE, or the environment's
///    LAPROB_SOAK_SCHEDULE), one per line "T_S KIND N" with T_S seconds from its start:
///      forge N    N datagrams with a corrupted MAC (the next sequence numbers, never valid)
///      replay N   N byte-exact copies of datagrams it sent 8..40 cycles earlier (inside the
///                 daemon's 64-wide replay window: each must count as replayed)
///      dropout MS no datagram for MS milliseconds (the master link drops out), begun only while
///                 the daemon reports following and the script pivots, inserts or holds steady
///                 (deferred up to 40 s, else skipped)
///    and prints for each one line
///      soak-inject kind=K n=N wall=T [last_sent_wall=T resumed_wall=T]   (wall: s since the epoch)
///    or "soak-skip kind=K reason=...".
/// Exit status as laprob_scripted_operator: 0 when the run ended, 2 bad arguments, 1 socket error.

#include <arpa/inet.h>
#include <fmt/core.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "laprob/teleop/auth.hpp"
#include "laprob/teleop/master_link.hpp"
#include "laprob/teleop/scripted_operator.hpp"

namespace {

using namespace laprob::teleop;

struct Action {
  double t_s = 0.0;
  std::string kind;
  long n = 0;
  bool done = false;
};

struct Options {
  Endpoint target{0x7f000001u, kDefaultMasterPort};
  Endpoint bind{0x7f000001u, 0};
  std::uint64_t seed = 1;
  double duration_s = 0.0;
  double rate_hz = 1000.0;
  std::uint32_t device_id = 0;
  std::string key_file;
  bool no_auth = false;
  std::string schedule;
};

bool parse_number(const char* text, double& out) {
  char* end = nullptr;
  errno = 0;
  out = std::strtod(text, &end);
  return errno == 0 && end != text && *end == '\0' && std::isfinite(out);
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-auth") {
      o.no_auth = true;
      continue;
    }
    if (a == "--no-feedback" || a == "--quiet") {
      fmt::print(stderr, "laprob_soak_operator: {} is not supported\n", a);
      return false;
    }
    if (i + 1 >= argc) {
      fmt::print(stderr, "missing value for {}\n", a);
      return false;
    }
    const char* v = argv[++i];
    double x = 0.0;
    if (a == "--target" || a == "--bind") {
      if (!parse_endpoint(v, a == "--target" ? o.target : o.bind)) return false;
    } else if (a == "--key-file") {
      o.key_file = v;
    } else if (a == "--schedule") {
      o.schedule = v;
    } else if (a == "--seed" && parse_number(v, x) && x >= 0) {
      o.seed = static_cast<std::uint64_t>(x);
    } else if (a == "--device-id" && parse_number(v, x) && x >= 0) {
      o.device_id = static_cast<std::uint32_t>(x);
    } else if (a == "--duration-s" && parse_number(v, x) && x > 0) {
      o.duration_s = x;
    } else if (a == "--rate-hz" && parse_number(v, x) && x >= 1 && x <= 10000) {
      o.rate_hz = x;
    } else {
      fmt::print(stderr, "bad argument {} {}\n", a, v);
      return false;
    }
  }
  if (o.schedule.empty()) {
    if (const char* s = std::getenv("LAPROB_SOAK_SCHEDULE")) o.schedule = s;
  }
  if (o.no_auth == !o.key_file.empty()) {
    fmt::print(stderr, "give --key-file KEY or --no-auth\n");
    return false;
  }
  return o.duration_s > 0.0 && o.target.port != 0;
}

bool read_schedule(const std::string& path, std::vector<Action>& out) {
  if (path.empty()) return true;
  std::ifstream f(path);
  if (!f) {
    fmt::print(stderr, "laprob_soak_operator: cannot read the schedule {}\n", path);
    return false;
  }
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    Action a;
    if (!(in >> a.t_s >> a.kind >> a.n) || a.n <= 0 ||
        (a.kind != "forge" && a.kind != "replay" && a.kind != "dropout")) {
      fmt::print(stderr, "laprob_soak_operator: bad schedule line '{}'\n", line);
      return false;
    }
    if (a.kind == "replay" && a.n > 32) {
      fmt::print(stderr, "laprob_soak_operator: replay at most 32 at once (inside the replay window)\n");
      return false;
    }
    out.push_back(a);
  }
  return true;
}

std::int64_t clock_ns(clockid_t c) {
  timespec ts{};
  clock_gettime(c, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}
double wall_s() { return static_cast<double>(clock_ns(CLOCK_REALTIME)) * 1e-9; }

void sleep_until_ns(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(t_ns % 1000000000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  std::vector<Action> actions;
  if (!parse(argc, argv, opt) || !read_schedule(opt.schedule, actions)) {
    fmt::print(stderr, "usage: laprob_soak_operator --target A.B.C.D:PORT (--key-file KEY | --no-auth) --duration-s T "
                       "[--seed N] [--rate-hz R] [--bind A:P] [--device-id N] [--schedule FILE]\n");
    return 2;
  }
  sigset_t mask;
  sigemptyset(&mask);
  sigaddset(&mask, SIGINT);
  sigaddset(&mask, SIGTERM);
  sigprocmask(SIG_BLOCK, &mask, nullptr);
  const int signal_fd = signalfd(-1, &mask, SFD_NONBLOCK | SFD_CLOEXEC);

  AuthConfig auth_config;
  auth_config.kind = opt.no_auth ? wire::AuthKind::kNone : wire::AuthKind::kHmacSha512_256;
  auth_config.key_file = opt.key_file;
  std::unique_ptr<wire::Authenticator> auth;
  std::string auth_error;
  if (!make_authenticator(auth_config, auth, auth_error)) {
    fmt::print(stderr, "laprob_soak_operator: {}\n", auth_error);
    return 2;
  }
  SenderConfig sender_config;
  sender_config.target = opt.target;
  sender_config.bind = opt.bind;
  sender_config.device_id = opt.device_id;
  MasterSender sender(sender_config, auth.get());
  if (!sender.open()) {
    fmt::print(stderr, "laprob_soak_operator: {}\n", sender.error());
    return 1;
  }
  // The same datagrams, encoded once more (same key, device, sequence and time stamp: the same
  // bytes), kept for the replays.
  MasterEncoder shadow(opt.device_id, 0, auth.get());
  std::deque<wire::MasterDatagram> sent_copies;
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(opt.target.address);
  to.sin_port = htons(opt.target.port);
  auto send_raw = [&](const wire::MasterDatagram& d) {
    return sendto(sender.fd(), d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) ==
           static_cast<ssize_t>(d.size());
  };

  const Script script = default_script();
  const double cycle_s = nominal_duration_s(script) + 2.0;
  std::uint64_t cycle = 0;
  OperatorConfig config;
  config.seed = opt.seed;
  auto op = std::make_unique<ScriptedOperator>(config, script);
  fmt::print("laprob_soak_operator: {} -> {}, seed {}, {:.1f} s at {:.0f} Hz, the default script repeated every "
             "{:.1f} s, {} scheduled master-link faults\n",
             to_string(sender.local()), to_string(opt.target), opt.seed, opt.duration_s, opt.rate_hz, cycle_s,
             actions.size());
  std::fflush(stdout);

  const double period_s = 1.0 / opt.rate_hz;
  const std::int64_t start_ns = clock_ns(CLOCK_MONOTONIC);
  std::uint64_t sent = 0, send_errors = 0, late = 0;
  std::size_t last_segment = static_cast<std::size_t>(-1);
  bool stopped = false;
  bool following = false;
  double dropout_until_s = -1.0;
  double last_sent_wall = 0.0;
  Action* dropout = nullptr;
  std::uint64_t forged_total = 0, replayed_total = 0, dropouts_total = 0;
  for (std::uint64_t k = 0;; ++k) {
    const double t_s = static_cast<double>(k) * period_s;
    if (t_s > opt.duration_s) break;
    const std::int64_t due_ns = start_ns + static_cast<std::int64_t>(std::llround(t_s * 1e9));
    if (clock_ns(CLOCK_MONOTONIC) > due_ns + 1000000) ++late;
    sleep_until_ns(due_ns);
    if (signal_fd >= 0) {
      signalfd_siginfo info{};
      if (read(signal_fd, &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
        stopped = true;
        break;
      }
    }
    // A new cycle of the script: a new operator (the previous one has left: idle).
    const double t_local = t_s - static_cast<double>(cycle) * cycle_s;
    if (t_local >= cycle_s) {
      ++cycle;
      config.seed = opt.seed + cycle;
      op = std::make_unique<ScriptedOperator>(config, script);
      last_segment = static_cast<std::size_t>(-1);
      fmt::print("  cycle {} at t = {:.2f} s (seed {})\n", cycle, t_s, config.seed);
    }
    const double t_op = t_s - static_cast<double>(cycle) * cycle_s;

    OperatorInput in;
    in.t_s = t_op;
    if (sender.poll_status() > 0 && sender.latest_status()) {
      const wire::StatusPacket& s = *sender.latest_status();
      following = s.following != 0;
      Observation o;
      o.t_s = t_op;
      o.state = static_cast<TeleopState>(s.state);
      o.T_trocar_tool = Eigen::Isometry3d::Identity();
      o.T_trocar_tool.translation() = s.p_trocar_tool_m;
      o.T_trocar_tool.linear() = s.q_trocar_tool.toRotationMatrix();
      o.misalignment_rad = s.misalignment_rad;
      o.misalignment_rotvec_master_rad = s.misalignment_rotvec_master_rad;
      in.observation = o;
    }
    OperatorOutput out;
    op->update(in, out);
    const std::uint64_t now_ns = static_cast<std::uint64_t>(clock_ns(CLOCK_MONOTONIC));

    // The schedule's faults due now (one at a time; a dropout waits for following).
    for (Action& a : actions) {
      if (a.done || a.t_s > t_s || dropout != nullptr) continue;
      if (a.kind == "forge") {
        MasterEncoder forger(opt.device_id, sender.next_sequence(), auth.get(), sender.session());
        const double w = wall_s();
        long n_sent = 0;  // what really left (a full send buffer refuses some)
        for (long i = 0; i < a.n; ++i) {
          wire::MasterDatagram d = forger.encode(out.reading, now_ns);
          d[wire::kMasterDatagramSize - 1 - static_cast<std::size_t>(i % 16)] ^= 0xA5;  // the MAC
          if (send_raw(d)) ++n_sent;
        }
        forged_total += static_cast<std::uint64_t>(n_sent);
        fmt::print("soak-inject kind=forge n={} wall={:.6f} scheduled={}\n", n_sent, w, a.n);
        a.done = true;
      } else if (a.kind == "replay") {
        if (sent_copies.size() < 40) continue;  // not enough sent yet: later
        const double w = wall_s();
        long n_sent = 0;
        for (long i = 0; i < a.n; ++i) {
          if (send_raw(sent_copies[sent_copies.size() - 8 - static_cast<std::size_t>(i)])) ++n_sent;
        }
        replayed_total += static_cast<std::uint64_t>(n_sent);
        fmt::print("soak-inject kind=replay n={} wall={:.6f} scheduled={}\n", n_sent, w, a.n);
        a.done = true;
      } else if (a.kind == "dropout") {
        // Only where the hand barely turns (pivots, insertions, steady): the daemon re-engages
        // after the link's return only while the hand is still aligned, and the scripted operator
        // re-aligns only in its align segment (a dropout in a roll or bend leaves it misaligned for
        // the rest of the cycle, the tool where the link left it).
        const std::string label = out.segment_label;
        const bool calm = label.rfind("pivot", 0) == 0 || label.rfind("insert", 0) == 0 || label == "steady";
        if (following && calm) {
          dropout = &a;
          dropout_until_s = t_s + static_cast<double>(a.n) * 1e-3;
          ++dropouts_total;
        } else if (t_s > a.t_s + 40.0) {
          fmt::print("soak-skip kind=dropout n={} reason=not-following-in-a-pivot-or-insertion-for-40s\n", a.n);
          a.done = true;
        }
      }
      std::fflush(stdout);
    }

    // During a dropout nothing is sent (and nothing encoded: the shadow encoder keeps in step with
    // the sender's numbering, so every kept copy is a datagram the daemon really received).
    const bool link_down = dropout != nullptr && t_s < dropout_until_s;
    if (!link_down) {
      if (dropout != nullptr) {
        fmt::print("soak-inject kind=dropout n={} wall={:.6f} last_sent_wall={:.6f} resumed_wall={:.6f}\n", dropout->n,
                   last_sent_wall, last_sent_wall, wall_s());
        dropout->done = true;
        dropout = nullptr;
        std::fflush(stdout);
      }
      shadow.set_session(sender.session());  // the daemon's session nonce, as the sender's datagram
      const wire::MasterDatagram copy = shadow.encode(out.reading, now_ns);
      if (sender.send(out.reading, now_ns) == NetStatus::kOk) {
        ++sent;
        last_sent_wall = wall_s();
        sent_copies.push_back(copy);
        if (sent_copies.size() > 64) sent_copies.pop_front();
      } else {
        ++send_errors;
        sent_copies.clear();  // a gap: a copy of an unsent number would be no replay
      }
    }
    if (out.segment_index != last_segment) {
      last_segment = out.segment_index;
      fmt::print("  t = {:6.2f} s  segment {:2d}: {}\n", t_s, out.segment_index, out.segment_label);
      std::fflush(stdout);
    }
  }
  fmt::print("laprob_soak_operator: {}; sent {} datagrams, {} send errors, {} late cycles, {} script cycles; "
             "injected forged {}, replayed {}, dropouts {}\n",
             stopped ? "stopped by signal" : "done", sent, send_errors, late, cycle + 1, forged_total, replayed_total,
             dropouts_total);
  if (signal_fd >= 0) close(signal_fd);
  return 0;
}
