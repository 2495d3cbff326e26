// Host cost harness (host only: uses stdio). Brings the controller against the plant into a
// representative state (homed, enabled, moving to a bent pose under a 1 N tip load, a setpoint
// streamed at 1 kHz), then runs ticks exactly as WristController::update() does, but with the
// 10 kHz step and the 1 kHz step called through two marked functions:
//
//   laprob_firmware_step_cost [fast_steps] [slow_steps]
//   valgrind --tool=callgrind --toggle-collect=laprob_cost_fast_step  ... -> Ir / fast_steps
//   valgrind --tool=callgrind --toggle-collect=laprob_cost_slow_step  ... -> Ir / slow_steps
//
// Only the first `fast_steps` fast steps and the first `slow_steps` slow steps go through the
// marked functions; the plant and the host are never counted. step_cost.sh does the arithmetic.

#include <cstdio>
#include <cstdlib>

#include "laprob/firmware_sim/lockstep.hpp"

namespace fw = laprob::firmware;

extern "C" {

__attribute__((noinline)) void laprob_cost_fast_step(fw::WristController& c, const fw::ControllerInput& in) {
  c.fast_step(in);
}

__attribute__((noinline)) void laprob_cost_slow_step(fw::WristController& c) { c.slow_step(); }

}  // extern "C"

int main(int argc, char** argv) {
  const unsigned fast = argc > 1 ? static_cast<unsigned>(std::strtoul(argv[1], nullptr, 10)) : 10000u;
  const unsigned slow = argc > 2 ? static_cast<unsigned>(std::strtoul(argv[2], nullptr, 10)) : 1000u;

  fw::sim::Lockstep sim(fw::default_controller_config(), fw::sim::default_plant_config());
  sim.run_until(10, [](fw::sim::Lockstep&) { return false; });
  sim.request(fw::ModeRequest::kHome);
  sim.run_until(80000, [](fw::sim::Lockstep& s) { return s.output().mode != fw::Mode::kHoming; });
  sim.request(fw::ModeRequest::kEnable);
  fw::Setpoint sp;
  sp.pose = sim.controller().config().homing.home_pose;
  sim.stream(100, sp);
  fw::Vec3 load;
  load.x = 1.0f;
  sim.plant().disturbance().tip_force_N = load;

  fw::WristController& c = sim.controller();
  fw::sim::Plant& plant = sim.plant();
  const unsigned divider = c.config().slow_divider;
  const unsigned ticks = fast > slow * divider ? fast : slow * divider;
  unsigned fast_done = 0;
  unsigned slow_done = 0;
  fw::ControllerOutput out;
  for (unsigned k = 0; k < ticks; ++k) {
    fw::ControllerInput in;
    plant.sense(in.sense);
    if (k % divider == 5u) {  // the host's 1 kHz setpoint: a slow ramp in pitch and yaw
      in.command_received = true;
      in.has_setpoint = true;
      const float t = static_cast<float>(k) * 1.0e-4f;
      sp.pose.w_x_rad = 0.3f * (t < 1.0f ? t : 1.0f);
      sp.pose.w_y_rad = 0.5f * (t < 1.0f ? t : 1.0f);
      in.setpoint = sp;
    }
    if (fast_done < fast) {
      laprob_cost_fast_step(c, in);
      ++fast_done;
    } else {
      c.fast_step(in);
    }
    if (k % divider == c.config().slow_slot) {
      if (slow_done < slow) {
        laprob_cost_slow_step(c);
        ++slow_done;
      } else {
        c.slow_step();
      }
    }
    c.write_output(out);
    plant.step(out.drive);
  }
  std::printf("fast_steps %u slow_steps %u mode %u faults 0x%x\n", fast_done, slow_done,
              static_cast<unsigned>(out.mode), static_cast<unsigned>(out.faults.mask));
  return out.mode == fw::Mode::kEnabled ? 0 : 1;
}
