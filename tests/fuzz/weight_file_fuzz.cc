// libFuzzer target for the rlsw reader: any bytes must give either a Status or a file whose every
// view lies inside the input (read here, so ASan sees any escape), never a crash.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>

#include "models/inference_network.h"
#include "runtime/crc32.h"
#include "runtime/weight_file.h"

namespace {

void open_and_touch(const uint8_t* copy, size_t size) {
  rls::WeightFile file;
  if (!rls::WeightFile::open(copy, size, &file).ok()) return;
  volatile uint32_t sink = 0;
  for (int i = 0; i < file.tensor_count(); ++i) {
    const rls::WeightTensor& t = file.tensor(i);
    const uint8_t* bytes = static_cast<const uint8_t*>(t.data);
    for (uint32_t k = 0; k < t.bytes; ++k)
      sink = sink + bytes[k];
    for (uint32_t r = 0; r < t.scale_count; ++r)
      sink = sink + (t.scales[r] > 1.0f ? 1u : 0u);
  }
  (void)rls::models::InferenceNetwork::check(file);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The reader wants 4-byte-aligned input (floats are read in place); fuzzer buffers have no
  // promised alignment, so copy into an exactly sized aligned one (ASan catches overreads).
  uint8_t* copy =
      static_cast<uint8_t*>(::operator new (size == 0 ? 1 : size, std::align_val_t{64}));
  if (size != 0) std::memcpy(copy, data, size);
  open_and_touch(copy, size);
  // Again with both CRCs made right, so that mutations reach the field checks behind them
  // instead of stopping at a checksum.
  if (size >= rls::kWeightHeaderBytes) {
    using namespace rls::weight_layout;
    store_u32(copy + kPayloadCrc, rls::crc32(copy + 64, size - 64));
    store_u32(copy + kHeaderCrc, rls::crc32(copy, kHeaderCrc));
    open_and_touch(copy, size);
  }
  ::operator delete (copy, std::align_val_t{64});
  return 0;
}
