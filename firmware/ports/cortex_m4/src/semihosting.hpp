// Minimal ARM semihosting for the Cortex-M4F port: console output and exit status.
//
// Semihosting is a trap (BKPT 0xAB on M-profile) that a debugger or QEMU
// (`-semihosting-config enable=on,target=native`) services on the host. Only three
// operations are used, so the image needs neither newlib stdio nor a heap:
//   SYS_WRITE0        (0x04) write a NUL-terminated string to the debug console
//   SYS_EXIT          (0x18) stop; on A32/T32 r1 is the reason code itself
//   SYS_EXIT_EXTENDED (0x20) stop; r1 -> {reason, subcode}, so a status can be returned
//
// Exit status as seen by the host (QEMU 7.2, semihosting/arm-compat-semi.c, verified by
// experiment with this port, see firmware/ports/cortex_m4/CMakeLists.txt):
//   SYS_EXIT, reason ADP_Stopped_ApplicationExit           -> qemu exits 0
//   SYS_EXIT, any other reason                             -> qemu exits 1
//   SYS_EXIT_EXTENDED {ADP_Stopped_ApplicationExit, code}  -> qemu exits `code`
// exit_with() uses SYS_EXIT for 0 (understood by every host) and SYS_EXIT_EXTENDED for a
// non-zero status, falling back to SYS_EXIT with an error reason if the host does not know it.
#pragma once

#include <cstdint>

namespace laprob::m4 {

// Exit statuses of the self-test image.
inline constexpr int kExitPass = 0;
inline constexpr int kExitFail = 1;   // the self-test ran and a check failed
inline constexpr int kExitFault = 2;  // an unexpected exception (fault, NMI, stray IRQ)

// Writes a NUL-terminated string to the semihosting console.
void semihost_write0(const char* text) noexcept;

// Ends the program with `status` as the host's exit status (see above). Never returns.
[[noreturn]] void semihost_exit(int status) noexcept;

// A fixed-capacity line builder with just the number formatting the port needs
// (no printf: newlib's float printf would pull in a heap and ~20 KiB of code).
class Line {
 public:
  static constexpr std::uint32_t kCapacity = 160;

  Line& put(const char* text) noexcept;
  Line& put(char c) noexcept;
  Line& put_u32(std::uint32_t value) noexcept;
  Line& put_i32(std::int32_t value) noexcept;
  Line& put_hex(std::uint32_t value) noexcept;  // 0x%08x
  // %g-like: up to `digits` significant digits, fixed notation for 1e-4 <= |v| < 1e7,
  // scientific otherwise; "nan"/"inf" spelled out.
  Line& put_float(float value, int digits = 6) noexcept;
  Line& put_bool(bool value) noexcept { return put(value ? "true" : "false"); }

  // Writes the line plus '\n' to the console and clears it.
  void flush() noexcept;

 private:
  char buf_[kCapacity + 2]{};  // + '\n' + NUL
  std::uint32_t len_ = 0;
};

}  // namespace laprob::m4
