# Warnings are errors in the project's own code.
function(laprob_warnings target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -Wshadow -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
endfunction()

# The firmware core also refuses silent float -> double promotion.
function(laprob_firmware_warnings target)
  laprob_warnings(${target})
  target_compile_options(${target} PRIVATE -Wdouble-promotion -Wfloat-conversion)
endfunction()
