# Runs one command line of a tool and checks what it did; ctest runs it via `cmake -P`.
#   PROGRAM       the executable
#   ARGS          its arguments, one string split like a shell would (no quoting needed here)
#   EXPECT_EXIT   the exit code it must return
#   STDOUT_REGEX / STDERR_REGEX   optional patterns the output must match
#   ONE_LINE_ERROR  if set, stderr must be exactly one line (the usage-error contract)
#   EXPECT_FILE / EXPECT_SIZE     optional: a file it must have written, and its size in bytes
#   REMOVE        optional: a file removed before the run, so a stale one cannot pass the test
cmake_minimum_required(VERSION 3.20)

if(REMOVE)
  file(REMOVE "${REMOVE}")
endif()
separate_arguments(arguments UNIX_COMMAND "${ARGS}")
execute_process(COMMAND "${PROGRAM}" ${arguments}
                RESULT_VARIABLE exit_code OUTPUT_VARIABLE out ERROR_VARIABLE err)

set(shown "command: ${PROGRAM} ${ARGS}\nexit: ${exit_code}\nstdout: ${out}\nstderr: ${err}")
if(NOT "${exit_code}" STREQUAL "${EXPECT_EXIT}")
  message(FATAL_ERROR "expected exit ${EXPECT_EXIT}\n${shown}")
endif()
if(STDOUT_REGEX AND NOT out MATCHES "${STDOUT_REGEX}")
  message(FATAL_ERROR "stdout does not match '${STDOUT_REGEX}'\n${shown}")
endif()
if(STDERR_REGEX AND NOT err MATCHES "${STDERR_REGEX}")
  message(FATAL_ERROR "stderr does not match '${STDERR_REGEX}'\n${shown}")
endif()
if(ONE_LINE_ERROR)
  string(REGEX MATCHALL "\n" newlines "${err}")
  list(LENGTH newlines lines)
  if(NOT lines EQUAL 1 OR NOT err MATCHES "\n$")
    message(FATAL_ERROR "stderr should be one line, has ${lines}\n${shown}")
  endif()
endif()
if(EXPECT_FILE)
  if(NOT EXISTS "${EXPECT_FILE}")
    message(FATAL_ERROR "no file ${EXPECT_FILE}\n${shown}")
  endif()
  if(EXISTS "${EXPECT_FILE}.tmp")
    message(FATAL_ERROR "temporary ${EXPECT_FILE}.tmp left behind\n${shown}")
  endif()
  if(EXPECT_SIZE)
    file(SIZE "${EXPECT_FILE}" size)
    if(NOT size EQUAL EXPECT_SIZE)
      message(FATAL_ERROR "${EXPECT_FILE} is ${size} bytes, expected ${EXPECT_SIZE}\n${shown}")
    endif()
  endif()
endif()
