// Runs the conformance suite on a fresh local: bus per test.

#include <unistd.h>

#include <gtest/gtest.h>

#include "conformance.hpp"

namespace laprob::can::test {

std::string conformance_spec() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info != nullptr ? info->name() : "none";
  if (name.size() > 40) name.resize(40);
  return "local:conf-" + std::to_string(::getpid()) + "-" + name;
}

}  // namespace laprob::can::test
