// laprob_experiments: the paper's two experiments (sect. IV) on the simulated robot in lockstep,
// for every variant (exact IK / the paper's VLRI, response compensation off / on). Writes the 1 kHz
// records as CSV and every figure as summary.json into --out, and prints the headline lines
//   expA_std_mm x y z                    (exact IK, compensation on)
//   expA_std_mm_uncompensated x y z      (exact IK, compensation off)
//   expB_rms_mm r                        (exact IK, compensation on)
// Deterministic from --seed. scripts/experiments runs it and writes the report.
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "laprob/config/reader.hpp"
#include "laprob/experiments/rotation_experiment.hpp"
#include "laprob/experiments/setup.hpp"
#include "laprob/experiments/zigzag_experiment.hpp"

namespace ex = laprob::experiments;

namespace {

constexpr double kMm = 1e3;
constexpr double kDeg = 57.29577951308232;

std::string vec_mm(const Eigen::Vector3d& v) { return fmt::format("[{:.4f}, {:.4f}, {:.4f}]", v.x() * kMm, v.y() * kMm, v.z() * kMm); }

std::string lag_json(const ex::LagEstimate& l) {
  return fmt::format("{{\"valid\": {}, \"lag_ms\": {:.3f}, \"rms_at_lag\": {:.6g}, \"rms_at_zero\": {:.6g}}}",
                     l.valid ? "true" : "false", l.lag_s * 1e3, l.rms_at_lag, l.rms_at_zero);
}

std::string lags_json(const ex::LagReport& r) {
  return fmt::format("{{\"arm_from_ik\": {}, \"wrist_from_ik\": {}, \"arm_from_sent\": {}, \"wrist_from_sent\": {}}}",
                     lag_json(r.arm_from_ik), lag_json(r.wrist_from_ik), lag_json(r.arm_from_sent),
                     lag_json(r.wrist_from_sent));
}

std::string quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

std::string model_json(const laprob::daemon::ResponseModel& m) {
  return fmt::format("{{\"delay_s\": {:.6g}, \"natural_frequency_hz\": {:.6g}, \"damping_ratio\": {:.6g}, \"ramp_lag_ms\": {:.3f}}}",
                     m.delay_s, m.natural_frequency_hz, m.damping_ratio, laprob::daemon::ramp_lag_s(m) * 1e3);
}

std::string rotation_json(const ex::RotationResult& r, const std::string& csv) {
  std::ostringstream o;
  o << "{\"variant\": " << quote(r.variant.name) << ", \"ik\": " << quote(laprob::daemon::to_string(r.variant.ik))
    << ", \"compensation\": " << (r.variant.compensation ? "true" : "false") << ", \"ok\": " << (r.ok ? "true" : "false")
    << ", \"error\": " << quote(r.error);
  if (r.ok) {
    o << fmt::format(
        ", \"samples\": {}, \"mean_mm\": {}, \"std_mm\": {}, \"cmd_mean_mm\": {}, \"cmd_std_mm\": {}, "
        "\"daemon_mean_mm\": {}, \"daemon_std_mm\": {}, \"error_rms_mm\": {:.4f}, \"error_max_mm\": {:.4f}, "
        "\"orientation_error_rms_deg\": {:.4f}, \"orientation_error_max_deg\": {:.4f}, \"ik_refused\": {}, "
        "\"teleop_limited\": {}, \"teleop_limited_by\": {}, \"arm_guard_limited\": {}, "
        "\"setup_s\": {:.3f}, \"lags\": {}, \"coverage\": {{\"max_bend_deg\": {:.2f}, \"min_roll_deg\": {:.2f}, "
        "\"max_roll_deg\": {:.2f}, \"mean_rate_deg_s\": {:.2f}, \"peak_rate_deg_s\": {:.2f}, \"submovements\": {}}}, "
        "\"csv\": {}",
        r.exec_m.count(), vec_mm(r.exec_m.mean()), vec_mm(r.exec_m.stddev()), vec_mm(r.cmd_m.mean()),
        vec_mm(r.cmd_m.stddev()), vec_mm(r.daemon_m.mean()), vec_mm(r.daemon_m.stddev()), r.error_m.rms() * kMm,
        r.error_m.max() * kMm, r.orientation_error_rad.rms() * kDeg, r.orientation_error_rad.max() * kDeg, r.ik_refused,
        r.teleop_limited, quote(r.teleop_limited_by), r.arm_guard_limited,
        r.setup_s, lags_json(r.lags), r.coverage.max_bend_rad * kDeg, r.coverage.min_roll_rad * kDeg,
        r.coverage.max_roll_rad * kDeg, r.coverage.mean_rate_rad_s * kDeg, r.coverage.peak_rate_rad_s * kDeg,
        r.coverage.submovements, quote(csv));
  }
  o << "}";
  return o.str();
}

std::string zigzag_json(const ex::ZigzagResult& r, const std::string& csv) {
  std::ostringstream o;
  o << "{\"variant\": " << quote(r.variant.name) << ", \"ik\": " << quote(laprob::daemon::to_string(r.variant.ik))
    << ", \"compensation\": " << (r.variant.compensation ? "true" : "false") << ", \"ok\": " << (r.ok ? "true" : "false")
    << ", \"error\": " << quote(r.error);
  if (r.ok) {
    int hits = 0;
    std::ostringstream v;
    for (std::size_t i = 0; i < r.visits.size(); ++i) {
      const ex::VisitResult& x = r.visits[i];
      hits += x.hit ? 1 : 0;
      v << (i ? ", " : "")
        << fmt::format("{{\"pin\": {}, \"commanded_mm\": {:.4f}, \"executed_mm\": {:.4f}, \"hit\": {}}}",
                       quote(r.pins[x.pin].name), x.commanded_m * kMm, x.executed_m * kMm, x.hit ? "true" : "false");
    }
    o << fmt::format(
        ", \"samples\": {}, \"rms_mm\": {:.4f}, \"max_mm\": {:.4f}, \"axis_rms_mm\": {}, \"axis_mean_mm\": {}, "
        "\"path_deviation_rms_mm\": {:.4f}, \"path_deviation_max_mm\": {:.4f}, \"tip_lag\": {}, \"lags\": {}, "
        "\"path_length_mm\": {:.2f}, \"hits\": {}, \"visits\": [{}], \"ik_refused\": {}, \"teleop_limited\": {}, "
        "\"teleop_limited_by\": {}, \"arm_guard_limited\": {}, \"csv\": {}",
        r.error_norm_m.count(), r.error_norm_m.rms() * kMm, r.error_norm_m.max() * kMm, vec_mm(r.error_m.rms()),
        vec_mm(r.error_m.mean()), r.path_deviation_m.rms() * kMm, r.path_deviation_m.max() * kMm, lag_json(r.tip_lag),
        lags_json(r.lags), r.path_length_m * kMm, hits, v.str(), r.ik_refused, r.teleop_limited,
        quote(r.teleop_limited_by), r.arm_guard_limited, quote(csv));
  }
  o << "}";
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"laprob_experiments: the paper's experiments (sect. IV) on the simulated robot, in lockstep"};
  std::string root = LAPROB_SOURCE_DIR;
  std::string config_path;
  std::string out_dir;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_a;
  std::optional<int> passes_b;
  std::string only = "ab";
  std::vector<std::string> variant_names;
  bool sweep = true;
  int jobs = 2;
  app.add_option("--root", root, "repository root (for the daemon configuration the experiments file names)");
  app.add_option("--config", config_path, "experiments file (default ROOT/config/experiments.yaml)");
  std::string daemon_config;
  app.add_option("--daemon-config", daemon_config,
                 "the daemon's configuration instead of the experiments file's daemon_config (relative to ROOT; "
                 "e.g. config/sim-ur5e.yaml: the driving mechanism it names, arm simulator included)");
  app.add_option("--out", out_dir, "output directory (created)")->required();
  app.add_option("--seed", seed, "seed (overrides the file's)");
  app.add_option("--duration-a-s", duration_a, "experiment A's recorded duration (overrides the file's)");
  app.add_option("--passes-b", passes_b, "experiment B's passes (overrides the file's)");
  app.add_option("--only", only, "a, b or ab")->check(CLI::IsMember({"a", "b", "ab"}));
  app.add_option("--variant", variant_names, "run only these variants (repeatable)");
  app.add_flag("!--no-sweep", sweep, "skip the sweep over arm responses and model errors");
  app.add_option("--jobs", jobs, "runs in parallel (threads; results do not depend on it)")->check(CLI::Range(1, 16));
  CLI11_PARSE(app, argc, argv);
  if (config_path.empty()) config_path = root + "/config/experiments.yaml";

