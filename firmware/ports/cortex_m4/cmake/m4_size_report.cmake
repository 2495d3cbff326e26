# Post-link step of laprob_m4_selftest.elf: prints the flash/RAM use and writes it to a
# machine-readable file, and refuses an image that links a heap.
#
#   cmake -DELF=... -DSIZE=arm-none-eabi-size -DNM=arm-none-eabi-nm -DOUT=....size.txt
#         -DSTACK_BYTES=N -DGUARD_BYTES=N -DFLASH_BUDGET=N -DRAM_BUDGET=N -P m4_size_report.cmake
#
# Definitions (Berkeley format of arm-none-eabi-size, which sums SHF_ALLOC sections):
#   text  = .vectors + .text + .rodata + .ARM.extab/.ARM.exidx + .init_array   (read-only, flash)
#   data  = .data                                      (stored in flash, copied to RAM at reset)
#   bss   = .bss + .stack                (NOBITS; .stack is the main stack + its 32 B MPU guard)
#   flash_bytes = text + data
#   ram_bytes   = data + bss        = static data + the reserved stack and guard; no heap.
# If MAP (the linker map) is given, flash is also split by origin: the firmware core, the
# plant + self-test scenario (test-only code), this port, and the C/math/compiler libraries.

foreach(var ELF SIZE NM OUT STACK_BYTES GUARD_BYTES FLASH_BUDGET RAM_BUDGET)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "m4_size_report: ${var} not set")
  endif()
endforeach()

execute_process(COMMAND ${SIZE} -B ${ELF} OUTPUT_VARIABLE berkeley RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "m4_size_report: ${SIZE} -B ${ELF} failed")
endif()
string(REGEX MATCH "\n[ \t]*([0-9]+)[ \t]+([0-9]+)[ \t]+([0-9]+)" m "${berkeley}")
if(NOT m)
  message(FATAL_ERROR "m4_size_report: cannot parse size output:\n${berkeley}")
endif()
set(text ${CMAKE_MATCH_1})
set(data ${CMAKE_MATCH_2})
set(bss ${CMAKE_MATCH_3})
math(EXPR flash "${text} + ${data}")
math(EXPR ram "${data} + ${bss}")
math(EXPR static_ram "${ram} - ${STACK_BYTES} - ${GUARD_BYTES}")

# No heap: malloc & co. must not be in the image at all.
execute_process(COMMAND ${NM} ${ELF} OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "m4_size_report: ${NM} ${ELF} failed")
endif()
foreach(sym malloc _malloc_r free _free_r _sbrk _sbrk_r realloc calloc)
  if(symbols MATCHES "[ \t][TtWw] ${sym}\n")
    message(FATAL_ERROR "m4_size_report: ${ELF} links '${sym}': the firmware must not use a heap "
                        "(see the .map file next to it for who pulls it in)")
  endif()
endforeach()

# The firmware is float-only: software double-precision helpers in the image mean some code
# computes in double (10-100x slower on an FPv4-SP FPU). Reported, not fatal.
string(REGEX MATCHALL "[ \t][TtWw] __aeabi_(d[a-z0-9]+|[fil]2d|ul2d|ui2d|f2d)\n" soft_double "${symbols}")
list(LENGTH soft_double soft_double_count)
if(soft_double_count GREATER 0)
  string(REGEX REPLACE "[ \t\n]+[TtWw]?" " " soft_double_names "${soft_double}")
  message(WARNING "m4_size_report: ${ELF} contains software double-precision routines:${soft_double_names}"
                  "-- some firmware code computes in double (see the .map file for who calls them)")
endif()

