// NumPy's .npy files (format versions 1.0, 2.0 and 3.0) of integer arrays in C order: the
// preamble, the header (a Python dict literal with 'descr', 'fortran_order' and 'shape'), then
// the data. Read through a ByteSource with fixed buffers and no allocation, so a file is checked
// field by field before anything trusts it; every mismatch is a Status naming the field and the
// number. The reader knows the format, not what an array means: callers check the shape and
// range they expect. A writer of the header as np.save lays it out completes the pair.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/byte_stream.h"
#include "runtime/status.h"

namespace rls {

constexpr uint8_t kNpyMagic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
constexpr int kNpyMaxRank = 8;
// np.load refuses longer headers by default (its max_header_size); so does this reader, which
// also bounds its buffer by it.
constexpr size_t kNpyMaxHeaderBytes = 10000;

struct NpyHeader {
  uint8_t major_version = 0;  // 1, 2 or 3 (minor always 0)
  char byte_order = 0;        // '<' little-endian, '>' big-endian, '|' for 1-byte types
  char kind = 0;              // 'u' unsigned or 'i' signed: the integer kinds this reader takes
  uint32_t item_bytes = 0;    // 1, 2, 4 or 8
  int rank = 0;
  uint64_t shape[kNpyMaxRank] = {};
  uint64_t element_count = 0;  // the product of the shape (1 for rank 0)
  uint64_t data_offset = 0;    // bytes before the data: preamble, length field, header text
  uint64_t data_bytes = 0;     // element_count * item_bytes
};

// Parses the header text (the dict literal and its padding). Takes NumPy's spellings: either
// quote, any key order, a trailing comma, Python 2's "5L" integers. Refuses what np.load refuses
// and also Fortran order and every dtype but the integers above (floats, bool, structured...).
Status parse_npy_header_text(const char* text, size_t length, NpyHeader* header);

// Reads the preamble and the header from the start of `source`, leaving it at the first data
// byte. Uses kNpyMaxHeaderBytes of stack for the header text.
Status read_npy_header(ByteSource& source, NpyHeader* header);

// The file must end exactly where the data does: shorter is a truncated file, longer holds bytes
// no array accounts for (np.save never writes them; a wrong shape or a concatenation does).
Status check_npy_file_size(const NpyHeader& header, uint64_t file_bytes);

// Reads the next `count` elements of an integer array from `source` (positioned in its data),
// each checked to lie in [low, high] (within int32) and stored in out[0..count). An element
// outside is kOutOfRange naming its index and its value; the index counts from the first element
// read plus `first_index`, so an array read in pieces names the element of the whole array.
Status npy_read_integers(ByteSource& source, const NpyHeader& header, uint64_t count, int64_t low,
                         int64_t high, int32_t* out, uint64_t first_index = 0);

// "(35, 84, 84)", "(7,)" or "()": the shape as Python prints it, for messages.
void format_npy_shape(const uint64_t* shape, int rank, char* out, size_t size);

// Writes the preamble and header np.save writes for a C-order array of dtype `descr` (a type
// string such as "|u1" or "<i4") and `shape`: sorted keys, its spare space after the shape,
// padded with spaces and a newline to a multiple of 64 bytes; version 1.0 unless the header needs
// 2.0's longer length field. The caller writes the data after it. *header_bytes (may be null)
// receives the bytes written.
Status write_npy_header(ByteSink& sink, const char* descr, const uint64_t* shape, int rank,
                        uint64_t* header_bytes);

}  // namespace rls
