# Fails if a linked firmware image references the heap: the malloc family (and newlib's reentrant
# _malloc_r...), or C++ operator new/delete in any form. Run after every link (POST_BUILD) and as
# a test. Script mode: cmake -DNM=arm-none-eabi-nm -DELF=image.elf -P RlsNoHeapCheck.cmake
# nm lists defined and undefined symbols alike, so a reference that the linker resolved to an
# allocator (or left for one) is caught either way.
execute_process(COMMAND ${NM} ${ELF} RESULT_VARIABLE rc OUTPUT_VARIABLE symbols
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "no-heap check: ${NM} ${ELF} failed: ${err}")
endif()
string(REPLACE "\n" ";" lines "${symbols}")
set(found "")
foreach(line IN LISTS lines)
  # "<address> <type> <name>" or "         U <name>"
  string(REGEX REPLACE "^[0-9a-fA-F ]* [A-Za-z] " "" name "${line}")
  # C: malloc calloc realloc free memalign aligned_alloc posix_memalign valloc pvalloc, newlib's
  # _malloc_r etc., sbrk (the heap's only source). C++: _Znw*/_Zna* (new, new[]), _Zdl*/_Zda*
  # (delete, delete[]), in every overload.
  if(name MATCHES "^_?(malloc|calloc|realloc|free|memalign|aligned_alloc|posix_memalign|valloc|pvalloc|reallocf)(_r)?$"
     OR name MATCHES "^_?_?sbrk(_r)?$"
     OR name MATCHES "^_Z(nw|na|dl|da)")
    list(APPEND found "${name}")
  endif()
endforeach()
if(found)
  list(REMOVE_DUPLICATES found)
  string(REPLACE ";" ", " found "${found}")
  message(FATAL_ERROR "no-heap check: ${ELF} references the heap: ${found}\n"
                      "(see the .map file next to it for which object pulled them in)")
endif()
message(STATUS "no-heap check: ${ELF}: no malloc/new/free/sbrk")
