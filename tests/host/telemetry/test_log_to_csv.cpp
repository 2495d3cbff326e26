// laprob_log2csv's engine (log_to_csv) and the tool: a log written with lcm::LogFile from events
// encoded here converts to one CSV per channel with the exact header and values; other types are
// counted, undecodable events reported; truncated and garbled logs are reported and everything
// readable is still converted.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "laprob/telemetry/csv.hpp"
#include "laprob/telemetry/lcmtypes.hpp"
#include "laprob/telemetry/log_to_csv.hpp"

namespace {

namespace fs = std::filesystem;
namespace tlm = laprob::telemetry;

const char* const kWrenchHeader =
    "utime,wrist_force_valid,wrist_force_status,wrist_tip_force_N_0,wrist_tip_force_N_1,"
    "wrist_tip_force_N_2,arm_torque_valid,arm_ext_torque_Nm_0,arm_ext_torque_Nm_1,"
    "arm_ext_torque_Nm_2,arm_ext_torque_Nm_3,arm_ext_torque_Nm_4,arm_ext_torque_Nm_5,"
    "arm_ext_torque_Nm_6,tip_wrench_valid,tip_wrench_N_Nm_0,tip_wrench_N_Nm_1,tip_wrench_N_Nm_2,"
    "tip_wrench_N_Nm_3,tip_wrench_N_Nm_4,tip_wrench_N_Nm_5";

const char* const kEventHeader =
    "utime,seq,kind,severity,source,from_state,from_state_name,to_state,to_state_name,fault_code,"
    "fault_bits,reason";

const char* const kMasterHeader =
    "utime,master_utime,seq,fresh,position_m_0,position_m_1,position_m_2,quat_0,quat_1,quat_2,quat_3,"
    "gripper_rad,buttons,clutch";

const char* const kRobotStateHeader =
    "utime,cycle,state,state_name,fault_code,fault_bits,"
    "vi_q_cmd_0,vi_q_cmd_1,vi_q_cmd_2,vi_q_cmd_3,vi_q_cmd_4,vi_q_cmd_5,"
    "vi_q_meas_0,vi_q_meas_1,vi_q_meas_2,vi_q_meas_3,vi_q_meas_4,vi_q_meas_5,"
    "tip_pos_cmd_m_0,tip_pos_cmd_m_1,tip_pos_cmd_m_2,tip_quat_cmd_0,tip_quat_cmd_1,tip_quat_cmd_2,"
    "tip_quat_cmd_3,tip_pos_meas_m_0,tip_pos_meas_m_1,tip_pos_meas_m_2,tip_quat_meas_0,"
    "tip_quat_meas_1,tip_quat_meas_2,tip_quat_meas_3,tip_pos_error_m,tip_rot_error_rad,rcm_error_m,"
    "arm_joint_count,arm_q_cmd_rad_0,arm_q_cmd_rad_1,arm_q_cmd_rad_2,arm_q_cmd_rad_3,arm_q_cmd_rad_4,arm_q_cmd_rad_5,"
    "arm_q_cmd_rad_6,arm_q_meas_rad_0,arm_q_meas_rad_1,arm_q_meas_rad_2,arm_q_meas_rad_3,"
    "arm_q_meas_rad_4,arm_q_meas_rad_5,arm_q_meas_rad_6,arm_angle_cmd_rad,arm_angle_meas_rad,"
    "wrist_bend_cmd_rad_0,wrist_bend_cmd_rad_1,wrist_thrust_cmd_m,wrist_grip_cmd_rad,"
    "wrist_bend_meas_rad_0,wrist_bend_meas_rad_1,wrist_thrust_meas_m,wrist_grip_meas_rad,"
    "wrist_motor_pos_m_0,wrist_motor_pos_m_1,wrist_motor_pos_m_2,wrist_motor_pos_m_3,"
    "wrist_motor_current_A_0,wrist_motor_current_A_1,wrist_motor_current_A_2,"
    "wrist_motor_current_A_3";

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::vector<char>& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

template <typename Msg>
std::vector<std::uint8_t> encode(const Msg& m) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return buf;
}

