// laprob_telemetry_demo: publishes synthetic telemetry of a teleoperation (the tip circling at 0.5 Hz,
// a lagging measurement, a small RCM error, a wrist force estimate) on every laprob channel through
// laprob::telemetry::Publisher, at the daemon's rate, and reports what publishing cost. For trying
// lcm-spy, lcm-logger and the CSV/plot tools without a robot, and for measuring publish cost.
//
//   laprob_telemetry_demo [--url URL] [--duration S] [--rate HZ] [--direct]
//                         [--decimate KEY=N]... [--queue-slots N] [--quiet]
//
//   --url URL        LCM URL (default: the daemon's default, udpm://239.255.76.67:7667?ttl=0);
//                    memq:// (in-process), file:///path.lcmlog?mode=w (writes a log directly)
//   --duration S     seconds to run (default 2)
//   --rate HZ        cycles per second (default 1000)
//   --direct         publish in the loop thread (SendMode::kDirect) instead of the sender thread
//   --decimate K=N   channel decimation, e.g. loop_stats=100 (keys: robot_state wrench loop_stats
//                    link_stats master event)
//
// Prints one line per channel (counters, cost of publish() on the loop thread and of LCM's publish)
// and the distribution of the loop thread's publish() cost. Exit status 0, 1 when a message was
// dropped or failed, 2 on usage or start-up errors.

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <lcm/lcm-cpp.hpp>

#include "laprob/lcmt_event.hpp"
#include "laprob/lcmt_link_stats.hpp"
#include "laprob/lcmt_loop_stats.hpp"
#include "laprob/lcmt_master_state.hpp"
#include "laprob/lcmt_robot_state.hpp"
#include "laprob/lcmt_wrench_estimate.hpp"
#include "laprob/telemetry/publisher.hpp"

