// libFuzzer target for the rlsw reader: any bytes must give either a Status or a file whose every
// view lies inside the input (read here, so ASan sees any escape), never a crash. What open()
// accepts must then satisfy expect(): against a table made from its own tensors (for f32 and
// int8 files alike), and never against that table with one field changed, nor against the DQN's
// table unless InferenceNetwork::check agrees.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <new>

#include "models/inference_network.h"
#include "models/network.h"
#include "runtime/crc32.h"
#include "runtime/weight_file.h"

namespace {

void require(bool condition) {
  if (!condition) __builtin_trap();
}

void check_views(const rls::WeightFile& file, const uint8_t* base, size_t size) {
  const rls::WeightHeader& h = file.header();
  require(h.total_bytes == size && h.tensor_count >= 1 && h.tensor_count <= rls::kWeightMaxTensors);
  volatile uint32_t sink = 0;
  uint64_t previous_end = h.data_offset;
  for (int i = 0; i < file.tensor_count(); ++i) {
    const rls::WeightTensor& t = file.tensor(i);
    const uint8_t* bytes = static_cast<const uint8_t*>(t.data);
    require(bytes >= base + previous_end && t.offset <= size && t.bytes <= size - t.offset);
    require(t.element_count() * (t.dtype == rls::WeightDtype::kS8 ? 1 : 4) == t.bytes);
    for (uint32_t k = 0; k < t.bytes; ++k)
      sink = sink + bytes[k];
    previous_end = t.offset + t.bytes;
    if (t.dtype == rls::WeightDtype::kS8) {
      require(h.dtype == rls::WeightDtype::kS8 && t.scales != nullptr &&
              t.scale_count == static_cast<uint32_t>(t.shape[0]));
      const uint8_t* scale_bytes = reinterpret_cast<const uint8_t*>(t.scales);
      require(scale_bytes >= base + previous_end &&
              scale_bytes + 4 * uint64_t{t.scale_count} <= base + size);
      for (uint32_t r = 0; r < t.scale_count; ++r)
        require(t.scales[r] > 0.0f && t.scales[r] - t.scales[r] == 0.0f);
      for (uint32_t k = 0; k < t.bytes; ++k)
        require(t.s8()[k] != -128);
      previous_end = t.scales_offset + 4 * uint64_t{t.scale_count};
    } else {
      require(t.scales == nullptr && t.scale_count == 0);
      for (uint32_t k = 0; k < t.bytes / 4; ++k) {
        const float v = t.f32()[k];
        require(v == v && v - v == 0.0f);  // finite
      }
    }
  }
  require(previous_end == size);
}

void check_expect(const rls::WeightFile& file, uint8_t selector) {
  // The file's own table: what it holds must be what it is expected to hold.
  rls::ExpectedTensor own[rls::kWeightMaxTensors];
  const int count = file.tensor_count();
  for (int i = 0; i < count; ++i) {
    const rls::WeightTensor& t = file.tensor(i);
    own[i].name = t.name;
    own[i].rank = t.rank;
    for (uint32_t d = 0; d < rls::kWeightMaxRank; ++d)
      own[i].shape[d] = t.shape[d];
    // An f32 file keeps every tensor f32 whatever the table says; an int8 file's weights are int8.
    own[i].quantizable = file.header().dtype == rls::WeightDtype::kF32
                             ? (selector & 1) != 0
                             : t.dtype == rls::WeightDtype::kS8;
  }
  require(file.expect(file.header().arch, own, count).ok());
  require(!file.expect(file.header().arch, own, count - 1).ok());

  // One field of one tensor changed, chosen by the input: refused.
  const int index = selector % count;
  rls::ExpectedTensor changed[rls::kWeightMaxTensors];
  std::memcpy(changed, own, sizeof(own));
  char other_name[rls::kWeightNameBytes + 1];
  switch ((selector >> 4) % 4) {
    case 0:
      std::snprintf(other_name, sizeof(other_name), "%s_", own[index].name);
      changed[index].name = other_name;
      break;
    case 1:
      changed[index].rank = own[index].rank == 1 ? 2 : own[index].rank - 1;
      break;
    case 2:
      changed[index].shape[(selector >> 2) % own[index].rank] += 1;
      break;
    case 3:
      if (file.header().dtype == rls::WeightDtype::kF32) {
        changed[index].shape[0] = 0;
      } else {
        changed[index].quantizable = !own[index].quantizable;
      }
      break;
  }
  require(!file.expect(file.header().arch, changed, count).ok());

  // The network's own table, f32 or int8 by the file and of its history (conv1's input depth):
  // the same verdict as InferenceNetwork.
  require(file.header().history >= 1 && file.header().history <= rls::kWeightMaxHistory);
  rls::ExpectedTensor dqn[rls::models::kTensorCount];
  rls::models::InferenceNetwork::expected_tensors(static_cast<int>(file.header().actions),
                                                  static_cast<int>(file.header().history), dqn);
  const bool fits = file.expect(rls::WeightArch::kNatureDqn84, dqn, rls::models::kTensorCount).ok();
  require(fits == rls::models::InferenceNetwork::check(file).ok());
}

void open_and_check(const uint8_t* copy, size_t size, uint8_t selector) {
  rls::WeightFile file;
  if (!rls::WeightFile::open(copy, size, &file).ok()) {
    require(!file.valid() && !file.expect(rls::WeightArch::kNatureDqn84, nullptr, 0).ok());
    return;
  }
  require(file.valid() && file.base() == copy && file.size() == size);
  check_views(file, copy, size);
  check_expect(file, selector);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The reader wants 4-byte-aligned input (floats are read in place); fuzzer buffers have no
  // promised alignment, so copy into an exactly sized aligned one (ASan catches overreads).
  uint8_t* copy =
      static_cast<uint8_t*>(::operator new (size == 0 ? 1 : size, std::align_val_t{64}));
  if (size != 0) std::memcpy(copy, data, size);
  // A byte no field check depends on chooses which expect() variation to try.
  const uint8_t selector = size > 0 ? data[size / 2] : 0;
  open_and_check(copy, size, selector);
  // Again with both CRCs made right: a build that checks them (the replay ctest) then also gets
  // past them to the field checks.
  if (size >= rls::kWeightHeaderBytes) {
    using namespace rls::weight_layout;
    store_u32(copy + kPayloadCrc, rls::crc32(copy + 64, size - 64));
    store_u32(copy + kHeaderCrc, rls::crc32(copy, kHeaderCrc));
    open_and_check(copy, size, selector);
  }
  ::operator delete (copy, std::align_val_t{64});
  return 0;
}