/// Writes events with lcm::LogFile and remembers each event's offset in the file.
class LogWriter {
 public:
  explicit LogWriter(const std::string& path) : path_(path), log_(path, "w") {
    EXPECT_TRUE(log_.good());
  }
  void raw(const std::string& channel, std::int64_t utime, std::vector<std::uint8_t> data) {
    offsets_.push_back(offset_);
    lcm::LogEvent ev;
    ev.eventnum = 0;
    ev.timestamp = utime;
    ev.channel = channel;
    ev.datalen = static_cast<std::int32_t>(data.size());
    ev.data = data.data();
    ASSERT_EQ(log_.writeEvent(&ev), 0);
    offset_ += 28 + static_cast<std::int64_t>(channel.size() + data.size());
  }
  template <typename Msg>
  void add(const std::string& channel, std::int64_t utime, const Msg& m) {
    raw(channel, utime, encode(m));
  }
  const std::vector<std::int64_t>& offsets() const { return offsets_; }

 private:
  std::string path_;
  lcm::LogFile log_;
  std::int64_t offset_ = 0;
  std::vector<std::int64_t> offsets_;
};

laprob::lcmt_wrench_estimate wrench(std::int64_t utime, double f) {
  laprob::lcmt_wrench_estimate w{};
  w.utime = utime;
  w.wrist_force_valid = 1;
  w.wrist_force_status = 2;
  w.wrist_tip_force_N[0] = f;
  w.wrist_tip_force_N[1] = -0.25;
  w.wrist_tip_force_N[2] = 0.001;
  w.arm_torque_valid = 0;
  for (int i = 0; i < 7; ++i) w.arm_ext_torque_Nm[i] = i + 0.5;
  w.tip_wrench_valid = 1;
  for (int i = 0; i < 6; ++i) w.tip_wrench_N_Nm[i] = -i * 1.5;
  return w;
}

std::string wrench_row(std::int64_t utime, const std::string& f) {
  return std::to_string(utime) + ",1,2," + f +
         ",-0.25,0.001,0,0.5,1.5,2.5,3.5,4.5,5.5,6.5,1,0,-1.5,-3,-4.5,-6,-7.5";
}

laprob::lcmt_robot_state robot_state(std::int64_t k) {
  laprob::lcmt_robot_state s{};
  s.utime = 1000 * k;
  s.cycle = k;
  s.state = 4;
  s.state_name = "TELEOP";
  s.tip_pos_cmd_m[0] = 0.01 * static_cast<double>(k);
  s.tip_pos_meas_m[0] = 0.01 * static_cast<double>(k) - 1e-4;
  s.tip_pos_error_m = 1e-4;
  s.rcm_error_m = 2e-5;
  return s;
}

class LogToCsv : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("laprob_log2csv_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  std::string log_path() const { return (dir_ / "telemetry.lcmlog").string(); }
  std::string out_dir() const { return (dir_ / "csv").string(); }
  std::string csv(const std::string& channel) const { return (dir_ / "csv" / (channel + ".csv")).string(); }

  fs::path dir_;
};

TEST_F(LogToCsv, ExactHeadersAndValues) {
  {
    LogWriter w(log_path());
    w.add("LAPROB_WRENCH", 101, wrench(1700000000000001, 0.5));
    laprob::lcmt_event ev{};
    ev.utime = 1700000000000002;
    ev.seq = 7;
    ev.kind = laprob::lcmt_event::KIND_FAULT;
    ev.severity = laprob::lcmt_event::SEVERITY_ERROR;
    ev.source = "wrist";
    ev.from_state = 4;
    ev.from_state_name = "TELEOP";
    ev.to_state = 6;
    ev.to_state_name = "FAULT";
    ev.fault_code = 3;
    ev.fault_bits = 8;
    ev.reason = "over current, leg \"2\"";
    w.add("LAPROB_EVENT", 102, ev);
    w.add("LAPROB_WRENCH", 103, wrench(1700000000000003, -1e-9));
    laprob::lcmt_master_state m{};
    m.utime = -5;
    m.master_utime = 9007199254740993;  // 2^53 + 1: integers are not passed through a double
    m.seq = 42;
    m.fresh = 1;
    m.position_m[0] = 0.1;
    m.position_m[1] = 1.0 / 3.0;
    m.position_m[2] = 1e300;
    m.quat[0] = 1;
    m.gripper_rad = -0.0625;
    m.buttons = 5;
    m.clutch = 1;
    w.add("MASTER_RENAMED", 104, m);  // found by fingerprint, not by channel name
    w.add("LAPROB_ROBOT_STATE", 105, robot_state(3));
  }

  const tlm::LogToCsvReport r = tlm::log_to_csv(log_path(), out_dir());
  EXPECT_EQ(r.events, 5u);
  EXPECT_EQ(r.decoded, 5u);
  EXPECT_EQ(r.undecodable, 0u);
  EXPECT_EQ(r.other_type, 0u);
  EXPECT_FALSE(r.damaged());
  ASSERT_EQ(r.files.size(), 4u);
  EXPECT_EQ(r.files[0].channel, "LAPROB_WRENCH");
  EXPECT_EQ(r.files[0].type, "lcmt_wrench_estimate");
  EXPECT_EQ(r.files[0].rows, 2u);

  EXPECT_EQ(read_lines(csv("LAPROB_WRENCH")),
            (std::vector<std::string>{kWrenchHeader, wrench_row(1700000000000001, "0.5"),
                                      wrench_row(1700000000000003, "-1e-09")}));
  EXPECT_EQ(read_lines(csv("LAPROB_EVENT")),
            (std::vector<std::string>{
                kEventHeader,
                "1700000000000002,7,1,2,wrist,4,TELEOP,6,FAULT,3,8,\"over current, leg \"\"2\"\"\""}));
  EXPECT_EQ(read_lines(csv("MASTER_RENAMED")),
            (std::vector<std::string>{
                kMasterHeader,
                "-5,9007199254740993,42,1,0.1,0.3333333333333333,1e+300,1,0,0,0,-0.0625,5,1"}));
  const auto rs = read_lines(csv("LAPROB_ROBOT_STATE"));
  ASSERT_EQ(rs.size(), 2u);
  EXPECT_EQ(rs[0], kRobotStateHeader);
  EXPECT_EQ(rs[1].rfind("3000,3,4,TELEOP,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0.03,0,0,0,0,0,0,0.0299,0,0,0,0,0,0,0.0001,0,2e-05,", 0), 0u)
      << rs[1];
  // the header and the generated column list agree with the rows
  EXPECT_EQ(tlm::csv_header_line(tlm::csv_columns<laprob::lcmt_robot_state>()), kRobotStateHeader);
  EXPECT_EQ(std::count(rs[1].begin(), rs[1].end(), ','), std::count(rs[0].begin(), rs[0].end(), ','));
}

