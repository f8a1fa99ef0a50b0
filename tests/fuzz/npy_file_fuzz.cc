// libFuzzer target for the .npy reader: the input is a whole file, read through an in-memory
// ByteSource as the demonstration folder reads its files. Whatever read_npy_header accepts must
// describe a C-order integer array whose sizes fit (shape product, data bytes and the file end,
// computed here without overflow), must survive write_npy_header and a second read, and an array
// that check_npy_file_size accepts must read back as this target decodes it on its own, whole or
// in pieces. The whole input is also given to parse_npy_header_text as header text.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "runtime/byte_stream.h"
#include "runtime/npy_file.h"

namespace {

void require(bool condition) {
  if (!condition) __builtin_trap();
}

__extension__ typedef unsigned __int128 u128;

// The writer's output, in memory.
class VectorSink final : public rls::ByteSink {
 public:
  rls::Status write(const void* data, size_t bytes) override {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + bytes);
    return rls::Status::Ok();
  }
  std::vector<uint8_t> bytes_;
};

void check_header(const rls::NpyHeader& h) {
  require(h.major_version >= 1 && h.major_version <= 3);
  require(h.kind == 'u' || h.kind == 'i');
  require(h.item_bytes == 1 || h.item_bytes == 2 || h.item_bytes == 4 || h.item_bytes == 8);
  require(h.item_bytes == 1 ? h.byte_order == '|' : h.byte_order == '<' || h.byte_order == '>');
  require(h.rank >= 0 && h.rank <= rls::kNpyMaxRank);
  u128 product = 1;
  for (int i = 0; i < h.rank; ++i) {
    product *= h.shape[i];
    if (product > (u128{1} << 64)) product = u128{1} << 64;  // saturate: a zero may follow
  }
  require(product == h.element_count);
  require(u128{h.element_count} * h.item_bytes == h.data_bytes);
  // The file's end must be a number a size_t of a 64-bit host and an off_t can hold.
  require(u128{h.data_offset} + h.data_bytes < (u128{1} << 63));
  for (int i = h.rank; i < rls::kNpyMaxRank; ++i)
    require(h.shape[i] == 0);
}

// The element as this target reads it: little- or big-endian, sign-extended for 'i'.
int64_t decode(const rls::NpyHeader& h, const uint8_t* item) {
  uint64_t bits = 0;
  for (uint32_t i = 0; i < h.item_bytes; ++i) {
    const uint8_t byte = h.byte_order == '>' ? item[i] : item[h.item_bytes - 1 - i];
    bits = bits << 8 | byte;
  }
  if (h.kind == 'i' && h.item_bytes < 8 && (bits >> (8 * h.item_bytes - 1)) != 0) {
    bits |= ~uint64_t{0} << (8 * h.item_bytes);
  }
  if (h.kind == 'u' && bits > static_cast<uint64_t>(INT64_MAX)) return INT64_MAX;
  int64_t value = 0;
  std::memcpy(&value, &bits, sizeof(value));
  return value;
}

// The writer's header for the same dtype and shape must read back as the same array.
void check_rewrite(const rls::NpyHeader& h) {
  char descr[4] = {h.byte_order, h.kind, static_cast<char>('0' + h.item_bytes), '\0'};
  VectorSink sink;
  uint64_t written = 0;
  require(rls::write_npy_header(sink, descr, h.shape, h.rank, &written).ok());
  require(written == sink.bytes_.size() && written % 64 == 0);
  rls::BufferSource source(sink.bytes_.data(), sink.bytes_.size());
  rls::NpyHeader again;
  require(rls::read_npy_header(source, &again).ok());
  require(again.kind == h.kind && again.item_bytes == h.item_bytes &&
          again.byte_order == h.byte_order && again.rank == h.rank &&
          again.element_count == h.element_count && again.data_offset == written);
  for (int i = 0; i < h.rank; ++i)
    require(again.shape[i] == h.shape[i]);
}

void check_data(const uint8_t* data, size_t size, const rls::NpyHeader& h) {
  const uint8_t* items = data + h.data_offset;
  const size_t count = static_cast<size_t>(h.element_count);
  // The range: the whole of int32, or a narrower one the input's last byte picks.
  int64_t low = INT32_MIN;
  int64_t high = INT32_MAX;
  if (count > 0 && (data[size - 1] & 1) != 0) {
    low = -static_cast<int64_t>(data[size - 1] >> 1);
    high = data[size - 1];
  }
  size_t first_outside = count;
  for (size_t i = 0; i < count && first_outside == count; ++i) {
    const int64_t v = decode(h, items + i * h.item_bytes);
    if (v < low || v > high) first_outside = i;
  }
  std::vector<int32_t> whole(count + 1);
  rls::BufferSource source(data, size);
  rls::NpyHeader again;
  require(rls::read_npy_header(source, &again).ok());
  const rls::Status status = rls::npy_read_integers(source, h, count, low, high, whole.data());
  require(status.ok() == (first_outside == count));
  if (!status.ok()) require(status.code() == rls::StatusCode::kOutOfRange);
  for (size_t i = 0; i < first_outside; ++i)
    require(whole[i] == decode(h, items + i * h.item_bytes));

  // In pieces of 7, each naming its elements by their index in the whole array.
  rls::BufferSource pieces(data, size);
  require(rls::read_npy_header(pieces, &again).ok());
  int32_t piece[7];
  bool all_ok = true;
  for (size_t done = 0; done < count && all_ok; done += 7) {
    const size_t n = count - done < 7 ? count - done : 7;
    all_ok = rls::npy_read_integers(pieces, h, n, low, high, piece, done).ok();
    for (size_t i = 0; all_ok && i < n; ++i)
      require(piece[i] == whole[done + i]);
  }
  require(all_ok == status.ok());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  rls::NpyHeader text_header;
  if (rls::parse_npy_header_text(reinterpret_cast<const char*>(data), size, &text_header).ok()) {
    text_header.major_version = 1;
    check_header(text_header);
  }

  rls::BufferSource source(data, size);
  rls::NpyHeader h;
  if (!rls::read_npy_header(source, &h).ok()) return 0;
  check_header(h);
  require(h.data_offset == source.position());
  check_rewrite(h);
  if (!rls::check_npy_file_size(h, size).ok()) {
    // A wrong size: reading must still stop at the input's end, with a Status.
    int32_t out[64];
    const uint64_t count = h.element_count < 64 ? h.element_count : 64;
    (void)rls::npy_read_integers(source, h, count, INT32_MIN, INT32_MAX, out);
    return 0;
  }
  require(size - h.data_offset == h.data_bytes);
  check_data(data, size, h);
  return 0;
}
