#include "runtime/npy_file.h"

#include <cctype>
#include <cstdio>
#include <cstring>

namespace rls {
namespace {

constexpr size_t kPreambleBytes = 8;  // magic, major and minor version
// np.save leaves room after the shape for its first axis to grow to this many digits.
constexpr size_t kGrowthAxisMaxDigits = 21;
constexpr uint64_t kAlignment = 64;
constexpr uint64_t kMaxDimension = uint64_t{1} << 62;
constexpr uint64_t kMaxDataBytes = uint64_t{1} << 62;

// A cursor over the header text: the dict literal is parsed by hand, token by token.
struct Cursor {
  const char* start;
  const char* at;
  const char* end;

  void skip_space() {
    while (at < end && (*at == ' ' || *at == '\t' || *at == '\n' || *at == '\r'))
      ++at;
  }
  bool take(char c) {
    skip_space();
    if (at < end && *at == c) {
      ++at;
      return true;
    }
    return false;
  }
  bool take_word(const char* word) {
    skip_space();
    const size_t length = std::strlen(word);
    if (static_cast<size_t>(end - at) < length || std::memcmp(at, word, length) != 0) return false;
    const char* after = at + length;
    // "Truer" is not True.
    if (after < end && (std::isalnum(static_cast<unsigned char>(*after)) || *after == '_')) {
      return false;
    }
    at = after;
    return true;
  }
  char peek() {
    skip_space();
    return at < end ? *at : '\0';
  }
  size_t offset() const { return static_cast<size_t>(at - start); }
};

// A quoted Python string without escapes (NumPy's keys and type strings have none).
Status parse_string(Cursor& c, char* out, size_t size) {
  const char quote = c.peek();
  if (quote != '\'' && quote != '"') {
    return Status::Error(StatusCode::kDataLoss, "header: a quoted string expected at byte %zu",
                         c.offset());
  }
  ++c.at;
  size_t length = 0;
  while (c.at < c.end && *c.at != quote) {
    if (*c.at == '\\' || *c.at == '\n') {
      return Status::Error(StatusCode::kDataLoss, "header: escape or newline inside a string");
    }
    if (length + 1 >= size) {
      return Status::Error(StatusCode::kDataLoss, "header: a string longer than %zu chars",
                           size - 1);
    }
    out[length++] = *c.at++;
  }
  if (c.at >= c.end) return Status::Error(StatusCode::kDataLoss, "header: unterminated string");
  ++c.at;
  out[length] = '\0';
  return Status::Ok();
}

// A type string such as '<i2': byte order, kind, size in bytes.
Status parse_descr(const char* descr, NpyHeader* h) {
  if (std::strlen(descr) < 3)
    return Status::Error(StatusCode::kDataLoss, "dtype '%s' is not a NumPy type string", descr);
  const char order = descr[0];
  if (order != '<' && order != '>' && order != '|' && order != '=') {
    return Status::Error(StatusCode::kDataLoss, "dtype '%s' has no byte order ('<', '>' or '|')",
                         descr);
  }
  if (order == '=') {
    return Status::Error(StatusCode::kDataLoss,
                         "dtype '%s': '=' is the writing machine's own byte order, unknown here",
                         descr);
  }
  const char kind = descr[1];
  if (kind == 'b')
    return Status::Error(StatusCode::kDataLoss, "dtype '%s' is bool; an integer dtype is expected",
                         descr);
  if (kind != 'u' && kind != 'i') {
    return Status::Error(StatusCode::kDataLoss,
                         "dtype '%s' is not an integer dtype (u1..u8, i1..i8)", descr);
  }
  const char* digits = descr + 2;
  if (digits[0] < '1' || digits[0] > '8' || digits[1] != '\0') {
    return Status::Error(StatusCode::kDataLoss,
                         "dtype '%s' is not an integer of 1, 2, 4 or 8 bytes", descr);
  }
  const uint32_t bytes = static_cast<uint32_t>(digits[0] - '0');
  if (bytes != 1 && bytes != 2 && bytes != 4 && bytes != 8) {
    return Status::Error(StatusCode::kDataLoss,
                         "dtype '%s' is not an integer of 1, 2, 4 or 8 bytes", descr);
  }
  if (order == '|' && bytes > 1) {
    return Status::Error(StatusCode::kDataLoss,
                         "dtype '%s': byte order '|' (none) on a multi-byte integer", descr);
  }
  h->byte_order = bytes == 1 ? '|' : order;
  h->kind = kind;
  h->item_bytes = bytes;
  return Status::Ok();
}

// A Python integer: decimal digits, then Python 2's optional 'L'.
Status parse_dimension(Cursor& c, uint64_t* value) {
  c.skip_space();
  if (c.at < c.end && *c.at == '-') {
    return Status::Error(StatusCode::kDataLoss, "header: shape has a negative dimension");
  }
  if (c.at >= c.end || *c.at < '0' || *c.at > '9') {
    return Status::Error(StatusCode::kDataLoss, "header: shape holds something not an integer");
  }
  uint64_t v = 0;
  while (c.at < c.end && *c.at >= '0' && *c.at <= '9') {
    const uint64_t digit = static_cast<uint64_t>(*c.at++ - '0');
    if (v > (kMaxDimension - digit) / 10) {
      return Status::Error(StatusCode::kDataLoss, "header: a shape dimension over 2^62");
    }
    v = v * 10 + digit;
  }
  if (c.at < c.end && *c.at == 'L') ++c.at;
  *value = v;
  return Status::Ok();
}

Status parse_shape(Cursor& c, NpyHeader* h) {
  if (!c.take('(')) {
    return Status::Error(StatusCode::kDataLoss, "header: 'shape' is not a tuple");
  }
  int rank = 0;
  bool trailing_comma = false;
  while (!c.take(')')) {
    if (rank == kNpyMaxRank) {
      return Status::Error(StatusCode::kDataLoss, "header: shape of more than %d dimensions",
                           kNpyMaxRank);
    }
    RLS_RETURN_IF_ERROR(parse_dimension(c, &h->shape[rank++]));
    trailing_comma = c.take(',');
    if (!trailing_comma && c.peek() != ')') {
      return Status::Error(StatusCode::kDataLoss, "header: ',' or ')' expected in the shape");
    }
  }
  // Python reads "(5)" as the integer 5, not a tuple; np.load refuses it.
  if (rank == 1 && !trailing_comma) {
    return Status::Error(StatusCode::kDataLoss, "header: shape (%llu) is not a tuple",
                         static_cast<unsigned long long>(h->shape[0]));
  }
  h->rank = rank;
  return Status::Ok();
}

// The value after a key, by key. `seen` bits: 1 descr, 2 fortran_order, 4 shape.
Status parse_entry(Cursor& c, unsigned* seen, NpyHeader* h) {
  char key[32];
  RLS_RETURN_IF_ERROR(parse_string(c, key, sizeof(key)));
  unsigned bit = 0;
  if (std::strcmp(key, "descr") == 0) bit = 1;
  if (std::strcmp(key, "fortran_order") == 0) bit = 2;
  if (std::strcmp(key, "shape") == 0) bit = 4;
  if (bit == 0) {
    return Status::Error(StatusCode::kDataLoss,
                         "header: unexpected key '%s' (expected 'descr', 'fortran_order', 'shape')",
                         key);
  }
  if (*seen & bit) return Status::Error(StatusCode::kDataLoss, "header: key '%s' given twice", key);
  *seen |= bit;
  if (!c.take(':'))
    return Status::Error(StatusCode::kDataLoss, "header: ':' expected after '%s'", key);
  if (bit == 1) {
    if (c.peek() == '[') {
      return Status::Error(StatusCode::kDataLoss,
                           "header: structured dtype (a list of fields); an integer dtype is "
                           "expected");
    }
    char descr[16];
    RLS_RETURN_IF_ERROR(parse_string(c, descr, sizeof(descr)));
    return parse_descr(descr, h);
  }
  if (bit == 2) {
    if (c.take_word("False")) return Status::Ok();
    if (c.take_word("True")) {
      return Status::Error(StatusCode::kDataLoss,
                           "fortran_order is True; this reader takes C order (save "
                           "np.ascontiguousarray(a))");
    }
    return Status::Error(StatusCode::kDataLoss, "header: fortran_order is not True or False");
  }
  return parse_shape(c, h);
}

uint64_t load_bits(const NpyHeader& h, const uint8_t* item) {
  uint64_t bits = 0;
  for (uint32_t i = 0; i < h.item_bytes; ++i) {
    // Most significant byte first: the last byte of a little-endian item, the first of a big one.
    const uint32_t index = h.byte_order == '>' ? i : h.item_bytes - 1 - i;
    bits = bits << 8 | item[index];
  }
  return bits;
}

}  // namespace

Status parse_npy_header_text(const char* text, size_t length, NpyHeader* header) {
  NpyHeader h;
  Cursor c{text, text, text + length};
  if (!c.take('{')) {
    return Status::Error(StatusCode::kDataLoss, "header: not a dict (no '{' at its start)");
  }
  unsigned seen = 0;
  while (!c.take('}')) {
    RLS_RETURN_IF_ERROR(parse_entry(c, &seen, &h));
    if (!c.take(',') && c.peek() != '}') {
      return Status::Error(StatusCode::kDataLoss, "header: ',' or '}' expected at byte %zu",
                           c.offset());
    }
  }
  c.skip_space();
  if (c.at != c.end) {
    return Status::Error(StatusCode::kDataLoss, "header: %zu B of text after its dict",
                         static_cast<size_t>(c.end - c.at));
  }
  const char* const keys[] = {"descr", "fortran_order", "shape"};
  for (unsigned i = 0; i < 3; ++i) {
    if ((seen & (1u << i)) == 0)
      return Status::Error(StatusCode::kDataLoss, "header: no '%s' key", keys[i]);
  }
  // The data's size in bytes, not only the element count, must stay far from 2^64: a reader adds
  // the header's size to it, and a sum that wraps would let a short file pass as the right size.
  // The zero dimensions are left out of the bound, as np.load does, so that the verdict on a
  // shape does not depend on where its zero stands.
  uint64_t nonzero_bytes = h.item_bytes;
  bool empty = false;
  for (int i = 0; i < h.rank; ++i) {
    if (h.shape[i] == 0) {
      empty = true;
      continue;
    }
    if (nonzero_bytes > kMaxDataBytes / h.shape[i]) {
      return Status::Error(StatusCode::kDataLoss,
                           "header: shape of more than 2^62 B of data (%u B elements)",
                           h.item_bytes);
    }
    nonzero_bytes *= h.shape[i];
  }
  h.data_bytes = empty ? 0 : nonzero_bytes;
  h.element_count = h.data_bytes / h.item_bytes;
  *header = h;
  return Status::Ok();
}

Status read_npy_header(ByteSource& source, NpyHeader* header) {
  uint8_t preamble[kPreambleBytes];
  if (!source.read(preamble, sizeof(preamble)).ok()) {
    return Status::Error(StatusCode::kDataLoss, "not a .npy file: shorter than its %zu B preamble",
                         kPreambleBytes + 2);
  }
  if (std::memcmp(preamble, kNpyMagic, sizeof(kNpyMagic)) != 0) {
    return Status::Error(StatusCode::kDataLoss,
                         "not a .npy file: magic expected 93 4e 55 4d 50 59 (\\x93NUMPY), found "
                         "%02x %02x %02x %02x %02x %02x",
                         preamble[0], preamble[1], preamble[2], preamble[3], preamble[4],
                         preamble[5]);
  }
  const uint8_t major = preamble[6];
  const uint8_t minor = preamble[7];
  if (major < 1 || major > 3 || minor != 0) {
    return Status::Error(StatusCode::kDataLoss,
                         ".npy format version %u.%u; this reader takes 1.0, 2.0 and 3.0", major,
                         minor);
  }
  // Version 1.0 gives the header length in 2 bytes, 2.0 and 3.0 in 4 (little-endian).
  const size_t length_bytes = major == 1 ? 2 : 4;
  uint8_t length_field[4] = {};
  if (!source.read(length_field, length_bytes).ok()) {
    return Status::Error(StatusCode::kDataLoss, "truncated inside the .npy header length");
  }
  uint64_t length = 0;
  for (size_t i = length_bytes; i-- > 0;)
    length = length << 8 | length_field[i];
  if (length > kNpyMaxHeaderBytes) {
    return Status::Error(StatusCode::kDataLoss,
                         "header of %s B, more than the %s B np.load itself reads",
                         grouped(length).text, grouped(kNpyMaxHeaderBytes).text);
  }
  char text[kNpyMaxHeaderBytes];
  if (!source.read(text, static_cast<size_t>(length)).ok()) {
    return Status::Error(StatusCode::kDataLoss, "truncated inside the %s B header",
                         grouped(length).text);
  }
  NpyHeader h;
  RLS_RETURN_IF_ERROR(parse_npy_header_text(text, static_cast<size_t>(length), &h));
  h.major_version = major;
  h.data_offset = kPreambleBytes + length_bytes + length;
  *header = h;
  return Status::Ok();
}

Status check_npy_file_size(const NpyHeader& h, uint64_t file_bytes) {
  char shape[160];
  format_npy_shape(h.shape, h.rank, shape, sizeof(shape));
  const uint64_t expected = h.data_offset + h.data_bytes;
  if (file_bytes < expected) {
    return Status::Error(StatusCode::kDataLoss,
                         "truncated: shape %s needs %s B of data, the file holds %s B after its "
                         "header",
                         shape, grouped(h.data_bytes).text,
                         grouped(file_bytes > h.data_offset ? file_bytes - h.data_offset : 0).text);
  }
  if (file_bytes > expected) {
    return Status::Error(StatusCode::kDataLoss,
                         "%s B after the %s B of data of shape %s (wrong shape, or two files in "
                         "one?)",
                         grouped(file_bytes - expected).text, grouped(h.data_bytes).text, shape);
  }
  return Status::Ok();
}

Status npy_read_integers(ByteSource& source, const NpyHeader& h, uint64_t count, int64_t low,
                         int64_t high, int32_t* out, uint64_t first_index) {
  if (h.item_bytes == 0 || h.item_bytes > 8 || (h.kind != 'u' && h.kind != 'i')) {
    return Status::Error(StatusCode::kInvalidArgument, "npy: not an integer array header");
  }
  if (low > high || low < INT32_MIN || high > INT32_MAX) {
    return Status::Error(StatusCode::kInvalidArgument, "npy: range %lld..%lld is not within int32",
                         static_cast<long long>(low), static_cast<long long>(high));
  }
  if (count > 0 && out == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "npy: null output");
  }
  uint8_t chunk[512];
  const uint64_t per_chunk = sizeof(chunk) / h.item_bytes;
  const unsigned bits_per_item = 8 * h.item_bytes;
  for (uint64_t done = 0; done < count;) {
    const uint64_t items = count - done < per_chunk ? count - done : per_chunk;
    RLS_RETURN_IF_ERROR(source.read(chunk, static_cast<size_t>(items * h.item_bytes)));
    for (uint64_t i = 0; i < items; ++i) {
      const uint64_t bits = load_bits(h, chunk + i * h.item_bytes);
      const uint64_t index = first_index + done + i;
      int64_t value = 0;
      if (h.kind == 'u') {
        if (bits > static_cast<uint64_t>(high)) {
          return Status::Error(StatusCode::kOutOfRange, "element %llu is %llu, allowed %lld..%lld",
                               static_cast<unsigned long long>(index),
                               static_cast<unsigned long long>(bits), static_cast<long long>(low),
                               static_cast<long long>(high));
        }
        value = static_cast<int64_t>(bits);
      } else {
        // Sign-extend from the item's width (two's complement, as NumPy stores it).
        const bool negative =
            bits_per_item < 64 ? (bits >> (bits_per_item - 1)) & 1 : (bits >> 63) != 0;
        const uint64_t extended =
            negative && bits_per_item < 64 ? bits | ~((uint64_t{1} << bits_per_item) - 1) : bits;
        std::memcpy(&value, &extended, sizeof(value));
      }
      if (value < low || value > high) {
        return Status::Error(StatusCode::kOutOfRange, "element %llu is %lld, allowed %lld..%lld",
                             static_cast<unsigned long long>(index), static_cast<long long>(value),
                             static_cast<long long>(low), static_cast<long long>(high));
      }
      out[done + i] = static_cast<int32_t>(value);
    }
    done += items;
  }
  return Status::Ok();
}