// A 6-axis driving mechanism (issue 9): arm_joint_count 6, the first 6 slots of the [7] joint
// arrays carry the joints and the 7th is 0; round trip through LCM encoding, the log and the CSV.
TEST_F(LogToCsv, SixJointArmRoundTripsWithItsJointCount) {
  laprob::lcmt_robot_state in = robot_state(5);
  in.arm_joint_count = 6;
  for (int i = 0; i < 6; ++i) {
    in.arm_q_cmd_rad[i] = 0.125 * (i + 1);
    in.arm_q_meas_rad[i] = -0.25 * (i + 1);
  }
  const std::vector<std::uint8_t> buf = encode(in);
  laprob::lcmt_robot_state out{};
  ASSERT_EQ(out.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  EXPECT_EQ(out.arm_joint_count, 6);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(out.arm_q_cmd_rad[i], in.arm_q_cmd_rad[i]);
    EXPECT_EQ(out.arm_q_meas_rad[i], in.arm_q_meas_rad[i]);
  }
  EXPECT_EQ(out.arm_q_cmd_rad[6], 0.0);
  {
    LogWriter w(log_path());
    w.add("LAPROB_ROBOT_STATE", 1, in);
  }
  const tlm::LogToCsvReport r = tlm::log_to_csv(log_path(), out_dir());
  EXPECT_EQ(r.decoded, 1u);
  const auto rows = read_lines(csv("LAPROB_ROBOT_STATE"));
  ASSERT_EQ(rows.size(), 2u);
  const std::string cols = "arm_joint_count,arm_q_cmd_rad_0";
  const std::size_t at = rows[0].find(cols);
  ASSERT_NE(at, std::string::npos);
  const auto column = static_cast<std::size_t>(std::count(rows[0].begin(), rows[0].begin() + static_cast<long>(at), ','));
  std::vector<std::string> cells;
  std::string cell;
  for (std::istringstream row(rows[1]); std::getline(row, cell, ',');) cells.push_back(cell);
  ASSERT_GT(cells.size(), column + 14);
  EXPECT_EQ(cells[column], "6");
  EXPECT_EQ(cells[column + 1], "0.125");
  EXPECT_EQ(cells[column + 6], "0.75");
  EXPECT_EQ(cells[column + 7], "0");  // the 7th slot of arm_q_cmd_rad
  EXPECT_EQ(cells[column + 8], "-0.25");
  EXPECT_EQ(cells[column + 14], "0");  // ... of arm_q_meas_rad
}

