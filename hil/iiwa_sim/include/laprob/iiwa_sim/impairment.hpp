#pragma once
/// @file
/// Seeded network impairment of one direction of the link: loss, delay with jitter, reordering;
/// and the fixed-capacity queue that holds datagrams until their release time.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace laprob::iiwa_sim {

/// SplitMix64: a small, fully specified generator (same sequence on every platform).
class SplitMix64 {
 public:
  /// Seeded generator.
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  /// Next 64 random bits.
  std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

/// Impairment of one direction.
struct ImpairmentConfig {
  double loss_probability = 0.0;     ///< share of datagrams dropped
  double delay_s = 0.0;              ///< fixed one-way delay
  double jitter_s = 0.0;             ///< plus uniform [0, jitter)
  double reorder_probability = 0.0;  ///< share held back by reorder_delay_s (overtaken)
  double reorder_delay_s = 0.0015;   ///< extra delay of a reordered datagram
};

/// Decides the fate of each datagram.
class Impairment {
 public:
  /// Seeded.
  Impairment(const ImpairmentConfig& config, std::uint64_t seed) : config_(config), rng_(seed) {}
  /// False: dropped. Else *release_ns = when it reaches the other side.
  bool admit(std::int64_t now_ns, std::int64_t* release_ns) noexcept;
  /// Configuration.
  const ImpairmentConfig& config() const noexcept { return config_; }
  /// Whether it does anything.
  bool active() const noexcept;

 private:
  ImpairmentConfig config_;
  SplitMix64 rng_;
};

/// Datagrams in flight, released in order of release time (ties: arrival order).
class DelayQueue {
 public:
  /// `slots` datagrams of up to `slot_bytes` each, allocated here once.
  DelayQueue(std::size_t slots, std::size_t slot_bytes);
  /// Holds a datagram until release_ns; false when full (dropped) or too large.
  bool push(std::int64_t release_ns, const std::uint8_t* data, std::size_t size) noexcept;
  /// The earliest datagram due at now_ns, copied into buffer (capacity >= slot_bytes).
  bool pop_due(std::int64_t now_ns, std::uint8_t* buffer, std::size_t* size,
               std::int64_t* release_ns) noexcept;
  /// Datagrams held.
  std::size_t size() const noexcept { return used_; }
  /// Earliest release time held, or INT64_MAX when empty.
  std::int64_t earliest_release_ns() const noexcept;

 private:
  std::size_t slot_bytes_;
  std::vector<std::uint8_t> data_;
  std::vector<std::size_t> sizes_;
  std::vector<std::int64_t> release_;
  std::vector<std::uint64_t> order_;
  std::vector<bool> used_flag_;
  std::size_t used_ = 0;
  std::uint64_t next_order_ = 0;
};

}  // namespace laprob::iiwa_sim