void format_npy_shape(const uint64_t* shape, int rank, char* out, size_t size) {
  if (size == 0) return;
  size_t used = 0;
  out[0] = '\0';
  for (int i = 0; i <= rank && used < size; ++i) {
    const char* opening = i == 0 ? "(" : ", ";
    const int n = i < rank ? std::snprintf(out + used, size - used, "%s%llu", opening,
                                           static_cast<unsigned long long>(shape[i]))
                           : std::snprintf(out + used, size - used, "%s", rank == 1 ? ",)" : ")");
    if (n < 0) return;
    used += static_cast<size_t>(n);
  }
  if (rank == 0) std::snprintf(out, size, "()");
}

Status write_npy_header(ByteSink& sink, const char* descr, const uint64_t* shape, int rank,
                        uint64_t* header_bytes) {
  const size_t descr_length = std::strlen(descr);
  if (descr_length == 0 || descr_length > 8 || std::strpbrk(descr, "'\"\\") != nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "npy: dtype '%s' is not a type string",
                         descr);
  }
  if (rank < 0 || rank > kNpyMaxRank) {
    return Status::Error(StatusCode::kInvalidArgument, "npy: rank %d, allowed 0..%d", rank,
                         kNpyMaxRank);
  }
  // The header as np.save's _write_array_header makes it: "{'descr': ..., 'fortran_order':
  // False, 'shape': (...), }", then room for the first axis to grow to 21 digits.
  char shape_text[kNpyMaxRank * 22 + 4];
  format_npy_shape(shape, rank, shape_text, sizeof(shape_text));
  char text[512];
  int length =
      std::snprintf(text, sizeof(text), "{'descr': '%s', 'fortran_order': False, 'shape': %s, }",
                    descr, shape_text);
  if (rank > 0) {
    char first[24];
    const size_t digits = static_cast<size_t>(
        std::snprintf(first, sizeof(first), "%llu", static_cast<unsigned long long>(shape[0])));
    for (size_t i = digits; i < kGrowthAxisMaxDigits; ++i)
      text[length++] = ' ';
  }
  // Spaces and a final newline so that the data starts on a 64-byte boundary; NumPy pads a whole
  // 64 bytes when the text alone would already end on one. The text is at most 512 B, so the
  // 2-byte length field of version 1.0 always holds it.
  const uint64_t text_with_newline = static_cast<uint64_t>(length) + 1;
  const uint64_t prefix = kPreambleBytes + 2;
  const uint64_t padding = kAlignment - (prefix + text_with_newline) % kAlignment;
  const uint64_t header_length = text_with_newline + padding;
  uint8_t preamble[10];
  std::memcpy(preamble, kNpyMagic, sizeof(kNpyMagic));
  preamble[6] = 1;
  preamble[7] = 0;
  preamble[8] = static_cast<uint8_t>(header_length);
  preamble[9] = static_cast<uint8_t>(header_length >> 8);
  RLS_RETURN_IF_ERROR(sink.write(preamble, sizeof(preamble)));
  RLS_RETURN_IF_ERROR(sink.write(text, static_cast<size_t>(length)));
  static const char kSpaces[64 + 1] =
      "                                                                ";
  RLS_RETURN_IF_ERROR(sink.write(kSpaces, static_cast<size_t>(padding)));
  RLS_RETURN_IF_ERROR(sink.write("\n", 1));
  if (header_bytes != nullptr) *header_bytes = prefix + header_length;
  return Status::Ok();
}

}  // namespace rls
