#include "runtime/weight_file.h"

#include <cstdio>
#include <cstring>

#include "runtime/crc32.h"

// Tensor data is read in place as little-endian floats: a big-endian target would need a copy,
// which this reader exists to avoid. Every target rlshape builds for is little-endian.
#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "weight files are read in place: LE only");
#endif

namespace rls {
namespace {

using namespace weight_layout;

// The header CRC covers bytes [0, 60) (unused in fuzz builds, which skip the comparison).
[[maybe_unused]] constexpr uint32_t kHeaderCrcBytes = kHeaderCrc;
constexpr uint32_t kMaxBytes = 0xFFFFFFFFu;  // offsets are u32: files stay under 4 GiB

bool is_aligned(uint64_t value, uint64_t alignment) {
  return value % alignment == 0;
}

// A float is finite when its exponent bits are not all ones; checked on the bits so that no
// floating-point compare (or -ffast-math) can let a NaN through.
bool all_finite(const uint8_t* bytes, size_t count, size_t* bad_index) {
  for (size_t i = 0; i < count; ++i) {
    const uint32_t bits = load_u32(bytes + 4 * i);
    if ((bits & 0x7F800000u) == 0x7F800000u) {
      *bad_index = i;
      return false;
    }
  }
  return true;
}

size_t element_bytes(WeightDtype dtype) {
  return dtype == WeightDtype::kS8 ? 1 : 4;
}

// What makes the bytes an rlsw header of this version that the writer finished: the size, the
// magic, the version, the header CRC, then the fields that say how the header itself is laid out.
Status check_header_frame(const uint8_t* p, size_t size, WeightHeader* h) {
  if (size < kWeightHeaderBytes) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: file is %zu B, expected at least the %u B header", size,
                         kWeightHeaderBytes);
  }
  if (std::memcmp(p + kMagic, kWeightMagic, sizeof(kWeightMagic)) != 0) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: magic expected \"RLSW\", found %02x %02x %02x %02x", p[0], p[1],
                         p[2], p[3]);
  }
  h->version = load_u32(p + kVersion);
  if (h->version != kWeightFormatVersion) {
    return Status::Error(StatusCode::kDataLoss, "weights: format version expected %u, found %u",
                         kWeightFormatVersion, h->version);
  }
  // The header CRC next: once it holds, every other header field is what the writer wrote, and
  // the checks below are about meaning, not corruption.
  h->header_crc = load_u32(p + kHeaderCrc);
  // A fuzz build skips the comparison (cmake/RlsFuzz.cmake): mutations must reach the fields.
#ifndef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  const uint32_t header_crc = crc32(p, kHeaderCrcBytes);
  if (header_crc != h->header_crc) {
    return Status::Error(StatusCode::kDataLoss, "weights: header CRC expected %08x, found %08x",
                         h->header_crc, header_crc);
  }
#endif
  h->header_bytes = load_u32(p + kHeaderBytes);
  if (h->header_bytes != kWeightHeaderBytes) {
    return Status::Error(StatusCode::kDataLoss, "weights: header size expected %u B, found %u B",
                         kWeightHeaderBytes, h->header_bytes);
  }
  // Files written before the field existed hold 0 there: one frame, as they always meant.
  const uint32_t history = load_u32(p + kHistory);
  if (history > kWeightMaxHistory) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: history (header byte %u) expected 0..%u frames, found %u",
                         kHistory, kWeightMaxHistory, history);
  }
  h->history = history == 0 ? 1 : history;
  for (uint32_t i = kReserved; i < kHeaderCrc; ++i) {
    if (p[i] != 0) {
      return Status::Error(StatusCode::kDataLoss,
                           "weights: reserved header byte %u expected 0, found %u", i, p[i]);
    }
  }
  return Status::Ok();
}

// What the header says of the network and the layout of the rest: the architecture, the dtype,
// the actions, the tensor table and where the data starts, against the file's size.
Status check_header_contents(const uint8_t* p, size_t size, WeightHeader* h) {
  const uint32_t arch = load_u32(p + kArch);
  if (arch != static_cast<uint32_t>(WeightArch::kNatureDqn84)) {
    return Status::Error(StatusCode::kDataLoss, "weights: architecture id expected 1, found %u",
                         arch);
  }
  h->arch = static_cast<WeightArch>(arch);
  const uint32_t dtype = load_u32(p + kDtype);
  if (dtype != static_cast<uint32_t>(WeightDtype::kF32) &&
      dtype != static_cast<uint32_t>(WeightDtype::kS8)) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: file dtype expected 1 (f32) or 2 (int8), found %u", dtype);
  }
  h->dtype = static_cast<WeightDtype>(dtype);
  h->actions = load_u32(p + kActions);
  if (h->actions < 1 || h->actions > 4096) {
    return Status::Error(StatusCode::kDataLoss, "weights: actions expected 1..4096, found %u",
                         h->actions);
  }
  h->tensor_count = load_u32(p + kTensorCount);
  if (h->tensor_count < 1 || h->tensor_count > kWeightMaxTensors) {
    return Status::Error(StatusCode::kDataLoss, "weights: tensor count expected 1..%u, found %u",
                         kWeightMaxTensors, h->tensor_count);
  }
  h->entry_bytes = load_u32(p + kEntryBytes);
  if (h->entry_bytes != kWeightEntryBytes) {
    return Status::Error(StatusCode::kDataLoss, "weights: table entry size expected %u, found %u",
                         kWeightEntryBytes, h->entry_bytes);
  }
  h->total_bytes = load_u64(p + kTotalBytes);
  if (h->total_bytes != size) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: total size expected %llu B (header), found %zu B (file)",
                         static_cast<unsigned long long>(h->total_bytes), size);
  }
  if (h->total_bytes > kMaxBytes) {
    return Status::Error(StatusCode::kDataLoss, "weights: total size %llu B over the 4 GiB limit",
                         static_cast<unsigned long long>(h->total_bytes));
  }
  h->data_offset = load_u32(p + kDataOffset);
  const uint32_t table_end = kWeightHeaderBytes + h->tensor_count * kWeightEntryBytes;
  const uint32_t expected_data =
      (table_end + kWeightDataAlignment - 1) / kWeightDataAlignment * kWeightDataAlignment;
  if (h->data_offset != expected_data) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: data offset expected %u (table of %u entries), found %u",
                         expected_data, h->tensor_count, h->data_offset);
  }
  if (h->data_offset > size) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: data offset %u past the end of the %zu B file", h->data_offset,
                         size);
  }
  h->payload_crc = load_u32(p + kPayloadCrc);
  return Status::Ok();
}

Status check_header(const uint8_t* p, size_t size, WeightHeader* h) {
  RLS_RETURN_IF_ERROR(check_header_frame(p, size, h));
  return check_header_contents(p, size, h);
}

// One [offset, offset + bytes) region of the data: in the file, aligned, after the previous one.
Status check_region(const char* what, int index, uint32_t offset, uint64_t bytes, uint64_t* cursor,
                    uint64_t size) {
  if (!is_aligned(offset, kWeightDataAlignment)) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: tensor %d %s offset %u expected a multiple of %u", index, what,
                         offset, kWeightDataAlignment);
  }
  if (offset < *cursor) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: tensor %d %s offset %u expected >= %llu (after the previous "
                         "region)",
                         index, what, offset, static_cast<unsigned long long>(*cursor));
  }
  if (offset > size || bytes > size - offset) {  // offset first: size - offset must not wrap
    return Status::Error(StatusCode::kDataLoss,
                         "weights: tensor %d %s [%u, +%llu) past the end of the %llu B file", index,
                         what, offset, static_cast<unsigned long long>(bytes),
                         static_cast<unsigned long long>(size));
  }
  *cursor = offset + bytes;
  return Status::Ok();
}

