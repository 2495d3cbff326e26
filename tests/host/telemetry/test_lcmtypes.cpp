// The laprob LCM types: every type round-trips through encode/decode with every field distinct,
// fingerprints are distinct and found by laprob_type_name(), damaged buffers are refused, and the
// channel table is consistent.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "laprob/telemetry/channels.hpp"
#include "laprob/telemetry/csv.hpp"
#include "laprob/telemetry/lcmtypes.hpp"
#include "laprob/telemetry/publisher.hpp"

namespace {

namespace tlm = laprob::telemetry;

/// Gives every scalar of a message a distinct value (strings distinct text, with a comma and a quote
/// in one of them), counting from `seed`.
struct Filler {
  int n;
  template <typename T>
  void set(T& v) {
    if constexpr (std::is_array_v<T>) {
      for (auto& e : v) set(e);
    } else {
      ++n;
      if constexpr (std::is_same_v<T, std::string>) {
        v = "text " + std::to_string(n) + (n % 3 == 0 ? ", with \"quotes\"" : "");
      } else if constexpr (std::is_floating_point_v<T>) {
        v = static_cast<T>(n) * static_cast<T>(1.25) + static_cast<T>(1e-9);
      } else {
        v = static_cast<T>(n % 100 + 1);
      }
    }
  }
  template <typename T>
  void operator()(const char*, T& v) {
    set(v);
  }
};

/// Collects every scalar of a message as text, for comparing two messages field by field.
struct Collector {
  std::vector<std::string> out;
  template <typename T>
  void add(const std::string& name, const T& v) {
    if constexpr (std::is_array_v<T>) {
      for (std::size_t i = 0; i < std::extent_v<T>; ++i) add(name + "_" + std::to_string(i), v[i]);
    } else {
      std::string s = name + "=";
      tlm::append_csv_value(s, v);
      out.push_back(s);
    }
  }
  template <typename T>
  void operator()(const char* name, const T& v) {
    add(name, v);
  }
};

template <typename Msg>
std::vector<std::string> fields_of(const Msg& m) {
  Collector c;
  tlm::visit_fields(m, c);
  return c.out;
}

/// Gives the scalars extreme values: infinities, largest magnitudes, denormals, -0, long strings.
struct Extreme {
  int n = 0;
  template <typename T>
  void set(T& v) {
    if constexpr (std::is_array_v<T>) {
      for (auto& e : v) set(e);
    } else if constexpr (std::is_same_v<T, std::string>) {
      v = std::string(300, 'x');
    } else if constexpr (std::is_floating_point_v<T>) {
      const T vals[] = {std::numeric_limits<T>::infinity(), -std::numeric_limits<T>::max(),
                        std::numeric_limits<T>::denorm_min(), static_cast<T>(-0.0)};
      v = vals[n++ % 4];
    } else {
      v = (n++ % 2) ? std::numeric_limits<T>::min() : std::numeric_limits<T>::max();
    }
  }
  template <typename T>
  void operator()(const char*, T& v) {
    set(v);
  }
};

template <typename Msg>
class LcmTypeTest : public ::testing::Test {};

using AllTypes = ::testing::Types<laprob::lcmt_robot_state, laprob::lcmt_wrench_estimate,
                                  laprob::lcmt_loop_stats, laprob::lcmt_link_stats,
                                  laprob::lcmt_master_state, laprob::lcmt_event>;
TYPED_TEST_SUITE(LcmTypeTest, AllTypes);

TYPED_TEST(LcmTypeTest, RoundTripsEveryField) {
  TypeParam in{};
  Filler fill{0};
  tlm::visit_fields(in, fill);
  ASSERT_GT(fill.n, 1);

  const int size = in.getEncodedSize();
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(size));
  ASSERT_EQ(in.encode(buf.data(), 0, size), size);

  TypeParam out{};
  ASSERT_EQ(out.decode(buf.data(), 0, size), size);
  EXPECT_EQ(fields_of(out), fields_of(in));

  // The values were all distinct, so a swapped field would have shown.
  const auto f = fields_of(in);
  std::set<std::string> values;
  for (const auto& s : f) values.insert(s.substr(s.find('=') + 1));
  EXPECT_EQ(values.size(), f.size());
}

TYPED_TEST(LcmTypeTest, ExtremeValuesRoundTrip) {
  TypeParam in{};
  in.utime = std::numeric_limits<std::int64_t>::max();
  Extreme extreme;
  tlm::visit_fields(in, extreme);
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(in.getEncodedSize()));
  ASSERT_GT(in.encode(buf.data(), 0, static_cast<int>(buf.size())), 0);
  TypeParam out{};
  ASSERT_EQ(out.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  EXPECT_EQ(fields_of(out), fields_of(in));
}

