// laprob::telemetry::Publisher on memq://: a subscriber of the same LCM instance receives every type
// on its channel name, decimation keeps the first of every N, renamed and disabled channels, both send
// modes, counters, and clear errors for a bad URL or configuration.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "laprob/telemetry/lcmtypes.hpp"
#include "laprob/telemetry/publisher.hpp"

namespace laprob::telemetry {
// Test names show the mode, not its bytes.
void PrintTo(SendMode m, std::ostream* os) { *os << (m == SendMode::kDirect ? "direct" : "background"); }
}  // namespace laprob::telemetry

namespace {

namespace tlm = laprob::telemetry;
using namespace std::chrono_literals;

/// Records what arrives: channel -> (type name, utime) in order.
struct Recorder {
  struct Item {
    std::string type;
    std::int64_t utime;
    std::size_t bytes;
  };
  std::map<std::string, std::vector<Item>> got;
  // Through LCM's C API: lcm-cpp 1.3.1's untyped member-function subscription trips UBSan's vptr
  // check (debug-asan preset).
  static void on(const lcm_recv_buf_t* rbuf, const char* channel, void* self) {
    auto& got = static_cast<Recorder*>(self)->got;
    const std::int64_t hash = tlm::fingerprint_of(rbuf->data, rbuf->data_size);
    const char* name = tlm::laprob_type_name(hash);
    std::int64_t utime = -1;
    // Every laprob type starts with utime, right after the fingerprint.
    if (rbuf->data_size >= 16) {
      utime = tlm::fingerprint_of(static_cast<const std::uint8_t*>(rbuf->data) + 8, 8);
    }
    got[channel].push_back(Item{name ? name : "?", utime, rbuf->data_size});
  }
  void subscribe(tlm::Publisher& pub, const char* pattern) {
    lcm_subscribe(pub.lcm().getUnderlyingLCM(), pattern, &Recorder::on, this);
  }
  std::size_t count(const std::string& channel) const {
    auto it = got.find(channel);
    return it == got.end() ? 0 : it->second.size();
  }
};

/// Handles everything pending on `l` (memq delivers on handle()); in kBackground, first waits for the
/// sender thread.
void drain(tlm::Publisher& pub) {
  ASSERT_TRUE(pub.flush(2000ms));
  while (pub.lcm().handleTimeout(0) > 0) {
  }
}

tlm::PublisherConfig memq_config(tlm::SendMode mode) {
  tlm::PublisherConfig cfg;
  cfg.url = "memq://";
  cfg.mode = mode;
  return cfg;
}

template <typename Msg>
Msg with_utime(std::int64_t t) {
  Msg m{};
  m.utime = t;
  return m;
}

class PublisherModes : public ::testing::TestWithParam<tlm::SendMode> {};

TEST_P(PublisherModes, DeliversEveryTypeOnItsChannel) {
  tlm::PublisherConfig cfg = memq_config(GetParam());
  for (auto& ch : cfg.channels) ch.decimation = 1;
  tlm::Publisher pub(cfg);
  Recorder rec;
  rec.subscribe(pub, "LAPROB_.*");

  const tlm::PublishResult expect =
      GetParam() == tlm::SendMode::kDirect ? tlm::PublishResult::kSent : tlm::PublishResult::kQueued;
  EXPECT_EQ(pub.publish(with_utime<laprob::lcmt_robot_state>(11)), expect);
  EXPECT_EQ(pub.publish(with_utime<laprob::lcmt_wrench_estimate>(12)), expect);
  EXPECT_EQ(pub.publish(with_utime<laprob::lcmt_loop_stats>(13)), expect);
  EXPECT_EQ(pub.publish(with_utime<laprob::lcmt_link_stats>(14)), expect);
  EXPECT_EQ(pub.publish(with_utime<laprob::lcmt_master_state>(15)), expect);
  laprob::lcmt_event ev = with_utime<laprob::lcmt_event>(16);
  ev.reason = "clutch released";
  EXPECT_EQ(pub.publish(ev), expect);
  drain(pub);

  const std::map<std::string, std::pair<std::string, std::int64_t>> want = {
      {"LAPROB_ROBOT_STATE", {"lcmt_robot_state", 11}},  {"LAPROB_WRENCH", {"lcmt_wrench_estimate", 12}},
      {"LAPROB_LOOP_STATS", {"lcmt_loop_stats", 13}},    {"LAPROB_LINK_STATS", {"lcmt_link_stats", 14}},
      {"LAPROB_MASTER", {"lcmt_master_state", 15}},      {"LAPROB_EVENT", {"lcmt_event", 16}}};
  ASSERT_EQ(rec.got.size(), want.size());
  for (const auto& [channel, tu] : want) {
    ASSERT_EQ(rec.count(channel), 1u) << channel;
    EXPECT_EQ(rec.got[channel][0].type, tu.first) << channel;
    EXPECT_EQ(rec.got[channel][0].utime, tu.second) << channel;
  }
  for (tlm::Channel c : tlm::kAllChannels) {
    const tlm::ChannelStats s = pub.stats(c);
    EXPECT_EQ(s.offered, 1u);
    EXPECT_EQ(s.published, 1u);
    EXPECT_EQ(s.dropped + s.encode_failures + s.publish_failures, 0u);
    EXPECT_GT(s.bytes, 8u);
  }
  EXPECT_EQ(pub.totals().published, 6u);
  EXPECT_EQ(pub.totals().failures, 0u);
}

TEST_P(PublisherModes, DecimationKeepsTheFirstOfEveryN) {
  tlm::PublisherConfig cfg = memq_config(GetParam());  // defaults: state 1, stats 100
  tlm::apply_decimation_spec(cfg, "master=3");
  tlm::apply_decimation_spec(cfg, "LAPROB_WRENCH=0");
  tlm::Publisher pub(cfg);
  Recorder rec;
  rec.subscribe(pub, "LAPROB_.*");

  for (std::int64_t k = 0; k < 1000; ++k) {  // one second of a 1 kHz loop
    pub.publish(with_utime<laprob::lcmt_robot_state>(k));
    const tlm::PublishResult r = pub.publish(with_utime<laprob::lcmt_loop_stats>(k));
    EXPECT_EQ(r == tlm::PublishResult::kDecimated, k % 100 != 0) << k;
    pub.publish(with_utime<laprob::lcmt_link_stats>(k));
    pub.publish(with_utime<laprob::lcmt_master_state>(k));
    EXPECT_EQ(pub.publish(with_utime<laprob::lcmt_wrench_estimate>(k)), tlm::PublishResult::kDisabled);
    if (k % 100 == 0) drain(pub);  // keep the queues short
  }
  drain(pub);

  EXPECT_EQ(rec.count("LAPROB_ROBOT_STATE"), 1000u);
  EXPECT_EQ(rec.count("LAPROB_LOOP_STATS"), 10u);
  EXPECT_EQ(rec.count("LAPROB_LINK_STATS"), 10u);
  EXPECT_EQ(rec.count("LAPROB_MASTER"), 334u);
  EXPECT_EQ(rec.count("LAPROB_WRENCH"), 0u);
  for (std::size_t i = 0; i < rec.count("LAPROB_LOOP_STATS"); ++i) {
    EXPECT_EQ(rec.got["LAPROB_LOOP_STATS"][i].utime, static_cast<std::int64_t>(100 * i));
  }
  for (std::size_t i = 0; i < rec.count("LAPROB_MASTER"); ++i) {
    EXPECT_EQ(rec.got["LAPROB_MASTER"][i].utime, static_cast<std::int64_t>(3 * i));
  }
  for (std::size_t i = 0; i < rec.count("LAPROB_ROBOT_STATE"); ++i) {
    EXPECT_EQ(rec.got["LAPROB_ROBOT_STATE"][i].utime, static_cast<std::int64_t>(i)) << "order";
  }
  const tlm::ChannelStats loop = pub.stats(tlm::Channel::kLoopStats);
  EXPECT_EQ(loop.offered, 1000u);
  EXPECT_EQ(loop.decimated, 990u);
  EXPECT_EQ(loop.published, 10u);
  EXPECT_EQ(pub.stats(tlm::Channel::kWrench).decimated, 1000u);
}

INSTANTIATE_TEST_SUITE_P(Modes, PublisherModes,
                         ::testing::Values(tlm::SendMode::kDirect, tlm::SendMode::kBackground),
                         [](const auto& param_info) {
                           return param_info.param == tlm::SendMode::kDirect ? "Direct" : "Background";
                         });

TEST(Publisher, RenamedChannels) {
  tlm::PublisherConfig cfg = memq_config(tlm::SendMode::kDirect);
  cfg.channels[tlm::index(tlm::Channel::kRobotState)].name = "ARM2_STATE";
  tlm::Publisher pub(cfg);
  EXPECT_EQ(pub.channel_name(tlm::Channel::kRobotState), "ARM2_STATE");
  Recorder rec;
  rec.subscribe(pub, ".*");
  pub.publish(with_utime<laprob::lcmt_robot_state>(5));
  drain(pub);
  EXPECT_EQ(rec.count("ARM2_STATE"), 1u);
  EXPECT_EQ(rec.count("LAPROB_ROBOT_STATE"), 0u);
}

TEST(Publisher, TooLargeMessageIsCountedNotThrown) {
  tlm::PublisherConfig cfg = memq_config(tlm::SendMode::kBackground);
  cfg.slot_bytes = 1024;
  tlm::Publisher pub(cfg);
  laprob::lcmt_event ev{};
  ev.reason = std::string(5000, 'r');
  EXPECT_EQ(pub.publish(ev), tlm::PublishResult::kEncodeFailed);
  ev.reason = "short";
  EXPECT_EQ(pub.publish(ev), tlm::PublishResult::kQueued);
  ASSERT_TRUE(pub.flush());
  const tlm::ChannelStats s = pub.stats(tlm::Channel::kEvent);
  EXPECT_EQ(s.encode_failures, 1u);
  EXPECT_EQ(s.published, 1u);
  EXPECT_EQ(pub.totals().failures, 1u);
}

TEST(Publisher, FullQueueDropsAndCounts) {
  tlm::PublisherConfig cfg = memq_config(tlm::SendMode::kBackground);
  cfg.queue_slots = 2;
  cfg.sender_period = std::chrono::microseconds(1000000);
  tlm::Publisher pub(cfg);
  std::uint64_t dropped = 0, queued = 0;
  const laprob::lcmt_robot_state s{};
  for (int i = 0; i < 200000 && dropped < 10; ++i) {
    const tlm::PublishResult r = pub.publish(s);
    dropped += r == tlm::PublishResult::kDropped;
    queued += r == tlm::PublishResult::kQueued;
  }
  EXPECT_GE(dropped, 10u) << "a two-slot queue filled faster than a sleeping sender drains it";
  ASSERT_TRUE(pub.flush(3000ms));
  const tlm::ChannelStats st = pub.stats(tlm::Channel::kRobotState);
  EXPECT_EQ(st.dropped, dropped);
  EXPECT_EQ(st.published, queued);
  EXPECT_EQ(st.offered, st.published + st.dropped);
  EXPECT_EQ(pub.totals().dropped, dropped);
}

TEST(Publisher, DestructorSendsWhatIsQueued) {
  // A file:// URL (LCM's log writer) records what the sender thread published.
  const std::string path = ::testing::TempDir() + "/laprob_tlm_destructor.lcmlog";
  std::remove(path.c_str());
  {
    tlm::PublisherConfig cfg;
    cfg.url = "file://" + path + "?mode=w";
    cfg.sender_period = std::chrono::microseconds(500000);
    std::optional<tlm::Publisher> pub;
    pub.emplace(cfg);
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(pub->publish(with_utime<laprob::lcmt_event>(i)), tlm::PublishResult::kQueued);
    }
    const auto t0 = std::chrono::steady_clock::now();
    pub.reset();  // joins the sender after it sent the queue
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 400ms) << "the destructor wakes the sender";
  }
  lcm::LogFile log(path, "r");
  ASSERT_TRUE(log.good());
  std::vector<std::int64_t> utimes;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    EXPECT_EQ(ev->channel, "LAPROB_EVENT");
    laprob::lcmt_event m{};
    ASSERT_EQ(m.decode(ev->data, 0, ev->datalen), ev->datalen);
    utimes.push_back(m.utime);
  }
  EXPECT_EQ(utimes, (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
}

TEST(Publisher, CostIsMeasured) {
  tlm::Publisher pub(memq_config(tlm::SendMode::kBackground));
  for (int i = 0; i < 100; ++i) pub.publish(with_utime<laprob::lcmt_robot_state>(i));
  ASSERT_TRUE(pub.flush());
  const tlm::ChannelStats s = pub.stats(tlm::Channel::kRobotState);
  EXPECT_GT(s.cost_max_s, 0.0);
  EXPECT_GE(s.cost_max_s, s.cost_mean_s);
  EXPECT_LT(s.cost_mean_s, 1e-3);
  EXPECT_GT(s.send_max_s, 0.0);
  const double window = pub.take_cost_max_s();
  EXPECT_GT(window, 0.0);
  EXPECT_EQ(pub.take_cost_max_s(), 0.0) << "take_cost_max_s() resets the window";
}

TEST(Publisher, BadUrlIsAClearErrorAtStart) {
  tlm::PublisherConfig cfg;
  cfg.url = "nosuchprovider://x";
  try {
    tlm::Publisher pub(cfg);
    FAIL() << "constructed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nosuchprovider://x"), std::string::npos) << e.what();
  }
}

