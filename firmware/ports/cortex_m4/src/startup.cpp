// Startup code for the Cortex-M4F port (ARMv7E-M, FPv4-SP, MPS2-AN386 under QEMU).
//
//  * the vector table (initial MSP + 15 system exceptions + the AN386's 32 IRQs), placed in
//    section .vectors at address 0 by mps2_an386.ld;
//  * Reset_Handler: enables the FPU (CPACR, before any floating-point instruction can run,
//    i.e. before static constructors and main), copies .data from flash to RAM, zeroes .bss,
//    paints the free stack for the high-water mark, sets an MPU guard region below the stack,
//    runs static constructors, calls main and hands main's return value to the host as the exit
//    status (semihosting);
//  * fault and default handlers that report over semihosting and exit with kExitFault.
//
// No newlib start files are used (-nostartfiles); newlib itself is not initialised because
// the image uses no stdio, no heap and no locale.

#include <cstdint>

#include "m4_runtime.hpp"
#include "semihosting.hpp"

extern "C" {
// Linker-script symbols (mps2_an386.ld).
extern std::uint32_t __data_load[];
extern std::uint32_t __data_start[];
extern std::uint32_t __data_end[];
extern std::uint32_t __bss_start[];
extern std::uint32_t __bss_end[];
extern std::uint32_t __stack_guard[];
extern std::uint32_t __stack_bottom[];
extern std::uint32_t __stack_top[];
extern std::uint32_t __vectors_start[];
using InitFn = void (*)();
extern InitFn __preinit_array_start[];
extern InitFn __preinit_array_end[];
extern InitFn __init_array_start[];
extern InitFn __init_array_end[];

[[noreturn]] void Reset_Handler() noexcept;
void Default_Handler() noexcept;
void Fault_Handler() noexcept;
[[noreturn]] void fault_report(const std::uint32_t* frame, std::uint32_t exc_return) noexcept;

// Every handler can be overridden by a strong definition elsewhere in the image.
void NMI_Handler() noexcept __attribute__((weak, alias("Fault_Handler")));
void HardFault_Handler() noexcept __attribute__((weak, alias("Fault_Handler")));
void MemManage_Handler() noexcept __attribute__((weak, alias("Fault_Handler")));
void BusFault_Handler() noexcept __attribute__((weak, alias("Fault_Handler")));
void UsageFault_Handler() noexcept __attribute__((weak, alias("Fault_Handler")));
void SVC_Handler() noexcept __attribute__((weak, alias("Default_Handler")));
void DebugMon_Handler() noexcept __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler() noexcept __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler() noexcept __attribute__((weak, alias("Default_Handler")));
}

int main();

namespace {

// System Control Block registers (ARMv7-M ARM, B3.2).
constexpr std::uintptr_t kScbVtor = 0xE000ED08;   // vector table offset
constexpr std::uintptr_t kScbCcr = 0xE000ED14;    // configuration and control
constexpr std::uintptr_t kScbShcsr = 0xE000ED24;  // system handler control and state
constexpr std::uintptr_t kScbCfsr = 0xE000ED28;   // configurable fault status
constexpr std::uintptr_t kScbHfsr = 0xE000ED2C;   // hard fault status
constexpr std::uintptr_t kScbMmfar = 0xE000ED34;  // MemManage fault address
constexpr std::uintptr_t kScbBfar = 0xE000ED38;   // BusFault address
constexpr std::uintptr_t kScbCpacr = 0xE000ED88;  // coprocessor access control
// Memory Protection Unit, PMSAv7 (ARMv7-M ARM, B3.5).
constexpr std::uintptr_t kMpuCtrl = 0xE000ED94;
constexpr std::uintptr_t kMpuRnr = 0xE000ED98;
constexpr std::uintptr_t kMpuRbar = 0xE000ED9C;
constexpr std::uintptr_t kMpuRasr = 0xE000EDA0;

constexpr std::uint32_t kCpacrCp10Cp11Full = 0xFU << 20;  // CP10+CP11 full access
constexpr std::uint32_t kCcrDiv0Trap = 1U << 4;
constexpr std::uint32_t kShcsrFaultEnables = (1U << 16) | (1U << 17) | (1U << 18);  // Mem/Bus/Usage

constexpr std::uint32_t kMpuCtrlEnable = 1U << 0;
constexpr std::uint32_t kMpuCtrlPrivDefEna = 1U << 2;  // default memory map for everything else
// Guard region: 32 bytes (SIZE field 4 -> 2^(4+1)), AP = 000 (no access), XN, enabled.
constexpr std::uint32_t kMpuRasrGuard32 = (1U << 28) | (0U << 24) | (4U << 1) | 1U;
constexpr std::uint32_t kStackGuardBytes = 32;

constexpr std::uint32_t kStackPaint = 0xC0DEFEEDU;
constexpr int kNumIrqs = 32;  // QEMU mps2-an386: armv7m num-irq = 32

inline volatile std::uint32_t& reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

struct VectorTable {
  const void* initial_sp;
  void (*system[15])();
  void (*irq[kNumIrqs])();
};

}  // namespace

