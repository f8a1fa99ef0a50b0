// The .npy reader and writer against hand-built files: headers spelled out byte by byte (each
// version's length field, NumPy's padding), integers of every width, sign and byte order encoded
// by hand, and a battery of bad files (magic, version, dtype, shape, Fortran order, truncation,
// trailing bytes, out-of-range values), each written into a temporary folder and read back
// through FileReader as a program reads it. Every failure must be a Status naming the problem.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "runtime/byte_stream.h"
#include "runtime/host/posix_file.h"
#include "runtime/npy_file.h"

namespace rls {
namespace {

using Bytes = std::vector<uint8_t>;

// A .npy file from its parts: the version, the header text as given (no padding added unless
// `pad`), and the data bytes.
Bytes npy_file(int major, const std::string& text, const Bytes& data, bool pad = true,
               int minor = 0) {
  std::string header = text;
  const size_t prefix = major == 1 ? 10 : 12;
  if (pad) {
    header += std::string(63 - (prefix + header.size()) % 64, ' ');
    header += '\n';
  }
  Bytes out = {
      0x93, 'N', 'U', 'M', 'P', 'Y', static_cast<uint8_t>(major), static_cast<uint8_t>(minor)};
  const size_t length = header.size();
  for (size_t i = 0; i < prefix - 8; ++i)
    out.push_back(static_cast<uint8_t>(length >> (8 * i)));
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), data.begin(), data.end());
  return out;
}

std::string dict(const std::string& descr, const std::string& shape,
                 const std::string& fortran = "False") {
  return "{'descr': '" + descr + "', 'fortran_order': " + fortran + ", 'shape': " + shape + ", }";
}

class NpyFileTest : public testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = testing::TempDir() + "rls_npy_test_XXXXXX";
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    ASSERT_NE(::mkdtemp(name.data()), nullptr);
    dir_ = name.data();
  }
  void TearDown() override {
    for (const std::string& path : written_)
      std::remove(path.c_str());
    ::rmdir(dir_.c_str());
  }

  std::string write(const Bytes& bytes) {
    const std::string path = dir_ + "/a" + std::to_string(written_.size()) + ".npy";
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.close();
    written_.push_back(path);
    return path;
  }

  // Header, then the size check, as a reader of a whole file does; the first failure.
  Status open(const Bytes& bytes, NpyHeader* header, FileReader* reader) {
    const std::string path = write(bytes);
    RLS_RETURN_IF_ERROR(reader->open(path.c_str()));
    RLS_RETURN_IF_ERROR(read_npy_header(*reader, header));
    return check_npy_file_size(*header, reader->size());
  }
  Status open(const Bytes& bytes) {
    NpyHeader header;
    FileReader reader;
    return open(bytes, &header, &reader);
  }

  // Reads every element of a valid integer file within [low, high].
  Status read_all(const Bytes& bytes, int64_t low, int64_t high, std::vector<int32_t>* values) {
    NpyHeader header;
    FileReader reader;
    RLS_RETURN_IF_ERROR(open(bytes, &header, &reader));
    values->assign(static_cast<size_t>(header.element_count), -999);
    return npy_read_integers(reader, header, header.element_count, low, high, values->data());
  }

  std::string dir_;
  std::vector<std::string> written_;
};

void expect_error(const Status& status, const char* needle) {
  EXPECT_FALSE(status.ok()) << "expected an error containing '" << needle << "'";
  EXPECT_NE(std::strstr(status.message(), needle), nullptr)
      << "message '" << status.message() << "' lacks '" << needle << "'";
}

// What the writer wrote, in memory; a write past `capacity` bytes fails, as a full disk does.
class MemorySink final : public ByteSink {
 public:
  explicit MemorySink(size_t capacity = SIZE_MAX) : capacity_(capacity) {}
  Status write(const void* data, size_t bytes) override {
    if (bytes > capacity_ - bytes_.size()) {
      return Status::Error(StatusCode::kIoError, "memory sink: full at %zu B", bytes_.size());
    }
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + bytes);
    return Status::Ok();
  }
  const Bytes& bytes() const { return bytes_; }

 private:
  size_t capacity_;
  Bytes bytes_;
};

