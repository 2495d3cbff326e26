// What the Cortex-M4F startup code knows about the board and the run-time image.
#pragma once

#include <cstdint>

namespace laprob::m4 {

// Size of the main stack reserved by the linker script (__stack_size), not counting the guard.
std::uint32_t stack_size_bytes() noexcept;

// Size of the no-access MPU region directly below the stack (an overflow faults there).
std::uint32_t stack_guard_bytes() noexcept;

// High-water mark of the main stack: Reset_Handler paints the unused stack with a pattern
// before anything else runs; this returns how many bytes from the top have been overwritten
// since. Equal to stack_size_bytes() means the stack was (probably) overrun.
std::uint32_t stack_used_bytes() noexcept;

// True if CPACR grants full access to CP10/CP11 (the FPU), as Reset_Handler sets it.
bool fpu_enabled() noexcept;

}  // namespace laprob::m4
