#pragma once
/// A simulated board: the hardware seam (board.hpp) over the plant, with a host<->node CAN
/// "bus" made of two fixed-size frame queues, a microsecond clock, and bus-state injection.
/// Lockstep use: `runner.tick(); board.advance();` once per 10 kHz tick.

#include <cstdint>

#include "laprob/firmware/board.hpp"
#include "laprob/firmware_sim/plant.hpp"

namespace laprob::firmware::sim {

/// Fixed-capacity FIFO of CAN frames (no heap).
template <uint8_t N>
class FrameQueue {
 public:
  /// Appends; false (frame dropped) when full.
  bool push(const CanFrame& f) {
    if (count_ >= N) return false;
    frames_[(head_ + count_) % N] = f;
    ++count_;
    return true;
  }
  /// Removes the oldest; false when empty.
  bool pop(CanFrame& f) {
    if (count_ == 0) return false;
    f = frames_[head_];
    head_ = static_cast<uint8_t>((head_ + 1u) % N);
    --count_;
    return true;
  }
  uint8_t size() const { return count_; }
  void clear() { head_ = count_ = 0; }

 private:
  CanFrame frames_[N];
  uint8_t head_ = 0;
  uint8_t count_ = 0;
};

/// The simulated board.
class SimBoard {
 public:
  static constexpr uint8_t kQueueDepth = 32;  ///< frames per direction

  explicit SimBoard(const PlantConfig& config) : plant_(config) {}

  // --- The seam (what the firmware calls) ---
  void read_sense(SenseSample& out) {
    ++sense_reads_;
    plant_.sense(out);
  }
  void write_drive(const DriveCommand& cmd) {
    ++drive_writes_;
    drive_ = cmd;
  }
  uint32_t now_us() const { return time_us_; }
  bool can_receive(CanFrame& out) { return bus_.state != CanBusState::kBusOff && to_node_.pop(out); }
  bool can_send(const CanFrame& frame) {
    if (bus_.state == CanBusState::kBusOff) return false;
    return to_host_.push(frame);
  }
  CanStatus can_status() const { return bus_; }

  // --- The simulation's side ---
  /// Advances the plant by one tick under the last drive command.
  void advance() {
    plant_.step(drive_);
    time_us_ += static_cast<uint32_t>(plant_.config().tick_s * 1.0e6f + 0.5f);
  }
  /// The host puts a frame on the bus (false if the queue is full or the node is bus-off).
  bool host_send(const CanFrame& frame) { return to_node_.push(frame); }
  /// The host takes the oldest frame the node sent.
  bool host_receive(CanFrame& frame) { return to_host_.pop(frame); }

  Plant& plant() { return plant_; }
  CanStatus& bus() { return bus_; }
  const DriveCommand& drive() const { return drive_; }
  uint32_t sense_reads() const { return sense_reads_; }
  uint32_t drive_writes() const { return drive_writes_; }

 private:
  Plant plant_;
  DriveCommand drive_;
  CanStatus bus_;
  FrameQueue<kQueueDepth> to_node_;
  FrameQueue<kQueueDepth> to_host_;
  uint32_t time_us_ = 0;
  uint32_t sense_reads_ = 0;
  uint32_t drive_writes_ = 0;
};

}  // namespace laprob::firmware::sim
