#include "laprob/daemon/arm_config.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <filesystem>

#include "laprob/common/iiwa7.hpp"

namespace laprob::daemon {
namespace {

constexpr double kDeg = 0.017453292519943295;
constexpr int kMaxJoints = arms::kMaxJoints;

std::string joint_key(int i) { return fmt::format("j{}", i + 1); }

arms::DhJoint read_joint(config::Section s) {
  arms::DhJoint j;
  const std::string type = s.text("type", std::string("revolute"), {"revolute", "prismatic"});
  j.type = type == "prismatic" ? arms::JointType::kPrismatic : arms::JointType::kRevolute;
  j.a_m = s.number("a_m", 0.0, -5.0, 5.0, "m");
  j.alpha_rad = s.number("alpha_deg", 0.0, -360.0, 360.0, "deg") * kDeg;
  j.d_m = s.number("d_m", 0.0, -5.0, 5.0, "m");
  j.theta_rad = s.number("theta_deg", 0.0, -360.0, 360.0, "deg") * kDeg;
  if (j.type == arms::JointType::kRevolute) {
    j.min = s.number("min_deg", std::nullopt, -720.0, 720.0, "deg") * kDeg;
    j.max = s.number("max_deg", std::nullopt, -720.0, 720.0, "deg") * kDeg;
    j.max_speed = s.number("max_speed_deg_s", std::nullopt, 1e-3, 3600.0, "deg/s") * kDeg;
  } else {
    j.min = s.number("min_m", std::nullopt, -5.0, 5.0, "m");
    j.max = s.number("max_m", std::nullopt, -5.0, 5.0, "m");
    j.max_speed = s.number("max_speed_m_s", std::nullopt, 1e-6, 10.0, "m/s");
  }
  if (!(j.min < j.max)) {
    throw s.error(j.type == arms::JointType::kRevolute ? "max_deg" : "max_m", "must exceed the minimum");
  }
  return j;
}

void read_dls(config::Section s, arms::DlsConfig& c, int joint_count) {
  c.tolerance_m = s.number("tolerance_m", c.tolerance_m, 1e-14, 1e-3, "m");
  c.tolerance_rad = s.number("tolerance_rad", c.tolerance_rad, 1e-14, 1e-3, "rad");
  c.max_iterations = static_cast<int>(s.integer("max_iterations", c.max_iterations, 1, 1000));
  c.cold_start_max_iterations =
      static_cast<int>(s.integer("cold_start_max_iterations", c.cold_start_max_iterations, 1, 100000));
  c.damping_m = s.number("damping_m", c.damping_m, 1e-12, 1.0, "m");
  c.max_step_rad = s.number("max_step_deg", c.max_step_rad / kDeg, 0.01, 90.0, "deg") * kDeg;
  c.max_step_m = s.number("max_step_m", c.max_step_m, 1e-5, 1.0, "m");
  c.max_joint_jump_rad = s.number("max_joint_jump_deg", c.max_joint_jump_rad / kDeg, 0.01, 360.0, "deg") * kDeg;
  c.limit_weight_rad2 = s.number("limit_weight_rad2", c.limit_weight_rad2, 0.0, 100.0, "rad^2");
  c.posture_weight = s.number("posture_weight", c.posture_weight, 0.0, 100.0, "");
  c.elbow_weight_rad_per_m = s.number("elbow_weight_rad_per_m", c.elbow_weight_rad_per_m, 0.0, 100.0, "rad/m");
  c.elbow_frame = static_cast<int>(s.integer("elbow_frame", c.elbow_frame, 0, joint_count));
}

void read_remote_centre(config::Section s, arms::Description& d) {
  arms::RemoteCentreGeometry& g = d.remote_centre;
  g.T_base_trocar = s.pose("trocar", std::nullopt);
  g.T_flange_ee = s.pose("tool_mount", Eigen::Isometry3d::Identity());
  config::Section map = s.section("map");
  for (int i = 0; i < d.joint_count; ++i) {
    config::Section m = map.section(joint_key(i));
    arms::VirtualMap& v = g.map[static_cast<std::size_t>(i)];
    const std::string src = m.text("virtual", std::nullopt, {"phi", "psi", "insertion", "gamma"});
    v.source = src == "phi"         ? arms::VirtualJoint::kPhi
               : src == "psi"       ? arms::VirtualJoint::kPsi
               : src == "insertion" ? arms::VirtualJoint::kInsertion
                                    : arms::VirtualJoint::kGamma;
    v.scale = m.number("scale", 1.0, -1.0, 1.0, "");
    if (v.scale != 1.0 && v.scale != -1.0) throw m.error("scale", "must be 1 or -1");
    v.offset = v.source == arms::VirtualJoint::kInsertion ? m.number("offset_m", 0.0, -5.0, 5.0, "m")
                                                           : m.number("offset_deg", 0.0, -720.0, 720.0, "deg") * kDeg;
  }
  g.singularity.rho_min_m = s.number("rho_min_m", g.singularity.rho_min_m, 0.0, 0.1, "m");
  g.singularity.psi_margin_rad =
      s.number("psi_margin_deg", g.singularity.psi_margin_rad / kDeg, 0.0, 30.0, "deg") * kDeg;
  g.rcm_tolerance_m = s.number("rcm_tolerance_m", g.rcm_tolerance_m, 1e-12, 1e-3, "m");
}

arms::Description read_inline(config::Section s) {
  arms::Description d;
  d.name = s.text("name", std::nullopt);
  const std::string kind = s.text("kind", std::nullopt, {"iiwa7_closed_form", "serial_dls", "remote_centre"});
  d.kind = kind == "iiwa7_closed_form" ? arms::Kind::kIiwa7ClosedForm
           : kind == "serial_dls"      ? arms::Kind::kSerialDls
                                       : arms::Kind::kRemoteCentre;
  const std::string conv = s.text("dh_convention", std::string("standard"), {"standard", "modified"});
  d.convention = conv == "modified" ? arms::DhConvention::kModified : arms::DhConvention::kStandard;
  config::Section joints = s.section("joints");
  int n = 0;
  while (n < kMaxJoints && joints.has(joint_key(n))) {
    d.joints[static_cast<std::size_t>(n)] = read_joint(joints.section(joint_key(n)));
    ++n;
  }
  d.joint_count = n;
  const bool serial = d.kind != arms::Kind::kRemoteCentre;
  if (serial ? (n < 6 || n > 7) : n != 4) {
    throw joints.error("", fmt::format("{} joints j1..j{}; {} needs {}", n, n, kind, serial ? "6 or 7" : "4"));
  }
  d.T_base_chain = s.pose("base", Eigen::Isometry3d::Identity());
  d.T_chain_flange = s.pose("flange", Eigen::Isometry3d::Identity());
  if (s.has("home_deg")) {
    for (int i = 0; i < n; ++i) {
      if (d.joints[static_cast<std::size_t>(i)].type != arms::JointType::kRevolute) {
        throw s.error("home_deg", "needs revolute joints only");
      }
    }
    const std::vector<double> h =
        s.numbers("home_deg", std::nullopt, static_cast<std::size_t>(n), -720.0, 720.0, "deg");
    arms::Joints home(n);
    for (int i = 0; i < n; ++i) home[i] = h[static_cast<std::size_t>(i)] * kDeg;
    d.home = home;
  }
  d.limit_margin_rad = s.number("limit_margin_deg", d.limit_margin_rad / kDeg, 0.0, 25.0, "deg") * kDeg;
  if (auto dls = s.optional_section("dls")) read_dls(*dls, d.dls, n);
  if (d.kind == arms::Kind::kRemoteCentre) {
    read_remote_centre(s.section("remote_centre"), d);
  } else if (s.has("remote_centre")) {
    throw s.error("remote_centre", "only for kind remote_centre");
  }
  const arms::DescriptionCheck check = arms::validate(d);
  if (!check.ok()) {
    std::string key;
    if (check.error == arms::DescriptionError::kMapIncomplete ||
        check.error == arms::DescriptionError::kMapInconsistent) {
      key = "remote_centre";
    } else if (check.error == arms::DescriptionError::kSolverSettings) {
      key = s.has("dls") ? "dls" : "";
    } else if (check.joint > 0) {
      key = "joints";
    }
    std::string msg = arms::to_string(check.error);
    if (check.joint > 0) msg = fmt::format("{}: {}", joint_key(check.joint - 1), msg);
    if (check.error == arms::DescriptionError::kMapInconsistent) {
      msg += fmt::format(" (mismatch {:.3g})", check.mismatch);
    }
    throw s.error(key, msg);
  }
  return d;
}

}  // namespace

arms::Description read_arm_description(config::Section s, const std::string& base_dir) {
  if (s.has("file")) {
    std::string path = s.text("file", std::nullopt);
    if (!path.empty() && path.front() != '/') path = base_dir + "/" + path;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw s.error("file", fmt::format("no such file: {}", path));
    try {
      return load_arm_description(path);
    } catch (const config::Error&) {
      throw;
    } catch (const std::exception& e) {
      throw s.error("file", e.what());
    }
  }
  return read_inline(s);
}

arms::Description read_mechanism(config::Section s, const std::string& source) {
  std::string base_dir = std::filesystem::path(source).parent_path().string();
  if (base_dir.empty()) base_dir = ".";
  std::optional<arms::Kind> kind;
  if (s.has("file") && s.has("kind")) {
    const std::string k = s.text("kind", std::nullopt, {"iiwa7_closed_form", "serial_dls", "remote_centre"});
    kind = k == "iiwa7_closed_form" ? arms::Kind::kIiwa7ClosedForm
           : k == "serial_dls"      ? arms::Kind::kSerialDls
                                    : arms::Kind::kRemoteCentre;
  }
  arms::Description d = read_arm_description(s, base_dir);
  if (kind && *kind != d.kind) {
    d.kind = *kind;
    const arms::DescriptionCheck check = arms::validate(d);
    if (!check.ok()) {
      throw s.error("kind", fmt::format("{} refuses {}'s table: {}", arms::to_string(*kind), d.name,
                                        arms::to_string(check.error)));
    }
  }
  if (d.joint_count < 6 || d.joint_count > iiwa7::kNumJoints) {
    throw s.error(s.has("file") ? "file" : "joints",
                  fmt::format("{} has {} joints; the daemon's arm link (FRI) drives 6 or 7", d.name, d.joint_count));
  }
  return d;
}

arms::Description load_arm_description(const std::string& path) {
  config::Section s = config::Section::load_file(path);
  arms::Description d = read_inline(s);
  s.finish();
  return d;
}

}  // namespace laprob::daemon
