#include "laprob/telemetry/publisher.hpp"

#include <pthread.h>
#include <semaphore.h>

#include <cerrno>
#include <charconv>
#include <ctime>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <lcm/lcm-cpp.hpp>

#include "laprob/lcmt_event.hpp"
#include "laprob/lcmt_link_stats.hpp"
#include "laprob/lcmt_loop_stats.hpp"
#include "laprob/lcmt_master_state.hpp"
#include "laprob/lcmt_robot_state.hpp"
#include "laprob/lcmt_wrench_estimate.hpp"

namespace laprob::telemetry {

namespace {

using Clock = std::chrono::steady_clock;

std::uint64_t elapsed_ns(Clock::time_point t0, Clock::time_point t1) noexcept {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
  return ns > 0 ? static_cast<std::uint64_t>(ns) : 0;
}

void raise_max(std::atomic<std::uint64_t>& max, std::uint64_t v) noexcept {
  // Single writer per counter (the producer or the sender), so load + store suffices.
  if (v > max.load(std::memory_order_relaxed)) max.store(v, std::memory_order_relaxed);
}

void bump(std::atomic<std::uint64_t>& c, std::uint64_t n = 1) noexcept {
  c.store(c.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
}

double seconds(std::uint64_t ns) noexcept { return static_cast<double>(ns) * 1e-9; }

}  // namespace

std::array<ChannelConfig, kChannelCount> default_channel_configs() {
  std::array<ChannelConfig, kChannelCount> out;
  for (Channel c : kAllChannels) {
    out[index(c)].name = std::string(default_channel_name(c));
    out[index(c)].decimation = default_decimation(c);
  }
  return out;
}

void apply_decimation_spec(PublisherConfig& config, std::string_view spec) {
  const auto eq = spec.find('=');
  if (eq == std::string_view::npos) {
    throw std::invalid_argument(fmt::format("telemetry: decimation '{}' is not key=N", spec));
  }
  const std::string_view key = spec.substr(0, eq);
  const std::string_view value = spec.substr(eq + 1);
  const auto c = channel_from_string(key);
  if (!c) {
    throw std::invalid_argument(fmt::format(
        "telemetry: unknown channel '{}' (robot_state, wrench, loop_stats, link_stats, master, event)",
        key));
  }
  std::uint32_t n = 0;
  const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), n);
  if (ec != std::errc{} || ptr != value.data() + value.size() || value.empty()) {
    throw std::invalid_argument(
        fmt::format("telemetry: decimation '{}' of {} is not a non-negative integer", value, key));
  }
  config.channels[index(*c)].decimation = n;
}

const char* to_string(PublishResult r) noexcept {
  switch (r) {
    case PublishResult::kQueued: return "queued";
    case PublishResult::kSent: return "sent";
    case PublishResult::kDecimated: return "decimated";
    case PublishResult::kDisabled: return "disabled";
    case PublishResult::kDropped: return "dropped";
    case PublishResult::kEncodeFailed: return "encode_failed";
    case PublishResult::kPublishFailed: return "publish_failed";
  }
  return "unknown";
}

/// Per-channel counters. Producer-written: offered .. cost; sender-written: published .. send.
struct Publisher::Counters {
  std::atomic<std::uint64_t> offered{0};
  std::atomic<std::uint64_t> decimated{0};
  std::atomic<std::uint64_t> dropped{0};
  std::atomic<std::uint64_t> encode_failures{0};
  std::atomic<std::uint64_t> cost_count{0};
  std::atomic<std::uint64_t> cost_sum_ns{0};
  std::atomic<std::uint64_t> cost_max_ns{0};
  std::atomic<std::uint64_t> published{0};
  std::atomic<std::uint64_t> publish_failures{0};
  std::atomic<std::uint64_t> bytes{0};
  std::atomic<std::uint64_t> send_count{0};
  std::atomic<std::uint64_t> send_sum_ns{0};
  std::atomic<std::uint64_t> send_max_ns{0};
};

/// The single-producer single-consumer queue of encoded messages and its sender thread
/// (kBackground), or the scratch buffer of kDirect.
struct Publisher::Queue {
  std::size_t slots = 0;
  std::size_t slot_bytes = 0;
  std::vector<std::uint8_t> data;      // slots * slot_bytes
  std::vector<std::uint32_t> lengths;  // per slot
  std::vector<Channel> channels;       // per slot
  alignas(64) std::atomic<std::uint64_t> head{0};  // next slot the producer fills
  alignas(64) std::atomic<std::uint64_t> tail{0};  // next slot the sender publishes
  alignas(64) std::atomic<bool> sleeping{false};   // the sender waits (or is about to) on `wake`
  std::atomic<bool> stop{false};
  sem_t wake{};
  bool sem_ok = false;
  std::thread thread;

  Queue(std::size_t n, std::size_t bytes)
      : slots(n), slot_bytes(bytes), data(n * bytes), lengths(n, 0), channels(n, Channel::kRobotState) {
    sem_ok = sem_init(&wake, 0, 0) == 0;
  }
  ~Queue() {
    if (sem_ok) sem_destroy(&wake);
  }
  Queue(const Queue&) = delete;
  Queue& operator=(const Queue&) = delete;

