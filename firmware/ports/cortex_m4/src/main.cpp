// The Cortex-M4F self-test image: runs the shared firmware self-test scenario (the real control
// core against the freestanding plant model, in lockstep at 10 kHz, see
// laprob/firmware_sim/selftest.hpp) on the target CPU/FPU and reports every check over
// semihosting. The last line is "selftest: PASS" or "selftest: FAIL"; main's return value
// becomes QEMU's exit status (0 pass, 1 fail) via Reset_Handler -> semihost_exit.

#include <cstdint>

#include "laprob/firmware/mode.hpp"
#include "laprob/firmware_sim/selftest.hpp"
#include "m4_runtime.hpp"
#include "semihosting.hpp"

namespace {

using laprob::m4::Line;

// The report lives in .bss rather than on the stack, so the stack high-water mark below is
// the scenario's own use.
laprob::firmware::sim::SelftestReport g_report;

}  // namespace

int main() {
  Line line;
  line.put("laprob m4 selftest: cortex-m4f, fpu ").put(laprob::m4::fpu_enabled() ? "on" : "OFF");
  line.put(", stack ").put_u32(laprob::m4::stack_size_bytes()).put(" B");
  line.flush();

  const bool scenario_pass = laprob::firmware::sim::run_selftest(g_report);

  bool pass = scenario_pass && g_report.pass;
  const auto count = g_report.count;
  if (count == 0U || count > laprob::firmware::sim::SelftestReport::kMaxChecks) {
    line.put("check report_count value ").put_u32(count).put(" FAIL (no checks, or more than capacity)");
    line.flush();
    pass = false;
  }
  for (std::uint32_t i = 0; i < count && i < laprob::firmware::sim::SelftestReport::kMaxChecks; ++i) {
    const auto& check = g_report.checks[i];
    line.put("check ").put(check.name).put(" value ").put_float(check.value);
    line.put(" limit ").put_float(check.limit).put(check.pass ? " PASS" : " FAIL");
    line.flush();
    pass = pass && check.pass;
  }

  line.put("ticks ").put_u32(g_report.ticks);
  line.put(" final_mode ").put(laprob::firmware::mode_name(static_cast<laprob::firmware::Mode>(g_report.final_mode)));
  line.put(" final_fault_mask ").put_hex(g_report.final_fault_mask);
  line.flush();

  const std::uint32_t stack_used = laprob::m4::stack_used_bytes();
  const bool stack_ok = stack_used < laprob::m4::stack_size_bytes();
  line.put("stack_used_bytes ").put_u32(stack_used).put(" of ").put_u32(laprob::m4::stack_size_bytes());
  line.put(stack_ok ? " PASS" : " FAIL (stack overrun)");
  line.flush();
  pass = pass && stack_ok;

  laprob::m4::semihost_write0(pass ? "selftest: PASS\n" : "selftest: FAIL\n");
  return pass ? laprob::m4::kExitPass : laprob::m4::kExitFail;
}
