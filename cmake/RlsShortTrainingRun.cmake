# A short training run of the real program: rlshape-sim train, plain DQN on 5x5 (no P to train
# first), 100 environment steps and 10 batch-8 gradient steps on 2 threads, then summary.json must
# say the run made no heap allocation after startup, hit exactly its planned arena, and (when
# given) ran on the expected kernel path. Sized so it takes seconds natively and well under a
# minute under qemu-aarch64. Script mode:
#   cmake -DPROGRAM=rlshape-sim -DOUT=dir [-DEMULATOR=qemu-...] [-DEXPECT_KERNEL_PATH=neon]
#         -P RlsShortTrainingRun.cmake
file(REMOVE_RECURSE ${OUT})
execute_process(
  COMMAND ${EMULATOR} ${PROGRAM} train --grid 5 --shaping off --epochs 1 --steps-per-epoch 100
          --replay-start 64 --batch 8 --replay-capacity 1000 --test-steps 20 --threads 2 --quiet
          --out ${OUT}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "rlshape-sim train exited ${rc}\n${out}${err}")
endif()
file(READ ${OUT}/summary.json summary)
string(JSON heap GET "${summary}" heap_allocations_after_startup)
string(JSON planned GET "${summary}" arena_bytes_planned)
string(JSON high_water GET "${summary}" arena_bytes_high_water)
string(JSON grad_steps GET "${summary}" grad_steps)
string(JSON path GET "${summary}" kernel_path)
message("short run: ${grad_steps} gradient steps on ${path}, heap after startup ${heap}, "
        "arena ${high_water} of ${planned} B")
if(NOT heap EQUAL 0)
  message(FATAL_ERROR "heap allocations after startup: ${heap}")
endif()
if(NOT planned EQUAL high_water)
  message(FATAL_ERROR "arena high-water ${high_water} B != planned ${planned} B")
endif()
if(NOT grad_steps EQUAL 10)
  message(FATAL_ERROR "expected 10 gradient steps, got ${grad_steps}")
endif()
if(EXPECT_KERNEL_PATH AND NOT path STREQUAL EXPECT_KERNEL_PATH)
  message(FATAL_ERROR "kernel path ${path}, expected ${EXPECT_KERNEL_PATH}")
endif()