// The vector table. Only address constants, so it is constant-initialised in flash.
extern "C" __attribute__((section(".vectors"), used)) const VectorTable laprob_vector_table = {
    __stack_top,
    {
        Reset_Handler,       // 1  Reset
        NMI_Handler,         // 2  NMI
        HardFault_Handler,   // 3  HardFault
        MemManage_Handler,   // 4  MemManage
        BusFault_Handler,    // 5  BusFault
        UsageFault_Handler,  // 6  UsageFault
        nullptr,             // 7  reserved
        nullptr,             // 8  reserved
        nullptr,             // 9  reserved
        nullptr,             // 10 reserved
        SVC_Handler,         // 11 SVCall
        DebugMon_Handler,    // 12 DebugMonitor
        nullptr,             // 13 reserved
        PendSV_Handler,      // 14 PendSV
        SysTick_Handler,     // 15 SysTick
    },
    {
        Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
        Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
        Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
        Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
        Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
        Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
        Default_Handler, Default_Handler,
    },
};

extern "C" [[noreturn]] void Reset_Handler() noexcept {
  // 1. FPU on, before anything that may use a floating-point register. (-mfloat-abi=hard code
  //    may touch s0-s31 in any function, including static constructors.) DSB makes the write
  //    complete, ISB makes the following instructions see it.
  reg(kScbCpacr) = reg(kScbCpacr) | kCpacrCp10Cp11Full;
  asm volatile("dsb\n\tisb" ::: "memory");

  // 2. Vector table base (already 0 at reset; explicit so the image could be relocated), divide
  //    by zero traps instead of silently yielding 0, and separate Mem/Bus/Usage fault handlers
  //    instead of escalation to HardFault.
  reg(kScbVtor) = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__vectors_start));
  reg(kScbCcr) = reg(kScbCcr) | kCcrDiv0Trap;
  reg(kScbShcsr) = reg(kScbShcsr) | kShcsrFaultEnables;
  asm volatile("dsb\n\tisb" ::: "memory");

  // 3. .data from its load image in flash, .bss to zero. Word loops: the linker script aligns
  //    both to 4 bytes. Volatile so the compiler cannot turn them into library calls.
  {
    const volatile std::uint32_t* src = __data_load;
    volatile std::uint32_t* dst = __data_start;
    while (dst < __data_end) {
      *dst++ = *src++;
    }
    for (volatile std::uint32_t* p = __bss_start; p < __bss_end; ++p) {
      *p = 0U;
    }
  }

  // 4. Paint the stack below the current SP for stack_used_bytes().
  {
    std::uint32_t* sp;
    asm volatile("mov %0, sp" : "=r"(sp));
    for (volatile std::uint32_t* p = __stack_bottom; p < sp; ++p) {
      *p = kStackPaint;
    }
  }

  // 5. Stack guard: region 0 of the MPU makes the 32 bytes below the stack inaccessible, so an
  //    overflow is a MemManage fault (reported by Fault_Handler) instead of silent corruption.
  //    PRIVDEFENA keeps the default map everywhere else (the image runs privileged).
  reg(kMpuRnr) = 0U;
  reg(kMpuRbar) = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_guard));
  reg(kMpuRasr) = kMpuRasrGuard32;
  reg(kMpuCtrl) = kMpuCtrlEnable | kMpuCtrlPrivDefEna;
  asm volatile("dsb\n\tisb" ::: "memory");

  // 6. Static constructors.
  for (InitFn* f = __preinit_array_start; f < __preinit_array_end; ++f) {
    (*f)();
  }
  for (InitFn* f = __init_array_start; f < __init_array_end; ++f) {
    (*f)();
  }

  // 7. Run, and report main's result as the host process's exit status.
  const int status = main();
  laprob::m4::semihost_exit(status);
}