TEST_F(NpyFileTest, ReadsVersionOneHeader) {
  const Bytes data = {1, 2, 3, 4, 5, 6};
  NpyHeader h;
  FileReader reader;
  ASSERT_TRUE(open(npy_file(1, dict("|u1", "(2, 3)"), data), &h, &reader).ok());
  EXPECT_EQ(h.major_version, 1);
  EXPECT_EQ(h.kind, 'u');
  EXPECT_EQ(h.item_bytes, 1u);
  EXPECT_EQ(h.byte_order, '|');
  ASSERT_EQ(h.rank, 2);
  EXPECT_EQ(h.shape[0], 2u);
  EXPECT_EQ(h.shape[1], 3u);
  EXPECT_EQ(h.element_count, 6u);
  EXPECT_EQ(h.data_bytes, 6u);
  EXPECT_EQ(h.data_offset, 128u);  // 10 + 59 chars of dict, padded to a 64-byte boundary
  uint8_t got[6];
  ASSERT_TRUE(reader.read(got, sizeof(got)).ok());
  EXPECT_EQ(std::memcmp(got, data.data(), 6), 0);
}

// Versions 2.0 and 3.0 differ from 1.0 only in the 4-byte header length.
TEST_F(NpyFileTest, ReadsVersionsTwoAndThree) {
  for (int major : {2, 3}) {
    NpyHeader h;
    FileReader reader;
    const Bytes file = npy_file(major, dict("<i2", "(3,)"), {1, 0, 2, 0, 3, 0});
    ASSERT_TRUE(open(file, &h, &reader).ok()) << major;
    EXPECT_EQ(h.major_version, major);
    EXPECT_EQ(h.data_offset, 128u);  // 12 + 57 chars of dict, padded
    EXPECT_EQ(h.rank, 1);
    EXPECT_EQ(h.shape[0], 3u);
  }
}

// NumPy's other spellings: double quotes, keys in any order, no trailing comma, Python 2 longs,
// no padding at all, a scalar's empty shape.
TEST_F(NpyFileTest, AcceptsEveryNumPySpelling) {
  NpyHeader h;
  FileReader reader;
  ASSERT_TRUE(
      open(npy_file(1, "{\"shape\": (2L, 1L), \"descr\": \"<u2\", \"fortran_order\": False}",
                    {7, 0, 8, 0}, false),
           &h, &reader)
          .ok());
  EXPECT_EQ(h.rank, 2);
  EXPECT_EQ(h.element_count, 2u);
  EXPECT_EQ(h.data_offset, 10u + 59u);
  FileReader scalar_reader;
  ASSERT_TRUE(open(npy_file(1, dict("<i4", "()"), {9, 0, 0, 0}), &h, &scalar_reader).ok());
  EXPECT_EQ(h.rank, 0);
  EXPECT_EQ(h.element_count, 1u);
}