TEST(Publisher, BadConfigurationIsRefused) {
  auto refused = [](tlm::PublisherConfig cfg) {
    cfg.url = cfg.url.empty() ? cfg.url : std::string("memq://");
    EXPECT_THROW(tlm::Publisher{cfg}, std::invalid_argument);
  };
  tlm::PublisherConfig cfg;
  cfg.url = "";
  EXPECT_THROW(tlm::Publisher{cfg}, std::invalid_argument);
  cfg = tlm::PublisherConfig{};
  cfg.channels[1].name = cfg.channels[0].name;
  refused(cfg);
  cfg = tlm::PublisherConfig{};
  cfg.channels[2].name = std::string(64, 'A');
  refused(cfg);
  cfg = tlm::PublisherConfig{};
  cfg.queue_slots = 1;
  refused(cfg);
  cfg = tlm::PublisherConfig{};
  cfg.slot_bytes = 100;
  refused(cfg);
  cfg = tlm::PublisherConfig{};
  cfg.sender_period = std::chrono::microseconds(0);
  refused(cfg);

  tlm::PublisherConfig d;
  EXPECT_THROW(tlm::apply_decimation_spec(d, "robot_state"), std::invalid_argument);
  EXPECT_THROW(tlm::apply_decimation_spec(d, "nope=3"), std::invalid_argument);
  EXPECT_THROW(tlm::apply_decimation_spec(d, "event=-1"), std::invalid_argument);
  EXPECT_THROW(tlm::apply_decimation_spec(d, "event=2x"), std::invalid_argument);
  tlm::apply_decimation_spec(d, "event=7");
  EXPECT_EQ(d.channels[tlm::index(tlm::Channel::kEvent)].decimation, 7u);
}

TEST(Publisher, DefaultUrlStaysOnTheHost) {
  // The daemon's default: LCM's group with TTL 0 (never routed off this machine).
  EXPECT_EQ(std::string(tlm::kDefaultUrl), "udpm://239.255.76.67:7667?ttl=0");
  EXPECT_EQ(tlm::PublisherConfig{}.mode, tlm::SendMode::kBackground);
}

}  // namespace
