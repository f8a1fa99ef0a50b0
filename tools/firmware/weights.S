/* Places the Q network's weight file in flash, byte for byte, in its own section (.weights in the
 * linker script) so the footprint report shows it. The file is read in place by WeightFile::open,
 * which wants it 4-byte aligned; 64 keeps the tensor data's own 64-byte alignment real.
 * RLS_WEIGHTS_FILE is the file's absolute path, set by tools/firmware/CMakeLists.txt. */
  .section .rls_weights, "a"
  .balign 64
  .global rls_q_weights
rls_q_weights:
  .incbin RLS_WEIGHTS_FILE
  .global rls_q_weights_end
rls_q_weights_end:
