# Warnings and sanitizers shared by every target; rls_target_defaults() applies them.
set(RLS_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)
if(RLS_WERROR)
  list(APPEND RLS_WARNING_FLAGS -Werror)
endif()

if(RLS_SANITIZE)
  # vptr checks need RTTI, which the embedded libraries are built without.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(RLS_TSAN)
  # TSan and ASan cannot share a process. Frame pointers give both stacks of a report in full;
  # the preset's RelWithDebInfo (-O2 -g) keeps the line numbers and the instrumented runs short.
  # The heap guard counts through the sanitizer's malloc hook here too (runtime/host/heap_guard.cc).
  if(RLS_SANITIZE)
    message(FATAL_ERROR "RLS_TSAN and RLS_SANITIZE cannot be on in the same build")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

function(rls_target_defaults target)
  target_compile_options(${target} PRIVATE ${RLS_WARNING_FLAGS})
endfunction()

# A library that may ship in firmware: no exceptions, no RTTI. No floating-point contraction
# either: GCC fuses a * b + c into an FMA wherever the target has one (aarch64, Cortex-M7, x86
# files built with -mfma) and the x86 baseline has none, so the same source would round
# differently on the controller than on the host. Explicit FMA intrinsics (the NEON and AVX2
# GEMMs) are unaffected; scalar code gives the same bits everywhere (the int8 epilogue is tested
# bit for bit, and the firmware compares its actions with the host's).
function(rls_embedded_library target)
  rls_target_defaults(${target})
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>
                         -ffp-contract=off)
endfunction()