  ex::ExperimentSetup setup;
  try {
    setup = ex::load_setup(config_path, root, daemon_config);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "laprob_experiments: %s\n", e.what());
    return 2;
  }
  if (seed) setup.seed = *seed;
  if (duration_a) setup.rotation.duration_s = *duration_a;
  if (passes_b) setup.zigzag.passes = *passes_b;
  std::vector<ex::Variant> variants;
  for (const ex::Variant& v : ex::standard_variants()) {
    if (variant_names.empty() || std::find(variant_names.begin(), variant_names.end(), v.name) != variant_names.end()) {
      variants.push_back(v);
    }
  }
  if (variants.empty()) {
    std::fprintf(stderr, "laprob_experiments: no such variant\n");
    return 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);

  const auto wall0 = std::chrono::steady_clock::now();
  const laprob::daemon::ResponseCompensation comp([&] {
    laprob::daemon::ResponseCompensationConfig c = setup.daemon.response_compensation;
    c.enabled = true;
    return c;
  }());
  const auto shown = [&](const std::string& path) {  // relative to the repository when inside it
    const std::string prefix = root + "/";
    return path.rfind(prefix, 0) == 0 ? path.substr(prefix.size()) : path;
  };
  std::ostringstream json;
  json << "{\n\"seed\": " << setup.seed << ",\n\"config\": " << quote(shown(setup.source))
       << ",\n\"daemon_config\": " << quote(shown(setup.daemon_config_path)) << ",\n";
  json << fmt::format(
      "\"arm\": {{\"send_period_ms\": {}, \"transport_delay_s\": {:.6g}, \"natural_frequency_hz\": {:.6g}, "
      "\"damping_ratio\": {:.6g}}},\n",
      setup.arm.send_period_ms, setup.arm.transport_delay_s, setup.arm.natural_frequency_hz, setup.arm.damping_ratio);
  json << fmt::format(
      "\"wrist\": {{\"kp_N_per_m\": {:.6g}, \"ki_N_per_m_s\": {:.6g}, \"kd_N_s_per_m\": {:.6g}, "
      "\"max_bend_rate_rad_s\": {:.6g}, \"moving_mass_kg\": {:.6g}}},\n",
      setup.wrist.kp_N_per_m, setup.wrist.ki_N_per_m_s, setup.wrist.kd_N_s_per_m, setup.wrist.max_bend_rate_rad_s,
      setup.wrist.moving_mass_kg);
  json << "\"compensation\": {\"arm\": " << model_json(setup.daemon.response_compensation.arm)
       << ", \"wrist\": " << model_json(setup.daemon.response_compensation.wrist)
       << fmt::format(", \"common_delay_ms\": {:.3f}, \"wrist_added_lag_ms\": {:.3f}, \"arm_added_lag_ms\": {:.3f}}},\n",
                      comp.common_delay_s() * 1e3, comp.wrist_added_lag_s() * 1e3, comp.arm_added_lag_s() * 1e3);

  std::optional<Eigen::Vector3d> std_comp, std_uncomp;
  std::optional<double> rms_b, rms_b_uncomp;
  int failures = 0;
  const bool run_a = only.find('a') != std::string::npos;
  const bool run_b = only.find('b') != std::string::npos;

  // Every run is independent and deterministic (its own rig, bus and seeded generators): they go to
  // a pool of `jobs` threads, and their results are reported in this order whatever the timing.
  struct Timed {
    double wall_s = 0.0;
  };
  std::vector<std::function<void()>> work;
  const auto timed = [](Timed& t, auto f) {
    return [&t, f] {
      const auto t0 = std::chrono::steady_clock::now();
      f();
      t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
  };
  std::vector<ex::RotationResult> a_res(run_a ? variants.size() : 0);
  std::vector<Timed> a_time(a_res.size());
  for (std::size_t i = 0; i < a_res.size(); ++i) {
    work.push_back(timed(a_time[i], [&, i] { a_res[i] = ex::run_rotation(setup, variants[i], true); }));
  }
  std::vector<ex::Variant> b_variants;
  for (const ex::Variant& v : variants) {
    if (!(v.ik == laprob::daemon::IkMode::kVlri && v.compensation)) b_variants.push_back(v);  // A shows it
  }
  std::vector<ex::ZigzagResult> b_res(run_b ? b_variants.size() : 0);
  std::vector<Timed> b_time(b_res.size());
  for (std::size_t i = 0; i < b_res.size(); ++i) {
    work.push_back(timed(b_time[i], [&, i] { b_res[i] = ex::run_zigzag(setup, b_variants[i], true); }));
  }
  const ex::SweepConfig& sw = setup.sweep;
  const bool run_sweep = sweep && run_a;
  std::vector<ex::ExperimentSetup> sweep_setups;
  if (run_sweep) {
    for (const ex::ArmResponse& arm : sw.arms) {
      ex::ExperimentSetup s2 = setup;
      s2.arm = arm;
      s2.arm.send_period_ms = setup.arm.send_period_ms;
      s2.daemon.response_compensation.arm = ex::arm_model_for(s2.arm);
      s2.rotation.duration_s = sw.duration_s;
      sweep_setups.push_back(s2);
    }
  }
  const ex::Variant off{"exact_uncompensated", laprob::daemon::IkMode::kExact, false};
  const ex::Variant on{"exact_compensated", laprob::daemon::IkMode::kExact, true};
  std::vector<ex::RotationResult> sweep_off(sweep_setups.size()), sweep_on(sweep_setups.size());
  std::vector<Timed> sweep_time(2 * sweep_setups.size());
  for (std::size_t i = 0; i < sweep_setups.size(); ++i) {
    work.push_back(timed(sweep_time[2 * i], [&, i] { sweep_off[i] = ex::run_rotation(sweep_setups[i], off, false); }));
    work.push_back(timed(sweep_time[2 * i + 1], [&, i] { sweep_on[i] = ex::run_rotation(sweep_setups[i], on, false); }));
  }
  std::vector<ex::ExperimentSetup> model_setups;
  if (run_sweep) {
    const std::size_t n = std::min(sw.model_frequency_factors.size(), sw.model_delay_offsets_s.size());
    for (std::size_t i = 0; i < n; ++i) {
      ex::ExperimentSetup s2 = setup;
      s2.rotation.duration_s = sw.duration_s;
      laprob::daemon::ResponseModel& m = s2.daemon.response_compensation.arm;
      m.natural_frequency_hz *= sw.model_frequency_factors[i];
      m.delay_s = std::max(0.0, m.delay_s + sw.model_delay_offsets_s[i]);
      model_setups.push_back(s2);
    }
  }
  std::vector<ex::RotationResult> model_res(model_setups.size());
  std::vector<Timed> model_time(model_setups.size());
  for (std::size_t i = 0; i < model_setups.size(); ++i) {
    work.push_back(timed(model_time[i], [&, i] { model_res[i] = ex::run_rotation(model_setups[i], on, false); }));
  }
  {
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> done{0};
    std::mutex print;
    const auto worker = [&] {
      for (std::size_t k; (k = next.fetch_add(1)) < work.size();) {
        work[k]();
        const std::lock_guard<std::mutex> lock(print);
        std::fprintf(stderr, "laprob_experiments: %zu of %zu runs done\n", done.fetch_add(1) + 1, work.size());
      }
    };
    std::vector<std::thread> pool;
    for (int j = 1; j < std::max(1, jobs); ++j) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
  }

  const ex::RotationConfig& rc = setup.rotation;
  json << fmt::format(
      "\"experiment_a\": {{\"duration_s\": {:.3f}, \"tip_mm\": {}, \"max_bend_deg\": {:.2f}, \"min_roll_deg\": {:.2f}, "
      "\"max_roll_deg\": {:.2f}, \"peak_bend_rate_deg_s\": {:.2f}, \"peak_roll_rate_deg_s\": {:.2f}, \"paper\": "
      "{{\"mean_mm\": [-0.1227, -0.1886, 135.1938], \"std_mm\": [1.4577, 1.7878, 0.4581]}}, \"runs\": [",
      rc.duration_s, vec_mm(rc.tip_m), rc.max_bend_rad * kDeg, rc.min_roll_rad * kDeg, rc.max_roll_rad * kDeg,
      rc.peak_bend_rate_rad_s * kDeg, rc.peak_roll_rate_rad_s * kDeg);
  for (std::size_t i = 0; i < a_res.size(); ++i) {
    const ex::RotationResult& r = a_res[i];
    const ex::Variant& v = variants[i];
    const std::string csv = "expA_" + v.name + ".csv";
    if (r.ok && !ex::write_samples_csv(out_dir + "/" + csv, r.samples)) {
      std::fprintf(stderr, "laprob_experiments: cannot write %s/%s\n", out_dir.c_str(), csv.c_str());
      return 1;
    }
    json << (i ? ",\n" : "\n") << rotation_json(r, csv);
    if (!r.ok) {
      ++failures;
      std::printf("experiment A %-20s FAILED: %s\n", v.name.c_str(), r.error.c_str());
      continue;
    }
    const Eigen::Vector3d m = r.exec_m.mean() * kMm, sd = r.exec_m.stddev() * kMm;
    std::printf("experiment A %-20s mean %8.4f %8.4f %9.4f mm  std %.4f %.4f %.4f mm  lag arm %.1f wrist %.1f ms  (%.1f s wall)\n",
                v.name.c_str(), m.x(), m.y(), m.z(), sd.x(), sd.y(), sd.z(), r.lags.arm_from_ik.lag_s * 1e3,
                r.lags.wrist_from_ik.lag_s * 1e3, a_time[i].wall_s);
    if (v.name == "exact_compensated") std_comp = sd;
    if (v.name == "exact_uncompensated") std_uncomp = sd;
  }
  json << "]},\n";

  const ex::ZigzagConfig& zc = setup.zigzag;
  json << fmt::format(
      "\"experiment_b\": {{\"depth_mm\": {:.3f}, \"pins_per_row\": {}, \"pitch_mm\": {:.3f}, \"row_gap_mm\": {:.3f}, "
      "\"pin_radius_mm\": {:.3f}, \"lift_mm\": {:.3f}, \"move_s\": {:.3f}, \"dwell_s\": {:.3f}, \"passes\": {}, \"pins\": [",
      zc.depth_m * kMm, zc.pins_per_row, zc.pitch_m * kMm, zc.row_gap_m * kMm, zc.pin_radius_m * kMm, zc.lift_m * kMm,
      zc.move_s, zc.dwell_s, zc.passes);
  const std::vector<ex::Pin> pins = ex::phantom_pins(zc);
  for (std::size_t i = 0; i < pins.size(); ++i) {
    json << (i ? ", " : "")
         << fmt::format("{{\"name\": {}, \"center_mm\": {}, \"radius_mm\": {:.3f}}}", quote(pins[i].name),
                        vec_mm(pins[i].center_m), pins[i].radius_m * kMm);
  }
  json << "], \"runs\": [";
  for (std::size_t i = 0; i < b_res.size(); ++i) {
    const ex::ZigzagResult& r = b_res[i];
    const ex::Variant& v = b_variants[i];
    const std::string csv = "expB_" + v.name + ".csv";
    if (r.ok && !ex::write_samples_csv(out_dir + "/" + csv, r.samples)) {
      std::fprintf(stderr, "laprob_experiments: cannot write %s/%s\n", out_dir.c_str(), csv.c_str());
      return 1;
    }
    json << (i ? ",\n" : "\n") << zigzag_json(r, csv);
    if (!r.ok) {
      ++failures;
      std::printf("experiment B %-20s FAILED: %s\n", v.name.c_str(), r.error.c_str());
      continue;
    }
    int hits = 0;
    for (const ex::VisitResult& x : r.visits) hits += x.hit ? 1 : 0;
    std::printf("experiment B %-20s rms %.4f mm  max %.4f mm  path deviation rms %.4f mm  lag %.1f ms  hits %d/%zu  (%.1f s wall)\n",
                v.name.c_str(), r.error_norm_m.rms() * kMm, r.error_norm_m.max() * kMm, r.path_deviation_m.rms() * kMm,
                r.tip_lag.lag_s * 1e3, hits, r.visits.size(), b_time[i].wall_s);
    if (v.name == "exact_compensated") rms_b = r.error_norm_m.rms() * kMm;
    if (v.name == "exact_uncompensated") rms_b_uncomp = r.error_norm_m.rms() * kMm;
  }
  json << "]},\n";

  // The sweep: experiment A on other arm responses (model matched), and with a wrong model.
  json << fmt::format("\"sweep\": {{\"duration_s\": {:.3f}, \"machines\": [", sw.duration_s);
  for (std::size_t i = 0; i < sweep_setups.size(); ++i) {
    const ex::ExperimentSetup& s2 = sweep_setups[i];
    const ex::RotationResult& a = sweep_off[i];
    const ex::RotationResult& b = sweep_on[i];
    failures += (a.ok ? 0 : 1) + (b.ok ? 0 : 1);
    json << (i ? ",\n" : "\n")
         << fmt::format("{{\"transport_delay_s\": {:.6g}, \"natural_frequency_hz\": {:.6g}, \"damping_ratio\": {:.6g}, "
                        "\"model\": {}, \"uncompensated\": {}, \"compensated\": {}}}",
                        s2.arm.transport_delay_s, s2.arm.natural_frequency_hz, s2.arm.damping_ratio,
                        model_json(s2.daemon.response_compensation.arm), rotation_json(a, ""), rotation_json(b, ""));
    std::printf("sweep arm %.3f s %5.1f Hz zeta %.2f: std uncompensated %.4f %.4f %.4f, compensated %.4f %.4f %.4f mm%s\n",
                s2.arm.transport_delay_s, s2.arm.natural_frequency_hz, s2.arm.damping_ratio,
                a.exec_m.stddev().x() * kMm, a.exec_m.stddev().y() * kMm, a.exec_m.stddev().z() * kMm,
                b.exec_m.stddev().x() * kMm, b.exec_m.stddev().y() * kMm, b.exec_m.stddev().z() * kMm,
                a.ok && b.ok ? "" : " (FAILED)");
  }
  json << "], \"model_errors\": [";
  for (std::size_t i = 0; i < model_setups.size(); ++i) {
    const ex::RotationResult& b = model_res[i];
    const laprob::daemon::ResponseModel& m = model_setups[i].daemon.response_compensation.arm;
    failures += b.ok ? 0 : 1;
    json << (i ? ",\n" : "\n")
         << fmt::format("{{\"frequency_factor\": {:.6g}, \"delay_offset_s\": {:.6g}, \"model\": {}, \"compensated\": {}}}",
                        sw.model_frequency_factors[i], sw.model_delay_offsets_s[i], model_json(m), rotation_json(b, ""));
    std::printf("model error f_n x%.2f, delay %+.1f ms: std compensated %.4f %.4f %.4f mm%s\n",
                sw.model_frequency_factors[i], sw.model_delay_offsets_s[i] * 1e3, b.exec_m.stddev().x() * kMm,
                b.exec_m.stddev().y() * kMm, b.exec_m.stddev().z() * kMm, b.ok ? "" : " (FAILED)");
  }
  const double wall_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  json << fmt::format("]}},\n\"wall_s\": {:.2f}\n}}\n", wall_total);
  {
    std::ofstream f(out_dir + "/summary.json");
    f << json.str();
    if (!f) {
      std::fprintf(stderr, "laprob_experiments: cannot write %s/summary.json\n", out_dir.c_str());
      return 1;
    }
  }
  if (std_comp) std::printf("expA_std_mm %.4f %.4f %.4f\n", std_comp->x(), std_comp->y(), std_comp->z());
  if (std_uncomp) std::printf("expA_std_mm_uncompensated %.4f %.4f %.4f\n", std_uncomp->x(), std_uncomp->y(), std_uncomp->z());
  if (rms_b) std::printf("expB_rms_mm %.4f\n", *rms_b);
  if (rms_b_uncomp) std::printf("expB_rms_mm_uncompensated %.4f\n", *rms_b_uncomp);
  return failures == 0 ? 0 : 1;
}