// Every width, sign and byte order, values encoded by hand.
TEST_F(NpyFileTest, DecodesIntegersOfEveryWidthSignAndOrder) {
  struct Case {
    const char* descr;
    Bytes data;
    std::vector<int32_t> expected;
  };
  const Case cases[] = {
      {"|u1", {0, 3, 255}, {0, 3, 255}},
      {"|i1", {0xFE, 0x7F, 0x80}, {-2, 127, -128}},
      {"<u1", {2}, {2}},
      {">i1", {0xFF}, {-1}},
      {"<i2", {0x03, 0x00, 0xFF, 0xFF, 0x00, 0x80}, {3, -1, -32768}},
      {">i2", {0x00, 0x03, 0xFF, 0xFE, 0x01, 0x00}, {3, -2, 256}},
      {"<u2", {0xFF, 0xFF, 0x01, 0x02}, {65535, 0x0201}},
      {">u2", {0x01, 0x02}, {0x0102}},
      {"<i4", {0x70, 0x11, 0x01, 0x00, 0xFB, 0xFF, 0xFF, 0xFF}, {70000, -5}},
      {">i4", {0x00, 0x01, 0x11, 0x70, 0x80, 0x00, 0x00, 0x00}, {70000, INT32_MIN}},
      {"<u4", {0x03, 0x00, 0x00, 0x00}, {3}},
      {">u4", {0x7F, 0xFF, 0xFF, 0xFF}, {INT32_MAX}},
      {"<i8", {0xFE, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 2, 0, 0, 0, 0, 0, 0, 0}, {-2, 2}},
      {">i8", {0, 0, 0, 0, 0, 0, 0, 3}, {3}},
      {"<u8", {1, 0, 0, 0, 0, 0, 0, 0}, {1}},
      {">u8", {0, 0, 0, 0, 0, 0, 1, 0}, {256}},
  };
  for (const Case& c : cases) {
    const std::string shape = "(" + std::to_string(c.expected.size()) + ",)";
    std::vector<int32_t> values;
    const Status status =
        read_all(npy_file(1, dict(c.descr, shape), c.data), INT32_MIN, INT32_MAX, &values);
    ASSERT_TRUE(status.ok()) << c.descr << ": " << status.message();
    EXPECT_EQ(values, c.expected) << c.descr;
  }
}

// More elements than one internal chunk (512 B): indices keep counting across chunks.
TEST_F(NpyFileTest, ReadsAcrossChunksAndNamesTheBadIndex) {
  Bytes data;
  for (int i = 0; i < 1000; ++i) {
    const int v = i == 777 ? 4 : i % 4;
    data.insert(data.end(), {static_cast<uint8_t>(v >> 8), static_cast<uint8_t>(v)});
  }
  std::vector<int32_t> values;
  expect_error(read_all(npy_file(1, dict(">i2", "(1000,)"), data), 0, 3, &values),
               "element 777 is 4, allowed 0..3");
  data[2 * 777 + 1] = 1;
  ASSERT_TRUE(read_all(npy_file(1, dict(">i2", "(1000,)"), data), 0, 3, &values).ok());
  for (int i = 0; i < 1000; ++i)
    ASSERT_EQ(values[static_cast<size_t>(i)], i == 777 ? 1 : i % 4) << i;
}

// An array read in pieces: each piece lands at out[0..count) and names its elements by their
// index in the whole array (first_index), so the message is the same as a whole read's.
TEST_F(NpyFileTest, ReadsInPiecesNamingIndicesOfTheWholeArray) {
  Bytes data;
  for (int i = 0; i < 10; ++i)
    data.push_back(static_cast<uint8_t>(i == 7 ? 9 : i % 4));
  NpyHeader header;
  FileReader reader;
  ASSERT_TRUE(open(npy_file(1, dict("|u1", "(10,)"), data), &header, &reader).ok());
  int32_t piece[4] = {-1, -1, -1, -1};
  ASSERT_TRUE(npy_read_integers(reader, header, 4, 0, 3, piece, 0).ok());
  EXPECT_EQ(piece[3], 3);
  ASSERT_TRUE(npy_read_integers(reader, header, 2, 0, 3, piece, 4).ok());
  EXPECT_EQ(piece[0], 0);  // element 4
  EXPECT_EQ(piece[1], 1);  // element 5
  EXPECT_EQ(piece[2], 2);  // untouched since the first piece
  expect_error(npy_read_integers(reader, header, 4, 0, 3, piece, 6),
               "element 7 is 9, allowed 0..3");
}

TEST_F(NpyFileTest, OutOfRangeValuesNameIndexAndValue) {
  std::vector<int32_t> values;
  expect_error(read_all(npy_file(1, dict("<i2", "(2,)"), {1, 0, 0xFF, 0xFF}), 0, 3, &values),
               "element 1 is -1, allowed 0..3");
  expect_error(read_all(npy_file(1, dict("<u8", "(1,)"), Bytes(8, 0xFF)), 0, 3, &values),
               "element 0 is 18446744073709551615, allowed 0..3");
  expect_error(
      read_all(npy_file(1, dict(">i8", "(1,)"), {0x80, 0, 0, 0, 0, 0, 0, 0}), 0, 3, &values),
      "element 0 is -9223372036854775808");
  expect_error(read_all(npy_file(1, dict("|u1", "(1,)"), {4}), 0, 3, &values),
               "element 0 is 4, allowed 0..3");
}