// Name: printable ASCII, NUL-terminated, every byte after the terminator zero.
Status check_entry_name(const uint8_t* e, int index, WeightTensor* t) {
  const uint8_t* name = e + kEntryName;
  uint32_t length = 0;
  while (length < kWeightNameBytes && name[length] != 0)
    ++length;
  if (length == 0 || length == kWeightNameBytes) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: tensor %d name expected 1..%u chars and a NUL, found %u", index,
                         kWeightNameBytes - 1, length);
  }
  for (uint32_t i = 0; i < length; ++i) {
    if (name[i] < 0x21 || name[i] > 0x7E) {
      return Status::Error(StatusCode::kDataLoss,
                           "weights: tensor %d name byte %u expected printable ASCII, found 0x%02x",
                           index, i, name[i]);
    }
  }
  for (uint32_t i = length; i < kWeightNameBytes; ++i) {
    if (name[i] != 0) {
      return Status::Error(StatusCode::kDataLoss,
                           "weights: tensor %d name padding byte %u expected 0, found 0x%02x",
                           index, i, name[i]);
    }
  }
  std::memcpy(t->name, name, kWeightNameBytes);
  return Status::Ok();
}

// The dtype (int8 only in an int8 file), the rank and the shape; *count is the element count.
Status check_entry_shape(const uint8_t* e, const WeightHeader& h, int index, WeightTensor* t,
                         uint64_t* count) {
  const uint32_t dtype = load_u32(e + kEntryDtype);
  if (dtype != static_cast<uint32_t>(WeightDtype::kF32) &&
      !(dtype == static_cast<uint32_t>(WeightDtype::kS8) && h.dtype == WeightDtype::kS8)) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: tensor %d (%s) dtype expected %s, found %u", index, t->name,
                         h.dtype == WeightDtype::kS8 ? "1 (f32) or 2 (int8)" : "1 (f32)", dtype);
  }
  t->dtype = static_cast<WeightDtype>(dtype);
  const uint32_t rank = load_u32(e + kEntryRank);
  if (rank < 1 || rank > kWeightMaxRank) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: tensor %d (%s) rank expected 1..%u, found %u", index, t->name,
                         kWeightMaxRank, rank);
  }
  t->rank = static_cast<int>(rank);
  *count = 1;
  for (uint32_t d = 0; d < kWeightMaxRank; ++d) {
    const uint32_t dim = load_u32(e + kEntryShape + 4 * d);
    if (d < rank && (dim < 1 || dim > (1u << 24))) {
      return Status::Error(StatusCode::kDataLoss,
                           "weights: tensor %d (%s) dim %u expected 1..16777216, found %u", index,
                           t->name, d, dim);
    }
    if (d >= rank && dim != 0) {
      return Status::Error(StatusCode::kDataLoss,
                           "weights: tensor %d (%s) dim %u past rank %u expected 0, found %u",
                           index, t->name, d, rank, dim);
    }
    t->shape[d] = static_cast<int32_t>(dim);
    if (d < rank) {
      *count *= dim;
      if (*count > kMaxBytes) {
        return Status::Error(StatusCode::kDataLoss,
                             "weights: tensor %d (%s) has over 2^32 elements", index, t->name);
      }
    }
  }
  return Status::Ok();
}

// An int8 tensor's per-output-channel scales, in the file after its data; none for f32.
Status check_entry_scales(const uint8_t* base, const uint8_t* e, const WeightHeader& h, int index,
                          uint64_t* cursor, WeightTensor* t) {
  t->scales_offset = load_u32(e + kEntryScalesOffset);
  t->scale_count = load_u32(e + kEntryScaleCount);
  t->scales = nullptr;
  if (t->dtype == WeightDtype::kS8) {
    if (t->scale_count != static_cast<uint32_t>(t->shape[0])) {
      return Status::Error(StatusCode::kDataLoss,
                           "weights: tensor %d (%s) scale count expected %d (one per output "
                           "channel), found %u",
                           index, t->name, t->shape[0], t->scale_count);
    }
    RLS_RETURN_IF_ERROR(check_region("scales", index, t->scales_offset,
                                     uint64_t{4} * t->scale_count, cursor, h.total_bytes));
    t->scales = reinterpret_cast<const float*>(base + t->scales_offset);
  } else if (t->scales_offset != 0 || t->scale_count != 0) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: f32 tensor %d (%s) scales expected offset 0 and count 0, "
                         "found %u and %u",
                         index, t->name, t->scales_offset, t->scale_count);
  }
  return Status::Ok();
}

