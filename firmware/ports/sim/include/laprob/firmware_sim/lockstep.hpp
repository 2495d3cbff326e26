#pragma once
/// The controller and the plant in lockstep, one fast tick at a time: sense (plant) -> controller
/// update -> actuate (plant over the tick). The host's side is a plain `HostInput` per tick.
/// Freestanding (used by the self-test on the Cortex-M4F too).

#include <cstdint>

#include "laprob/firmware/controller.hpp"
#include "laprob/firmware_sim/plant.hpp"

namespace laprob::firmware::sim {

/// What the host sends in one tick (the CAN adapter's decoded view).
struct HostInput {
  bool command_received = false;              ///< a valid frame arrived (kicks the watchdog)
  bool has_setpoint = false;                  ///< `setpoint` is new
  Setpoint setpoint;                          ///< the setpoint
  ModeRequest mode_request = ModeRequest::kNone;  ///< a mode request
  bool bus_off = false;                       ///< CAN controller bus-off
};

/// Controller + plant, advanced together.
class Lockstep {
 public:
  Lockstep(const ControllerConfig& controller_config, const PlantConfig& plant_config)
      : controller_(controller_config), plant_(plant_config) {}

  /// One fast tick; returns the controller's result and leaves its output in `output()`.
  Result tick(const HostInput& host) {
    ControllerInput in;
    plant_.sense(in.sense);
    in.time_us = static_cast<uint32_t>(plant_.state().ticks * 100u);
    in.command_received = host.command_received;
    in.has_setpoint = host.has_setpoint;
    in.setpoint = host.setpoint;
    in.mode_request = host.mode_request;
    in.bus_off = host.bus_off;
    const Result r = controller_.update(in, output_);
    plant_.step(output_.drive);
    return r;
  }

  /// `n` ticks of a host that streams `setpoint` at 1 kHz (every 10th tick, in slot 5) and sends
  /// nothing else; stops early when `stop_mode` is reached if `stop` is set.
  void stream(uint32_t n, const Setpoint& setpoint) {
    for (uint32_t k = 0; k < n; ++k) {
      HostInput h;
      if (controller_.state().tick % 10u == 5u) {
        h.command_received = true;
        h.has_setpoint = true;
        h.setpoint = setpoint;
      }
      tick(h);
    }
  }

  /// One tick carrying a mode request (a valid command).
  Result request(ModeRequest r) {
    HostInput h;
    h.command_received = true;
    h.mode_request = r;
    return tick(h);
  }

  /// Ticks with a 1 kHz heartbeat-only host (valid commands, no setpoint) until `done` or `max_ticks`.
  template <class Done>
  uint32_t run_until(uint32_t max_ticks, Done done) {
    uint32_t k = 0;
    for (; k < max_ticks && !done(*this); ++k) {
      HostInput h;
      h.command_received = controller_.state().tick % 10u == 5u;
      tick(h);
    }
    return k;
  }

  WristController& controller() { return controller_; }
  Plant& plant() { return plant_; }
  const ControllerOutput& output() const { return output_; }

 private:
  WristController controller_;
  Plant plant_;
  ControllerOutput output_;
};

}  // namespace laprob::firmware::sim
