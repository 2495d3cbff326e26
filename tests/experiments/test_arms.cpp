// Experiment A (rotation about a fixed tip, lockstep) on other driving mechanisms by configuration
// only (issue 9): the experiments file as shipped, the daemon's configuration replaced by
// config/sim-generic-iiwa.yaml (the generic DLS solver on the iiwa's DH) or config/sim-ur5e.yaml
// (the 6-axis UR5e; the rig gives the simulated arm the same joints, limits and speeds). The tip
// is held as on the iiwa's closed form, and the joint targets hold the RCM to 1e-6 m.
#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "laprob/daemon/mechanism.hpp"
#include "laprob/experiments/rotation_experiment.hpp"
#include "laprob/experiments/setup.hpp"

namespace laprob::experiments {
namespace {

const std::string kRoot = LAPROB_SOURCE_DIR;

ExperimentSetup short_setup(const std::string& daemon_config = "") {
  ExperimentSetup s = load_setup(kRoot + "/config/experiments.yaml", kRoot, daemon_config);
  s.rotation.duration_s = 8.0;
  return s;
}

struct Rcm {
  double ik_max_m = 0.0;    // trocar to shaft line, FK of the IK's joint targets
  double meas_max_m = 0.0;  // ... of the measured joints (the arm's lag)
  double slot7_max = 0.0;   // |7th joint slot| of IK, sent and measured joints
};

Rcm rcm_of(const ExperimentSetup& s, const RotationResult& r) {
  const arms::AnyMechanism m = daemon::build_mechanism(s.daemon);
  const int n = m.joint_count();
  Rcm out;
  for (const Sample& x : r.samples) {
    out.ik_max_m = std::max(out.ik_max_m, m.rcm_error_m(arms::Joints(x.arm_ik_rad.head(n))));
    out.meas_max_m = std::max(out.meas_max_m, m.rcm_error_m(arms::Joints(x.arm_meas_rad.head(n))));
    if (n < 7) {
      out.slot7_max = std::max({out.slot7_max, std::abs(x.arm_ik_rad[6]), std::abs(x.arm_sent_rad[6]),
                                std::abs(x.arm_meas_rad[6])});
    }
  }
  return out;
}

void print(const char* name, const RotationResult& r, const Rcm& c) {
  std::printf("experiment A (compensated, 8 s) on %s: spread %.4f %.4f %.4f mm, error max %.4f mm, RCM max %.2e mm "
              "(IK joints) %.5f mm (measured), arm guard limited %llu\n",
              name, r.exec_m.stddev().x() * 1e3, r.exec_m.stddev().y() * 1e3, r.exec_m.stddev().z() * 1e3,
              r.error_m.max() * 1e3, c.ik_max_m * 1e3, c.meas_max_m * 1e3,
              static_cast<unsigned long long>(r.arm_guard_limited));
}

TEST(ExperimentArms, ExperimentARunsOnTheUr5eAndTheGenericDhIiwaByConfigurationOnly) {
  const Variant v{"exact_compensated", daemon::IkMode::kExact, true};
  const ExperimentSetup cf = short_setup();
  const RotationResult a = run_rotation(cf, v, true);
  ASSERT_TRUE(a.ok) << a.error;
  const ExperimentSetup g = short_setup("config/sim-generic-iiwa.yaml");
  ASSERT_TRUE(g.daemon.mechanism.has_value());
  const RotationResult b = run_rotation(g, v, true);
  ASSERT_TRUE(b.ok) << b.error;
  const ExperimentSetup u = short_setup("config/sim-ur5e.yaml");
  ASSERT_TRUE(u.daemon.mechanism.has_value());
  EXPECT_EQ(u.daemon.mechanism->joint_count, 6);
  EXPECT_NE(u.daemon_config_path.find("sim-ur5e.yaml"), std::string::npos);
  const RotationResult c = run_rotation(u, v, true);
  ASSERT_TRUE(c.ok) << c.error;
  const Rcm ra = rcm_of(cf, a), rb = rcm_of(g, b), rc = rcm_of(u, c);
  print("iiwa7_closed_form", a, ra);
  print("serial_dls (iiwa DH)", b, rb);
  print("serial_dls (ur5e)", c, rc);

  for (const RotationResult* r : {&b, &c}) {
    EXPECT_EQ(r->exec_m.count(), 8000u);
    EXPECT_GT(r->coverage.max_bend_rad, 0.6);  // the tool really turned
    EXPECT_EQ(r->ik_refused, 0u);
    EXPECT_EQ(r->arm_guard_refused, 0u);
    // The bounds of the iiwa's closed form (test_short_runs): spread under 0.06 mm, error under 0.2 mm.
    EXPECT_LT(r->exec_m.stddev().maxCoeff(), 0.06e-3);
    EXPECT_LT(r->error_m.max(), 0.2e-3);
    EXPECT_LT(r->cmd_m.stddev().maxCoeff(), 1e-9);  // the commanded tip is held still
  }
  // The joint targets hold the RCM (issue 9: <= 1e-6 m); the measured arm within the lag's 0.05 mm.
  EXPECT_LE(rb.ik_max_m, 1e-6);
  EXPECT_LE(rc.ik_max_m, 1e-6);
  EXPECT_LT(rb.meas_max_m, 0.05e-3);
  EXPECT_LT(rc.meas_max_m, 0.05e-3);
  // The 6-axis arm: the 7th slot never commanded, never moved.
  EXPECT_EQ(rc.slot7_max, 0.0);
  // The generic iiwa: the closed form's figures (the same arm).
  EXPECT_NEAR(b.error_m.max(), a.error_m.max(), 0.1 * a.error_m.max() + 5e-6);
}

}  // namespace
}  // namespace laprob::experiments