Status check_entry(const uint8_t* base, const WeightHeader& h, int index, uint64_t* cursor,
                   WeightTensor* t) {
  const uint8_t* e = base + kWeightHeaderBytes + static_cast<size_t>(index) * kWeightEntryBytes;
  RLS_RETURN_IF_ERROR(check_entry_name(e, index, t));
  uint64_t count = 0;
  RLS_RETURN_IF_ERROR(check_entry_shape(e, h, index, t, &count));
  t->offset = load_u32(e + kEntryOffset);
  t->bytes = load_u32(e + kEntryBytesField);
  const uint64_t expected_bytes = count * element_bytes(t->dtype);
  if (t->bytes != expected_bytes) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: tensor %d (%s) size expected %llu B (shape x dtype), found %u B",
                         index, t->name, static_cast<unsigned long long>(expected_bytes), t->bytes);
  }
  if (index == 0 && t->offset < h.data_offset) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: tensor 0 (%s) offset expected >= %u (the data start), found %u",
                         t->name, h.data_offset, t->offset);
  }
  RLS_RETURN_IF_ERROR(check_region("data", index, t->offset, t->bytes, cursor, h.total_bytes));
  t->data = base + t->offset;
  return check_entry_scales(base, e, h, index, cursor, t);
}

// Values that would poison inference even though the bytes are intact: non-finite floats, and
// scales that are not positive.
Status check_values(const WeightTensor& t, int index) {
  size_t bad = 0;
  if (t.dtype == WeightDtype::kF32 &&
      !all_finite(static_cast<const uint8_t*>(t.data), t.bytes / 4, &bad)) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: tensor %d (%s) element %zu expected a finite float, found "
                         "bits %08x",
                         index, t.name, bad,
                         load_u32(static_cast<const uint8_t*>(t.data) + 4 * bad));
  }
  if (t.dtype == WeightDtype::kS8) {
    const uint8_t* scales = reinterpret_cast<const uint8_t*>(t.scales);
    for (uint32_t r = 0; r < t.scale_count; ++r) {
      const uint32_t bits = load_u32(scales + 4 * r);
      // Positive, normal or subnormal, finite: sign 0, exponent not all ones, not zero.
      if ((bits & 0x80000000u) != 0 || (bits & 0x7F800000u) == 0x7F800000u || bits == 0) {
        return Status::Error(StatusCode::kDataLoss,
                             "weights: tensor %d (%s) scale %u expected a finite positive float, "
                             "found bits %08x",
                             index, t.name, r, bits);
      }
    }
    const int8_t* q = static_cast<const int8_t*>(t.data);
    for (uint32_t i = 0; i < t.bytes; ++i) {
      if (q[i] == -128) {
        return Status::Error(StatusCode::kDataLoss,
                             "weights: tensor %d (%s) element %u expected -127..127, found -128",
                             index, t.name, i);
      }
    }
  }
  return Status::Ok();
}

}  // namespace

const char* weight_dtype_name(WeightDtype dtype) {
  switch (dtype) {
    case WeightDtype::kF32:
      return "f32";
    case WeightDtype::kS8:
      return "int8";
  }
  return "?";
}

size_t WeightTensor::element_count() const {
  size_t count = rank > 0 ? 1 : 0;
  for (int d = 0; d < rank; ++d)
    count *= static_cast<size_t>(shape[d]);
  return count;
}

Status WeightFile::open(const void* data, size_t size, WeightFile* out) {
  if (out == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "weights: null output");
  }
  *out = WeightFile();
  // An empty file may come with a null pointer (an empty buffer): say it is empty, not null.
  if (data == nullptr && size >= kWeightHeaderBytes) {
    return Status::Error(StatusCode::kInvalidArgument, "weights: null data (%zu B)", size);
  }
  if (size < kWeightHeaderBytes) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: file is %zu B, expected at least the %u B header", size,
                         kWeightHeaderBytes);
  }
  const uintptr_t address = reinterpret_cast<uintptr_t>(data);
  if (address % 4 != 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "weights: data at address %% 64 = %u, expected 4-byte alignment (64 "
                         "recommended)",
                         static_cast<unsigned>(address % 64));
  }
  const uint8_t* p = static_cast<const uint8_t*>(data);
  WeightHeader header{};
  RLS_RETURN_IF_ERROR(check_header(p, size, &header));
  // Table and data before any entry is trusted: the CRC makes a corrupt offset a checksum
  // error, and bounds checks below keep a forged-but-consistent file from reading out of bounds.