# Flash by origin, from the input sections the linker placed in flash-resident output sections.
set(split_lines "")
if(DEFINED MAP AND EXISTS "${MAP}")
  set(by_core 0)
  set(by_sim 0)
  set(by_port 0)
  set(by_libm 0)
  set(by_libc 0)
  set(by_other_lib 0)
  file(STRINGS ${MAP} map_lines)
  set(in_map FALSE)
  set(pending "")
  set(flash_sec "^\\.(vectors|text|rodata|data|ARM\\.ex|init_array)")
  foreach(l IN LISTS map_lines)
    if(NOT in_map)
      if(l MATCHES "^Linker script and memory map")
        set(in_map TRUE)
      endif()
      continue()
    endif()
    set(sec "")
    if(l MATCHES "^ (\\.[^ ]+)$")
      set(pending "${CMAKE_MATCH_1}")
      continue()
    elseif(l MATCHES "^ (\\.[^ ]+) +0x([0-9a-f]+) +0x([0-9a-f]+) (.+)$")
      set(sec "${CMAKE_MATCH_1}")
      set(addr "${CMAKE_MATCH_2}")
      set(sz "${CMAKE_MATCH_3}")
      set(obj "${CMAKE_MATCH_4}")
    elseif(NOT pending STREQUAL "" AND l MATCHES "^ +0x([0-9a-f]+) +0x([0-9a-f]+) (.+)$")
      set(sec "${pending}")
      set(addr "${CMAKE_MATCH_1}")
      set(sz "${CMAKE_MATCH_2}")
      set(obj "${CMAKE_MATCH_3}")
    endif()
    set(pending "")
    if(sec STREQUAL "" OR NOT sec MATCHES "${flash_sec}")
      continue()
    endif()
    math(EXPR n "0x${sz}")
    if(obj MATCHES "liblaprob_firmware_core\\.a")
      math(EXPR by_core "${by_core} + ${n}")
    elseif(obj MATCHES "liblaprob_firmware_sim\\.a")
      math(EXPR by_sim "${by_sim} + ${n}")
    elseif(obj MATCHES "laprob_m4_selftest\\.dir")
      math(EXPR by_port "${by_port} + ${n}")
    elseif(obj MATCHES "/libm\\.a|/libm_nano\\.a")
      math(EXPR by_libm "${by_libm} + ${n}")
    elseif(obj MATCHES "/libc_nano\\.a|/libc\\.a")
      math(EXPR by_libc "${by_libc} + ${n}")
    else()
      math(EXPR by_other_lib "${by_other_lib} + ${n}")
    endif()
  endforeach()
  math(EXPR by_rest "${flash} - ${by_core} - ${by_sim} - ${by_port} - ${by_libm} - ${by_libc} - ${by_other_lib}")
  message("flash by origin: core ${by_core}, plant+selftest ${by_sim}, port ${by_port}, "
          "libm ${by_libm}, libc ${by_libc}, libgcc/other ${by_other_lib}, "
          "padding minus merged duplicate strings ${by_rest}")
  string(CONCAT split_lines
    "flash_core_bytes ${by_core}\n"
    "flash_sim_selftest_bytes ${by_sim}\n"
    "flash_port_bytes ${by_port}\n"
    "flash_libm_bytes ${by_libm}\n"
    "flash_libc_bytes ${by_libc}\n"
    "flash_other_lib_bytes ${by_other_lib}\n"
    "flash_padding_minus_merged_bytes ${by_rest}\n")
endif()

math(EXPR flash_pct "100 * ${flash} / ${FLASH_BUDGET}")
math(EXPR ram_pct "100 * ${ram} / ${RAM_BUDGET}")
get_filename_component(name ${ELF} NAME)
string(STRIP "${berkeley}" berkeley)
message("${berkeley}")
message("${name}: flash ${flash} B (${flash_pct}% of ${FLASH_BUDGET} B budget) = text ${text} + data ${data}")
message("${name}: RAM   ${ram} B (${ram_pct}% of ${RAM_BUDGET} B budget) = data ${data} + bss ${bss} "
        "(of which stack ${STACK_BYTES} + guard ${GUARD_BYTES}, heap 0)")

file(WRITE ${OUT}
  "# ${name}: memory use of the Cortex-M4F image (arm-none-eabi-size -B)\n"
  "# flash = text + data; RAM = data + bss, bss includes the ${STACK_BYTES} B main stack and its ${GUARD_BYTES} B MPU guard; no heap\n"
  "flash_bytes ${flash}\n"
  "ram_bytes ${ram}\n"
  "text_bytes ${text}\n"
  "data_bytes ${data}\n"
  "bss_bytes ${bss}\n"
  "stack_bytes ${STACK_BYTES}\n"
  "stack_guard_bytes ${GUARD_BYTES}\n"
  "heap_bytes 0\n"
  "soft_double_routines ${soft_double_count}\n"
  "static_ram_bytes ${static_ram}\n"
  "flash_budget_bytes ${FLASH_BUDGET}\n"
  "ram_budget_bytes ${RAM_BUDGET}\n"
  "${split_lines}")