TEST_F(NpyFileTest, RefusesBadPreambles) {
  Bytes file = npy_file(1, dict("|u1", "(1,)"), {0});
  Bytes bad = file;
  bad[1] = 'n';
  expect_error(open(bad), "magic expected 93 4e 55 4d 50 59");
  expect_error(open(Bytes(file.begin(), file.begin() + 5)), "shorter than its 10 B preamble");
  expect_error(open(npy_file(4, dict("|u1", "(1,)"), {0})), "format version 4.0");
  expect_error(open(npy_file(1, dict("|u1", "(1,)"), {0}, true, 1)), "format version 1.1");
  expect_error(open(npy_file(0, dict("|u1", "(1,)"), {0})), "format version 0.0");
  expect_error(open(Bytes(file.begin(), file.begin() + 9)), "inside the .npy header length");
  expect_error(open(Bytes(file.begin(), file.begin() + 40)), "truncated inside the 118 B header");
  // A header longer than np.load reads: the length field alone decides, before any read.
  Bytes huge = {0x93, 'N', 'U', 'M', 'P', 'Y', 2, 0, 0x11, 0x27, 0, 0};  // 10,001
  expect_error(open(huge), "header of 10,001 B, more than the 10,000 B");
}

TEST_F(NpyFileTest, RefusesDtypesThatAreNotPlainIntegers) {
  const struct {
    const char* descr;
    const char* needle;
  } cases[] = {
      {"<f4", "dtype '<f4' is not an integer dtype"},
      {"<f8", "is not an integer dtype"},
      {"<c8", "is not an integer dtype"},
      {"|b1", "is bool"},
      {"|S4", "is not an integer dtype"},
      {"<i3", "not an integer of 1, 2, 4 or 8 bytes"},
      {"<i16", "not an integer of 1, 2, 4 or 8 bytes"},
      {"|i2", "byte order '|' (none) on a multi-byte integer"},
      {"=i2", "'=' is the writing machine's own byte order"},
      {"i2", "is not a NumPy type string"},
      {"xi2", "has no byte order"},
      {"<M8[ns]", "not an integer dtype"},
  };
  for (const auto& c : cases) {
    expect_error(open(npy_file(1, dict(c.descr, "(1,)"), Bytes(8, 0))), c.needle);
  }
  expect_error(
      open(npy_file(1, "{'descr': [('a', '<i4')], 'fortran_order': False, 'shape': (1,), }",
                    Bytes(4, 0))),
      "structured dtype");
}