#ifndef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  const uint32_t crc = crc32(p + kWeightHeaderBytes, size - kWeightHeaderBytes);
  if (crc != header.payload_crc) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: payload CRC (bytes %u..%zu) expected %08x, found %08x",
                         kWeightHeaderBytes, size, header.payload_crc, crc);
  }
#endif
  WeightFile file;
  file.header_ = header;
  uint64_t cursor = header.data_offset;
  for (uint32_t i = 0; i < header.tensor_count; ++i) {
    RLS_RETURN_IF_ERROR(check_entry(p, header, static_cast<int>(i), &cursor, &file.tensors_[i]));
    RLS_RETURN_IF_ERROR(check_values(file.tensors_[i], static_cast<int>(i)));
  }
  // The file ends where its last region ends: trailing bytes would be unchecked content.
  if (cursor != size) {
    return Status::Error(StatusCode::kDataLoss,
                         "weights: file size expected %llu B (end of the last tensor), found %zu B",
                         static_cast<unsigned long long>(cursor), size);
  }
  file.base_ = p;
  file.size_ = size;
  *out = file;
  return Status::Ok();
}

Status WeightFile::expect(WeightArch arch, const ExpectedTensor* tensors, int count) const {
  if (!valid()) {
    return Status::Error(StatusCode::kFailedPrecondition, "weights: expect() on an unopened file");
  }
  if (header_.arch != arch) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "weights: architecture expected %u, found %u", static_cast<unsigned>(arch),
                         static_cast<unsigned>(header_.arch));
  }
  if (count != tensor_count()) {
    return Status::Error(StatusCode::kInvalidArgument, "weights: expected %d tensors, found %d",
                         count, tensor_count());
  }
  for (int i = 0; i < count; ++i) {
    const ExpectedTensor& want = tensors[i];
    const WeightTensor& have = tensors_[i];
    if (std::strncmp(want.name, have.name, kWeightNameBytes) != 0) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "weights: tensor %d name expected %s, found %s", i, want.name,
                           have.name);
    }
    bool same = want.rank == have.rank;
    for (int d = 0; same && d < want.rank; ++d)
      same = want.shape[d] == have.shape[d];
    if (!same) {
      char wanted[64];
      char found[64];
      int w = 0;
      int f = 0;
      for (int d = 0; d < want.rank && d < 4; ++d)
        w += std::snprintf(wanted + w, sizeof(wanted) - w, d ? "x%d" : "%d",
                           static_cast<int>(want.shape[d]));
      for (int d = 0; d < have.rank; ++d)
        f += std::snprintf(found + f, sizeof(found) - f, d ? "x%d" : "%d",
                           static_cast<int>(have.shape[d]));
      return Status::Error(StatusCode::kInvalidArgument,
                           "weights: tensor %d (%s) shape expected %s, found %s", i, want.name,
                           wanted, found);
    }
    const WeightDtype dtype = want.quantizable && header_.dtype == WeightDtype::kS8
                                  ? WeightDtype::kS8
                                  : WeightDtype::kF32;
    if (have.dtype != dtype) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "weights: tensor %d (%s) dtype expected %s (file dtype %s), found %s", i,
                           want.name, weight_dtype_name(dtype), weight_dtype_name(header_.dtype),
                           weight_dtype_name(have.dtype));
    }
  }
  return Status::Ok();
}

const WeightTensor& WeightFile::tensor(int index) const {
  static const WeightTensor kEmpty{};
  if (index < 0 || index >= tensor_count()) return kEmpty;
  return tensors_[index];
}

}  // namespace rls
