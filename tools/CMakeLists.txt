# The programs. A firmware build (RLS_FIRMWARE) has only the Cortex-M image of tools/firmware.
if(RLS_FIRMWARE)
  add_subdirectory(firmware)
  return()
endif()

add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(export)
add_subdirectory(bench)
# Host side of the firmware: the expected-actions table tool and its check.
add_subdirectory(firmware)
