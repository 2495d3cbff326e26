// The driving mechanism as a module of the daemon (issue 9): the `mechanism:` section selects it
// (the iiwa closed form by default, a DH description through the generic DLS solver, ...), its
// errors name file, line and key; and the whole simulated robot (lockstep daemon + iiwa simulator
// + wrist node + scripted operator) follows the default script with the generic-DH iiwa by a
// change of configuration only, as closely as with the closed form.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "laprob/config/reader.hpp"
#include "laprob/daemon/mechanism.hpp"
#include "rig.hpp"

namespace laprob::daemon::test {
namespace {

// ---- configuration ---------------------------------------------------------------------------

TEST(DaemonMechanism, DefaultIsTheClosedForm) {
  const Config sim = sim_config();
  EXPECT_FALSE(sim.mechanism.has_value());
  EXPECT_FALSE(load_config(source_path("config/real-hardware.yaml")).mechanism.has_value());
  const arms::AnyMechanism m = build_mechanism(sim);
  EXPECT_EQ(m.kind(), arms::Kind::kIiwa7ClosedForm);
  EXPECT_EQ(m.joint_count(), 7);
  // The closed form on rcm.arm (its margin, limits) with rcm's trocar and tool mount.
  const auto* cf = std::get_if<arms::Iiwa7ClosedForm>(&m.implementation());
  ASSERT_NE(cf, nullptr);
  EXPECT_DOUBLE_EQ(cf->config().limit_margin_rad, sim.rcm.arm.limit_margin_rad);
  EXPECT_TRUE(m.mount().T_base_trocar.isApprox(sim.rcm.T_base_trocar, 1e-15));
  EXPECT_TRUE(m.mount().T_flange_ee.isApprox(sim.rcm.T_flange_ee, 1e-15));
  // Same FK as the closed form's own chain.
  const iiwa7::Joints q = (iiwa7::Joints() << 0.1, 0.5, -0.2, -1.2, 0.3, 0.8, -0.4).finished();
  EXPECT_LT((m.shaft_pose(arms::Joints(q)).matrix() - rcm::ee_from_arm(sim.rcm, q).matrix()).norm(), 1e-14);
  EXPECT_NEAR(m.rcm_error_m(arms::Joints(q)), rcm::rcm_error_m(sim.rcm, q), 1e-14);
}

TEST(DaemonMechanism, GenericIiwaConfigSelectsTheDlsSolverOnTheIiwaTable) {
  const Config g = load_config(source_path("config/sim-generic-iiwa.yaml"));
  ASSERT_TRUE(g.mechanism.has_value());
  EXPECT_EQ(g.mechanism->kind, arms::Kind::kSerialDls);
  EXPECT_EQ(g.mechanism->name, "iiwa7_r800");
  EXPECT_EQ(g.mechanism->joint_count, 7);
  const arms::AnyMechanism m = build_mechanism(g);
  EXPECT_EQ(m.kind(), arms::Kind::kSerialDls);
  // The same arm: the DH table's FK equals the closed form's.
  const arms::AnyMechanism cf = build_mechanism(sim_config());
  const arms::Joints q = (arms::Joints(7) << 0.3, -0.7, 0.9, 1.1, -0.5, -0.6, 1.3).finished();
  EXPECT_LT((m.flange_pose(q).matrix() - cf.flange_pose(q).matrix()).norm(), 1e-12);
  // The rest of the file is sim.yaml's.
  const Config sim = sim_config();
  EXPECT_TRUE(g.rcm.T_base_trocar.isApprox(sim.rcm.T_base_trocar, 0.0));
  EXPECT_EQ(g.instrument.home_rho_m, sim.instrument.home_rho_m);
}

TEST(DaemonMechanism, InlineDescriptionAndFileRelativeToTheConfig) {
  // Inline: the closed form written out (as config/arms/iiwa7_r800.yaml), limits narrowed.
  const std::string inline_text =
      "mechanism:\n"
      "  name: narrow_iiwa\n"
      "  kind: serial_dls\n"
      "  joints:\n"
      "    j1: {alpha_deg: -90.0, d_m: 0.340, min_deg: -160.0, max_deg: 160.0, max_speed_deg_s: 98.0}\n"
      "    j2: {alpha_deg: 90.0, min_deg: -120.0, max_deg: 120.0, max_speed_deg_s: 98.0}\n"
      "    j3: {alpha_deg: 90.0, d_m: 0.400, min_deg: -170.0, max_deg: 170.0, max_speed_deg_s: 100.0}\n"
      "    j4: {alpha_deg: -90.0, min_deg: -120.0, max_deg: 120.0, max_speed_deg_s: 130.0}\n"
      "    j5: {alpha_deg: -90.0, d_m: 0.400, min_deg: -170.0, max_deg: 170.0, max_speed_deg_s: 140.0}\n"
      "    j6: {alpha_deg: 90.0, min_deg: -120.0, max_deg: 120.0, max_speed_deg_s: 180.0}\n"
      "    j7: {d_m: 0.126, min_deg: -175.0, max_deg: 175.0, max_speed_deg_s: 180.0}\n"
      "  home_deg: [0.0, 35.0, 0.0, -90.0, 0.0, 55.0, 0.0]\n"
      "  dls: {elbow_frame: 3, max_iterations: 40}\n";
  const Config c = load_config_string(inline_text, "inline.yaml");
  ASSERT_TRUE(c.mechanism.has_value());
  EXPECT_EQ(c.mechanism->name, "narrow_iiwa");
  EXPECT_EQ(c.mechanism->dls.max_iterations, 40);
  EXPECT_NEAR(build_mechanism(c).limits().max[0], 160.0 * 0.017453292519943295, 1e-12);
  // file: relative to the daemon file's directory (here config/), no kind override: the closed form.
  const Config f = load_config_string("mechanism:\n  file: arms/iiwa7_r800.yaml\n", source_path("config/x.yaml"));
  ASSERT_TRUE(f.mechanism.has_value());
  EXPECT_EQ(f.mechanism->kind, arms::Kind::kIiwa7ClosedForm);
  EXPECT_EQ(build_mechanism(f).kind(), arms::Kind::kIiwa7ClosedForm);
}

// Loads `text` (named as a file in config/, so relative paths find config/arms) and expects an
// error at `key` on `line` whose message contains `words`.
void expect_error(const std::string& text, const std::string& key, int line, const std::string& words) {
  SCOPED_TRACE(text);
  try {
    load_config_string(text, source_path("config/bad.yaml"));
    ADD_FAILURE() << "no error";
  } catch (const config::Error& e) {
    EXPECT_EQ(e.key_path(), key) << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
  }
}

TEST(DaemonMechanism, ConfigErrorsNameFileLineAndKey) {
  // A typo beside file:.
  expect_error("loop: {period_s: 0.001}\nmechanism:\n  file: arms/iiwa7_r800.yaml\n  knd: serial_dls\n",
               "mechanism.knd", 4, "knd");
  // A kind that is not one of the three.
  expect_error("mechanism:\n  file: arms/iiwa7_r800.yaml\n  kind: newton\n", "mechanism.kind", 3, "serial_dls");
  // A missing file.
  expect_error("mechanism:\n  file: arms/nonexistent.yaml\n", "mechanism.file", 2, "nonexistent.yaml");
  // The 4-joint PSM-like mechanism: the FRI arm link drives 6 or 7 joints (the UR5e's 6 are fine).
  expect_error("mechanism:\n  file: arms/psm_like.yaml\n", "mechanism.file", 2, "4 joints");
  EXPECT_EQ(load_config_string("mechanism:\n  file: arms/ur5e.yaml\n", source_path("config/x.yaml")).mechanism->joint_count, 6);
  // The closed form on a table that is not the iiwa's.
  expect_error("mechanism:\n  file: arms/ur5e.yaml\n  kind: iiwa7_closed_form\n", "mechanism.kind", 3,
               "iiwa7_closed_form refuses");
  // Inline: a range the wrong way round, an out-of-range value, an unknown key inside a joint.
  const std::string joints =
      "    j2: {alpha_deg: 90.0, min_deg: -120.0, max_deg: 120.0, max_speed_deg_s: 98.0}\n"
      "    j3: {alpha_deg: 90.0, d_m: 0.4, min_deg: -170.0, max_deg: 170.0, max_speed_deg_s: 100.0}\n"
      "    j4: {alpha_deg: -90.0, min_deg: -120.0, max_deg: 120.0, max_speed_deg_s: 130.0}\n"
      "    j5: {alpha_deg: -90.0, d_m: 0.4, min_deg: -170.0, max_deg: 170.0, max_speed_deg_s: 140.0}\n"
      "    j6: {alpha_deg: 90.0, min_deg: -120.0, max_deg: 120.0, max_speed_deg_s: 180.0}\n"
      "    j7: {d_m: 0.126, min_deg: -175.0, max_deg: 175.0, max_speed_deg_s: 180.0}\n";
  const std::string head = "mechanism:\n  name: x\n  kind: serial_dls\n  joints:\n";
  expect_error(head + "    j1: {alpha_deg: -90.0, d_m: 0.34, min_deg: 10.0, max_deg: -10.0, max_speed_deg_s: 98.0}\n" +
                   joints,
               "mechanism.joints.j1.max_deg", 5, "must exceed");
  expect_error(head + "    j1: {alpha_deg: -90.0, d_m: 9.0, min_deg: -10.0, max_deg: 10.0, max_speed_deg_s: 98.0}\n" +
                   joints,
               "mechanism.joints.j1.d_m", 5, "d_m");
  expect_error(head + "    j1: {alpha_deg: -90.0, d_m: 0.34, min_deg: -10.0, max_deg: 10.0, max_sped_deg_s: 98.0}\n" +
                   joints,
               "mechanism.joints.j1", 5, "missing required key 'max_speed_deg_s'");
  expect_error(head + "    j1: {alpha_deg: -90.0, d_m: 0.34, min_deg: -10.0, max_deg: 10.0, max_speed_deg_s: 98.0, "
                      "gain: 1.0}\n" + joints,
               "mechanism.joints.j1.gain", 5, "unknown key");
  // Five joints inline: a serial arm has 6 or 7.
  expect_error(head + "    j1: {alpha_deg: -90.0, d_m: 0.34, min_deg: -10.0, max_deg: 10.0, max_speed_deg_s: 98.0}\n" +
                   joints.substr(0, joints.rfind("    j6")),
               "mechanism.joints", 5, "5 joints");  // a section's line is that of its first entry
}

// ---- the simulated robot ---------------------------------------------------------------------

struct Tracking {
  std::uint64_t n = 0;
  double sq = 0.0, tip_max = 0.0, model_max = 0.0, rcm_max = 0.0;
  double rcm_cmd_max = 0.0;  // trocar to shaft line, FK of the commanded joints (the IK's own RCM)
  int arm_joint_count = 0;   // lcmt_robot_state.arm_joint_count
  double slot7_max = 0.0;    // largest |7th slot| commanded or measured (0 on a 6-axis arm)
  std::uint64_t ik_refused = 0;
  double dls_iterations_per_cycle = 0.0;
  double update_us_mean = 0.0;  // wall clock per Core::update while following (printed only)
  double rms() const { return n ? std::sqrt(sq / static_cast<double>(n)) : 0.0; }
};

// The default script (~33 s: pivots, insertion, clutch, roll, wrist bends, gripper, tissue) on
// the lockstep rig with `cfg`.
Tracking run_script(const Config& cfg, const char* name) {
  Rig r(cfg);
  EXPECT_TRUE(r.bring_up()) << "state " << to_string(r.core().state()) << " fault " << to_string(r.core().fault());
  r.start_operator(1);
  Tracking t;
  double update_s = 0.0;
  for (int k = 0; k < 40000 && !r.op()->finished(); ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const Output& o = r.cycle();
    const auto t1 = std::chrono::steady_clock::now();
    EXPECT_NE(o.state, DaemonState::kFault) << to_string(o.fault);
    if (o.state == DaemonState::kFault) break;
    if (o.state == DaemonState::kFollowing) {
      ++t.n;
      t.sq += o.tip_error_m * o.tip_error_m;
      t.tip_max = std::max(t.tip_max, o.tip_error_m);
      t.model_max = std::max(t.model_max, o.tip_model_error_m);
      t.rcm_max = std::max(t.rcm_max, o.rcm_error_m);
      const arms::Mechanism& m = r.core().mechanism();
      t.rcm_cmd_max = std::max(t.rcm_cmd_max, m.rcm_error_m(arms::Joints(o.arm_q_cmd_rad.head(m.joint_count()))));
      t.arm_joint_count = o.robot_state.arm_joint_count;
      if (m.joint_count() < 7) {
        t.slot7_max = std::max({t.slot7_max, std::abs(o.robot_state.arm_q_cmd_rad[6]),
                                std::abs(o.robot_state.arm_q_meas_rad[6]), std::abs(r.sim().state().q_rad[6])});
      }
      update_s += std::chrono::duration<double>(t1 - t0).count();
    }
  }
  EXPECT_TRUE(r.op()->finished());
  t.ik_refused = r.core().stats().ik_refused;
  t.dls_iterations_per_cycle = static_cast<double>(r.core().stats().mechanism_iterations) /
                               std::max(1.0, static_cast<double>(r.core().stats().following_cycles));
  t.update_us_mean = t.n ? 1e6 * update_s / static_cast<double>(t.n) : 0.0;
  std::printf("mechanism %s: following %.2f s, tip error rms %.4f mm max %.4f mm, model error max %.2e mm, "
              "RCM error max %.5f mm (commanded joints %.2e mm), ik refused %llu, DLS iterations %.2f/cycle, "
              "rig cycle %.1f us\n",
              name, static_cast<double>(t.n) * 1e-3, t.rms() * 1e3, t.tip_max * 1e3, t.model_max * 1e3,
              t.rcm_max * 1e3, t.rcm_cmd_max * 1e3, static_cast<unsigned long long>(t.ik_refused), t.dls_iterations_per_cycle,
              t.update_us_mean);
  return t;
}

TEST(DaemonMechanism, SimulatedRobotFollowsWithTheGenericDhIiwaByConfigurationOnly) {
  const Tracking cf = run_script(sim_config(), "iiwa7_closed_form");
  const Tracking g = run_script(load_config(source_path("config/sim-generic-iiwa.yaml")), "serial_dls (iiwa DH)");
  // The closed form as before issue 9 (test_end_to_end's bounds).
  EXPECT_GT(cf.n, 15000u);
  EXPECT_LT(cf.rms(), 0.4e-3);
  EXPECT_LT(cf.tip_max, 1.0e-3);
  EXPECT_LT(cf.rcm_max, 0.05e-3);
  EXPECT_EQ(cf.dls_iterations_per_cycle, 0.0);
  // The generic solver: the same bounds, and within 10 % (+ 10 um) of the closed form's figures.
  EXPECT_GT(g.n, 15000u);
  EXPECT_LT(g.rms(), 0.4e-3);
  EXPECT_LT(g.tip_max, 1.0e-3);
  EXPECT_LT(g.model_max, 1e-8);   // the instrument IK is the same exact one
  EXPECT_LT(g.rcm_max, 0.05e-3);  // the RCM holds through the flange mapping
  EXPECT_NEAR(g.rms(), cf.rms(), 0.1 * cf.rms() + 10e-6);
  EXPECT_NEAR(g.tip_max, cf.tip_max, 0.1 * cf.tip_max + 10e-6);
  EXPECT_LT(g.rcm_max, cf.rcm_max + 10e-6);
  EXPECT_EQ(g.ik_refused, cf.ik_refused);
  EXPECT_LE(g.rcm_cmd_max, 1e-6);
  EXPECT_EQ(g.arm_joint_count, 7);
  // Warm-started each cycle from the last joints: a few iterations, far under the budget.
  EXPECT_GT(g.dls_iterations_per_cycle, 0.0);
  EXPECT_LT(g.dls_iterations_per_cycle, 6.0);
}

TEST(DaemonMechanism, Ur5eConfigDrivesSixJointsThroughTheArmLink) {
  const Config u = load_config(source_path("config/sim-ur5e.yaml"));
  ASSERT_TRUE(u.mechanism.has_value());
  EXPECT_EQ(u.mechanism->name, "ur5e");
  const arms::AnyMechanism m = build_mechanism(u);
  EXPECT_EQ(m.kind(), arms::Kind::kSerialDls);
  EXPECT_EQ(m.joint_count(), 6);
  // The command guard on the UR5e's 6 joints, its limits and speeds; the 7th slot held at 0.
  const fri::ClientConfig f = arm_link_config(u, m);
  EXPECT_EQ(f.guard.joint_count, 6);
  for (int i = 0; i < 6; ++i) {
    EXPECT_DOUBLE_EQ(f.guard.arm.q_min_rad[i], m.limits().min[i]);
    EXPECT_DOUBLE_EQ(f.guard.arm.q_max_rad[i], m.limits().max[i]);
    EXPECT_DOUBLE_EQ(f.guard.arm.qd_max_rad_s[i], m.limits().max_speed[i]);
  }
  EXPECT_NEAR(f.guard.arm.q_max_rad[2], 3.14159265358979323846, 1e-12);  // the elbow: +-180 deg
  EXPECT_EQ(f.guard.arm.q_min_rad[6], 0.0);
  EXPECT_EQ(f.guard.arm.q_max_rad[6], 0.0);
  // The simulated arm from the same description (the rig's arm_sim_for): 6 joints, the home pose,
  // gravity not modelled; the iiwa's description keeps the iiwa simulator as it was.
  const iiwa_sim::Config a = experiments::arm_sim_for(u, sim_arm_config());
  EXPECT_EQ(a.joint_count, 6);
  EXPECT_FALSE(a.gravity_modelled);
  EXPECT_NEAR(a.q_start_rad[1], -0.5 * 3.14159265358979323846, 1e-12);
  EXPECT_EQ(a.q_start_rad[6], 0.0);
  const iiwa_sim::Config g = experiments::arm_sim_for(load_config(source_path("config/sim-generic-iiwa.yaml")),
                                                      sim_arm_config());
  EXPECT_EQ(g.joint_count, 7);
  EXPECT_TRUE(g.gravity_modelled);
  EXPECT_LT((g.q_start_rad - sim_arm_config().q_start_rad).norm(), 1e-15);
  EXPECT_LT((g.arm.q_max_rad - sim_arm_config().arm.q_max_rad).norm(), 1e-12);
  EXPECT_LT((g.arm.qd_max_rad_s - sim_arm_config().arm.qd_max_rad_s).norm(), 1e-12);
}

TEST(DaemonMechanism, SimulatedRobotFollowsWithTheUr5eByConfigurationOnly) {
  const Config u = load_config(source_path("config/sim-ur5e.yaml"));
  Rig r(u);
  EXPECT_EQ(r.sim().config().joint_count, 6);
  const Tracking t = run_script(u, "serial_dls (ur5e)");
  // The same script, bounds and RCM as the iiwa's (the arm simulator's servo is the same; the arm
  // link carries 6 joints).
  EXPECT_GT(t.n, 15000u);
  EXPECT_LT(t.rms(), 0.4e-3);
  EXPECT_LT(t.tip_max, 1.0e-3);
  EXPECT_LT(t.model_max, 1e-8);
  EXPECT_LT(t.rcm_max, 0.05e-3);   // measured: the servo's lag (the iiwa's: ~1 um)
  EXPECT_LE(t.rcm_cmd_max, 1e-6);  // the joint targets hold the RCM (issue 9: <= 1e-6 m)
  EXPECT_EQ(t.arm_joint_count, 6);
  EXPECT_EQ(t.slot7_max, 0.0);     // the 7th slot: never commanded, never moved
  EXPECT_EQ(t.ik_refused, 0u);
  EXPECT_GT(t.dls_iterations_per_cycle, 0.0);
  EXPECT_LT(t.dls_iterations_per_cycle, 6.0);
}

}  // namespace
}  // namespace laprob::daemon::test
