/// laprob_scripted_operator: the scripted simulated operator on a real-time clock, sending master
/// datagrams over UDP to the daemon and aligning on the status datagrams the daemon sends back.
///
///   laprob_scripted_operator --target 127.0.0.1:47110 --key-file KEY --seed 1 --duration-s 30
///       [--rate-hz 1000] [--bind 127.0.0.1:0] [--device-id 0] [--no-feedback] [--quiet]
///   laprob_scripted_operator --target ... --no-auth ...   (a daemon with master.authentication: none)
///
/// Master datagrams are signed and status datagrams verified with the key file's key
/// (HMAC-SHA-512-256, see auth.hpp); one of --key-file or --no-auth is required.
/// Exit status: 0 when the run ended (duration reached or SIGINT/SIGTERM), 2 on bad arguments or an
/// unusable key file, 1 on a socket error.

#include <fmt/core.h>
#include <poll.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>

#include "laprob/teleop/auth.hpp"
#include "laprob/teleop/master_link.hpp"
#include "laprob/teleop/scripted_operator.hpp"

namespace {

using namespace laprob::teleop;

struct Options {
  Endpoint target{0x7f000001u, kDefaultMasterPort};
  Endpoint bind{0x7f000001u, 0};
  std::uint64_t seed = 1;
  double duration_s = 0.0;  ///< 0: the script's nominal duration plus 2 s
  double rate_hz = 1000.0;
  std::uint32_t device_id = 0;
  bool feedback = true;
  bool quiet = false;
  std::string key_file;  ///< --key-file
  bool no_auth = false;  ///< --no-auth
};

void usage() {
  fmt::print(stderr,
             "usage: laprob_scripted_operator --target A.B.C.D:PORT (--key-file KEY | --no-auth) [--seed N]\n"
             "                                [--duration-s T] [--rate-hz R] [--bind A.B.C.D:PORT] [--device-id N]\n"
             "                                [--no-feedback] [--quiet]\n");
}

bool parse_number(const char* text, double& out) {
  char* end = nullptr;
  errno = 0;
  out = std::strtod(text, &end);
  return errno == 0 && end != text && *end == '\0' && std::isfinite(out);
}

bool parse_unsigned(const char* text, std::uint64_t& out) {
  char* end = nullptr;
  errno = 0;
  out = std::strtoull(text, &end, 10);
  return errno == 0 && end != text && *end == '\0' && text[0] != '-';
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--no-feedback") {
      o.feedback = false;
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (a == "--no-auth") {
      o.no_auth = true;
    } else if (a == "--help" || a == "-h") {
      return false;
    } else if (!has_value) {
      fmt::print(stderr, "missing value for {}\n", a);
      return false;
    } else if (a == "--target" || a == "--bind") {
      Endpoint e;
      if (!parse_endpoint(argv[++i], e)) {
        fmt::print(stderr, "{}: not an IPv4 address:port: {}\n", a, argv[i]);
        return false;
      }
      (a == "--target" ? o.target : o.bind) = e;
    } else if (a == "--key-file") {
      o.key_file = argv[++i];
    } else if (a == "--seed") {
      if (!parse_unsigned(argv[++i], o.seed)) return false;
    } else if (a == "--device-id") {
      std::uint64_t v = 0;
      if (!parse_unsigned(argv[++i], v) || v > 0xFFFFFFFFu) return false;
      o.device_id = static_cast<std::uint32_t>(v);
    } else if (a == "--duration-s") {
      if (!parse_number(argv[++i], o.duration_s) || o.duration_s < 0.0) return false;
    } else if (a == "--rate-hz") {
      if (!parse_number(argv[++i], o.rate_hz) || o.rate_hz < 1.0 || o.rate_hz > 10000.0) return false;
    } else {
      fmt::print(stderr, "unknown argument {}\n", a);
      return false;
    }
  }
  if (o.target.port == 0) {
    fmt::print(stderr, "--target needs a port\n");
    return false;
  }
  if (o.no_auth == !o.key_file.empty()) {
    fmt::print(stderr, "give --key-file KEY (the daemon's master.key_file) or, for a daemon with "
                       "master.authentication: none, --no-auth\n");
    return false;
  }
  return true;
}

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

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
  if (!parse(argc, argv, opt)) {
    usage();
    return 2;
  }
  // SIGINT / SIGTERM end the run cleanly, read from a signalfd (no global flag).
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
    fmt::print(stderr, "laprob_scripted_operator: {}\n", auth_error);
    return 2;
  }
  SenderConfig sender_config;
  sender_config.target = opt.target;
  sender_config.bind = opt.bind;
  sender_config.device_id = opt.device_id;
  MasterSender sender(sender_config, auth.get());
  if (!sender.open()) {
    fmt::print(stderr, "laprob_scripted_operator: {}\n", sender.error());
    return 1;
  }

  OperatorConfig config;
  config.seed = opt.seed;
  const Script script = default_script();
  ScriptedOperator op(config, script);
  const double duration_s = opt.duration_s > 0.0 ? opt.duration_s : nominal_duration_s(script) + 2.0;
  if (!opt.quiet) {
    fmt::print("laprob_scripted_operator: {} -> {}, seed {}, {:.1f} s at {:.0f} Hz (script ~{:.1f} s), feedback {}, "
               "authentication {}\n",
               to_string(sender.local()), to_string(opt.target), opt.seed, duration_s, opt.rate_hz,
               nominal_duration_s(script), opt.feedback ? "on" : "off", auth_kind_name(auth_config.kind));
  }

  const double period_s = 1.0 / opt.rate_hz;
  const std::int64_t start_ns = monotonic_ns();
  std::uint64_t sent = 0, send_errors = 0, late = 0;
  std::size_t last_segment = static_cast<std::size_t>(-1);
  bool stopped = false;
  for (std::uint64_t k = 0;; ++k) {
    const double t_s = static_cast<double>(k) * period_s;
    if (t_s > duration_s) break;
    const std::int64_t due_ns = start_ns + static_cast<std::int64_t>(std::llround(t_s * 1e9));
    if (monotonic_ns() > due_ns + 1000000) ++late;  // more than 1 ms behind
    sleep_until_ns(due_ns);
    if (signal_fd >= 0) {
      signalfd_siginfo info{};
      if (read(signal_fd, &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
        stopped = true;
        break;
      }
    }

    OperatorInput in;
    in.t_s = t_s;
    // Status is always read: it carries the daemon's session nonce, without which the daemon
    // refuses every datagram for motion. --no-feedback only keeps it from the operator's eyes.
    if (sender.poll_status() > 0 && opt.feedback && sender.latest_status()) {
      const wire::StatusPacket& s = *sender.latest_status();
      Observation o;
      o.t_s = t_s;
      o.state = static_cast<TeleopState>(s.state);
      o.T_trocar_tool = Eigen::Isometry3d::Identity();
      o.T_trocar_tool.translation() = s.p_trocar_tool_m;
      o.T_trocar_tool.linear() = s.q_trocar_tool.toRotationMatrix();
      o.misalignment_rad = s.misalignment_rad;
      o.misalignment_rotvec_master_rad = s.misalignment_rotvec_master_rad;
      in.observation = o;
    }
    OperatorOutput out;
    op.update(in, out);
    const std::uint64_t now_ns = static_cast<std::uint64_t>(monotonic_ns());
    if (sender.send(out.reading, now_ns) == NetStatus::kOk) ++sent;
    else ++send_errors;
    if (!opt.quiet && out.segment_index != last_segment) {
      last_segment = out.segment_index;
      fmt::print("  t = {:6.2f} s  segment {:2d}: {}\n", t_s, out.segment_index, out.segment_label);
    }
  }
  if (!opt.quiet) {
    const DecoderState& st = sender.status_decoder_state();
    fmt::print("laprob_scripted_operator: {}; sent {} datagrams, {} send errors, {} late cycles; status received {}, "
               "accepted {}, auth failed {}; align timeouts {}\n",
               stopped ? "stopped by signal" : "done", sent, send_errors, late, st.received, st.accepted(),
               st.count(wire::DecodeStatus::kAuthFailed) + st.count(wire::DecodeStatus::kAuthKindMismatch),
               op.state().align_timeouts);
  }
  if (signal_fd >= 0) close(signal_fd);
  return 0;
}
