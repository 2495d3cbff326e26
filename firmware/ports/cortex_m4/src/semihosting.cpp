#include "semihosting.hpp"

namespace laprob::m4 {
namespace {

constexpr std::uint32_t kSysWrite0 = 0x04;
constexpr std::uint32_t kSysExit = 0x18;
constexpr std::uint32_t kSysExitExtended = 0x20;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;
constexpr std::uint32_t kAdpStoppedRunTimeErrorUnknown = 0x20023;

// The semihosting trap: operation in r0, argument (value or pointer to a block) in r1,
// result back in r0.
std::uint32_t semihost_call(std::uint32_t op, const void* arg) noexcept {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void semihost_write0(const char* text) noexcept { semihost_call(kSysWrite0, text); }

void semihost_exit(int status) noexcept {
  if (status == 0) {
    // On A32/T32 the argument is the reason code itself, not a pointer.
    semihost_call(kSysExit, reinterpret_cast<const void*>(kAdpStoppedApplicationExit));
  } else {
    const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(status)};
    semihost_call(kSysExitExtended, block);
    // Only reached if the host does not implement SYS_EXIT_EXTENDED: any reason other than
    // ApplicationExit still makes it report failure.
    semihost_call(kSysExit, reinterpret_cast<const void*>(kAdpStoppedRunTimeErrorUnknown));
  }
  // No semihosting host at all (e.g. free-running hardware): park.
  for (;;) {
    asm volatile("bkpt 0x00");
  }
}

Line& Line::put(char c) noexcept {
  if (len_ < kCapacity) {
    buf_[len_++] = c;
  }
  return *this;
}

Line& Line::put(const char* text) noexcept {
  while (text != nullptr && *text != '\0') {
    put(*text++);
  }
  return *this;
}

Line& Line::put_u32(std::uint32_t value) noexcept {
  char digits[10];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + value % 10U);
    value /= 10U;
  } while (value != 0U);
  while (n > 0) {
    put(digits[--n]);
  }
  return *this;
}

Line& Line::put_i32(std::int32_t value) noexcept {
  if (value < 0) {
    put('-');
    // Well defined for INT32_MIN too.
    return put_u32(0U - static_cast<std::uint32_t>(value));
  }
  return put_u32(static_cast<std::uint32_t>(value));
}

Line& Line::put_hex(std::uint32_t value) noexcept {
  static constexpr char kHex[] = "0123456789abcdef";
  put("0x");
  for (int shift = 28; shift >= 0; shift -= 4) {
    put(kHex[(value >> shift) & 0xFU]);
  }
  return *this;
}

Line& Line::put_float(float value, int digits) noexcept {
  if (value != value) {
    return put("nan");
  }
  if (value < 0.0f) {
    put('-');
    value = -value;
  }
  if (value > 3.4028235e38f) {
    return put("inf");
  }
  if (value == 0.0f) {
    return put('0');
  }
  if (digits < 1) {
    digits = 1;
  }
  if (digits > 7) {
    digits = 7;  // what a float carries
  }
  // Normalise to 1 <= m < 10, value = m * 10^exp10.
  int exp10 = 0;
  float m = value;
  while (m >= 10.0f) {
    m /= 10.0f;
    ++exp10;
  }
  while (m < 1.0f) {
    m *= 10.0f;
    --exp10;
  }
  // Round to `digits` significant digits as an integer mantissa.
  std::uint32_t scale = 1;
  for (int i = 1; i < digits; ++i) {
    scale *= 10U;
  }
  auto mant = static_cast<std::uint32_t>(m * static_cast<float>(scale) + 0.5f);
  if (mant >= scale * 10U) {  // rounding carried into a new digit
    mant /= 10U;
    ++exp10;
  }
  char d[8];
  for (int i = digits - 1; i >= 0; --i) {
    d[i] = static_cast<char>('0' + mant % 10U);
    mant /= 10U;
  }
  // Drop trailing zeros of the mantissa.
  int nd = digits;
  while (nd > 1 && d[nd - 1] == '0') {
    --nd;
  }
  if (exp10 >= -4 && exp10 < 7) {
    if (exp10 >= 0) {
      for (int i = 0; i <= exp10; ++i) {
        put(i < nd ? d[i] : '0');
      }
      if (nd > exp10 + 1) {
        put('.');
        for (int i = exp10 + 1; i < nd; ++i) {
          put(d[i]);
        }
      }
    } else {
      put("0.");
      for (int i = -1; i > exp10; --i) {
        put('0');
      }
      for (int i = 0; i < nd; ++i) {
        put(d[i]);
      }
    }
    return *this;
  }
  put(d[0]);
  if (nd > 1) {
    put('.');
    for (int i = 1; i < nd; ++i) {
      put(d[i]);
    }
  }
  put('e');
  return put_i32(exp10);
}

void Line::flush() noexcept {
  buf_[len_] = '\n';
  buf_[len_ + 1] = '\0';
  semihost_write0(buf_);
  len_ = 0;
}

}  // namespace laprob::m4
