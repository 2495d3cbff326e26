#pragma once
// A wrist node (the real firmware on the simulated board) and a WristLink on an in-process local:
// bus, in lockstep: one cycle() = one 1 ms host cycle (link.update, then 10 firmware ticks). Local
// bus delivery is synchronous within the process, so every run is deterministic. A third endpoint
// (injector) puts foreign frames on the bus.

#include <unistd.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "laprob/can/transport.hpp"
#include "laprob/protocol/transmitter.hpp"
#include "laprob/wrist_link/frame_convert.hpp"
#include "laprob/wrist_link/home_enable.hpp"
#include "laprob/wrist_link/wrist_link.hpp"
#include "laprob/wrist_node/wrist_node.hpp"

namespace laprob::wrist_link::test {

inline std::unique_ptr<can::Transport> open_bus(const std::string& spec) {
  can::OpenResult r = can::open(spec);
  EXPECT_TRUE(r) << r.error;
  return std::move(r.transport);
}

inline std::string unique_bus_name() {
  static std::atomic<unsigned> counter{0};
  return "wl-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1));
}

class Rig {
 public:
  static constexpr std::int64_t kCycleNs = 1000000;

  explicit Rig(const wrist_node::NodeOptions& node_options = wrist_node::NodeOptions{},
               const LinkConfig& link_config = LinkConfig{})
      : spec_("local:" + unique_bus_name()),
        node_bus_(open_bus(spec_)),
        host_bus_(open_bus(spec_)),
        injector_(open_bus(spec_)),
        node_(*node_bus_, node_options),
        link_(*host_bus_, link_config) {
    link_.set_frame_observer([this](const FrameRecord& r) {
      if (r.sent) sent_.push_back(r);
    });
  }

  /// One host cycle: the link receives and sends, the procedure steps, the node runs 1 ms.
  void cycle() {
    link_.update(now_);
    if (procedure_.running()) procedure_.step(link_, now_);
    for (LinkEvent e; link_.poll_event(e);) events_.push_back(e);
    if (node_running_) node_.run(10);
    now_ += kCycleNs;
  }
  void run_ms(int ms) {
    for (int k = 0; k < ms; ++k) cycle();
  }
  /// Cycles until `done()` or `max_ms`; returns whether done() became true.
  template <class Done>
  bool run_until(Done done, int max_ms) {
    for (int k = 0; k < max_ms; ++k) {
      if (done()) return true;
      cycle();
    }
    return done();
  }
  /// Runs HomeThenEnable to its end; true if the node is enabled.
  bool home_and_enable(int max_ms = 10000) {
    procedure_.start(link_, now_);
    run_until([&] { return !procedure_.running(); }, max_ms);
    return procedure_.done();
  }
  /// The first event of `kind` at or after index `from`, or nullptr.
  const LinkEvent* find_event(LinkEventKind kind, std::size_t from = 0) const {
    for (std::size_t i = from; i < events_.size(); ++i) {
      if (events_[i].kind == kind) return &events_[i];
    }
    return nullptr;
  }
  std::size_t count_events(LinkEventKind kind) const {
    std::size_t n = 0;
    for (const LinkEvent& e : events_) n += e.kind == kind ? 1 : 0;
    return n;
  }
  /// Sends a protocol frame from the injector endpoint.
  void inject(const protocol::CanFrame& f) { ASSERT_EQ(injector_->send(to_transport(f)), can::TxStatus::kSent); }
  void inject(const can::Frame& f) { ASSERT_EQ(injector_->send(f), can::TxStatus::kSent); }

  WristLink& link() { return link_; }
  wrist_node::WristNode& node() { return node_; }
  HomeThenEnable& procedure() { return procedure_; }
  std::vector<LinkEvent>& events() { return events_; }
  const std::vector<FrameRecord>& sent() const { return sent_; }
  std::int64_t now() const { return now_; }
  /// While false, the node is frozen (no ticks: silent, as if hung).
  void set_node_running(bool running) { node_running_ = running; }

 private:
  std::string spec_;
  std::unique_ptr<can::Transport> node_bus_;
  std::unique_ptr<can::Transport> host_bus_;
  std::unique_ptr<can::Transport> injector_;
  wrist_node::WristNode node_;
  WristLink link_;
  HomeThenEnable procedure_;
  std::vector<LinkEvent> events_;
  std::vector<FrameRecord> sent_;
  std::int64_t now_ = 1000000000;  // any monotonic origin
  bool node_running_ = true;
};

}  // namespace laprob::wrist_link::test