  std::uint8_t* slot(std::uint64_t i) noexcept { return data.data() + (i % slots) * slot_bytes; }
};

Publisher::Publisher(PublisherConfig config) : config_(std::move(config)) {
  if (config_.url.empty()) throw std::invalid_argument("telemetry: the LCM URL is empty");
  if (config_.slot_bytes < 1024) {
    throw std::invalid_argument(
        fmt::format("telemetry: slot_bytes {} is too small (at least 1024)", config_.slot_bytes));
  }
  if (config_.mode == SendMode::kBackground &&
      (config_.sender_period.count() <= 0 || config_.sender_period > std::chrono::seconds(1))) {
    throw std::invalid_argument("telemetry: sender_period must be in (0, 1 s]");
  }
  if (config_.mode == SendMode::kBackground && config_.queue_slots < 2) {
    throw std::invalid_argument(
        fmt::format("telemetry: queue_slots {} is too small (at least 2)", config_.queue_slots));
  }
  for (Channel c : kAllChannels) {
    const std::string& name = config_.channels[index(c)].name;
    if (name.empty() || name.size() > 63) {  // LCM_MAX_CHANNEL_NAME_LENGTH
      throw std::invalid_argument(
          fmt::format("telemetry: channel name of {} must have 1..63 characters", channel_key(c)));
    }
    for (Channel d : kAllChannels) {
      if (index(d) < index(c) && config_.channels[index(d)].name == name) {
        throw std::invalid_argument(fmt::format("telemetry: {} and {} share the channel name '{}'",
                                                channel_key(d), channel_key(c), name));
      }
    }
  }

  lcm_ = std::make_unique<lcm::LCM>(config_.url);
  if (!lcm_->good()) {
    throw std::runtime_error(fmt::format(
        "telemetry: cannot open LCM at '{}' (unknown provider, bad address, or for udpm:// no "
        "multicast route: on loopback 'ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo')",
        config_.url));
  }
  counters_ = std::make_unique<Counters[]>(kChannelCount);
  const std::size_t slots = config_.mode == SendMode::kBackground ? config_.queue_slots : 1;
  queue_ = std::make_unique<Queue>(slots, config_.slot_bytes);
  if (config_.mode == SendMode::kBackground) {
    if (!queue_->sem_ok) throw std::runtime_error("telemetry: sem_init failed");
    queue_->thread = std::thread([this] { sender_main(); });
    pthread_setname_np(queue_->thread.native_handle(), "laprob-telemetry");
  }
}

Publisher::~Publisher() {
  if (queue_ && queue_->thread.joinable()) {
    queue_->stop.store(true, std::memory_order_seq_cst);
    sem_post(&queue_->wake);
    queue_->thread.join();
  }
}

lcm::LCM& Publisher::lcm() noexcept { return *lcm_; }

int Publisher::send(Channel c, const std::uint8_t* data, std::size_t len) noexcept {
  Counters& k = counters_[index(c)];
  const auto t0 = Clock::now();
  const int rc = lcm_publish(lcm_->getUnderlyingLCM(), config_.channels[index(c)].name.c_str(), data,
                             static_cast<unsigned int>(len));
  const std::uint64_t ns = elapsed_ns(t0, Clock::now());
  bump(k.send_count);
  bump(k.send_sum_ns, ns);
  raise_max(k.send_max_ns, ns);
  if (rc == 0) {
    bump(k.published);
    bump(k.bytes, len);
  } else {
    bump(k.publish_failures);
  }
  return rc;
}

void Publisher::sender_main() noexcept {
  Queue& q = *queue_;
  const auto period_ns = static_cast<std::int64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(config_.sender_period).count());
  for (;;) {
    std::uint64_t tail = q.tail.load(std::memory_order_relaxed);
    while (tail != q.head.load(std::memory_order_acquire)) {
      send(q.channels[tail % q.slots], q.slot(tail), q.lengths[tail % q.slots]);
      ++tail;
      q.tail.store(tail, std::memory_order_release);
    }
    if (q.stop.load(std::memory_order_seq_cst)) {
      if (tail == q.head.load(std::memory_order_acquire)) return;
      continue;
    }
    // Sleep one period; the producer posts `wake` early only when the queue is half full, so the
    // control thread makes no system call in the common case.
    timespec deadline{};
    clock_gettime(CLOCK_MONOTONIC, &deadline);
    const std::int64_t ns = static_cast<std::int64_t>(deadline.tv_nsec) + period_ns;
    deadline.tv_sec += static_cast<time_t>(ns / 1000000000);
    deadline.tv_nsec = static_cast<long>(ns % 1000000000);
    q.sleeping.store(true, std::memory_order_seq_cst);
    while (sem_clockwait(&q.wake, CLOCK_MONOTONIC, &deadline) != 0 && errno == EINTR) {
    }
    q.sleeping.store(false, std::memory_order_seq_cst);
  }
}