namespace {

namespace tlm = laprob::telemetry;

constexpr double kPi = 3.14159265358979323846;

int usage() {
  std::fprintf(stderr,
               "usage: laprob_telemetry_demo [--url URL] [--duration S] [--rate HZ] [--direct]\n"
               "                             [--decimate KEY=N]... [--queue-slots N] [--quiet]\n");
  return 2;
}

std::int64_t realtime_us() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void sleep_until_ns(std::int64_t t) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t / 1000000000);
  ts.tv_nsec = static_cast<long>(t % 1000000000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

void tip_position(double t, double out[3]) {
  const double w = 2.0 * kPi * 0.5;
  out[0] = 0.02 * std::cos(w * t);
  out[1] = 0.02 * std::sin(w * t);
  out[2] = 0.12 + 0.005 * std::sin(2.0 * kPi * 0.1 * t);
}

void fill_state(laprob::lcmt_robot_state& s, std::int64_t cycle, double t, std::int64_t utime) {
  s.utime = utime;
  s.cycle = cycle;
  s.state = 4;
  s.state_name = "TELEOP";
  s.fault_code = 0;
  s.fault_bits = 0;
  tip_position(t, s.tip_pos_cmd_m);
  tip_position(t - 0.005, s.tip_pos_meas_m);  // the measurement lags 5 ms
  const double q[4] = {1.0, 0.0, 0.0, 0.0};
  std::copy(q, q + 4, s.tip_quat_cmd);
  std::copy(q, q + 4, s.tip_quat_meas);
  double e2 = 0.0;
  for (int i = 0; i < 3; ++i) e2 += std::pow(s.tip_pos_cmd_m[i] - s.tip_pos_meas_m[i], 2);
  s.tip_pos_error_m = std::sqrt(e2);
  s.tip_rot_error_rad = 0.001 * std::fabs(std::sin(2.0 * kPi * 0.3 * t));
  s.rcm_error_m = 1e-4 * (1.0 + std::sin(2.0 * kPi * 0.2 * t));
  const double r = std::sqrt(s.tip_pos_cmd_m[0] * s.tip_pos_cmd_m[0] +
                             s.tip_pos_cmd_m[1] * s.tip_pos_cmd_m[1] +
                             s.tip_pos_cmd_m[2] * s.tip_pos_cmd_m[2]);
  const double vi[6] = {std::atan2(s.tip_pos_cmd_m[0], s.tip_pos_cmd_m[2]),
                        std::atan2(-s.tip_pos_cmd_m[1], std::hypot(s.tip_pos_cmd_m[0], s.tip_pos_cmd_m[2])),
                        r, 0.0, 0.0, 0.0};
  for (int i = 0; i < 6; ++i) {
    s.vi_q_cmd[i] = vi[i];
    s.vi_q_meas[i] = vi[i] * 0.999;
  }
  for (int i = 0; i < 7; ++i) {
    s.arm_q_cmd_rad[i] = 0.3 * std::sin(2.0 * kPi * 0.5 * t + i);
    s.arm_q_meas_rad[i] = 0.3 * std::sin(2.0 * kPi * 0.5 * (t - 0.005) + i);
  }
  s.arm_angle_cmd_rad = 0.4;
  s.arm_angle_meas_rad = 0.4;
  s.wrist_bend_cmd_rad[0] = 0.3 * std::sin(2.0 * kPi * 0.25 * t);
  s.wrist_bend_cmd_rad[1] = 0.3 * std::cos(2.0 * kPi * 0.25 * t);
  s.wrist_bend_meas_rad[0] = 0.3 * std::sin(2.0 * kPi * 0.25 * (t - 0.003));
  s.wrist_bend_meas_rad[1] = 0.3 * std::cos(2.0 * kPi * 0.25 * (t - 0.003));
  s.wrist_thrust_cmd_m = s.wrist_thrust_meas_m = 0.0065;
  s.wrist_grip_cmd_rad = s.wrist_grip_meas_rad = 0.2;
  for (int i = 0; i < 4; ++i) {
    s.wrist_motor_pos_m[i] = 0.001 * std::sin(2.0 * kPi * 0.25 * t + i);
    s.wrist_motor_current_A[i] = 0.1 * std::cos(2.0 * kPi * 0.25 * t + i);
  }
}

struct Percentiles {
  double p50 = 0, p99 = 0, p999 = 0, max = 0;
};

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&v](double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
  };
  p.p50 = at(0.5);
  p.p99 = at(0.99);
  p.p999 = at(0.999);
  p.max = v.back();
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  tlm::PublisherConfig config;
  double duration_s = 2.0;
  double rate_hz = 1000.0;
  bool quiet = false;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
        return argv[++i];
      };
      if (a == "--url") {
        config.url = value();
      } else if (a == "--duration") {
        duration_s = std::stod(value());
      } else if (a == "--rate") {
        rate_hz = std::stod(value());
      } else if (a == "--direct") {
        config.mode = tlm::SendMode::kDirect;
      } else if (a == "--decimate") {
        tlm::apply_decimation_spec(config, value());
      } else if (a == "--queue-slots") {
        config.queue_slots = static_cast<std::size_t>(std::stoul(value()));
      } else if (a == "--quiet") {
        quiet = true;
      } else {
        std::fprintf(stderr, "laprob_telemetry_demo: unknown argument '%s'\n", a.c_str());
        return usage();
      }
    }
    if (!(rate_hz > 0.0 && rate_hz <= 20000.0) || !(duration_s >= 0.0)) {
      throw std::invalid_argument("--rate must be in (0, 20000], --duration >= 0");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "laprob_telemetry_demo: %s\n", e.what());
    return usage();
  }

  try {
    tlm::Publisher pub(config);
    const auto cycles = static_cast<std::int64_t>(std::llround(duration_s * rate_hz));
    const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
    std::vector<double> cost_s;  // every non-decimated publish() call of the loop thread
    cost_s.reserve(static_cast<std::size_t>(cycles) * 4 + 16);
    auto timed = [&](const auto& msg) {
      const std::int64_t t0 = monotonic_ns();
      const tlm::PublishResult r = pub.publish(msg);
      const std::int64_t t1 = monotonic_ns();
      if (r != tlm::PublishResult::kDecimated && r != tlm::PublishResult::kDisabled) {
        cost_s.push_back(static_cast<double>(t1 - t0) * 1e-9);
      }
    };

    laprob::lcmt_event ev{};
    ev.utime = realtime_us();
    ev.seq = 0;
    ev.kind = laprob::lcmt_event::KIND_TRANSITION;
    ev.severity = laprob::lcmt_event::SEVERITY_INFO;
    ev.source = "daemon";
    ev.from_state = 3;
    ev.from_state_name = "READY";
    ev.to_state = 4;
    ev.to_state_name = "TELEOP";
    ev.reason = "demo: clutch released";
    timed(ev);

    laprob::lcmt_robot_state s{};
    laprob::lcmt_wrench_estimate w{};
    laprob::lcmt_master_state m{};
    laprob::lcmt_loop_stats ls{};
    laprob::lcmt_link_stats lk{};
    const std::int64_t start = monotonic_ns();
    std::int64_t last_wake = start;
    double pmin = 1e9, pmax = 0.0, psum = 0.0, psum2 = 0.0;
    std::int64_t window = 0;
    for (std::int64_t k = 0; k < cycles; ++k) {
      sleep_until_ns(start + k * period_ns);
      const std::int64_t wake = monotonic_ns();
      if (k > 0) {
        const double p = static_cast<double>(wake - last_wake) * 1e-9;
        pmin = std::min(pmin, p);
        pmax = std::max(pmax, p);
        psum += p;
        psum2 += p * p;
        ++window;
      }
      last_wake = wake;
      const double t = static_cast<double>(k) / rate_hz;
      const std::int64_t utime = realtime_us();

      fill_state(s, k, t, utime);
      timed(s);

      w.utime = utime;
      w.wrist_force_valid = 1;
      w.wrist_force_status = 0;
      w.wrist_tip_force_N[0] = 0.5 * std::sin(2.0 * kPi * 1.0 * t);
      w.wrist_tip_force_N[1] = 0.3 * std::cos(2.0 * kPi * 1.0 * t);
      w.wrist_tip_force_N[2] = -1.0 + 0.2 * std::sin(2.0 * kPi * 0.3 * t);
      w.arm_torque_valid = 1;
      for (int i = 0; i < 7; ++i) w.arm_ext_torque_Nm[i] = 0.1 * std::sin(t + i);
      w.tip_wrench_valid = 1;
      for (int i = 0; i < 3; ++i) w.tip_wrench_N_Nm[i] = w.wrist_tip_force_N[i];
      timed(w);

      m.utime = utime;
      m.master_utime = utime - 300;
      m.seq = k;
      m.fresh = 1;
      for (int i = 0; i < 3; ++i) m.position_m[i] = 2.0 * s.tip_pos_cmd_m[i];
      m.quat[0] = 1.0;
      m.gripper_rad = 0.2;
      m.buttons = 0;
      m.clutch = 0;
      timed(m);

      ls.utime = utime;
      ls.period_nominal_s = 1.0 / rate_hz;
      if (window > 0) {
        const double mean = psum / static_cast<double>(window);
        ls.period_mean_s = mean;
        ls.period_std_s = std::sqrt(std::max(0.0, psum2 / static_cast<double>(window) - mean * mean));
        ls.period_min_s = pmin;
        ls.period_max_s = pmax;
        ls.period_p99_s = pmax;
      }
      ls.window_cycles = window;
      ls.cycles = k + 1;
      const tlm::PublisherTotals tot = pub.totals();
      ls.telemetry_sent = static_cast<std::int64_t>(tot.published);
      ls.telemetry_dropped = static_cast<std::int64_t>(tot.dropped);
      ls.telemetry_failures = static_cast<std::int64_t>(tot.failures);
      const tlm::PublishResult lr = pub.publish(ls);
      if (lr != tlm::PublishResult::kDecimated) {
        ls.telemetry_cost_max_s = pub.take_cost_max_s();
        pmin = 1e9;
        pmax = psum = psum2 = 0.0;
        window = 0;
      }

      lk.utime = utime;
      lk.fri_session_state = 4;
      lk.fri_session_state_name = "COMMANDING_ACTIVE";
      lk.fri_quality = 3;
      lk.fri_rx = lk.fri_tx = k + 1;
      lk.can_tx = lk.can_rx = lk.can_rx_accepted = 2 * (k + 1);
      lk.master_rx = lk.master_accepted = k + 1;
      lk.master_last_seq = k;
      lk.master_age_s = 0.0003;
      timed(lk);
    }
    ev.utime = realtime_us();
    ev.seq = 1;
    ev.from_state = 4;
    ev.from_state_name = "TELEOP";
    ev.to_state = 3;
    ev.to_state_name = "READY";
    ev.reason = "demo: finished";
    timed(ev);
    const bool flushed = pub.flush(std::chrono::milliseconds(5000));

    bool lost = !flushed;
    for (tlm::Channel c : tlm::kAllChannels) {
      const tlm::ChannelStats st = pub.stats(c);
      lost = lost || st.dropped != 0 || st.encode_failures != 0 || st.publish_failures != 0;
      if (!quiet) {
        std::printf(
            "channel %-20s offered %8llu published %8llu dropped %llu failures %llu bytes %llu "
            "cost_mean_us %.3f cost_max_us %.3f send_mean_us %.3f send_max_us %.3f\n",
            pub.channel_name(c).c_str(), static_cast<unsigned long long>(st.offered),
            static_cast<unsigned long long>(st.published), static_cast<unsigned long long>(st.dropped),
            static_cast<unsigned long long>(st.encode_failures + st.publish_failures),
            static_cast<unsigned long long>(st.bytes), st.cost_mean_s * 1e6, st.cost_max_s * 1e6,
            st.send_mean_s * 1e6, st.send_max_s * 1e6);
      }
    }
    const Percentiles p = percentiles(cost_s);
    std::printf("publish_cost mode %s url %s calls %zu p50_us %.3f p99_us %.3f p999_us %.3f max_us %.3f\n",
                config.mode == tlm::SendMode::kDirect ? "direct" : "background", config.url.c_str(),
                cost_s.size(), p.p50 * 1e6, p.p99 * 1e6, p.p999 * 1e6, p.max * 1e6);
    return lost ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "laprob_telemetry_demo: %s\n", e.what());
    return 2;
  }
}
