# Regenerates the firmware's expected-actions table from the committed weights with this build's
# host inference and fails if it differs from the committed table (the firmware compares its own
# results against that table, so the table must be exactly what the host makes of the file).
# Script mode: cmake -DPROGRAM=rlshape-firmware-table -DWEIGHTS=f.rlsw -DTABLE=committed.h
#              -DOUT=scratch.h [-DEMULATOR=qemu-...] [-DARGS=--task;first-person;...]
#              -P RlsCompareTable.cmake
# ARGS: the program's further flags (a ;-list: the task the table was made for).
# EMULATOR: cross builds run the program through it (and so check that the target's inference
# agrees with the table too).
execute_process(COMMAND ${EMULATOR} ${PROGRAM} ${WEIGHTS} ${ARGS} --out ${OUT} RESULT_VARIABLE rc
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${PROGRAM} ${WEIGHTS} failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT} ${TABLE} RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "${TABLE} is not what the host makes of ${WEIGHTS} now (see ${OUT}); "
                      "regenerate it with tools/firmware/weights/regenerate.sh")
endif()