template <typename Msg>
PublishResult Publisher::publish_message(const Msg& m) noexcept {
  constexpr Channel c = ChannelOf<Msg>::value;
  Counters& k = counters_[index(c)];
  const std::uint64_t n = k.offered.load(std::memory_order_relaxed);
  k.offered.store(n + 1, std::memory_order_relaxed);
  const std::uint32_t decimation = config_.channels[index(c)].decimation;
  if (decimation == 0) {
    bump(k.decimated);
    return PublishResult::kDisabled;
  }
  if (n % decimation != 0) {
    bump(k.decimated);
    return PublishResult::kDecimated;
  }

  const auto t0 = Clock::now();
  PublishResult result;
  Queue& q = *queue_;
  const bool background = config_.mode == SendMode::kBackground;
  const std::uint64_t head = q.head.load(std::memory_order_relaxed);
  if (background && head - q.tail.load(std::memory_order_acquire) >= q.slots) {
    bump(k.dropped);
    result = PublishResult::kDropped;
  } else {
    std::uint8_t* buf = q.slot(head);
    const int size = m.getEncodedSize();
    const int len = size <= static_cast<int>(q.slot_bytes)
                        ? m.encode(buf, 0, static_cast<int>(q.slot_bytes))
                        : -1;
    if (len < 0) {
      bump(k.encode_failures);
      result = PublishResult::kEncodeFailed;
    } else if (!background) {
      result = send(c, buf, static_cast<std::size_t>(len)) == 0 ? PublishResult::kSent
                                                                 : PublishResult::kPublishFailed;
    } else {
      q.lengths[head % q.slots] = static_cast<std::uint32_t>(len);
      q.channels[head % q.slots] = c;
      q.head.store(head + 1, std::memory_order_release);
      if (head + 1 - q.tail.load(std::memory_order_relaxed) >= q.slots / 2 &&
          q.sleeping.exchange(false, std::memory_order_acq_rel)) {
        sem_post(&q.wake);  // half full: wake the sender before its period ends
      }
      result = PublishResult::kQueued;
    }
  }
  const std::uint64_t ns = elapsed_ns(t0, Clock::now());
  bump(k.cost_count);
  bump(k.cost_sum_ns, ns);
  raise_max(k.cost_max_ns, ns);
  if (ns > window_cost_max_ns_.load(std::memory_order_relaxed)) {
    window_cost_max_ns_.store(ns, std::memory_order_relaxed);
  }
  return result;
}

PublishResult Publisher::publish(const lcmt_robot_state& m) noexcept { return publish_message(m); }
PublishResult Publisher::publish(const lcmt_wrench_estimate& m) noexcept { return publish_message(m); }
PublishResult Publisher::publish(const lcmt_loop_stats& m) noexcept { return publish_message(m); }
PublishResult Publisher::publish(const lcmt_link_stats& m) noexcept { return publish_message(m); }
PublishResult Publisher::publish(const lcmt_master_state& m) noexcept { return publish_message(m); }
PublishResult Publisher::publish(const lcmt_event& m) noexcept { return publish_message(m); }

bool Publisher::flush(std::chrono::milliseconds timeout) noexcept {
  if (config_.mode == SendMode::kDirect) return true;
  const auto deadline = Clock::now() + timeout;
  Queue& q = *queue_;
  while (q.tail.load(std::memory_order_acquire) != q.head.load(std::memory_order_relaxed)) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  return true;
}

ChannelStats Publisher::stats(Channel c) const noexcept {
  const Counters& k = counters_[index(c)];
  ChannelStats s;
  s.offered = k.offered.load(std::memory_order_relaxed);
  s.decimated = k.decimated.load(std::memory_order_relaxed);
  s.published = k.published.load(std::memory_order_relaxed);
  s.dropped = k.dropped.load(std::memory_order_relaxed);
  s.encode_failures = k.encode_failures.load(std::memory_order_relaxed);
  s.publish_failures = k.publish_failures.load(std::memory_order_relaxed);
  s.bytes = k.bytes.load(std::memory_order_relaxed);
  const std::uint64_t cc = k.cost_count.load(std::memory_order_relaxed);
  const std::uint64_t sc = k.send_count.load(std::memory_order_relaxed);
  s.cost_mean_s = cc ? seconds(k.cost_sum_ns.load(std::memory_order_relaxed)) / static_cast<double>(cc) : 0.0;
  s.cost_max_s = seconds(k.cost_max_ns.load(std::memory_order_relaxed));
  s.send_mean_s = sc ? seconds(k.send_sum_ns.load(std::memory_order_relaxed)) / static_cast<double>(sc) : 0.0;
  s.send_max_s = seconds(k.send_max_ns.load(std::memory_order_relaxed));
  return s;
}

PublisherTotals Publisher::totals() const noexcept {
  PublisherTotals t;
  for (Channel c : kAllChannels) {
    const ChannelStats s = stats(c);
    t.published += s.published;
    t.dropped += s.dropped;
    t.failures += s.encode_failures + s.publish_failures;
    if (s.cost_max_s > t.cost_max_s) t.cost_max_s = s.cost_max_s;
  }
  return t;
}

double Publisher::take_cost_max_s() noexcept {
  return seconds(window_cost_max_ns_.exchange(0, std::memory_order_relaxed));
}

}  // namespace laprob::telemetry
