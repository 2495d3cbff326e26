#include "laprob/experiments/setup.hpp"

#include <fmt/format.h>

#include "laprob/config/reader.hpp"
#include "laprob/daemon/response_compensation_yaml.hpp"

namespace laprob::experiments {
namespace {

constexpr double kDeg = 0.017453292519943295;
constexpr double kMm = 1e-3;

void read_arm(config::Section s, ArmResponse& a) {
  a.send_period_ms = static_cast<int>(s.integer("send_period_ms", a.send_period_ms, 1, 10));
  a.transport_delay_s = s.number("transport_delay_s", a.transport_delay_s, 0.0, 0.05, "s");
  a.natural_frequency_hz = s.number("natural_frequency_hz", a.natural_frequency_hz, 1.0, 200.0, "Hz");
  a.damping_ratio = s.number("damping_ratio", a.damping_ratio, 0.3, 5.0, "");
}

void read_wrist(config::Section s, WristResponse& w) {
  w.kp_N_per_m = s.number("kp_N_per_m", w.kp_N_per_m, 100.0, 1e6, "N/m");
  w.ki_N_per_m_s = s.number("ki_N_per_m_s", w.ki_N_per_m_s, 0.0, 1e8, "N/(m s)");
  w.kd_N_s_per_m = s.number("kd_N_s_per_m", w.kd_N_s_per_m, 0.0, 1e4, "N s/m");
  w.max_bend_rate_rad_s = s.number("max_bend_rate_rad_s", w.max_bend_rate_rad_s, 0.1, 100.0, "rad/s");
  w.moving_mass_kg = s.number("moving_mass_kg", w.moving_mass_kg, 0.001, 5.0, "kg");
}

void read_hand(config::Section s, HandConfig& h) {
  h.approach_s = s.number("approach_s", h.approach_s, 0.2, 20.0, "s");
  h.settle_s = s.number("settle_s", h.settle_s, 0.0, 20.0, "s");
  h.rest_s = s.number("rest_s", h.rest_s, 0.0, 20.0, "s");
  h.align_error_rad = s.number("align_error_deg", h.align_error_rad / kDeg, 0.0, 8.0, "deg") * kDeg;
  h.tremor_min_hz = s.number("tremor_min_hz", h.tremor_min_hz, 1.0, 30.0, "Hz");
  h.tremor_max_hz = s.number("tremor_max_hz", h.tremor_max_hz, h.tremor_min_hz, 30.0, "Hz");
  h.tremor_components = static_cast<int>(s.integer("tremor_components", h.tremor_components, 1, 16));
}

void read_rotation(config::Section s, RotationConfig& r) {
  r.duration_s = s.number("duration_s", r.duration_s, 1.0, 600.0, "s");
  const std::vector<double> tip = s.numbers("tip_mm", std::vector<double>{0.0, 0.0, 135.0}, 3, -300.0, 300.0, "mm");
  r.tip_m = Eigen::Vector3d(tip[0], tip[1], tip[2]) * kMm;
  r.max_bend_rad = s.number("max_bend_deg", r.max_bend_rad / kDeg, 0.0, 80.0, "deg") * kDeg;
  r.min_bend_fraction = s.number("min_bend_fraction", r.min_bend_fraction, 0.0, 1.0, "");
  r.min_roll_rad = s.number("min_roll_deg", r.min_roll_rad / kDeg, -170.0, 0.0, "deg") * kDeg;
  r.max_roll_rad = s.number("max_roll_deg", r.max_roll_rad / kDeg, 0.0, 170.0, "deg") * kDeg;
  r.peak_bend_rate_rad_s =
      s.number("peak_bend_rate_deg_s", r.peak_bend_rate_rad_s / kDeg, 1.0, 1000.0, "deg/s") * kDeg;
  r.peak_roll_rate_rad_s =
      s.number("peak_roll_rate_deg_s", r.peak_roll_rate_rad_s / kDeg, 1.0, 1000.0, "deg/s") * kDeg;
  r.peak_bend_accel_rad_s2 =
      s.number("peak_bend_accel_deg_s2", r.peak_bend_accel_rad_s2 / kDeg, 1.0, 1e5, "deg/s^2") * kDeg;
  r.peak_roll_accel_rad_s2 =
      s.number("peak_roll_accel_deg_s2", r.peak_roll_accel_rad_s2 / kDeg, 1.0, 1e5, "deg/s^2") * kDeg;
  r.min_move_s = s.number("min_move_s", r.min_move_s, 0.05, 10.0, "s");
  r.max_move_s = s.number("max_move_s", r.max_move_s, r.min_move_s, 20.0, "s");
  r.overlap_min = s.number("overlap_min", r.overlap_min, 0.05, 1.0, "");
  r.overlap_max = s.number("overlap_max", r.overlap_max, r.overlap_min, 1.0, "");
  r.pause_probability = s.number("pause_probability", r.pause_probability, 0.0, 1.0, "");
  r.tremor_orientation_rms_rad =
      s.number("tremor_orientation_rms_deg", r.tremor_orientation_rms_rad / kDeg, 0.0, 2.0, "deg") * kDeg;
}

void read_zigzag(config::Section s, ZigzagConfig& z) {
  z.depth_m = s.number("depth_mm", z.depth_m / kMm, 40.0, 250.0, "mm") * kMm;
  z.pins_per_row = static_cast<int>(s.integer("pins_per_row", z.pins_per_row, 2, 20));
  z.pitch_m = s.number("pitch_mm", z.pitch_m / kMm, 2.0, 40.0, "mm") * kMm;
  z.row_gap_m = s.number("row_gap_mm", z.row_gap_m / kMm, 2.0, 60.0, "mm") * kMm;
  z.pin_radius_m = s.number("pin_radius_mm", z.pin_radius_m / kMm, 0.1, 10.0, "mm") * kMm;
  z.lift_m = s.number("lift_mm", z.lift_m / kMm, 0.0, 20.0, "mm") * kMm;
  z.move_s = s.number("move_s", z.move_s, 0.2, 10.0, "s");
  z.dwell_s = s.number("dwell_s", z.dwell_s, 0.0, 10.0, "s");
  z.aim_sigma_m = s.number("aim_sigma_mm", z.aim_sigma_m / kMm, 0.0, 5.0, "mm") * kMm;
  z.passes = static_cast<int>(s.integer("passes", z.passes, 1, 10));
  z.tremor_position_rms_m = s.number("tremor_position_rms_mm", z.tremor_position_rms_m / kMm, 0.0, 2.0, "mm") * kMm;
  z.tremor_orientation_rms_rad =
      s.number("tremor_orientation_rms_deg", z.tremor_orientation_rms_rad / kDeg, 0.0, 2.0, "deg") * kDeg;
}

void read_sweep(config::Section s, SweepConfig& w) {
  w.duration_s = s.number("duration_s", w.duration_s, 1.0, 600.0, "s");
  const std::int64_t n = s.integer("machines", static_cast<std::int64_t>(w.arms.size()), 0, 16);
  if (n > 0) {
    const std::size_t m = static_cast<std::size_t>(n);
    const std::vector<double> delay = s.numbers("transport_delay_s", std::nullopt, m, 0.0, 0.05, "s");
    const std::vector<double> fn = s.numbers("natural_frequency_hz", std::nullopt, m, 1.0, 200.0, "Hz");
    const std::vector<double> zeta = s.numbers("damping_ratio", std::nullopt, m, 0.5, 5.0, "");
    w.arms.clear();
    for (std::size_t i = 0; i < m; ++i) {
      ArmResponse a;
      a.transport_delay_s = delay[i];
      a.natural_frequency_hz = fn[i];
      a.damping_ratio = zeta[i];
      w.arms.push_back(a);
    }
  }
  const std::int64_t k = s.integer("model_errors", static_cast<std::int64_t>(w.model_frequency_factors.size()), 0, 16);
  if (k > 0) {
    const std::size_t m = static_cast<std::size_t>(k);
    w.model_frequency_factors = s.numbers("model_frequency_factor", std::nullopt, m, 0.2, 5.0, "");
    w.model_delay_offsets_s = s.numbers("model_delay_offset_s", std::nullopt, m, -0.05, 0.05, "s");
  }
}

}  // namespace

daemon::ResponseModel arm_model_for(const ArmResponse& arm) {
  daemon::ResponseModel m;
  m.delay_s = 0.001 + arm.transport_delay_s + 0.001 * arm.send_period_ms;
  m.natural_frequency_hz = arm.natural_frequency_hz;
  m.damping_ratio = arm.damping_ratio;
  return m;
}

ExperimentSetup load_setup(const std::string& path, const std::string& repo_root, const std::string& daemon_config) {
  config::Section root = config::Section::load_file(path);
  ExperimentSetup s;
  s.source = path;
  const std::string file_daemon = root.text("daemon_config", std::string("config/sim.yaml"));
  const std::string daemon_rel = daemon_config.empty() ? file_daemon : daemon_config;
  s.daemon_config_path = daemon_rel.empty() || daemon_rel[0] == '/' ? daemon_rel : repo_root + "/" + daemon_rel;
  s.daemon = daemon::load_config(s.daemon_config_path);
  s.seed = static_cast<std::uint64_t>(root.integer("seed", 1, 0, 0x7FFFFFFF));
  if (auto a = root.optional_section("arm")) read_arm(*a, s.arm);
  if (auto w = root.optional_section("wrist")) read_wrist(*w, s.wrist);
  if (auto c = root.optional_section("response_compensation")) {
    daemon::read_response_compensation(*c, s.daemon.response_compensation);
  }
  s.daemon.response_compensation.period_s = s.daemon.loop.period_s;
  if (const auto e = daemon::validate(s.daemon.response_compensation); e != daemon::CompensationConfigError::kOk) {
    throw root.error("response_compensation", fmt::format("unusable: {}", daemon::to_string(e)));
  }
  if (auto h = root.optional_section("hand")) read_hand(*h, s.hand);
  if (auto r = root.optional_section("experiment_a")) read_rotation(*r, s.rotation);
  if (auto z = root.optional_section("experiment_b")) read_zigzag(*z, s.zigzag);
  if (auto w = root.optional_section("sweep")) read_sweep(*w, s.sweep);
  root.finish();
  return s;
}

iiwa_sim::Config arm_sim_config(const ExperimentSetup& s) {
  iiwa_sim::Config c = default_arm_sim_config();
  c.send_period_ms = s.arm.send_period_ms;
  c.servo.transport_delay_s = s.arm.transport_delay_s;
  c.servo.natural_frequency_hz = s.arm.natural_frequency_hz;
  c.servo.damping_ratio = s.arm.damping_ratio;
  c.seed = s.seed;
  return c;
}

wrist_node::NodeOptions wrist_node_options(const ExperimentSetup& s) {
  wrist_node::NodeOptions o;
  o.controller.pid.kp_N_per_m = static_cast<float>(s.wrist.kp_N_per_m);
  o.controller.pid.ki_N_per_m_s = static_cast<float>(s.wrist.ki_N_per_m_s);
  o.controller.pid.kd_N_s_per_m = static_cast<float>(s.wrist.kd_N_s_per_m);
  o.controller.trajectory.max_bend_rate_rad_per_s = static_cast<float>(s.wrist.max_bend_rate_rad_s);
  o.plant.moving_mass_kg = static_cast<float>(s.wrist.moving_mass_kg);
  o.plant.seed = static_cast<std::uint32_t>(s.seed * 2654435761u) | 1u;
  return o;
}

daemon::Config daemon_config(const ExperimentSetup& s, const Variant& v) {
  daemon::Config c = s.daemon;
  c.instrument.ik = v.ik;
  c.response_compensation.enabled = v.compensation;
  return c;
}

std::vector<Variant> standard_variants() {
  return {
      {"exact_uncompensated", daemon::IkMode::kExact, false},
      {"exact_compensated", daemon::IkMode::kExact, true},
      {"vlri_uncompensated", daemon::IkMode::kVlri, false},
      {"vlri_compensated", daemon::IkMode::kVlri, true},
  };
}

}  // namespace laprob::experiments