TEST_F(NpyFileTest, RefusesBadHeaderDicts) {
  const struct {
    std::string text;
    const char* needle;
  } cases[] = {
      {dict("|u1", "(2, 2)", "True"), "fortran_order is True; this reader takes C order"},
      {dict("|u1", "(2, 2)", "1"), "fortran_order is not True or False"},
      {dict("|u1", "(2, 2)", "Truest"), "fortran_order is not True or False"},
      {dict("|u1", "(4)"), "shape (4) is not a tuple"},
      {dict("|u1", "[4]"), "'shape' is not a tuple"},
      {dict("|u1", "(-4,)"), "negative dimension"},
      {dict("|u1", "(4, 'a')"), "not an integer"},
      {dict("|u1", "(4 4)"), "',' or ')' expected in the shape"},
      {dict("|u1", "(1, 1, 1, 1, 1, 1, 1, 1, 1)"), "more than 8 dimensions"},
      {dict("|u1", "(99999999999999999999,)"), "over 2^62"},
      {dict("<u8", "(4611686018427387904, 4)"), "more than 2^62 B of data"},
      {"['descr', 'fortran_order', 'shape']", "not a dict"},
      {"{'descr': '|u1', 'fortran_order': False}", "no 'shape' key"},
      {"{'fortran_order': False, 'shape': (1,)}", "no 'descr' key"},
      {"{'descr': '|u1', 'shape': (1,)}", "no 'fortran_order' key"},
      {"{'descr': '|u1', 'fortran_order': False, 'shape': (1,), 'x': 1}", "unexpected key 'x'"},
      {"{'descr': '|u1', 'descr': '|u1', 'fortran_order': False, 'shape': (1,)}",
       "key 'descr' given twice"},
      {"{'descr' '|u1', 'fortran_order': False, 'shape': (1,)}", "':' expected after 'descr'"},
      {"{'descr': '|u1' 'fortran_order': False, 'shape': (1,)}", "',' or '}' expected"},
      {"{'descr: '|u1', 'fortran_order': False, 'shape': (1,)}", "unexpected key"},
      {"{descr: '|u1', 'fortran_order': False, 'shape': (1,)}", "a quoted string expected"},
      {dict("|u1", "(1,)") + " x", "B of text after its dict"},
  };
  for (const auto& c : cases) {
    expect_error(open(npy_file(1, c.text, Bytes(64, 0))), c.needle);
  }
  expect_error(open(npy_file(1, "{'descr': '|u1", {}, false)), "unterminated string");
  expect_error(open(npy_file(1, "{'descr': '|u1\n', }", {}, false)), "newline inside a string");
  expect_error(open(npy_file(1, "{'descr': '|u1234567890123456', }", {}, false)),
               "a string longer than 15 chars");
}

// Found by the npy_file fuzz target: 2^61 - 1 elements of 8 bytes passed the element bound, and
// their 2^64 - 8 data bytes plus the header's size wrapped, so check_npy_file_size took a file
// shorter than its own header as exactly the right size. The bound is on the data's bytes now,
// and leaves zero dimensions out wherever they stand, as np.load does.
TEST_F(NpyFileTest, RefusesShapesWhoseDataSizeWraps) {
  const std::string text = dict("<i8", "(2305843009213693951,)");
  NpyHeader h;
  const Status status = parse_npy_header_text(text.data(), text.size(), &h);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(std::string(status.message()).find("more than 2^62 B of data"), std::string::npos)
      << status.message();
  // The largest accepted: 2^62 bytes, 2^59 elements of 8 bytes.
  const std::string largest = dict("<i8", "(576460752303423488,)");
  ASSERT_TRUE(parse_npy_header_text(largest.data(), largest.size(), &h).ok());
  EXPECT_EQ(h.element_count, uint64_t{1} << 59);
  EXPECT_EQ(h.data_bytes, uint64_t{1} << 62);
  const std::string over = dict("<i8", "(576460752303423489,)");
  EXPECT_FALSE(parse_npy_header_text(over.data(), over.size(), &h).ok());
  // A zero anywhere: the same verdict on the other dimensions.
  for (const char* shape : {"(0, 4611686018427387904, 4)", "(4611686018427387904, 4, 0)"}) {
    const std::string t = dict("|u1", shape);
    EXPECT_FALSE(parse_npy_header_text(t.data(), t.size(), &h).ok()) << shape;
  }
  for (const char* shape : {"(0, 1048576, 4)", "(1048576, 4, 0)"}) {
    const std::string t = dict("<i4", shape);
    ASSERT_TRUE(parse_npy_header_text(t.data(), t.size(), &h).ok()) << shape;
    EXPECT_EQ(h.element_count, 0u);
    EXPECT_EQ(h.data_bytes, 0u);
  }
}

// The data must be exactly what the shape and dtype say: one byte less is truncation, one more is
// bytes no array accounts for.
TEST_F(NpyFileTest, RefusesTruncatedDataAndTrailingBytes) {
  const Bytes six = {1, 2, 3, 4, 5, 6};
  expect_error(open(npy_file(1, dict("<i2", "(3,)"), Bytes(six.begin(), six.begin() + 5))),
               "truncated: shape (3,) needs 6 B of data, the file holds 5 B");
  expect_error(open(npy_file(1, dict("<i2", "(3,)"), {})), "the file holds 0 B");
  Bytes seven = six;
  seven.push_back(0);
  expect_error(open(npy_file(1, dict("<i2", "(3,)"), seven)), "1 B after the 6 B of data");
  EXPECT_TRUE(open(npy_file(1, dict("<i2", "(3,)"), six)).ok());
}

