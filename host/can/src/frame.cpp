#include "laprob/can/frame.hpp"

#include <algorithm>
#include <cstring>

namespace laprob::can {

namespace {
std::uint32_t with_format_flag(std::uint32_t can_id) {
  if ((can_id & kEffFlag) != 0 || (can_id & kEffMask) > kSffMask) {
    return (can_id & (kEffMask | kRtrFlag)) | kEffFlag;
  }
  return can_id & (kSffMask | kRtrFlag);
}

void copy_payload(Frame& frame, std::initializer_list<std::uint8_t> payload, std::size_t max_len) {
  const std::size_t n = std::min(payload.size(), max_len);
  std::copy_n(payload.begin(), n, frame.data);
  frame.len = static_cast<std::uint8_t>(n);
}
}  // namespace

Frame Frame::classic(std::uint32_t can_id, std::initializer_list<std::uint8_t> payload) {
  Frame frame;
  frame.id = with_format_flag(can_id);
  copy_payload(frame, payload, kClassicMaxLen);
  return frame;
}

Frame Frame::fd(std::uint32_t can_id, std::initializer_list<std::uint8_t> payload,
                std::uint8_t fd_flags) {
  Frame frame;
  frame.id = with_format_flag(can_id) & ~kRtrFlag;
  frame.flags = static_cast<std::uint8_t>((fd_flags & (kFdBrs | kFdEsi)) | kFdFdf);
  copy_payload(frame, payload, kFdMaxLen);
  return frame;
}

bool is_valid_fd_len(std::size_t len) {
  if (len <= 8) {
    return true;
  }
  switch (len) {
    case 12: case 16: case 20: case 24: case 32: case 48: case 64:
      return true;
    default:
      return false;
  }
}

FrameCheck check_frame(const Frame& frame) {
  if (frame.is_fd()) {
    if (frame.len > kFdMaxLen) {
      return FrameCheck::kFdTooLong;
    }
    if (frame.is_remote()) {
      return FrameCheck::kFdRemote;
    }
    return FrameCheck::kOk;
  }
  if (frame.len > kClassicMaxLen) {
    return FrameCheck::kClassicTooLong;
  }
  if (frame.len8_dlc != 0 && (frame.len != kClassicMaxLen || frame.len8_dlc < 9 || frame.len8_dlc > 15)) {
    return FrameCheck::kBadLen8Dlc;
  }
  return FrameCheck::kOk;
}

bool same_frame(const Frame& a, const Frame& b) {
  if (a.id != b.id || a.len != b.len || a.is_fd() != b.is_fd()) {
    return false;
  }
  if (a.is_fd() ? a.flags != b.flags : a.len8_dlc != b.len8_dlc) {
    return false;
  }
  const std::size_t n = std::min<std::size_t>(a.len, kFdMaxLen);
  return (a.is_remote() && !a.is_fd()) || std::memcmp(a.data, b.data, n) == 0;
}

}  // namespace laprob::can
