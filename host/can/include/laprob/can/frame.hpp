#pragma once
/// @file One CAN or CAN FD frame in the Linux `struct canfd_frame` layout.

#include <cstddef>
#include <cstdint>
#include <initializer_list>

namespace laprob::can {

/// Bits of Frame::id, as in `linux/can.h`.
inline constexpr std::uint32_t kEffFlag = 0x80000000U;  ///< CAN_EFF_FLAG: 29-bit extended id
inline constexpr std::uint32_t kRtrFlag = 0x40000000U;  ///< CAN_RTR_FLAG: remote request
inline constexpr std::uint32_t kErrFlag = 0x20000000U;  ///< CAN_ERR_FLAG: error message frame
inline constexpr std::uint32_t kSffMask = 0x000007FFU;  ///< CAN_SFF_MASK
inline constexpr std::uint32_t kEffMask = 0x1FFFFFFFU;  ///< CAN_EFF_MASK
inline constexpr std::uint32_t kErrMask = 0x1FFFFFFFU;  ///< CAN_ERR_MASK: error classes

/// Bits of Frame::flags (CAN FD only), as in `linux/can.h`.
inline constexpr std::uint8_t kFdBrs = 0x01;  ///< CANFD_BRS: bit rate switch
inline constexpr std::uint8_t kFdEsi = 0x02;  ///< CANFD_ESI: error state indicator of the sender
inline constexpr std::uint8_t kFdFdf = 0x04;  ///< CANFD_FDF: this is a CAN FD frame

inline constexpr std::size_t kClassicMaxLen = 8;   ///< CAN_MAX_DLEN
inline constexpr std::size_t kFdMaxLen = 64;       ///< CANFD_MAX_DLEN
inline constexpr std::size_t kClassicMtu = 16;     ///< CAN_MTU = sizeof(struct can_frame)
inline constexpr std::size_t kFdMtu = 72;          ///< CANFD_MTU = sizeof(struct canfd_frame)

/// A classic or FD frame, byte for byte `struct canfd_frame`; its first 16 bytes are `struct can_frame`
/// (byte 5 is can_frame's padding, byte 7 its len8_dlc). Classic or FD is told by kFdFdf in `flags`,
/// which every FD frame coming out of a transport carries (as Linux >= 6.1 sets it).
struct Frame {
  std::uint32_t id = 0;       ///< identifier | kEffFlag | kRtrFlag | kErrFlag
  std::uint8_t len = 0;       ///< payload bytes: 0..8 classic, 0..64 FD
  std::uint8_t flags = 0;     ///< FD: kFdBrs | kFdEsi | kFdFdf; 0 for a classic frame
  std::uint8_t res0 = 0;      ///< reserved, 0
  std::uint8_t len8_dlc = 0;  ///< classic only: raw DLC 9..15 when len == 8, else 0
  alignas(8) std::uint8_t data[kFdMaxLen] = {};

  /// Classic data frame; the id gets kEffFlag if it does not fit 11 bits.
  static Frame classic(std::uint32_t can_id, std::initializer_list<std::uint8_t> payload);
  /// CAN FD frame (kFdFdf set, plus `fd_flags`); payload up to 64 bytes.
  static Frame fd(std::uint32_t can_id, std::initializer_list<std::uint8_t> payload,
                  std::uint8_t fd_flags = 0);

  bool is_fd() const { return (flags & kFdFdf) != 0; }
  bool is_extended() const { return (id & kEffFlag) != 0; }
  bool is_remote() const { return (id & kRtrFlag) != 0; }
  bool is_error() const { return (id & kErrFlag) != 0; }
  /// The identifier without flag bits (11 or 29 bits).
  std::uint32_t arbitration_id() const { return id & (is_extended() ? kEffMask : kSffMask); }
  /// Bytes this frame occupies on a raw CAN socket: kClassicMtu or kFdMtu.
  std::size_t wire_size() const { return is_fd() ? kFdMtu : kClassicMtu; }
};
static_assert(sizeof(Frame) == kFdMtu, "Frame must be laid out as struct canfd_frame");
static_assert(offsetof(Frame, data) == 8, "Frame::data must start at byte 8");

/// True if `len` is a length a CAN FD DLC can express (0..8, 12, 16, 20, 24, 32, 48, 64).
bool is_valid_fd_len(std::size_t len);

/// Why a frame may not be sent or was rejected on receipt; kOk if it is well formed.
enum class FrameCheck : std::uint8_t {
  kOk,
  kClassicTooLong,  ///< classic frame with len > 8
  kFdTooLong,       ///< FD frame with len > 64
  kFdRemote,        ///< FD frames have no remote request
  kBadLen8Dlc,      ///< len8_dlc set but not 9..15, or set with len != 8
};

/// Checks the fields of a frame (the kernel's own checks on a raw socket, plus len8_dlc).
FrameCheck check_frame(const Frame& frame);

/// Equal id, flags, len and the first `len` payload bytes (bytes past len are ignored).
bool same_frame(const Frame& a, const Frame& b);

}  // namespace laprob::can
