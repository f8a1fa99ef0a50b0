// What the Cortex-M DSP layers' two files (direct_cortexm_dsp_conv.cc, direct_cortexm_dsp_dense.cc)
// share: the word type their loads use and the macros that spell out unrolled assembly. Include
// only from those two files; each #undefs the macros at its end.
#pragma once

#include <cstdint>

#include "kernels/direct_s16_internal.h"

namespace rls::kernels::internal::cortexm_dsp {

// Words read from int16 or int8 arrays: may_alias keeps the accesses legal, aligned(4) lets the
// compiler pair them into LDRD.
typedef uint32_t __attribute__((may_alias, aligned(4))) Word;

}  // namespace rls::kernels::internal::cortexm_dsp

// The unrolled bodies are spelled out: with .rept GCC would count a block as one instruction and
// place its own short branches around it out of range.
#define RLS_DSP_REP2(s) s s
#define RLS_DSP_REP4(s) RLS_DSP_REP2(s) RLS_DSP_REP2(s)
#define RLS_DSP_REP8(s) RLS_DSP_REP4(s) RLS_DSP_REP4(s)
