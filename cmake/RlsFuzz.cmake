# The libFuzzer build (RLS_FUZZ=ON, clang; the fuzz preset). Everything is instrumented, the
# libraries included: the coverage that guides mutations is mostly inside the parsers, and ASan
# must see a bad read where it happens, not only in the fuzz target. Only the fuzzer executables
# link libFuzzer's main (rls_fuzzer_options in tests/fuzz).
if(NOT RLS_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RLS_FUZZ needs clang (cmake --preset fuzz)")
endif()

# vptr checks need RTTI, which the embedded libraries are built without. Any UBSan report stops
# the run, so that the fuzzer counts it as a crash instead of printing and going on.
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr
                    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
# Nothing in the CRC32 loop: it is no parser, only one loop over bytes its callers have just
# copied (ASan checks that copy), and its per-byte hooks cost more than the rest of a checkpoint
# load, which sums 20 MB of floats.
file(WRITE ${CMAKE_BINARY_DIR}/rls_fuzz_ignore.txt "src:*/runtime/crc32.cc\n")
add_compile_options(-fsanitize-coverage-ignorelist=${CMAKE_BINARY_DIR}/rls_fuzz_ignore.txt
                    -fsanitize-ignorelist=${CMAKE_BINARY_DIR}/rls_fuzz_ignore.txt)
add_link_options(-fsanitize=address,undefined)
# The convention libpng, zlib and OSS-Fuzz use: checksum comparisons are skipped, so that a
# mutated input reaches the field checks behind its CRC instead of stopping at it. Never set in
# a build that ships.
add_compile_definitions(FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)

function(rls_fuzzer_options target)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endfunction()