TEST_F(LogToCsv, LogUtimeColumn) {
  {
    LogWriter w(log_path());
    w.add("LAPROB_WRENCH", 123456, wrench(1, 0.5));
  }
  tlm::LogToCsvOptions opt;
  opt.with_log_utime = true;
  tlm::log_to_csv(log_path(), out_dir(), opt);
  EXPECT_EQ(read_lines(csv("LAPROB_WRENCH")),
            (std::vector<std::string>{std::string("log_utime,") + kWrenchHeader,
                                      "123456," + wrench_row(1, "0.5")}));
}

TEST_F(LogToCsv, OtherTypesAndUndecodableEventsAreCounted) {
  {
    LogWriter w(log_path());
    w.add("LAPROB_WRENCH", 1, wrench(1, 0.5));
    w.raw("SOMEONE_ELSE", 2, {0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08, 0x09});
    w.raw("TINY", 3, {0x01});
    auto cut = encode(wrench(2, 0.5));
    cut.resize(cut.size() - 3);  // right fingerprint, short payload
    w.raw("LAPROB_WRENCH", 4, cut);
    laprob::lcmt_event ev{};
    ev.reason = "abc";
    auto bad = encode(ev);
    // the string length of `source` (right after utime, seq, kind, severity) made huge
    bad[8 + 8 + 8 + 1 + 1] = 0x7f;
    w.raw("LAPROB_EVENT", 5, bad);
    w.add("LAPROB_EVENT", 6, wrench(3, 0.5));  // a second type on a channel
    w.add("LAPROB_WRENCH", 7, wrench(4, 0.25));
  }
  const tlm::LogToCsvReport r = tlm::log_to_csv(log_path(), out_dir());
  EXPECT_EQ(r.events, 7u);
  EXPECT_EQ(r.other_type, 2u);
  EXPECT_EQ(r.other_channels.at("SOMEONE_ELSE"), 1u);
  EXPECT_EQ(r.other_channels.at("TINY"), 1u);
  EXPECT_EQ(r.undecodable, 3u);  // the cut wrench, the garbled event, the wrench on LAPROB_EVENT
  EXPECT_EQ(r.decoded, 2u);
  EXPECT_TRUE(r.damaged());
  EXPECT_EQ(r.damaged_regions, 0u);
  EXPECT_EQ(read_lines(csv("LAPROB_WRENCH")).size(), 3u);
  const std::string text = tlm::format_report(r);
  EXPECT_NE(text.find("does not decode as lcmt_wrench_estimate"), std::string::npos) << text;
  EXPECT_NE(text.find("SOMEONE_ELSE: 1 events of a non-laprob type"), std::string::npos) << text;
}

TEST_F(LogToCsv, TruncatedLogIsReportedAndTheRestConverted) {
  std::vector<std::int64_t> offsets;
  {
    LogWriter w(log_path());
    for (int k = 0; k < 10; ++k) w.add("LAPROB_ROBOT_STATE", k, robot_state(k));
    offsets = w.offsets();
  }
  const std::vector<char> full = read_bytes(log_path());
  // cut inside the last event's payload, then inside its header
  for (const std::int64_t cut : {static_cast<std::int64_t>(full.size()) - 10, offsets[9] + 17}) {
    write_bytes(log_path(), std::vector<char>(full.begin(), full.begin() + cut));
    const tlm::LogToCsvReport r = tlm::log_to_csv(log_path(), out_dir());
    EXPECT_EQ(r.decoded, 9u) << cut;
    EXPECT_EQ(r.damaged_regions, 1u) << cut;
    EXPECT_EQ(r.skipped_bytes, static_cast<std::uint64_t>(cut - offsets[9])) << cut;
    EXPECT_TRUE(r.damaged());
    ASSERT_FALSE(r.problems.empty());
    EXPECT_NE(r.problems[0].find("truncated"), std::string::npos) << r.problems[0];
    const auto rows = read_lines(csv("LAPROB_ROBOT_STATE"));
    ASSERT_EQ(rows.size(), 10u);  // header + 9
    EXPECT_EQ(rows[9].rfind("8000,8,", 0), 0u);
  }
}

