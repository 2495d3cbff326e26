#pragma once
/// The firmware self-test scenario, shared by the host tests and the Cortex-M4F QEMU image:
/// the controller runs against the simulated plant in lockstep (10 kHz ticks), homes, enables,
/// tracks a pitch step, estimates a 2 N tip force, and trips the command watchdog.
/// Freestanding: no heap, no printing, no exceptions; the caller prints the report.

#include <cstdint>

namespace laprob::firmware::sim {

/// One named check of the self-test: a measured value against its limit.
struct SelftestCheck {
  const char* name = "";   ///< static string, e.g. "pitch_step_error_deg"
  float value = 0.0f;      ///< what was measured
  float limit = 0.0f;      ///< the pass limit (value <= limit passes unless noted in the name)
  bool pass = false;       ///< the check passed
};

/// Everything the self-test measured. Fixed size; filled in order; `count` checks are valid.
struct SelftestReport {
  static constexpr uint8_t kMaxChecks = 16;  ///< capacity of `checks`
  SelftestCheck checks[kMaxChecks];          ///< the checks, in scenario order
  uint8_t count = 0;                         ///< valid entries in `checks`
  bool pass = false;                         ///< every check passed
  uint32_t ticks = 0;                        ///< fast ticks simulated (10 kHz)
  uint32_t final_fault_mask = 0;             ///< latched faults at the end (watchdog expected)
  uint8_t final_mode = 0;                    ///< laprob::firmware::Mode at the end
};

/// Runs the scenario (about 2.3 s of simulated time: 23,000 ticks) and fills `out`. Returns
/// `out.pass`. The whole firmware (FirmwareRunner: CAN adapter + controller) runs on the simulated
/// board with a protocol host on its bus. The rig (~3 KiB) is built in static storage on each
/// call (not re-entrant), so the stack need is only the call depth (under 2 KiB).
bool run_selftest(SelftestReport& out);

}  // namespace laprob::firmware::sim