TYPED_TEST(LcmTypeTest, RefusesShortAndForeignBuffers) {
  TypeParam in{};
  Filler fill{7};
  tlm::visit_fields(in, fill);
  const int size = in.getEncodedSize();
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(size));
  ASSERT_EQ(in.encode(buf.data(), 0, size), size);
  EXPECT_LT(in.encode(buf.data(), 0, size - 1), 0) << "encode into a too-small buffer";

  TypeParam out{};
  EXPECT_LT(out.decode(buf.data(), 0, size - 1), 0) << "decode of a cut buffer";
  buf[3] ^= 0x5a;  // another fingerprint
  EXPECT_LT(out.decode(buf.data(), 0, size), 0);
}

TYPED_TEST(LcmTypeTest, FirstFieldIsUtimeAndFingerprintIsKnown) {
  std::vector<std::string> names;
  TypeParam m{};
  tlm::visit_fields(m, [&names](const char* name, const auto&) { names.emplace_back(name); });
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.front(), "utime");
  EXPECT_EQ(names.size(), tlm::FieldCount<TypeParam>::value);
  static_assert(std::is_same_v<decltype(m.utime), std::int64_t>);
  EXPECT_STREQ(tlm::laprob_type_name(TypeParam::getHash()), TypeParam::getTypeName());

  std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
  ASSERT_GT(m.encode(buf.data(), 0, static_cast<int>(buf.size())), 0);
  EXPECT_EQ(tlm::fingerprint_of(buf.data(), buf.size()), TypeParam::getHash());
}

TYPED_TEST(LcmTypeTest, ChannelTableAgrees) {
  constexpr tlm::Channel c = tlm::ChannelOf<TypeParam>::value;
  EXPECT_EQ(tlm::type_name(c), TypeParam::getTypeName());
  EXPECT_EQ(tlm::channel_from_string(tlm::channel_key(c)), c);
  EXPECT_EQ(tlm::channel_from_string(tlm::default_channel_name(c)), c);
}

TEST(LcmTypes, FingerprintsAreDistinctAndForeignOnesUnknown) {
  std::set<std::int64_t> hashes = {
      laprob::lcmt_robot_state::getHash(), laprob::lcmt_wrench_estimate::getHash(),
      laprob::lcmt_loop_stats::getHash(),  laprob::lcmt_link_stats::getHash(),
      laprob::lcmt_master_state::getHash(), laprob::lcmt_event::getHash()};
  EXPECT_EQ(hashes.size(), tlm::kLcmTypeCount);
  EXPECT_EQ(tlm::laprob_type_name(0x0123456789abcdefLL), nullptr);
  EXPECT_EQ(tlm::fingerprint_of("abc", 3), 0);
}

TEST(LcmTypes, DefaultChannels) {
  const auto cfg = tlm::default_channel_configs();
  std::set<std::string> names;
  for (tlm::Channel c : tlm::kAllChannels) names.insert(cfg[tlm::index(c)].name);
  EXPECT_EQ(names, (std::set<std::string>{"LAPROB_ROBOT_STATE", "LAPROB_WRENCH", "LAPROB_LOOP_STATS",
                                          "LAPROB_LINK_STATS", "LAPROB_MASTER", "LAPROB_EVENT"}));
  EXPECT_EQ(cfg[tlm::index(tlm::Channel::kRobotState)].decimation, 1u);
  EXPECT_EQ(cfg[tlm::index(tlm::Channel::kLoopStats)].decimation, 100u);
  EXPECT_EQ(cfg[tlm::index(tlm::Channel::kLinkStats)].decimation, 100u);
  EXPECT_EQ(cfg[tlm::index(tlm::Channel::kEvent)].decimation, 1u);
  EXPECT_FALSE(tlm::channel_from_string("LAPROB_NOPE").has_value());
}

TEST(LcmTypes, EventConstants) {
  EXPECT_EQ(laprob::lcmt_event::KIND_TRANSITION, 0);
  EXPECT_EQ(laprob::lcmt_event::KIND_FAULT, 1);
  EXPECT_EQ(laprob::lcmt_event::KIND_FAULT_CLEARED, 2);
  EXPECT_EQ(laprob::lcmt_event::SEVERITY_FATAL, 3);
}

}  // namespace
