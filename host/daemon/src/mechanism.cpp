#include "laprob/daemon/mechanism.hpp"

#include <fmt/format.h>

#include <optional>
#include <stdexcept>

namespace laprob::daemon {

arms::Mount mechanism_mount(const Config& c) {
  arms::Mount m;
  m.T_base_trocar = c.rcm.T_base_trocar;
  m.T_flange_ee = c.rcm.T_flange_ee;
  m.shaft_length_m = c.instrument.exact.shaft_length_m;
  return m;
}

arms::AnyMechanism build_mechanism(const Config& c) {
  const arms::Mount mount = mechanism_mount(c);
  if (!c.mechanism) return arms::AnyMechanism(arms::Iiwa7ClosedForm(c.rcm.arm, mount));
  arms::DescriptionCheck check;
  std::optional<arms::AnyMechanism> m = arms::AnyMechanism::create(*c.mechanism, mount, check);
  if (!m) {
    throw std::invalid_argument(
        fmt::format("mechanism {}: {} (joint {})", c.mechanism->name, arms::to_string(check.error), check.joint));
  }
  if (m->joint_count() < 6 || m->joint_count() > iiwa7::kNumJoints) {
    throw std::invalid_argument(fmt::format("mechanism {}: {} joints; the arm link (FRI) drives 6 or 7",
                                            c.mechanism->name, m->joint_count()));
  }
  return std::move(*m);
}

fri::ClientConfig arm_link_config(const Config& c, const arms::Mechanism& m) {
  fri::ClientConfig f = c.arm.client;
  const int n = m.joint_count();
  fri::GuardConfig& g = f.guard;
  g.joint_count = n;
  // The slots beyond n hold 0 (the guard never moves them).
  g.arm.q_min_rad.setZero();
  g.arm.q_max_rad.setZero();
  g.arm.qd_max_rad_s.setOnes();
  for (int i = 0; i < n; ++i) {
    g.arm.q_min_rad[i] = m.limits().min[i];
    g.arm.q_max_rad[i] = m.limits().max[i];
    g.arm.qd_max_rad_s[i] = m.limits().max_speed[i];
  }
  return f;
}

}  // namespace laprob::daemon
