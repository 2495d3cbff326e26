// CRC-8 SAE J1850 known answers, the E2E data ID and CRC, and the rolling-counter checker.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "laprob/protocol/crc8.hpp"
#include "laprob/protocol/e2e.hpp"
#include "laprob/protocol/ids.hpp"

namespace laprob::protocol {
namespace {

// Bitwise reference, written from the definition (poly 0x1D, init 0xFF, xorout 0xFF, MSB first).
std::uint8_t crc8_reference(const std::vector<std::uint8_t>& data) {
  unsigned crc = 0xFF;
  for (std::uint8_t b : data) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) {
      crc = (crc & 0x80u) != 0 ? ((crc << 1) ^ 0x1Du) & 0xFFu : (crc << 1) & 0xFFu;
    }
  }
  return static_cast<std::uint8_t>(crc ^ 0xFFu);
}

std::uint8_t crc_of(const std::vector<std::uint8_t>& v) { return crc8_j1850(v.data(), v.size()); }

TEST(Crc8J1850, CheckValueOf123456789Is0x4B) {
  const std::vector<std::uint8_t> v = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc_of(v), 0x4B);
}

// The known-answer table of the AUTOSAR CRC library specification (SWS_CRCLibrary, 8-bit SAE J1850).
TEST(Crc8J1850, AutosarKnownAnswers) {
  struct Vector {
    std::vector<std::uint8_t> data;
    std::uint8_t crc;
  };
  const std::vector<Vector> vectors = {
      {{0x00, 0x00, 0x00, 0x00}, 0x59},
      {{0xF2, 0x01, 0x83}, 0x37},
      {{0x0F, 0xAA, 0x00, 0x55}, 0x79},
      {{0x00, 0xFF, 0x55, 0x11}, 0xB8},
      {{0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}, 0xCB},
      {{0x92, 0x6B, 0x55}, 0x8C},
      {{0xFF, 0xFF, 0xFF, 0xFF}, 0x74},
  };
  for (const Vector& v : vectors) {
    EXPECT_EQ(crc_of(v.data), v.crc);
    EXPECT_EQ(crc8_reference(v.data), v.crc);
  }
}

TEST(Crc8J1850, EmptyInputIsInitXorOut) {
  EXPECT_EQ(crc8_j1850(nullptr, 0), 0x00);  // 0xFF ^ 0xFF
}

TEST(Crc8J1850, TableMatchesBitwiseReferenceOnRandomData) {
  std::mt19937_64 rng(0x1D1D);
  std::uniform_int_distribution<int> len(0, 64);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<std::uint8_t> v(static_cast<std::size_t>(len(rng)));
    for (auto& b : v) {
      b = static_cast<std::uint8_t>(byte(rng));
    }
    ASSERT_EQ(crc_of(v), crc8_reference(v));
  }
}

TEST(Crc8J1850, UpdateIsIncremental) {
  const std::vector<std::uint8_t> v = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  std::uint8_t reg = crc8_j1850_update(kCrc8J1850Init, v.data(), 4);
  reg = crc8_j1850_update(reg, v.data() + 4, 5);
  EXPECT_EQ(reg ^ kCrc8J1850XorOut, 0x4B);
}

TEST(E2e, DataIdIsProtocolMajorAndCanId) {
  EXPECT_EQ(e2e_data_id(0x041), 0x0841);  // protocol 1, Setpoint of node 1
  EXPECT_EQ(e2e_data_id(0x7FF), 0x0FFF);
  EXPECT_EQ(e2e_data_id(0x841), 0x0841);  // bits above the 11-bit ID are not part of it
}

TEST(E2e, CrcCoversDataIdLowHighThenBytesOneOnward) {
  const std::array<std::uint8_t, 8> frame = {0x00, 0x13, 0x22, 0x31, 0x40, 0x5F, 0x6E, 0x7D};
  const std::uint16_t data_id = 0x0841;
  for (std::uint8_t dlc = 1; dlc <= 8; ++dlc) {
    std::vector<std::uint8_t> in = {0x41, 0x08};
    for (std::uint8_t i = 1; i < dlc; ++i) {
      in.push_back(frame[i]);
    }
    EXPECT_EQ(e2e_crc(data_id, frame.data(), dlc), crc8_reference(in)) << "dlc " << int{dlc};
  }
}

