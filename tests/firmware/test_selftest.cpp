// The shared self-test scenario (also run by the Cortex-M4F image in QEMU) passes on the host.
#include <cstdio>

#include <gtest/gtest.h>

#include "laprob/firmware/mode.hpp"
#include "laprob/firmware_sim/selftest.hpp"

namespace {

using laprob::firmware::sim::run_selftest;
using laprob::firmware::sim::SelftestReport;

TEST(FirmwareSelftest, PassesOnHostAndReportsEveryCheck) {
  SelftestReport report;
  const bool pass = run_selftest(report);
  for (uint8_t i = 0; i < report.count; ++i) {
    const auto& c = report.checks[i];
    std::printf("  %-28s %10.4f (limit %8.4f) %s\n", c.name, static_cast<double>(c.value),
                static_cast<double>(c.limit), c.pass ? "pass" : "FAIL");
    EXPECT_TRUE(c.pass) << c.name;
  }
  EXPECT_TRUE(pass);
  EXPECT_EQ(report.pass, pass);
  EXPECT_GE(report.count, 10);
  // The scenario ends with the watchdog trip: fault latched, safe state.
  EXPECT_EQ(report.final_mode, static_cast<uint8_t>(laprob::firmware::Mode::kFault));
}

TEST(FirmwareSelftest, IsDeterministic) {
  SelftestReport a;
  SelftestReport b;
  run_selftest(a);
  run_selftest(b);
  ASSERT_EQ(a.count, b.count);
  for (uint8_t i = 0; i < a.count; ++i) EXPECT_EQ(a.checks[i].value, b.checks[i].value) << a.checks[i].name;
  EXPECT_EQ(a.ticks, b.ticks);
}

}  // namespace