// Common entry of all fault handlers: take the stacked exception frame's address (MSP or PSP,
// per EXC_RETURN bit 2) and report. Naked, so that no prologue touches the (possibly bad)
// stack first. If the frame is in the guard, below it, or within 512 bytes of the stack bottom
// (a stack overflow, or too little room left for the report), MSP first moves back to the top
// of the stack -- far above such a frame, so the frame is not overwritten. Nothing returns.
extern "C" __attribute__((naked)) void Fault_Handler() noexcept {
  asm volatile(
      "tst lr, #4\n\t"
      "ite eq\n\t"
      "mrseq r0, msp\n\t"
      "mrsne r0, psp\n\t"
      "mov r1, lr\n\t"
      "ldr r2, =__stack_bottom\n\t"
      "add r2, r2, #512\n\t"
      "cmp r0, r2\n\t"
      "bhs 1f\n\t"
      "ldr r2, =__stack_top\n\t"
      "msr msp, r2\n\t"
      "isb\n"
      "1:\n\t"
      "b fault_report\n\t"
      ".ltorg\n\t");
}

extern "C" [[noreturn]] void fault_report(const std::uint32_t* frame, std::uint32_t exc_return) noexcept {
  std::uint32_t ipsr;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  const std::uint32_t exception = ipsr & 0x1FFU;
  static const char* const kNames[] = {"thread", "reset", "NMI", "HardFault", "MemManage",
                                       "BusFault", "UsageFault"};
  laprob::m4::Line line;
  line.put("FAULT: ")
      .put(exception < 7U ? kNames[exception] : "exception")
      .put(" (exception ")
      .put_u32(exception)
      .put(")");
  line.flush();
  // The frame is only readable if it lies wholly inside the stack (not in the guard, not below).
  const auto frame_at = reinterpret_cast<std::uintptr_t>(frame);
  const bool frame_ok = frame_at >= reinterpret_cast<std::uintptr_t>(__stack_bottom) &&
                        frame_at + 8U * sizeof(std::uint32_t) <= reinterpret_cast<std::uintptr_t>(__stack_top);
  if (frame_ok) {
    line.put("  pc ").put_hex(frame[6]).put(" lr ").put_hex(frame[5]).put(" xpsr ").put_hex(frame[7]);
  } else {
    line.put("  STACK OVERFLOW: exception frame at ").put_hex(static_cast<std::uint32_t>(frame_at));
    line.put(" is below the stack bottom ").put_hex(static_cast<std::uint32_t>(
        reinterpret_cast<std::uintptr_t>(__stack_bottom)));
    line.put(" (raise LAPROB_M4_STACK_BYTES)");
  }
  line.put(" exc_return ").put_hex(exc_return);
  line.flush();
  line.put("  cfsr ").put_hex(reg(kScbCfsr)).put(" hfsr ").put_hex(reg(kScbHfsr));
  line.put(" mmfar ").put_hex(reg(kScbMmfar)).put(" bfar ").put_hex(reg(kScbBfar));
  line.flush();
  laprob::m4::semihost_write0("selftest: FAIL\n");
  laprob::m4::semihost_exit(laprob::m4::kExitFault);
}

// Anything enabled but unhandled (a stray IRQ, SysTick without a handler, SVC, PendSV).
extern "C" void Default_Handler() noexcept {
  std::uint32_t ipsr;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  laprob::m4::Line line;
  line.put("FAULT: unexpected exception ").put_u32(ipsr & 0x1FFU);
  if ((ipsr & 0x1FFU) >= 16U) {
    line.put(" (IRQ ").put_u32((ipsr & 0x1FFU) - 16U).put(")");
  }
  line.flush();
  laprob::m4::semihost_write0("selftest: FAIL\n");
  laprob::m4::semihost_exit(laprob::m4::kExitFault);
}

namespace laprob::m4 {

std::uint32_t stack_guard_bytes() noexcept { return kStackGuardBytes; }

std::uint32_t stack_size_bytes() noexcept {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(__stack_bottom));
}

std::uint32_t stack_used_bytes() noexcept {
  const volatile std::uint32_t* p = __stack_bottom;
  while (p < __stack_top && *p == kStackPaint) {
    ++p;
  }
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(p));
}

bool fpu_enabled() noexcept { return (reg(kScbCpacr) & kCpacrCp10Cp11Full) == kCpacrCp10Cp11Full; }

}  // namespace laprob::m4
