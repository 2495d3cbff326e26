// laprob_kinematics_walkthrough: solves and prints the full tip-to-joints chain for a few
// representative tip targets in the trocar frame, with the default installation.
#include <fmt/core.h>

#include <cmath>
#include <cstring>
#include <optional>

#include "laprob/common/rcm_chain.hpp"

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Target {
  const char* what;
  laprob::vlri::Joints q;  // the target is the instrument's FK of these joints
};

void print_solution(const laprob::rcm::Config& cfg, const Eigen::Isometry3d& target,
                    const laprob::rcm::Solution& s) {
  const laprob::vlri::Joints& v = s.instrument;
  fmt::print("  instrument  phi {:8.3f} deg  psi {:8.3f} deg  rho {:8.3f} mm  gamma {:8.3f} deg  alpha {:8.3f} deg  beta {:8.3f} deg\n",
             v.phi_rad / kDeg, v.psi_rad / kDeg, v.rho_m * 1e3, v.gamma_rad / kDeg, v.alpha_rad / kDeg, v.beta_rad / kDeg);
  const Eigen::Vector3d f = s.T_base_flange.translation();
  fmt::print("  flange      ({:8.2f}, {:8.2f}, {:8.2f}) mm in the arm base frame\n", f.x() * 1e3, f.y() * 1e3, f.z() * 1e3);
  fmt::print("  arm joints ");
  for (int i = 0; i < 7; ++i) fmt::print(" A{} {:8.3f}", i + 1, s.arm.q_rad[i] / kDeg);
  fmt::print("  deg\n");
  fmt::print("  arm angle   {:8.3f} deg, elbow GC ({:+d},{:+d},{:+d}), closest joint {:6.2f} deg from its limit\n",
             s.arm.arm_angle_rad / kDeg, s.arm.gc.gc2, s.arm.gc.gc4, s.arm.gc.gc6, s.arm.min_limit_distance_rad / kDeg);
  const Eigen::Isometry3d tip = laprob::rcm::tip_from_joints(cfg, s.arm.q_rad, v.alpha_rad, v.beta_rad);
  const double pos_err = (tip.translation() - target.translation()).norm();
  const double rot_err = Eigen::AngleAxisd(tip.linear().transpose() * target.linear()).angle();
  fmt::print("  check       tip error from arm FK {:.3e} mm, {:.3e} deg; RCM error {:.3e} mm\n", pos_err * 1e3,
             rot_err / kDeg, s.rcm_error_m * 1e3);
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      fmt::print("usage: laprob_kinematics_walkthrough\n"
                 "Solves tip target (trocar frame) -> virtual instrument -> flange -> iiwa 7 R800 joints\n"
                 "for a few representative targets and prints every stage with its checks.\n");
      return 0;
    }
    fmt::print(stderr, "laprob_kinematics_walkthrough: unknown argument '{}' (try --help)\n", argv[i]);
    return 2;
  }
  const laprob::rcm::Config cfg;
  const Eigen::Vector3d trocar = cfg.T_base_trocar.translation();
  fmt::print("laprob kinematics walkthrough\n");
  fmt::print("trocar at ({:.0f}, {:.0f}, {:.0f}) mm in the arm base frame; d = {:.1f} mm, L = {:.0f} mm\n\n",
             trocar.x() * 1e3, trocar.y() * 1e3, trocar.z() * 1e3, cfg.instrument.tool_length_m * 1e3,
             cfg.instrument.shaft_length_m * 1e3);
  const Target targets[] = {
      {"straight in, tip at 135 mm depth (the paper's experiment A point)", {0, 0, 0.123, 0, 0, 0}},
      {"pivoted 20 deg / -15 deg, 100 mm deep", {20 * kDeg, -15 * kDeg, 0.10, 0, 0, 0}},
      {"wrist bent 60 deg pitch, 30 deg yaw, rolled 90 deg", {10 * kDeg, 5 * kDeg, 0.12, 90 * kDeg, 60 * kDeg, 30 * kDeg}},
      {"rolled to -120 deg, pivoted 25 deg", {25 * kDeg, 0, 0.15, -120 * kDeg, -20 * kDeg, 10 * kDeg}},
      {"wrist centre 2 mm from the trocar (near rho = 0)", {0, 0, 0.002, 0, 0, 0}},
      {"wrist pitch 89.5 deg (near alpha = 90 deg)", {0, 0, 0.12, 0, 89.5 * kDeg, 0}},
  };
  int solved = 0;
  for (const Target& t : targets) {
    const Eigen::Isometry3d target = laprob::vlri::forward_kinematics(cfg.instrument, t.q);
    const Eigen::Vector3d p = target.translation();
    fmt::print("target: {}\n  tip         ({:8.2f}, {:8.2f}, {:8.2f}) mm in the trocar frame\n", t.what,
               p.x() * 1e3, p.y() * 1e3, p.z() * 1e3);
    laprob::rcm::Solution s;
    // Each target on its own (no previous cycle): the arm takes its most comfortable arm angle.
    const laprob::rcm::Result r =
        laprob::rcm::tip_to_joints(cfg, target, std::nullopt, laprob::rcm::ArmPreference{}, s);
    if (r.ok()) {
      print_solution(cfg, target, s);
      ++solved;
    } else {
      fmt::print("  refused     {}: {}\n", laprob::rcm::to_string(r.status),
                 r.status == laprob::rcm::Status::kInstrumentRefused ? laprob::vlri::to_string(r.instrument)
                                                                     : laprob::iiwa7::to_string(r.arm));
    }
    fmt::print("\n");
  }
  fmt::print("solved {} of {} targets; the last two are refused on purpose (singular)\n", solved,
             static_cast<int>(sizeof(targets) / sizeof(targets[0])));
  return solved == 4 ? 0 : 1;
}
