// The few C++ run-time hooks a freestanding, heap-free, exception-free image can still reference,
// defined here so that libsupc++/newlib do not drag in malloc, stdio or the unwinder for them.
// Anything unused is dropped by --gc-sections.

#include <cstddef>
#include <cstdint>

#include "semihosting.hpp"

namespace {

[[noreturn]] void runtime_trap(const char* what) noexcept {
  laprob::m4::Line line;
  line.put("FAULT: ").put(what);
  line.flush();
  laprob::m4::semihost_write0("selftest: FAIL\n");
  laprob::m4::semihost_exit(laprob::m4::kExitFault);
}

}  // namespace

extern "C" {

// Static objects' destructors are registered with __aeabi_atexit; firmware never exits through
// the C++ run time (main's return goes straight to the host), so there is nothing to register.
void* __dso_handle = nullptr;
int __aeabi_atexit(void* /*object*/, void (*/*destructor*/)(void*), void* /*dso*/) noexcept { return 0; }
int __cxa_atexit(void (*/*destructor*/)(void*), void* /*object*/, void* /*dso*/) noexcept { return 0; }

[[noreturn]] void __cxa_pure_virtual() noexcept { runtime_trap("pure virtual call"); }
[[noreturn]] void __cxa_deleted_virtual() noexcept { runtime_trap("deleted virtual call"); }

}  // extern "C"

// Deleting destructors of polymorphic classes reference operator delete even when nothing is
// ever allocated; the library version would pull in free() and with it malloc.
void operator delete(void* /*p*/) noexcept { runtime_trap("operator delete"); }
void operator delete(void* /*p*/, std::size_t /*n*/) noexcept { runtime_trap("operator delete"); }
