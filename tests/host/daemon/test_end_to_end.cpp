// The daemon end to end in lockstep: enable -> connecting -> homing (wrist home-then-enable, arm
// approach to the instrument's home) -> ready -> following the scripted operator's default script
// (~29 s: pivots, insertion, clutch, roll, wrist bends, gripper) -> disable.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "rig.hpp"

namespace laprob::daemon::test {
namespace {

struct Tracking {
  std::uint64_t n = 0;
  double sq = 0.0, tip_max = 0.0, model_max = 0.0, rcm_max = 0.0;
  void add(const Output& o) {
    ++n;
    sq += o.tip_error_m * o.tip_error_m;
    tip_max = std::max(tip_max, o.tip_error_m);
    model_max = std::max(model_max, o.tip_model_error_m);
    rcm_max = std::max(rcm_max, o.rcm_error_m);
  }
  double rms() const { return n ? std::sqrt(sq / static_cast<double>(n)) : 0.0; }
};

Tracking run_script(Config cfg, Rig** keep = nullptr) {
  static std::unique_ptr<Rig> rig;
  rig = std::make_unique<Rig>(cfg);
  Rig& r = *rig;
  if (keep) *keep = &r;
  EXPECT_TRUE(r.bring_up()) << "state " << to_string(r.core().state()) << " fault " << to_string(r.core().fault());
  r.start_operator(1);
  Tracking t;
  bool followed = false;
  Eigen::Vector3d p0 = r.out().robot_state.tip_pos_meas_m[0] * Eigen::Vector3d::UnitX();
  double travel = 0.0;
  Eigen::Vector3d last(r.out().robot_state.tip_pos_meas_m[0], r.out().robot_state.tip_pos_meas_m[1],
                       r.out().robot_state.tip_pos_meas_m[2]);
  (void)p0;
  for (int k = 0; k < 40000 && !r.op()->finished(); ++k) {
    const Output& o = r.cycle();
    EXPECT_NE(o.state, DaemonState::kFault) << to_string(o.fault);
    if (o.state == DaemonState::kFault) break;
    if (o.state == DaemonState::kFollowing) {
      followed = true;
      t.add(o);
    }
    const Eigen::Vector3d p(o.robot_state.tip_pos_meas_m[0], o.robot_state.tip_pos_meas_m[1],
                            o.robot_state.tip_pos_meas_m[2]);
    travel += (p - last).norm();
    last = p;
  }
  EXPECT_TRUE(followed);
  EXPECT_TRUE(r.op()->finished());
  std::printf("ik %s: following %.2f s, tip error rms %.3f mm max %.3f mm, model error max %.4f mm, "
              "RCM error max %.4f mm, tip travel %.1f mm, ik refused %llu, newton %.2f/cycle\n",
              to_string(cfg.instrument.ik), static_cast<double>(t.n) * 1e-3, t.rms() * 1e3, t.tip_max * 1e3,
              t.model_max * 1e3, t.rcm_max * 1e3, travel * 1e3,
              static_cast<unsigned long long>(r.core().stats().ik_refused),
              static_cast<double>(r.core().stats().newton_iterations) /
                  std::max<double>(1.0, static_cast<double>(r.core().stats().following_cycles)));
  EXPECT_GT(travel, 0.05);  // the tool really moved (> 50 mm of path)
  return t;
}

TEST(DaemonEndToEnd, FollowsTheScriptedOperatorWithTheExactInstrument) {
  Rig* r = nullptr;
  const Tracking t = run_script(sim_config(), &r);
  EXPECT_GT(t.n, 15000u);              // > 15 s of the ~29 s script spent following
  EXPECT_LT(t.rms(), 0.4e-3);          // tip (FK of measured joints) vs commanded: servo lag only (0.16 mm)
  EXPECT_LT(t.tip_max, 1.0e-3);        // 0.50 mm measured
  EXPECT_LT(t.model_max, 1e-8);        // the exact IK puts the model tip on target
  EXPECT_LT(t.rcm_max, 0.05e-3);       // the shaft stays within 50 um of the trocar point (0.9 um)
  // Ends cleanly: disable -> arm holds, wrist disabled.
  r->cycle(Request::kDisable);
  EXPECT_TRUE(r->run_until([&] { return r->out().safe; }, 500));
  EXPECT_EQ(r->core().state(), DaemonState::kDisabled);
}

TEST(DaemonEndToEnd, UncorrectedVlriShowsTheWristModelError) {
  Config cfg = sim_config();
  cfg.instrument.ik = IkMode::kVlri;
  const Tracking t = run_script(cfg);
  EXPECT_GT(t.model_max, 1e-5);  // the fixed-centre model misses the real wrist's tip
  EXPECT_LT(t.model_max, 3e-3);
}

}  // namespace
}  // namespace laprob::daemon::test
