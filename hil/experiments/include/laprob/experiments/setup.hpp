#pragma once
/// @file What the experiments run on (config/experiments.yaml): the daemon's configuration, the
/// response of the simulated arm and wrist, the compensation's models, the operator's hand, and
/// the two experiments' parameters. Read with laprob::config (units in key names, ranges checked,
/// unknown keys are errors naming file:line:key).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "laprob/daemon/config.hpp"
#include "laprob/experiments/teleop_hand.hpp"
#include "laprob/iiwa_sim/simulator.hpp"
#include "laprob/wrist_node/wrist_node.hpp"

namespace laprob::experiments {

/// The simulated arm's response (laprob_iiwa_sim's servo, servo.hpp).
struct ArmResponse {
  int send_period_ms = 1;             ///< FRI send period (the interpolation period)
  double transport_delay_s = 0.002;   ///< command arrival -> reference
  double natural_frequency_hz = 20.0; ///< joint servo f_n
  double damping_ratio = 1.0;         ///< joint servo zeta
};

/// The simulated wrist's response (the firmware's motor loop and the plant it drives).
struct WristResponse {
  double kp_N_per_m = 20000.0;         ///< PID proportional gain
  double ki_N_per_m_s = 1.0e6;         ///< PID integral gain
  double kd_N_s_per_m = 60.0;          ///< PID derivative gain
  double max_bend_rate_rad_s = 6.0;    ///< the firmware's setpoint shaping
  double moving_mass_kg = 0.05;        ///< per motor, reflected
};

/// Experiment A: rotation about a fixed tip (paper sect. IV-A).
struct RotationConfig {
  double duration_s = 71.9;                       ///< recorded at 1 kHz
  Eigen::Vector3d tip_m = Eigen::Vector3d(0.0, 0.0, 0.135);  ///< in the trocar frame
  double max_bend_rad = 1.2217304763960306;       ///< 70 deg: waypoints' largest bend
  double min_bend_fraction = 0.3;                 ///< waypoints' bend in [fraction, 1] x max
  double min_roll_rad = -1.0471975511965976;      ///< -60 deg: waypoints' roll in [min, max] (the default
  double max_roll_rad = 1.5707963267948966;       ///< 90 deg: installation has A7 at -90 deg at zero roll)
  double peak_bend_rate_rad_s = 2.0;              ///< a submovement's peak bend speed ...
  double peak_roll_rate_rad_s = 1.0;              ///< ... and roll speed (the slower one sets its duration)
  double peak_bend_accel_rad_s2 = 10.0;           ///< a submovement's peak bend acceleration ...
  double peak_roll_accel_rad_s2 = 4.0;            ///< ... and roll acceleration (the arm's A7 rolls the tool)
  double min_move_s = 0.5;                        ///< submovement duration bounds
  double max_move_s = 3.0;
  double overlap_min = 0.5;                       ///< next start after this fraction of the last move ...
  double overlap_max = 0.9;                       ///< ... and before this one
  double pause_probability = 0.15;                ///< a pause (0.1-0.6 s) instead of blending
  double tremor_orientation_rms_rad = 1.745e-3;   ///< 0.1 deg per axis at the handle
};

/// Experiment B: translational zigzag through pins (paper sect. IV-B).
struct ZigzagConfig {
  double depth_m = 0.135;          ///< the pins' heads, trocar z
  int pins_per_row = 5;            ///< row A; row B has one less, between them
  double pitch_m = 0.010;          ///< pin spacing in a row (x)
  double row_gap_m = 0.012;        ///< between the rows (y)
  double pin_radius_m = 0.0015;    ///< a pin head's radius (the circles of Fig. 10)
  double lift_m = 0.003;           ///< the tip rises this much between pins (a stitch's arc)
  double move_s = 0.9;             ///< pin to pin (minimum jerk; +-20 % seeded)
  double dwell_s = 0.3;            ///< on a pin
  double aim_sigma_m = 0.0003;     ///< the operator's aim error per axis (seeded)
  int passes = 2;                  ///< there and back
  double tremor_position_rms_m = 1.5e-4;  ///< per axis at the handle (0.15 mm)
  double tremor_orientation_rms_rad = 1.745e-3;
};

/// Experiment A again (shorter) on other arm responses, each with the compensation's arm model
/// matched to it, and on the configured arm with the model deliberately wrong (robustness).
struct SweepConfig {
  double duration_s = 30.0;
  std::vector<ArmResponse> arms;                  ///< the machines
  std::vector<double> model_frequency_factors;    ///< model f_n = factor x the arm's ...
  std::vector<double> model_delay_offsets_s;      ///< ... and model delay + offset (pairs)
};

/// The compensation's arm model for an arm response: the delay of the rig's command path (the next
/// robot cycle, the transport delay, one interpolation period) and the servo's f_n and zeta.
daemon::ResponseModel arm_model_for(const ArmResponse& arm);

/// One way of running the daemon.
struct Variant {
  std::string name;                       ///< e.g. "exact_compensated"
  daemon::IkMode ik = daemon::IkMode::kExact;
  bool compensation = false;
};

/// Everything.
struct ExperimentSetup {
  std::string source = "<defaults>";   ///< the experiments file
  std::string daemon_config_path;      ///< the daemon's YAML it names
  daemon::Config daemon;               ///< with experiments.yaml's response_compensation models
  ArmResponse arm;
  WristResponse wrist;
  std::uint64_t seed = 1;
  HandConfig hand;                     ///< approach/settle/rest and the alignment error
  RotationConfig rotation;
  ZigzagConfig zigzag;
  SweepConfig sweep;
};

/// Reads `path`; the daemon configuration it names is taken relative to `repo_root`, or
/// `daemon_config` instead when given (relative to repo_root too; e.g. config/sim-ur5e.yaml: the
/// experiments on another driving mechanism, issue 9; the rig gives the simulated arm the same
/// one). Throws config::Error naming file:line:key.
ExperimentSetup load_setup(const std::string& path, const std::string& repo_root,
                           const std::string& daemon_config = "");

/// The arm simulator configured with `s.arm` (the rig's MemoryPipe endpoint, commanding on).
iiwa_sim::Config arm_sim_config(const ExperimentSetup& s);
/// The wrist node configured with `s.wrist`.
wrist_node::NodeOptions wrist_node_options(const ExperimentSetup& s);
/// The daemon configuration of a variant.
daemon::Config daemon_config(const ExperimentSetup& s, const Variant& v);

/// The variants the report compares: exact IK with and without compensation, the paper's VLRI
/// closed form with and without it.
std::vector<Variant> standard_variants();

}  // namespace laprob::experiments