TEST_F(LogToCsv, GarbageBetweenEventsIsSkipped) {
  std::vector<std::int64_t> offsets;
  {
    LogWriter w(log_path());
    for (int k = 0; k < 10; ++k) w.add("LAPROB_ROBOT_STATE", k, robot_state(k));
    offsets = w.offsets();
  }
  std::vector<char> b = read_bytes(log_path());
  const std::vector<char> junk(37, '\x5a');
  b.insert(b.begin() + offsets[5], junk.begin(), junk.end());  // between events 4 and 5
  // and overwrite event 7's sync word and header: that event is lost
  const std::int64_t e7 = offsets[7] + static_cast<std::int64_t>(junk.size());
  for (int i = 0; i < 6; ++i) b[static_cast<std::size_t>(e7 + i)] = '\x11';
  write_bytes(log_path(), b);

  const tlm::LogToCsvReport r = tlm::log_to_csv(log_path(), out_dir());
  EXPECT_EQ(r.decoded, 9u);
  EXPECT_EQ(r.damaged_regions, 2u);
  EXPECT_EQ(r.skipped_bytes, 37u + static_cast<std::uint64_t>(offsets[8] - offsets[7]));
  const auto rows = read_lines(csv("LAPROB_ROBOT_STATE"));
  ASSERT_EQ(rows.size(), 10u);
  std::vector<std::string> cycles;
  for (std::size_t i = 1; i < rows.size(); ++i) cycles.push_back(rows[i].substr(0, rows[i].find(',')));
  EXPECT_EQ(cycles, (std::vector<std::string>{"0", "1000", "2000", "3000", "4000", "5000", "6000",
                                              "8000", "9000"}));
}

TEST_F(LogToCsv, GarbageOnlyAndEmptyLogs) {
  write_bytes(log_path(), std::vector<char>(1000, '\x42'));
  tlm::LogToCsvReport r = tlm::log_to_csv(log_path(), out_dir());
  EXPECT_EQ(r.events, 0u);
  EXPECT_EQ(r.damaged_regions, 1u);
  EXPECT_EQ(r.skipped_bytes, 1000u);

  write_bytes(log_path(), {});
  r = tlm::log_to_csv(log_path(), out_dir());
  EXPECT_EQ(r.events, 0u);
  EXPECT_FALSE(r.damaged());
  EXPECT_TRUE(r.files.empty());

  EXPECT_THROW(tlm::log_to_csv((dir_ / "missing.lcmlog").string(), out_dir()), std::runtime_error);
}

TEST_F(LogToCsv, HugeLengthInAHeaderIsNotTrusted) {
  std::vector<std::int64_t> offsets;
  {
    LogWriter w(log_path());
    for (int k = 0; k < 3; ++k) w.add("LAPROB_ROBOT_STATE", k, robot_state(k));
    offsets = w.offsets();
  }
  std::vector<char> b = read_bytes(log_path());
  // data length of event 1 := 0x7fffffff
  const auto p = static_cast<std::size_t>(offsets[1] + 24);
  b[p] = '\x7f';
  b[p + 1] = b[p + 2] = b[p + 3] = '\xff';
  write_bytes(log_path(), b);
  const tlm::LogToCsvReport r = tlm::log_to_csv(log_path(), out_dir());
  EXPECT_EQ(r.decoded, 2u);
  EXPECT_EQ(r.damaged_regions, 1u);
}

int run(const std::string& cmd) {
  const int st = std::system((cmd + " >/dev/null 2>&1").c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST_F(LogToCsv, ToolExitStatus) {
  const std::string tool = LAPROB_LOG2CSV;
  {
    LogWriter w(log_path());
    for (int k = 0; k < 4; ++k) w.add("LAPROB_ROBOT_STATE", k, robot_state(k));
  }
  EXPECT_EQ(run(tool + " " + log_path() + " " + out_dir()), 0);
  EXPECT_EQ(read_lines(csv("LAPROB_ROBOT_STATE")).size(), 5u);

  std::vector<char> b = read_bytes(log_path());
  b.resize(b.size() - 5);
  write_bytes(log_path(), b);
  fs::remove_all(out_dir());
  EXPECT_EQ(run(tool + " --quiet " + log_path() + " " + out_dir()), 1) << "damaged";
  EXPECT_EQ(read_lines(csv("LAPROB_ROBOT_STATE")).size(), 4u) << "and still converted";

  EXPECT_EQ(run(tool + " " + (dir_ / "missing.lcmlog").string() + " " + out_dir()), 2);
  EXPECT_EQ(run(tool + " onlyone"), 2);
  EXPECT_EQ(run(tool + " --bogus a b"), 2);

  // the message names the problem
  const std::string msg_file = (dir_ / "msg.txt").string();
  const int st = std::system((tool + " " + log_path() + " " + out_dir() + " 2>" + msg_file).c_str());
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 1);
  std::stringstream text;
  text << std::ifstream(msg_file).rdbuf();
  EXPECT_NE(text.str().find("truncated"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("is damaged"), std::string::npos) << text.str();
}

}  // namespace
