// laprob_bench_kinematics: cost of the kinematics core on one set of random reachable tip targets,
// beside Orocos KDL's joint-limited Newton-Raphson IK on the same iiwa chain and flange targets.
//   laprob_bench_kinematics --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <random>
#include <vector>

#include "laprob/common/rcm_chain.hpp"

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// One reachable tip target with what the chain answers for it (the flange target for the arm IK,
/// the true arm joints for KDL's warm start).
struct Case {
  Eigen::Isometry3d tip_trocar;
  Eigen::Isometry3d flange_base;
  laprob::rcm::Solution solution;
};

const laprob::rcm::Config& config() {
  static const laprob::rcm::Config cfg;
  return cfg;
}

/// 1000 random tip targets in a surgical workspace, each checked reachable by the full chain.
const std::vector<Case>& cases() {
  static const std::vector<Case> all = [] {
    std::vector<Case> out;
    std::mt19937_64 rng(2026);
    std::uniform_real_distribution<double> u(-1.0, 1.0), depth(0.05, 0.25);
    while (out.size() < 1000) {
      const laprob::vlri::Joints q{u(rng) * 40 * kDeg, u(rng) * 40 * kDeg, depth(rng), u(rng) * 170 * kDeg,
                                   u(rng) * 80 * kDeg, u(rng) * 80 * kDeg};
      Case c;
      c.tip_trocar = laprob::vlri::forward_kinematics(config().instrument, q);
      if (laprob::rcm::tip_to_joints(config(), c.tip_trocar, std::nullopt, {}, c.solution).ok()) {
        c.flange_base = c.solution.T_base_flange;
        out.push_back(c);
      }
    }
    return out;
  }();
  return all;
}

void BM_VlriIk(benchmark::State& state) {
  const auto& cs = cases();
  std::size_t i = 0, failed = 0;
  laprob::vlri::Joints q;
  for (auto _ : state) {
    const Case& c = cs[i++ % cs.size()];
    failed += laprob::vlri::inverse_kinematics(config().instrument, c.tip_trocar, c.solution.instrument, q) !=
              laprob::vlri::Status::kOk;
    benchmark::DoNotOptimize(q);
  }
  if (failed) state.SkipWithError("virtual-instrument IK failed on a reachable target");
}
BENCHMARK(BM_VlriIk);

void BM_IiwaIk(benchmark::State& state) {
  const auto& cs = cases();
  std::size_t i = 0, failed = 0;
  for (auto _ : state) {
    const Case& c = cs[i++ % cs.size()];
    laprob::iiwa7::SolveOptions options;
    options.gc = c.solution.arm.gc;
    options.previous_joints_rad = c.solution.arm.q_rad;
    const laprob::iiwa7::SolveResult s = laprob::iiwa7::solve(config().arm, c.flange_base, options);
    failed += s.status != laprob::iiwa7::Status::kOk;
    benchmark::DoNotOptimize(s);
  }
  if (failed) state.SkipWithError("iiwa IK failed on a reachable flange target");
}
BENCHMARK(BM_IiwaIk);

void BM_TipToJoints(benchmark::State& state) {
  const auto& cs = cases();
  std::size_t i = 0, failed = 0;
  laprob::rcm::Solution s;
  for (auto _ : state) {
    const Case& c = cs[i++ % cs.size()];
    failed += !laprob::rcm::tip_to_joints(config(), c.tip_trocar, c.solution, {}, s).ok();
    benchmark::DoNotOptimize(s);
  }
  state.counters["success_rate"] = 1.0 - static_cast<double>(failed) / static_cast<double>(state.iterations());
  if (failed) state.SkipWithError("the chain failed on a reachable target");
}
BENCHMARK(BM_TipToJoints);

/// The iiwa 7 R800 as a KDL chain, from the same DH (design.md sect. 3).
struct KdlArm {
  KDL::Chain chain;
  KDL::JntArray q_min{7}, q_max{7};
  KdlArm() {
    const double alpha[7] = {-kDeg * 90, kDeg * 90, kDeg * 90, -kDeg * 90, -kDeg * 90, kDeg * 90, 0};
    const double d[7] = {0.34, 0, 0.40, 0, 0.40, 0, 0.126};
    for (int j = 0; j < 7; ++j) {
      chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(0.0, alpha[j], d[j], 0.0)));
      q_max(static_cast<unsigned>(j)) = config().arm.q_max_rad[j];
      q_min(static_cast<unsigned>(j)) = config().arm.q_min_rad[j];
    }
  }
};

KDL::Frame to_kdl(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d& r = t.linear();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                    KDL::Vector(t.translation().x(), t.translation().y(), t.translation().z()));
}

void run_kdl(benchmark::State& state, bool warm) {
  const auto& cs = cases();
  static const KdlArm arm;
  KDL::ChainFkSolverPos_recursive fk(arm.chain);
  KDL::ChainIkSolverVel_pinv ik_vel(arm.chain);
  KDL::ChainIkSolverPos_NR_JL ik(arm.chain, arm.q_min, arm.q_max, fk, ik_vel, 100, 1e-6);
  std::vector<KDL::Frame> targets;
  std::vector<KDL::JntArray> seeds;
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> sign(0, 1);
  for (const Case& c : cs) {
    targets.push_back(to_kdl(c.flange_base));
    KDL::JntArray seed(7);
    for (unsigned j = 0; j < 7; ++j) {
      seed(j) = warm ? c.solution.arm.q_rad[j] + (sign(rng) ? 0.01 : -0.01) : 0.0;
    }
    seeds.push_back(seed);
  }
  KDL::JntArray out(7);
  std::size_t i = 0;
  std::int64_t ok = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % cs.size();
    ok += ik.CartToJnt(seeds[k], targets[k], out) >= 0;
    benchmark::DoNotOptimize(out);
  }
  state.counters["success_rate"] = static_cast<double>(ok) / static_cast<double>(state.iterations());
}