TEST_F(NpyFileTest, FormatsShapesAsPython) {
  char text[64];
  const uint64_t shape[3] = {35, 84, 84};
  format_npy_shape(shape, 3, text, sizeof(text));
  EXPECT_STREQ(text, "(35, 84, 84)");
  format_npy_shape(shape, 1, text, sizeof(text));
  EXPECT_STREQ(text, "(35,)");
  format_npy_shape(shape, 0, text, sizeof(text));
  EXPECT_STREQ(text, "()");
  format_npy_shape(shape, 3, text, 6);  // truncated, still terminated
  EXPECT_STREQ(text, "(35, ");
}

// The writer lays the header out as np.save does (numpy/lib/format.py: sorted keys, 21 - digits
// spaces of room for the first axis, then spaces and a newline to a multiple of 64 bytes).
TEST_F(NpyFileTest, WriterLaysOutTheHeaderAsNumPy) {
  MemorySink sink;
  const uint64_t frames[3] = {35, 84, 84};
  uint64_t bytes = 0;
  ASSERT_TRUE(write_npy_header(sink, "|u1", frames, 3, &bytes).ok());
  // 65 chars of dict, 19 of room for "35", 33 of padding and the newline: 10 + 118 = 128.
  std::string expected_text = "{'descr': '|u1', 'fortran_order': False, 'shape': (35, 84, 84), }";
  ASSERT_EQ(expected_text.size(), 65u);
  expected_text += std::string(19 + 33, ' ') + "\n";
  Bytes expected = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0, 118, 0};
  expected.insert(expected.end(), expected_text.begin(), expected_text.end());
  ASSERT_EQ(bytes, 128u);
  EXPECT_EQ(sink.bytes(), expected);

  // A header whose text and newline alone would end on 64 bytes gets a whole 64 bytes more
  // (NumPy's rule): 10 + 97 chars of dict + 20 of room + the newline = 128, padded to 192.
  MemorySink second;
  const uint64_t wide[3] = {1, 100000000000000000ull, 1000000000000000000ull};
  ASSERT_TRUE(write_npy_header(second, "<i4", wide, 3, &bytes).ok());
  EXPECT_EQ(bytes, 192u);
  const Bytes& padded = second.bytes();
  ASSERT_EQ(padded.size(), 192u);
  EXPECT_EQ(padded[8] | padded[9] << 8, 182);
  EXPECT_EQ(padded[191], '\n');
  for (size_t i = 10 + 97; i < 191; ++i)
    ASSERT_EQ(padded[i], ' ') << i;

  // Round trip through the reader, data and all.
  MemorySink third;
  const uint64_t actions[1] = {3};
  ASSERT_TRUE(write_npy_header(third, "<i4", actions, 1, &bytes).ok());
  ASSERT_EQ(third.bytes().size(), bytes);
  Bytes file = third.bytes();
  file.insert(file.end(), {2, 0, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0});
  std::vector<int32_t> values;
  ASSERT_TRUE(read_all(file, 0, 3, &values).ok());
  EXPECT_EQ(values, (std::vector<int32_t>{2, 0, 3}));
}

TEST_F(NpyFileTest, WriterRefusesBadArguments) {
  MemorySink sink(256);
  const uint64_t shape[1] = {1};
  expect_error(write_npy_header(sink, "", shape, 1, nullptr), "is not a type string");
  expect_error(write_npy_header(sink, "<i'4", shape, 1, nullptr), "is not a type string");
  expect_error(write_npy_header(sink, "<i4", shape, 9, nullptr), "rank 9, allowed 0..8");
  // A sink that fails part way: the writer returns the sink's own error.
  MemorySink small(16);
  expect_error(write_npy_header(small, "<i4", shape, 1, nullptr), "memory sink: full at");
}

}  // namespace
}  // namespace rls