TEST(E2e, CrcDependsOnDataId) {
  const std::array<std::uint8_t, 8> frame = {0, 1, 2, 3, 4, 5, 6, 7};
  // Every single-bit change of the data ID changes the CRC (CRC detects all 1-bit errors).
  const std::uint16_t id = 0x0841;
  for (int bit = 0; bit < 16; ++bit) {
    EXPECT_NE(e2e_crc(id, frame.data(), 8),
              e2e_crc(static_cast<std::uint16_t>(id ^ (1u << bit)), frame.data(), 8));
  }
}

TEST(SequenceChecker, FirstFrameIsInitialThenConsecutiveIncludingWrap) {
  SequenceChecker c;
  std::uint8_t lost = 99;
  EXPECT_FALSE(c.synced());
  EXPECT_EQ(c.check(13, 1, lost), SequenceStatus::kInitial);
  EXPECT_EQ(lost, 0);
  for (int kk : {14, 15, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 0}) {
    const auto k = static_cast<std::uint8_t>(kk);
    EXPECT_EQ(c.check(k, 1, lost), SequenceStatus::kOk) << int{k};
    EXPECT_EQ(lost, 0);
  }
  EXPECT_EQ(c.last_counter(), 0);
}

TEST(SequenceChecker, RepeatedCounterIsStale) {
  SequenceChecker c;
  std::uint8_t lost = 0;
  c.check(4, 2, lost);
  EXPECT_EQ(c.check(4, 2, lost), SequenceStatus::kRepeated);
  EXPECT_EQ(c.check(4, 2, lost), SequenceStatus::kRepeated);
  EXPECT_EQ(c.check(5, 2, lost), SequenceStatus::kOk);
}

TEST(SequenceChecker, StepsUpToMaxDeltaAreAcceptedAndCountLostFrames) {
  for (std::uint8_t max_delta = 1; max_delta <= 15; ++max_delta) {
    for (std::uint8_t step = 1; step <= 15; ++step) {
      SequenceChecker c;
      std::uint8_t lost = 0;
      c.check(15, max_delta, lost);
      const std::uint8_t next = static_cast<std::uint8_t>((15 + step) & 0x0F);
      const SequenceStatus s = c.check(next, max_delta, lost);
      if (step <= max_delta) {
        EXPECT_EQ(s, SequenceStatus::kOk) << int{max_delta} << " " << int{step};
        EXPECT_EQ(lost, step - 1);
      } else {
        EXPECT_EQ(s, SequenceStatus::kWrongSequence) << int{max_delta} << " " << int{step};
        EXPECT_EQ(lost, 0);
      }
    }
  }
}

TEST(SequenceChecker, ResyncsOnTheJumpedCounter) {
  SequenceChecker c;
  std::uint8_t lost = 0;
  c.check(0, 2, lost);
  EXPECT_EQ(c.check(1, 2, lost), SequenceStatus::kOk);
  EXPECT_EQ(c.check(9, 2, lost), SequenceStatus::kWrongSequence);
  EXPECT_EQ(c.check(10, 2, lost), SequenceStatus::kOk);
  // A stale frame from before the jump is now too far behind.
  EXPECT_EQ(c.check(2, 2, lost), SequenceStatus::kWrongSequence);
}

TEST(SequenceChecker, ResetForgetsHistory) {
  SequenceChecker c;
  std::uint8_t lost = 0;
  c.check(7, 1, lost);
  c.reset();
  EXPECT_FALSE(c.synced());
  EXPECT_EQ(c.check(7, 1, lost), SequenceStatus::kInitial);
}

TEST(SequenceChecker, OutOfRangeMaxDeltaIsClamped) {
  SequenceChecker c;
  std::uint8_t lost = 0;
  c.check(0, 0, lost);
  EXPECT_EQ(c.check(1, 0, lost), SequenceStatus::kOk);             // 0 acts as 1
  EXPECT_EQ(c.check(3, 0, lost), SequenceStatus::kWrongSequence);
  SequenceChecker d;
  d.check(0, 200, lost);
  EXPECT_EQ(d.check(15, 200, lost), SequenceStatus::kOk);          // 200 acts as 15
  EXPECT_EQ(d.check(15, 200, lost), SequenceStatus::kRepeated);
}

}  // namespace
}  // namespace laprob::protocol
