// Flat weight files ("rlsw", docs/FORMAT.md): a 64-byte header, a table of 64-byte tensor entries,
// then 64-byte-aligned tensor data, all little-endian. WeightFile::open validates a whole file in
// place (every header and table field, bounds, alignment, overlaps, the two CRCs, finite floats)
// and then hands out views that point into the caller's bytes: nothing is copied, nothing is
// allocated, so the same code reads a mapped file on a host and flash on a Cortex-M.
//
// The reader knows the format, not the network: checking the tensors against the shapes a network
// expects is expect_tensors(), which models/ calls with its own table.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/status.h"

namespace rls {

constexpr uint8_t kWeightMagic[4] = {'R', 'L', 'S', 'W'};
constexpr uint32_t kWeightFormatVersion = 1;
constexpr uint32_t kWeightHeaderBytes = 64;
constexpr uint32_t kWeightEntryBytes = 64;
constexpr uint32_t kWeightDataAlignment = 64;
constexpr uint32_t kWeightNameBytes = 24;   // NUL-terminated and NUL-padded
constexpr uint32_t kWeightMaxTensors = 16;  // the DQN has 10; bounds the reader's own size
constexpr uint32_t kWeightMaxRank = 4;

// The network a file is for. One architecture today: the paper's Nature DQN on 84x84 frames (its
// input depth, the frames of history, is the header's `history`).
enum class WeightArch : uint32_t { kNatureDqn84 = 1 };

// Frames of history a file may declare (conv1's input channels): models/layer_table.h's
// kMaxHistory, repeated here because runtime/ cannot include models/.
constexpr uint32_t kWeightMaxHistory = 8;

// The file's dtype says how its weight tensors are stored; biases and scales are always f32.
enum class WeightDtype : uint32_t {
  kF32 = 1,  // every tensor f32
  kS8 = 2,   // weight tensors int8 with f32 per-output-channel scales, biases f32
};

const char* weight_dtype_name(WeightDtype dtype);  // "f32", "int8", "?"

// One validated tensor: the pointers are into the bytes given to open().
struct WeightTensor {
  char name[kWeightNameBytes];
  WeightDtype dtype;  // kF32 or kS8
  int rank;
  int32_t shape[kWeightMaxRank];  // dims past rank are 0
  uint32_t offset;                // of the data, from the start of the file
  uint32_t bytes;
  const void* data;
  uint32_t scales_offset;  // 0 unless dtype == kS8
  uint32_t scale_count;    // shape[0] for kS8 (one per output channel), else 0
  const float* scales;     // null unless kS8; real value = scales[row] * int8 value
  size_t element_count() const;
  const float* f32() const {
    return dtype == WeightDtype::kF32 ? static_cast<const float*>(data) : nullptr;
  }
  const int8_t* s8() const {
    return dtype == WeightDtype::kS8 ? static_cast<const int8_t*>(data) : nullptr;
  }
};

// What a network expects of one tensor (models/ builds this from its own layer table).
struct ExpectedTensor {
  const char* name;
  int rank;
  int32_t shape[kWeightMaxRank];
  bool quantizable;  // a weight tensor: int8 in a kS8 file; biases stay f32
};

// The decoded header.
struct WeightHeader {
  uint32_t version;
  uint32_t header_bytes;
  WeightArch arch;
  WeightDtype dtype;
  uint32_t actions;
  uint32_t tensor_count;
  uint32_t entry_bytes;
  uint32_t data_offset;
  uint64_t total_bytes;
  uint32_t payload_crc;  // CRC32 of bytes [header_bytes, total_bytes)
  // Frames of history, conv1's input channels, 1..kWeightMaxHistory. The file stores 0 for 1, so
  // one-frame files keep the bytes they had before the field existed.
  uint32_t history;
  uint32_t header_crc;  // CRC32 of header bytes [0, 60)
};

class WeightFile {
 public:
  // Validates `size` bytes at `data` (which must be 4-byte aligned so floats can be read in place;
  // 64-byte aligned is what exports and --emit-c give). On success *out views them; on failure
  // *out is left empty and the Status says what was expected and what was found.
  static Status open(const void* data, size_t size, WeightFile* out);

  // Checks arch, the number of tensors, and each tensor's name, rank, shape and dtype (against the
  // file's dtype) in order.
  Status expect(WeightArch arch, const ExpectedTensor* tensors, int count) const;

  bool valid() const { return base_ != nullptr; }
  const WeightHeader& header() const { return header_; }
  int tensor_count() const { return static_cast<int>(header_.tensor_count); }
  // index in 0..tensor_count()-1; anything else gives an empty tensor.
  const WeightTensor& tensor(int index) const;
  const uint8_t* base() const { return base_; }
  size_t size() const { return size_; }

 private:
  const uint8_t* base_ = nullptr;
  size_t size_ = 0;
  WeightHeader header_{};
  WeightTensor tensors_[kWeightMaxTensors]{};
};

// Header field offsets and the little-endian helpers, shared by the writer (tools/export) so the
// two cannot disagree.
namespace weight_layout {
constexpr uint32_t kMagic = 0;
constexpr uint32_t kVersion = 4;
constexpr uint32_t kHeaderBytes = 8;
constexpr uint32_t kArch = 12;
constexpr uint32_t kDtype = 16;
constexpr uint32_t kActions = 20;
constexpr uint32_t kTensorCount = 24;
constexpr uint32_t kEntryBytes = 28;
constexpr uint32_t kTotalBytes = 32;  // u64
constexpr uint32_t kDataOffset = 40;
constexpr uint32_t kPayloadCrc = 44;
constexpr uint32_t kHistory = 48;   // u32: frames of history, 0 (read as 1) or 1..8
constexpr uint32_t kReserved = 52;  // 8 bytes, zero
constexpr uint32_t kHeaderCrc = 60;
// Within a table entry.
constexpr uint32_t kEntryName = 0;
constexpr uint32_t kEntryDtype = 24;
constexpr uint32_t kEntryRank = 28;
constexpr uint32_t kEntryShape = 32;  // 4 x u32
constexpr uint32_t kEntryOffset = 48;
constexpr uint32_t kEntryBytesField = 52;
constexpr uint32_t kEntryScalesOffset = 56;
constexpr uint32_t kEntryScaleCount = 60;

inline uint32_t load_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
         static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
}
inline uint64_t load_u64(const uint8_t* p) {
  return static_cast<uint64_t>(load_u32(p)) | static_cast<uint64_t>(load_u32(p + 4)) << 32;
}
inline void store_u32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
  p[2] = static_cast<uint8_t>(v >> 16);
  p[3] = static_cast<uint8_t>(v >> 24);
}
inline void store_u64(uint8_t* p, uint64_t v) {
  store_u32(p, static_cast<uint32_t>(v));
  store_u32(p + 4, static_cast<uint32_t>(v >> 32));
}
}  // namespace weight_layout

}  // namespace rls