void BM_KdlNrJlWarm(benchmark::State& state) { run_kdl(state, true); }
void BM_KdlNrJlCold(benchmark::State& state) { run_kdl(state, false); }
BENCHMARK(BM_KdlNrJlWarm);
BENCHMARK(BM_KdlNrJlCold);

}  // namespace

// BM_GenericDlsWarm (issue 9): the generic damped-least-squares solver on the iiwa's own DH table
// (arms::DlsArm, 1e-10 m / 1e-10 rad), on the same flange targets as above, warm-started as in a
// 1 kHz cycle: the seed is the solution of the target one cycle earlier along a continuous motion
// (pivots 0.5 mrad, insertion 0.1 mm, roll and wrist 1 mrad per cycle), with the per-cycle
// null-space step (distance from the joint limits, 1 mrad).
#include <algorithm>

#include "laprob/common/arms/dls_arm.hpp"
#include "laprob/common/arms/examples.hpp"
#include "laprob/common/arms/iiwa7_closed_form.hpp"

namespace {

struct DlsCase {
  Eigen::Isometry3d flange;
  laprob::arms::Joints seed;
};

const std::vector<DlsCase>& dls_cases() {
  static const std::vector<DlsCase> all = [] {
    std::vector<DlsCase> out;
    for (const Case& c : cases()) {
      laprob::vlri::Joints prev = c.solution.instrument;
      prev.phi_rad -= 5e-4;
      prev.psi_rad -= 5e-4;
      prev.rho_m -= 1e-4;
      prev.gamma_rad -= 1e-3;
      prev.alpha_rad -= 1e-3;
      prev.beta_rad -= 1e-3;
      laprob::rcm::Solution s;
      if (!laprob::rcm::tip_to_joints(config(), laprob::vlri::forward_kinematics(config().instrument, prev), c.solution,
                                      {}, s)
               .ok()) {
        continue;
      }
      out.push_back(DlsCase{c.flange_base, laprob::arms::Joints(s.arm.q_rad)});
    }
    return out;
  }();
  return all;
}

void BM_GenericDlsWarm(benchmark::State& state) {
  laprob::arms::DescriptionCheck check;
  const std::optional<laprob::arms::DlsArm> arm =
      laprob::arms::DlsArm::create(laprob::arms::iiwa7_r800(laprob::arms::Kind::kSerialDls), {}, check);
  const auto& cs = dls_cases();
  std::size_t i = 0;
  std::int64_t ok = 0, iterations = 0;
  int worst = 0;
  laprob::arms::Joints q;
  for (auto _ : state) {
    const DlsCase& c = cs[i++ % cs.size()];
    const laprob::arms::Result r = arm->solve_flange(c.flange, &c.seed, nullptr, {}, q);
    ok += r.ok();
    iterations += r.iterations;
    worst = std::max(worst, r.iterations);
    benchmark::DoNotOptimize(q);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["success_rate"] = static_cast<double>(ok) / n;
  state.counters["iterations_mean"] = static_cast<double>(iterations) / n;
  state.counters["iterations_max"] = worst;
  if (ok != static_cast<std::int64_t>(state.iterations())) {
    state.SkipWithError("generic DLS failed on a reachable target");
  }
}
BENCHMARK(BM_GenericDlsWarm);

// BM_ClosedFormMechanism: the closed form through the driving-mechanism interface, as the daemon
// calls it each cycle (arms::Iiwa7ClosedForm::solve on the shaft pose, previous joints given), on
// the same targets as BM_IiwaIk: the interface's own cost is this minus BM_IiwaIk.
void BM_ClosedFormMechanism(benchmark::State& state) {
  laprob::arms::Mount mount;
  mount.T_base_trocar = config().T_base_trocar;
  mount.T_flange_ee = config().T_flange_ee;
  mount.shaft_length_m = config().instrument.shaft_length_m;
  const laprob::arms::Iiwa7ClosedForm arm(config().arm, mount);
  const auto& cs = cases();
  std::vector<laprob::arms::Request> requests;
  for (const Case& c : cs) {
    laprob::arms::Request r;
    r.T_trocar_ee = c.solution.T_trocar_ee;
    r.previous = laprob::arms::Joints(c.solution.arm.q_rad);
    requests.push_back(r);
  }
  std::size_t i = 0, failed = 0;
  laprob::arms::Solution s;
  for (auto _ : state) {
    failed += !arm.solve(requests[i++ % requests.size()], s).ok();
    benchmark::DoNotOptimize(s);
  }
  state.counters["success_rate"] = 1.0 - static_cast<double>(failed) / static_cast<double>(state.iterations());
  if (failed) state.SkipWithError("the closed form failed on a reachable target");
}
BENCHMARK(BM_ClosedFormMechanism);

}  // namespace

BENCHMARK_MAIN();
