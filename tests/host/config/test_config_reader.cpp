// Specification of the configuration reader: every error names the file, line and key; unknown keys
// are errors; values are range-checked at load.
#include "laprob/config/reader.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace laprob::config {
namespace {

/// The message of the Error that `f` throws, or "" when it throws none.
template <typename F>
std::string error_of(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const char* kRobot = R"(arm:
  address: 127.0.0.1
  port: 30200
  send_period_s: 0.001
wrist:
  can: local:bus0
  node_id: 1
trocar:
  position_m: [0.55, 0.0, 0.20]
  rpy_deg: [180, 0, 0]
)";

TEST(ConfigReader, ReadsTypedValuesWithinTheirRanges) {
  Section root = Section::load_string(kRobot, "robot.yaml");
  Section arm = root.section("arm");
  EXPECT_EQ(arm.text("address", std::nullopt), "127.0.0.1");
  EXPECT_EQ(arm.integer("port", std::nullopt, 1, 65535), 30200);
  EXPECT_DOUBLE_EQ(arm.number("send_period_s", std::nullopt, 0.001, 0.01, "s"), 0.001);
  EXPECT_DOUBLE_EQ(arm.number("timeout_s", 0.05, 0.001, 1.0, "s"), 0.05);  // absent: default
  Section wrist = root.section("wrist");
  EXPECT_EQ(wrist.text("can", std::nullopt), "local:bus0");
  EXPECT_EQ(wrist.integer("node_id", std::nullopt, 1, 15), 1);
  const Eigen::Isometry3d t = root.pose("trocar", std::nullopt);
  EXPECT_NEAR(t.translation().x(), 0.55, 1e-15);
  EXPECT_NEAR(t.linear()(2, 2), -1.0, 1e-15);  // 180 deg about x: z points down
  EXPECT_NO_THROW(root.finish());
}

TEST(ConfigReader, AnUnknownKeyIsAnErrorWithFileLineAndKey) {
  Section root = Section::load_string("arm:\n  port: 30200\n  prot: 1\n", "robot.yaml");
  Section arm = root.section("arm");
  arm.integer("port", std::nullopt, 1, 65535);
  const std::string e = error_of([&] { root.finish(); });
  EXPECT_NE(e.find("robot.yaml:3:3: arm.prot: unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("port"), std::string::npos) << e;  // names what is known there
}

TEST(ConfigReader, AnUnreadSectionIsAnUnknownKey) {
  Section root = Section::load_string("arm:\n  port: 1\ntypo_section:\n  x: 1\n", "r.yaml");
  root.section("arm").integer("port", std::nullopt, 1, 65535);
  EXPECT_NE(error_of([&] { root.finish(); }).find("r.yaml:3:1: typo_section: unknown key"), std::string::npos);
}

TEST(ConfigReader, OutOfRangeWrongTypeAndMissingValuesNameTheKey) {
  Section root = Section::load_string("arm:\n  port: 70000\n  period_s: fast\n  gain: .nan\n  list: [1, 2]\n",
                                      "r.yaml");
  Section arm = root.section("arm");
  EXPECT_NE(error_of([&] { arm.integer("port", std::nullopt, 1, 65535); }).find("r.yaml:2:9: arm.port: 70000 is outside"),
            std::string::npos);
  EXPECT_NE(error_of([&] { arm.number("period_s", std::nullopt, 0, 1, "s"); })
                .find("r.yaml:3:13: arm.period_s: expected a number in s, found 'fast'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { arm.number("gain", std::nullopt, 0, 1, "1"); }).find("must be a finite number"),
            std::string::npos);
  EXPECT_NE(error_of([&] { arm.numbers("list", std::nullopt, 3, 0, 10, "m"); }).find("expected a list of 3 numbers"),
            std::string::npos);
  EXPECT_NE(error_of([&] { arm.number("missing_s", std::nullopt, 0, 1, "s"); })
                .find("arm: missing required key 'missing_s'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { root.section("wrist"); }).find("missing required section 'wrist'"), std::string::npos);
}

TEST(ConfigReader, ChoicesAreEnforced) {
  Section root = Section::load_string("arm:\n  kind: iiwa8\n", "r.yaml");
  Section arm = root.section("arm");
  const std::string e = error_of([&] { arm.text("kind", std::nullopt, {"iiwa7_r800", "generic_dh"}); });
  EXPECT_NE(e.find("'iiwa8' is not one of: iiwa7_r800, generic_dh"), std::string::npos) << e;
}

TEST(ConfigReader, SyntaxErrorsAndMissingFilesAreReportedWithTheirPlace) {
  EXPECT_NE(error_of([] { Section::load_string("arm:\n  port: [1, 2\n", "bad.yaml"); }).find("bad.yaml:"),
            std::string::npos);
  EXPECT_NE(error_of([] { Section::load_string("- a\n- b\n", "list.yaml"); }).find("expected a map of sections"),
            std::string::npos);
  EXPECT_NE(error_of([] { Section::load_file("/nonexistent/robot.yaml"); }).find("cannot open the file"),
            std::string::npos);
}

TEST(ConfigReader, LoadsFromAFile) {
  const std::string path = ::testing::TempDir() + "laprob_config_reader_test.yaml";
  {
    std::ofstream f(path);
    f << kRobot;
  }
  Section root = Section::load_file(path);
  EXPECT_EQ(root.section("wrist").integer("node_id", std::nullopt, 1, 15), 1);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace laprob::config
