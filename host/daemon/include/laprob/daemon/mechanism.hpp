#pragma once
/// @file
/// The daemon's driving mechanism (issue 9): built once from the configuration (the `mechanism:`
/// section, arm_config.hpp's read_mechanism; absent: the iiwa 7 R800 closed form), then the core
/// asks it every flange/shaft <-> joints question (arms::Mechanism).
#include "laprob/common/arms/any_mechanism.hpp"
#include "laprob/daemon/config.hpp"
#include "laprob/fri/client.hpp"

namespace laprob::daemon {

/// The mount of the daemon's mechanism: rcm.trocar, rcm.tool_mount, the instrument's shaft length
/// (a remote-centre mechanism replaces the first two with its own).
arms::Mount mechanism_mount(const Config& c);

/// The daemon's driving mechanism: c.mechanism's, else the iiwa 7 R800 closed form on c.rcm.arm
/// (with rcm.arm_limit_margin_deg). Throws std::invalid_argument when the description is refused
/// or does not have 6 or 7 joints (what the FRI arm link carries).
arms::AnyMechanism build_mechanism(const Config& c);

/// The arm link's settings for mechanism `m`: c.arm.client with the command guard on m's joint
/// count, position limits and speed limits (the slots beyond a 6-axis arm's joints held at 0).
fri::ClientConfig arm_link_config(const Config& c, const arms::Mechanism& m);

}  // namespace laprob::daemon
