// The rlsw reader against files built by the exporter's writer: round trips (f32 bit-identical,
// int8 as docs/FORMAT.md documents), every single-byte corruption of the header and table, every
// truncation, random data corruptions, and consistent forgeries (CRCs recomputed) that only the
// field checks can catch. Nothing may crash (the asan preset runs this too).
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "models/export/rlsw_writer.h"
#include "models/network.h"
#include "runtime/crc32.h"
#include "runtime/rng.h"
#include "runtime/weight_file.h"

namespace rls {
namespace {

using namespace weight_layout;

// A small int8 file: a 4-D weight (quantised), its bias, and a 2-D weight; 3 tensors.
struct SmallFile {
  std::vector<float> w1, b1, w2;
  std::vector<uint8_t> bytes;
};

SmallFile small_file(WeightDtype dtype) {
  SmallFile f;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  f.w1.resize(4 * 2 * 2 * 3);
  f.b1.resize(4);
  f.w2.resize(5 * 7);
  for (float& v : f.w1)
    v = u(rng);
  for (float& v : f.b1)
    v = u(rng);
  for (float& v : f.w2)
    v = u(rng);
  const models::RlswTensorInput tensors[] = {
      {"a.weight", 4, {4, 2, 2, 3}, f.w1.data(), true},
      {"a.bias", 1, {4, 0, 0, 0}, f.b1.data(), false},
      {"b.weight", 2, {5, 7, 0, 0}, f.w2.data(), true},
  };
  EXPECT_TRUE(
      models::build_rlsw_tensors(WeightArch::kNatureDqn84, dtype, 4, tensors, 3, &f.bytes).ok());
  return f;
}

// Recomputes both CRCs so that a modified field reaches the field checks.
void reseal(std::vector<uint8_t>& b) {
  store_u32(b.data() + kPayloadCrc, crc32(b.data() + kWeightHeaderBytes, b.size() - 64));
  store_u32(b.data() + kHeaderCrc, crc32(b.data(), kHeaderCrc));
}

// Opens a copy in a fresh, exactly sized heap buffer so ASan sees any read past the end.
Status open_copy(const std::vector<uint8_t>& bytes, WeightFile* file,
                 std::vector<uint8_t>* storage) {
  *storage = bytes;
  storage->shrink_to_fit();
  return WeightFile::open(storage->empty() ? nullptr : storage->data(), storage->size(), file);
}

// After a successful open every view must lie inside the buffer.
void expect_views_inside(const WeightFile& file, const std::vector<uint8_t>& storage) {
  const uint8_t* lo = storage.data();
  const uint8_t* hi = lo + storage.size();
  for (int i = 0; i < file.tensor_count(); ++i) {
    const WeightTensor& t = file.tensor(i);
    const uint8_t* d = static_cast<const uint8_t*>(t.data);
    ASSERT_TRUE(d >= lo && d + t.bytes <= hi) << i;
    if (t.scales != nullptr) {
      const uint8_t* s = reinterpret_cast<const uint8_t*>(t.scales);
      ASSERT_TRUE(s >= lo && s + 4 * t.scale_count <= hi) << i;
    }
  }
}

TEST(WeightFile, SmallFileOpensWithTheDocumentedLayout) {
  const SmallFile f = small_file(WeightDtype::kS8);
  WeightFile file;
  std::vector<uint8_t> storage;
  ASSERT_TRUE(open_copy(f.bytes, &file, &storage).ok());
  EXPECT_EQ(file.header().dtype, WeightDtype::kS8);
  EXPECT_EQ(file.header().data_offset, 256u);  // 64 + 3 * 64 = 256, already aligned
  ASSERT_EQ(file.tensor_count(), 3);
  EXPECT_STREQ(file.tensor(0).name, "a.weight");
  EXPECT_EQ(file.tensor(0).dtype, WeightDtype::kS8);
  EXPECT_EQ(file.tensor(0).offset, 256u);
  EXPECT_EQ(file.tensor(0).scales_offset, 320u);  // 48 B of int8, then the next 64-B boundary
  EXPECT_EQ(file.tensor(1).dtype, WeightDtype::kF32);
  EXPECT_EQ(file.tensor(1).offset, 384u);
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(file.tensor(i).offset % 64, 0u);
  EXPECT_EQ(file.tensor(5).data, nullptr);  // out of range: the empty tensor
}

TEST(WeightFile, F32RoundTripIsBitIdentical) {
  // The real network's table, initialised as training does, of one frame and of four.
  for (int history : {1, 4}) {
    const int actions = 4;
    std::vector<float> parameters(models::Network::parameter_count(actions, history));
    Rng rng(3, 1);
    for (float& v : parameters)
      v = rng.uniform_float(-0.3f, 0.3f);
    parameters[5] = -0.0f;   // sign of zero survives
    parameters[6] = 1e-40f;  // subnormals too
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(
        models::build_rlsw(parameters.data(), actions, history, WeightDtype::kF32, &bytes).ok());
    EXPECT_EQ(bytes.size(), 704u + parameters.size() * 4);  // header+table 704, then dense data
    // The history word: 0 for one frame (the bytes of a file from before it existed), else K.
    EXPECT_EQ(load_u32(bytes.data() + kHistory), history == 1 ? 0u : 4u);
    WeightFile file;
    ASSERT_TRUE(WeightFile::open(bytes.data(), bytes.size(), &file).ok());
    EXPECT_EQ(file.header().history, static_cast<uint32_t>(history));
    for (int i = 0; i < models::kTensorCount; ++i) {
      const models::ParameterTensor t = models::Network::tensor(actions, history, i);
      const WeightTensor& w = file.tensor(i);
      EXPECT_STREQ(w.name, t.name);
      ASSERT_EQ(w.element_count(), t.count);
      EXPECT_EQ(std::memcmp(w.f32(), parameters.data() + t.offset, t.count * 4), 0) << t.name;
      // In place: the view points into the caller's bytes.
      EXPECT_EQ(static_cast<const uint8_t*>(w.data), bytes.data() + w.offset);
    }
  }
}

TEST(WeightFile, HistoryIsTheFirstReservedWordZeroMeaningOne) {
  SmallFile f = small_file(WeightDtype::kS8);
  WeightFile file;
  std::vector<uint8_t> storage;
  ASSERT_TRUE(open_copy(f.bytes, &file, &storage).ok());
  EXPECT_EQ(file.header().history, 1u);  // written as 0
  for (uint32_t value : {1u, 2u, 8u}) {
    store_u32(f.bytes.data() + kHistory, value);
    reseal(f.bytes);
    ASSERT_TRUE(open_copy(f.bytes, &file, &storage).ok()) << value;
    EXPECT_EQ(file.header().history, value);
  }
  for (uint32_t value : {9u, 256u, 0xFFFFFFFFu}) {
    store_u32(f.bytes.data() + kHistory, value);
    reseal(f.bytes);
    const Status status = open_copy(f.bytes, &file, &storage);
    EXPECT_EQ(status.code(), StatusCode::kDataLoss);
    EXPECT_EQ(
        std::string(status.message()),
        "weights: history (header byte 48) expected 0..8 frames, found " + std::to_string(value));
  }
  // The writer puts K there and refuses what the reader would.
  std::vector<uint8_t> bytes;
  std::vector<float> w(4 * 2 * 2 * 3, 0.25f);
  const models::RlswTensorInput one[] = {{"a.weight", 4, {4, 2, 2, 3}, w.data(), true}};
  ASSERT_TRUE(
      models::build_rlsw_tensors(WeightArch::kNatureDqn84, WeightDtype::kS8, 4, 3, one, 1, &bytes)
          .ok());
  EXPECT_EQ(load_u32(bytes.data() + kHistory), 3u);
  EXPECT_FALSE(
      models::build_rlsw_tensors(WeightArch::kNatureDqn84, WeightDtype::kS8, 4, 9, one, 1, &bytes)
          .ok());
  EXPECT_FALSE(
      models::build_rlsw_tensors(WeightArch::kNatureDqn84, WeightDtype::kS8, 4, 0, one, 1, &bytes)
          .ok());
}

TEST(WeightFile, Int8ValuesAndScalesAreAsDocumented) {
  const SmallFile f = small_file(WeightDtype::kS8);
  WeightFile file;
  ASSERT_TRUE(WeightFile::open(f.bytes.data(), f.bytes.size(), &file).ok());
  const std::vector<float>* sources[] = {&f.w1, nullptr, &f.w2};
  for (int i : {0, 2}) {
    const WeightTensor& t = file.tensor(i);
    const std::vector<float>& w = *sources[i];
    const size_t cols = t.element_count() / static_cast<size_t>(t.shape[0]);
    for (int r = 0; r < t.shape[0]; ++r) {
      float max_abs = 0;
      for (size_t c = 0; c < cols; ++c)
        max_abs = std::fmax(max_abs, std::fabs(w[r * cols + c]));
      // scale = max|w| / 127, q = round(w / scale) in -127..127
      EXPECT_EQ(t.scales[r], max_abs / 127.0f);
      for (size_t c = 0; c < cols; ++c) {
        const int q = t.s8()[r * cols + c];
        EXPECT_EQ(q, static_cast<int>(std::nearbyint(w[r * cols + c] / t.scales[r])));
        EXPECT_LE(std::fabs(w[r * cols + c] - t.scales[r] * q), t.scales[r] * 0.5f + 1e-7f);
      }
    }
  }
  // The bias stays f32, bit for bit.
  EXPECT_EQ(std::memcmp(file.tensor(1).f32(), f.b1.data(), 16), 0);
}

TEST(WeightFile, EverySingleByteChangeOfHeaderAndTableIsRejected) {
  for (WeightDtype dtype : {WeightDtype::kF32, WeightDtype::kS8}) {
    const SmallFile f = small_file(dtype);
    const size_t end = 64 + 3 * 64;
    int rejected = 0;
    std::vector<uint8_t> storage;
    for (size_t at = 0; at < end; ++at) {
      for (int value = 0; value < 256; ++value) {
        if (value == f.bytes[at]) continue;
        std::vector<uint8_t> bad = f.bytes;
        bad[at] = static_cast<uint8_t>(value);
        WeightFile file;
        const Status status = open_copy(bad, &file, &storage);
        ASSERT_FALSE(status.ok()) << "byte " << at << " = " << value;
        ASSERT_FALSE(file.valid());
        ASSERT_GT(std::strlen(status.message()), 10u);
        ++rejected;
      }
    }
    EXPECT_EQ(rejected, static_cast<int>(end) * 255);
  }
}

TEST(WeightFile, EveryTruncationIsRejected) {
  const SmallFile f = small_file(WeightDtype::kS8);
  std::vector<uint8_t> storage;
  for (size_t length = 0; length < f.bytes.size(); ++length) {
    std::vector<uint8_t> cut(f.bytes.begin(), f.bytes.begin() + static_cast<ptrdiff_t>(length));
    WeightFile file;
    // A zero-length copy has no storage: open() must reject the null pointer too.
    const Status status = open_copy(cut, &file, &storage);
    ASSERT_FALSE(status.ok()) << length;
  }
  // One byte too many is rejected as well (the size is in the header).
  std::vector<uint8_t> longer = f.bytes;
  longer.push_back(0);
  WeightFile file;
  EXPECT_FALSE(open_copy(longer, &file, &storage).ok());
}

TEST(WeightFile, RandomDataCorruptionsAreRejected) {
  std::vector<float> parameters(models::Network::parameter_count(4, 1));
  Rng rng(9, 2);
  for (float& v : parameters)
    v = rng.uniform_float(-0.1f, 0.1f);
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(models::build_rlsw(parameters.data(), 4, WeightDtype::kS8, &bytes).ok());
  std::mt19937 pick(11);
  std::uniform_int_distribution<size_t> where(704, bytes.size() - 1);
  std::uniform_int_distribution<int> delta(1, 255);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<uint8_t> bad = bytes;
    const int flips = 1 + trial % 5;
    for (int k = 0; k < flips; ++k) {
      const size_t at = where(pick);
      bad[at] = static_cast<uint8_t>(bad[at] ^ delta(pick));
    }
    WeightFile file;
    const Status status = WeightFile::open(bad.data(), bad.size(), &file);
    ASSERT_FALSE(status.ok()) << trial;
    EXPECT_NE(std::strstr(status.message(), "CRC"), nullptr) << status.message();
  }
}

// Consistent forgeries: the CRCs are right, so only the field checks stand between the bytes
// and an out-of-bounds read. Each must be rejected with a message naming what it expected.
struct Forgery {
  const char* what;
  void (*apply)(std::vector<uint8_t>&);
  const char* message;
};

uint8_t* entry(std::vector<uint8_t>& b, int i) {
  return b.data() + 64 + 64 * i;
}

const Forgery kForgeries[] = {
    {"version", [](std::vector<uint8_t>& b) { store_u32(b.data() + kVersion, 2); }, "version"},
    {"header size", [](std::vector<uint8_t>& b) { store_u32(b.data() + kHeaderBytes, 128); },
     "header size"},
    {"arch", [](std::vector<uint8_t>& b) { store_u32(b.data() + kArch, 9); }, "architecture"},
    {"dtype", [](std::vector<uint8_t>& b) { store_u32(b.data() + kDtype, 3); }, "dtype"},
    {"actions", [](std::vector<uint8_t>& b) { store_u32(b.data() + kActions, 0); }, "actions"},
    {"tensor count high", [](std::vector<uint8_t>& b) { store_u32(b.data() + kTensorCount, 1000); },
     "tensor count"},
    {"tensor count 4", [](std::vector<uint8_t>& b) { store_u32(b.data() + kTensorCount, 4); },
     "data offset"},
    {"entry size", [](std::vector<uint8_t>& b) { store_u32(b.data() + kEntryBytes, 32); },
     "entry size"},
    {"total size", [](std::vector<uint8_t>& b) { store_u64(b.data() + kTotalBytes, 1u << 30); },
     "total size"},
    {"data offset", [](std::vector<uint8_t>& b) { store_u32(b.data() + kDataOffset, 64); },
     "data offset"},
    {"reserved", [](std::vector<uint8_t>& b) { b[kReserved + 3] = 1; }, "reserved"},
    {"reserved first", [](std::vector<uint8_t>& b) { b[kReserved] = 1; }, "reserved"},
    {"history 9", [](std::vector<uint8_t>& b) { store_u32(b.data() + kHistory, 9); }, "history"},
    {"name unterminated",
     [](std::vector<uint8_t>& b) { std::memset(entry(b, 0), 'x', kWeightNameBytes); }, "name"},
    {"name empty", [](std::vector<uint8_t>& b) { entry(b, 1)[0] = 0; }, "name"},
    {"name padding", [](std::vector<uint8_t>& b) { entry(b, 1)[20] = 'z'; }, "padding"},
    {"name control char", [](std::vector<uint8_t>& b) { entry(b, 2)[1] = '\n'; }, "printable"},
    {"tensor dtype", [](std::vector<uint8_t>& b) { store_u32(entry(b, 1) + kEntryDtype, 7); },
     "dtype"},
    {"rank 0", [](std::vector<uint8_t>& b) { store_u32(entry(b, 1) + kEntryRank, 0); }, "rank"},
    {"rank 5", [](std::vector<uint8_t>& b) { store_u32(entry(b, 1) + kEntryRank, 5); }, "rank"},
    {"dim 0", [](std::vector<uint8_t>& b) { store_u32(entry(b, 0) + kEntryShape + 4, 0); }, "dim"},
    {"dim past rank", [](std::vector<uint8_t>& b) { store_u32(entry(b, 1) + kEntryShape + 8, 1); },
     "past rank"},
    {"huge dims",
     [](std::vector<uint8_t>& b) {
       for (int d = 0; d < 4; ++d)
         store_u32(entry(b, 0) + kEntryShape + 4 * d, 1u << 24);
     },
     "elements"},
    {"shape vs bytes", [](std::vector<uint8_t>& b) { store_u32(entry(b, 1) + kEntryShape, 5); },
     "size expected"},
    {"offset misaligned",
     [](std::vector<uint8_t>& b) { store_u32(entry(b, 1) + kEntryOffset, 388); }, "multiple"},
    {"offset before data",
     [](std::vector<uint8_t>& b) { store_u32(entry(b, 0) + kEntryOffset, 64); }, "data start"},
    {"overlap", [](std::vector<uint8_t>& b) { store_u32(entry(b, 1) + kEntryOffset, 256); },
     "previous"},
    {"offset past end",
     [](std::vector<uint8_t>& b) { store_u32(entry(b, 2) + kEntryOffset, 0xFFFFFFC0u); },
     "past the end"},
    {"scale count", [](std::vector<uint8_t>& b) { store_u32(entry(b, 0) + kEntryScaleCount, 3); },
     "scale count"},
    {"scales misaligned",
     [](std::vector<uint8_t>& b) { store_u32(entry(b, 0) + kEntryScalesOffset, 324); }, "multiple"},
    {"scales on f32 tensor",
     [](std::vector<uint8_t>& b) { store_u32(entry(b, 1) + kEntryScaleCount, 4); }, "scales"},
    {"scale zero", [](std::vector<uint8_t>& b) { store_u32(b.data() + 320, 0); }, "scale 0"},
    {"scale negative", [](std::vector<uint8_t>& b) { store_u32(b.data() + 324, 0xBF800000u); },
     "scale 1"},
    {"scale nan", [](std::vector<uint8_t>& b) { store_u32(b.data() + 328, 0x7FC00000u); },
     "scale 2"},
    {"int8 -128", [](std::vector<uint8_t>& b) { b[256 + 5] = 0x80; }, "-128"},
    {"bias inf", [](std::vector<uint8_t>& b) { store_u32(b.data() + 384 + 4, 0x7F800000u); },
     "finite"},
};

TEST(WeightFile, ConsistentForgeriesAreRejectedByTheFieldChecks) {
  const SmallFile f = small_file(WeightDtype::kS8);
  std::vector<uint8_t> storage;
  for (const Forgery& forgery : kForgeries) {
    std::vector<uint8_t> bad = f.bytes;
    forgery.apply(bad);
    reseal(bad);
    WeightFile file;
    const Status status = open_copy(bad, &file, &storage);
    ASSERT_FALSE(status.ok()) << forgery.what;
    EXPECT_EQ(status.code(), StatusCode::kDataLoss) << forgery.what;
    EXPECT_NE(std::strstr(status.message(), forgery.message), nullptr)
        << forgery.what << ": " << status.message();
  }
}

TEST(WeightFile, ResealedSingleByteChangesNeverReadOutOfBounds) {
  // With the CRCs recomputed, a changed table byte may even be accepted (a name letter); then
  // every view must still lie inside the buffer.
  const SmallFile f = small_file(WeightDtype::kS8);
  std::vector<uint8_t> storage;
  int accepted = 0;
  for (size_t at = 0; at < 256; ++at) {
    const bool crc_field =
        (at >= kPayloadCrc && at < kPayloadCrc + 4) || (at >= kHeaderCrc && at < 64);
    if (crc_field) continue;  // reseal() overwrites these
    for (int value : {0x00, 0x01, 0x3F, 0x40, 0x7F, 0x80, 0xC0, 0xFF}) {
      std::vector<uint8_t> bad = f.bytes;
      if (bad[at] == value) continue;
      bad[at] = static_cast<uint8_t>(value);
      reseal(bad);
      WeightFile file;
      if (open_copy(bad, &file, &storage).ok()) {
        ++accepted;
        expect_views_inside(file, storage);
        // Only fields whose every value is meaningful: a name letter, the action count or the
        // history (which expect() then checks against the network).
        const bool name_byte = at >= 64 && (at - 64) % 64 < kWeightNameBytes;
        const bool actions_byte = at >= kActions && at < kActions + 4;
        const bool history_byte = at == kHistory && value <= 8;
        EXPECT_TRUE(name_byte || actions_byte || history_byte) << "byte " << at << " = " << value;
      }
    }
  }
  EXPECT_GT(accepted, 0);
}

TEST(WeightFile, AlignmentAndArgumentsAreChecked) {
  const SmallFile f = small_file(WeightDtype::kF32);
  std::vector<uint8_t> shifted(f.bytes.size() + 1);
  std::memcpy(shifted.data() + 1, f.bytes.data(), f.bytes.size());
  WeightFile file;
  Status status = WeightFile::open(shifted.data() + 1, f.bytes.size(), &file);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(status.message(), "4-byte alignment"), nullptr) << status.message();
  EXPECT_EQ(WeightFile::open(nullptr, 100, &file).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(WeightFile::open(nullptr, 0, &file).code(), StatusCode::kDataLoss);
  EXPECT_EQ(WeightFile::open(f.bytes.data(), f.bytes.size(), nullptr).code(),
            StatusCode::kInvalidArgument);
  // An f32 file may not hold int8 tensors.
  SmallFile s8 = small_file(WeightDtype::kS8);
  store_u32(s8.bytes.data() + kDtype, static_cast<uint32_t>(WeightDtype::kF32));
  reseal(s8.bytes);
  status = WeightFile::open(s8.bytes.data(), s8.bytes.size(), &file);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(std::strstr(status.message(), "dtype expected 1 (f32)"), nullptr) << status.message();
}

TEST(WeightFile, ExpectComparesNamesShapesAndDtypes) {
  const SmallFile f = small_file(WeightDtype::kS8);
  WeightFile file;
  ASSERT_TRUE(WeightFile::open(f.bytes.data(), f.bytes.size(), &file).ok());
  ExpectedTensor want[3] = {{"a.weight", 4, {4, 2, 2, 3}, true},
                            {"a.bias", 1, {4, 0, 0, 0}, false},
                            {"b.weight", 2, {5, 7, 0, 0}, true}};
  EXPECT_TRUE(file.expect(WeightArch::kNatureDqn84, want, 3).ok());
  EXPECT_FALSE(file.expect(WeightArch::kNatureDqn84, want, 2).ok());
  want[2].shape[1] = 8;
  Status status = file.expect(WeightArch::kNatureDqn84, want, 3);
  EXPECT_STREQ(status.message(), "weights: tensor 2 (b.weight) shape expected 5x8, found 5x7");
  want[2].shape[1] = 7;
  want[1].name = "a.bias2";
  status = file.expect(WeightArch::kNatureDqn84, want, 3);
  EXPECT_STREQ(status.message(), "weights: tensor 1 name expected a.bias2, found a.bias");
  want[1].name = "a.bias";
  want[2].quantizable = false;
  status = file.expect(WeightArch::kNatureDqn84, want, 3);
  EXPECT_STREQ(status.message(),
               "weights: tensor 2 (b.weight) dtype expected f32 (file dtype int8), found int8");
  WeightFile empty;
  EXPECT_EQ(empty.expect(WeightArch::kNatureDqn84, want, 3).code(),
            StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace rls
