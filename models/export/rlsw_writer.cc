#include "models/export/rlsw_writer.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "kernels/quantize.h"
#include "models/layer_table.h"
#include "models/network.h"
#include "runtime/crc32.h"

namespace rls::models {
namespace {

using namespace weight_layout;

size_t align_up(size_t value, size_t alignment) {
  return (value + alignment - 1) / alignment * alignment;
}

// Where a tensor lies in the file: its data, then (int8) its scales, each 64-aligned.
struct Region {
  size_t count, data_offset, data_bytes, scales_offset, scale_count;
  bool quantised;
};

// Lays the regions out from `data_offset` on; *total is the file's size.
Status lay_out_regions(const RlswTensorInput* tensors, uint32_t n, bool s8, size_t data_offset,
                       std::vector<Region>* regions, size_t* total) {
  regions->resize(n);
  size_t cursor = data_offset;
  for (uint32_t i = 0; i < n; ++i) {
    const RlswTensorInput& t = tensors[i];
    Region& r = (*regions)[i];
    if (t.rank < 1 || t.rank > static_cast<int>(kWeightMaxRank) || t.data == nullptr ||
        t.name == nullptr || std::strlen(t.name) >= kWeightNameBytes) {
      return Status::Error(StatusCode::kInvalidArgument, "export: tensor %u is malformed", i);
    }
    r.count = 1;
    for (int d = 0; d < t.rank; ++d)
      r.count *= static_cast<size_t>(t.shape[d]);
    r.quantised = s8 && t.quantise;
    r.data_offset = align_up(cursor, kWeightDataAlignment);
    r.data_bytes = r.count * (r.quantised ? 1 : 4);
    cursor = r.data_offset + r.data_bytes;
    r.scales_offset = 0;
    r.scale_count = 0;
    if (r.quantised) {
      r.scale_count = static_cast<size_t>(t.shape[0]);
      r.scales_offset = align_up(cursor, kWeightDataAlignment);
      cursor = r.scales_offset + 4 * r.scale_count;
    }
  }
  *total = cursor;
  if (*total > 0xFFFFFFFFu) {
    return Status::Error(StatusCode::kInvalidArgument, "export: %zu B over the 4 GiB limit",
                         *total);
  }
  return Status::Ok();
}

void write_entry(const RlswTensorInput& t, const Region& r, uint8_t* e) {
  std::memcpy(e + kEntryName, t.name, std::strlen(t.name));
  store_u32(e + kEntryDtype,
            static_cast<uint32_t>(r.quantised ? WeightDtype::kS8 : WeightDtype::kF32));
  store_u32(e + kEntryRank, static_cast<uint32_t>(t.rank));
  for (int d = 0; d < t.rank; ++d)
    store_u32(e + kEntryShape + 4 * d, static_cast<uint32_t>(t.shape[d]));
  store_u32(e + kEntryOffset, static_cast<uint32_t>(r.data_offset));
  store_u32(e + kEntryBytesField, static_cast<uint32_t>(r.data_bytes));
  store_u32(e + kEntryScalesOffset, static_cast<uint32_t>(r.scales_offset));
  store_u32(e + kEntryScaleCount, static_cast<uint32_t>(r.scale_count));
}

// An int8 tensor's values and scales: rounded here from t.data, or the caller's own (t.values,
// t.scales, e.g. calibrated), checked for the range the runtime assumes.
Status write_int8_data(const RlswTensorInput& t, const Region& r, uint8_t* p) {
  const int rows = static_cast<int>(t.shape[0]);
  const int cols = static_cast<int>(r.count / static_cast<size_t>(rows));
  std::vector<float> scales(static_cast<size_t>(rows));
  int8_t* values = reinterpret_cast<int8_t*>(p + r.data_offset);
  if (t.values == nullptr) {
    RLS_RETURN_IF_ERROR(kernels::s8_quantize_rows(rows, cols, t.data, values, scales.data()));
  } else {
    if (t.scales == nullptr) {
      return Status::Error(StatusCode::kInvalidArgument, "export: %s has values, no scales",
                           t.name);
    }
    for (size_t k = 0; k < r.count; ++k) {
      if (t.values[k] < -127) {
        return Status::Error(StatusCode::kInvalidArgument,
                             "export: %s element %zu is -128 (the range is -127..127)", t.name, k);
      }
    }
    for (int row = 0; row < rows; ++row) {
      const float s = t.scales[row];
      if (!(s > 0) || !std::isfinite(s)) {
        return Status::Error(StatusCode::kInvalidArgument,
                             "export: %s scale %d is not finite and > 0", t.name, row);
      }
    }
    std::memcpy(values, t.values, r.count);
    std::memcpy(scales.data(), t.scales, sizeof(float) * static_cast<size_t>(rows));
  }
  for (int row = 0; row < rows; ++row) {
    uint32_t bits;
    std::memcpy(&bits, &scales[static_cast<size_t>(row)], 4);
    store_u32(p + r.scales_offset + 4 * static_cast<size_t>(row), bits);
  }
  return Status::Ok();
}

Status write_f32_data(const RlswTensorInput& t, const Region& r, uint8_t* p) {
  for (size_t k = 0; k < r.count; ++k) {
    uint32_t bits;
    std::memcpy(&bits, &t.data[k], 4);
    if ((bits & 0x7F800000u) == 0x7F800000u) {
      return Status::Error(StatusCode::kInvalidArgument, "export: %s element %zu is not finite",
                           t.name, k);
    }
    store_u32(p + r.data_offset + 4 * k, bits);
  }
  return Status::Ok();
}

// The header, last: its CRCs cover what is written before it.
void write_header(WeightArch arch, WeightDtype dtype, int actions, int history, uint32_t n,
                  size_t data_offset, size_t total, uint8_t* p) {
  std::memcpy(p + kMagic, kWeightMagic, sizeof(kWeightMagic));
  store_u32(p + kVersion, kWeightFormatVersion);
  store_u32(p + kHeaderBytes, kWeightHeaderBytes);
  store_u32(p + kArch, static_cast<uint32_t>(arch));
  store_u32(p + kDtype, static_cast<uint32_t>(dtype));
  store_u32(p + kActions, static_cast<uint32_t>(actions));
  store_u32(p + weight_layout::kTensorCount, n);
  store_u32(p + kEntryBytes, kWeightEntryBytes);
  store_u64(p + kTotalBytes, total);
  store_u32(p + kDataOffset, static_cast<uint32_t>(data_offset));
  // 0 for one frame: such a file is byte for byte what it was before the field existed.
  store_u32(p + kHistory, history == 1 ? 0u : static_cast<uint32_t>(history));
  store_u32(p + kPayloadCrc, crc32(p + kWeightHeaderBytes, total - kWeightHeaderBytes));
  store_u32(p + kHeaderCrc, crc32(p, kHeaderCrc));
}

}  // namespace

Status build_rlsw_tensors(WeightArch arch, WeightDtype dtype, int actions, int history,
                          const RlswTensorInput* tensors, int count, std::vector<uint8_t>* out) {
  if (tensors == nullptr || out == nullptr || count < 1 ||
      count > static_cast<int>(kWeightMaxTensors)) {
    return Status::Error(StatusCode::kInvalidArgument, "export: %d tensors, allowed 1..%u", count,
                         kWeightMaxTensors);
  }
  if (history < 1 || history > static_cast<int>(kWeightMaxHistory)) {
    return Status::Error(StatusCode::kInvalidArgument, "export: history %d not in 1..%u", history,
                         kWeightMaxHistory);
  }
  const uint32_t n = static_cast<uint32_t>(count);
  const size_t data_offset =
      align_up(kWeightHeaderBytes + n * kWeightEntryBytes, kWeightDataAlignment);
  std::vector<Region> regions;
  size_t total = 0;
  RLS_RETURN_IF_ERROR(
      lay_out_regions(tensors, n, dtype == WeightDtype::kS8, data_offset, &regions, &total));
  std::vector<uint8_t>& file = *out;
  file.assign(total, 0);
  uint8_t* p = file.data();
  for (uint32_t i = 0; i < n; ++i) {
    const RlswTensorInput& t = tensors[i];
    const Region& r = regions[i];
    write_entry(t, r, p + kWeightHeaderBytes + i * kWeightEntryBytes);
    RLS_RETURN_IF_ERROR(r.quantised ? write_int8_data(t, r, p) : write_f32_data(t, r, p));
  }
  write_header(arch, dtype, actions, history, n, data_offset, total, p);
  return Status::Ok();
}

Status build_rlsw_tensors(WeightArch arch, WeightDtype dtype, int actions,
                          const RlswTensorInput* tensors, int count, std::vector<uint8_t>* out) {
  return build_rlsw_tensors(arch, dtype, actions, 1, tensors, count, out);
}

namespace {

static_assert(kWeightMaxHistory == models::layers::kMaxHistory, "the file holds any history");

Status check_dqn_arguments(const float* parameters, int actions, int history, const void* out) {
  if (parameters == nullptr || out == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "export: null parameters or output");
  }
  if (actions < 1 || actions > 4096) {
    return Status::Error(StatusCode::kInvalidArgument, "export: actions %d not in 1..4096",
                         actions);
  }
  if (history < 1 || history > models::layers::kMaxHistory) {
    return Status::Error(StatusCode::kInvalidArgument, "export: history %d not in 1..%d", history,
                         models::layers::kMaxHistory);
  }
  return Status::Ok();
}

// The DQN's table; with `calibrated`, int8 weights and biases come from it.
Status build_dqn_rlsw(const float* parameters, int actions, int history, WeightDtype dtype,
                      const CalibratedInt8* calibrated, std::vector<uint8_t>* out) {
  RLS_RETURN_IF_ERROR(check_dqn_arguments(parameters, actions, history, out));
  RlswTensorInput tensors[models::kTensorCount];
  for (int i = 0; i < models::kTensorCount; ++i) {
    const models::ParameterTensor t = models::Network::tensor(actions, history, i);
    RlswTensorInput& in = tensors[i];
    in.name = t.name;
    in.rank = t.rank;
    for (int d = 0; d < 4; ++d)
      in.shape[d] = d < t.rank ? t.shape[d] : 0;
    in.data = parameters + t.offset;
    in.quantise = i % 2 == 0;  // weight tensors; biases stay f32
    if (calibrated != nullptr) {
      const CalibratedLayer& layer = calibrated->layers[i / 2];
      const size_t rows = static_cast<size_t>(t.shape[0]);
      const bool fits = in.quantise ? layer.values.size() == t.count && layer.scales.size() == rows
                                    : layer.bias.size() == t.count;
      if (!fits) {
        return Status::Error(StatusCode::kInvalidArgument,
                             "export: calibrated %s does not match the network's shape", t.name);
      }
      if (in.quantise) {
        in.values = layer.values.data();
        in.scales = layer.scales.data();
      } else {
        in.data = layer.bias.data();
      }
    }
  }
  return build_rlsw_tensors(WeightArch::kNatureDqn84, dtype, actions, history, tensors,
                            models::kTensorCount, out);
}

}  // namespace

Status build_rlsw(const float* parameters, int actions, int history, WeightDtype dtype,
                  std::vector<uint8_t>* out) {
  return build_dqn_rlsw(parameters, actions, history, dtype, nullptr, out);
}

Status build_rlsw(const float* parameters, int actions, WeightDtype dtype,
                  std::vector<uint8_t>* out) {
  return build_dqn_rlsw(parameters, actions, 1, dtype, nullptr, out);
}

Status build_rlsw_calibrated(const float* parameters, int actions, const CalibratedInt8& calibrated,
                             std::vector<uint8_t>* out) {
  return build_dqn_rlsw(parameters, actions, calibrated.history, WeightDtype::kS8, &calibrated,
                        out);
}

Status build_safetensors(const float* parameters, int actions,
                         const std::vector<std::pair<std::string, std::string>>& metadata,
                         std::vector<uint8_t>* out) {
  return build_safetensors(parameters, actions, 1, metadata, out);
}

Status build_safetensors(const float* parameters, int actions, int history,
                         const std::vector<std::pair<std::string, std::string>>& metadata,
                         std::vector<uint8_t>* out) {
  if (!check_dqn_arguments(parameters, actions, history, out).ok()) {
    return Status::Error(StatusCode::kInvalidArgument, "export: bad safetensors arguments");
  }
  // Data in PyTorch's layouts, tensor after tensor.
  std::vector<float> data;
  std::string header = "{";
  for (int i = 0; i < models::kTensorCount; ++i) {
    const models::ParameterTensor t = models::Network::tensor(actions, history, i);
    const float* src = parameters + t.offset;
    const size_t begin = data.size();
    std::vector<int64_t> shape(t.shape, t.shape + t.rank);
    if (t.rank == 4) {
      // [O][KH][KW][I] -> [O][I][KH][KW]
      const int64_t o = t.shape[0], kh = t.shape[1], kw = t.shape[2], in = t.shape[3];
      shape = {o, in, kh, kw};
      data.resize(begin + t.count);
      for (int64_t a = 0; a < o; ++a)
        for (int64_t y = 0; y < kh; ++y)
          for (int64_t x = 0; x < kw; ++x)
            for (int64_t c = 0; c < in; ++c)
              data[begin + static_cast<size_t>(((a * in + c) * kh + y) * kw + x)] =
                  src[((a * kh + y) * kw + x) * in + c];
    } else if (i == 2 * models::layers::kConvCount) {
      // fc1.weight [out][in]: rlshape's column (h*side + w)*channels + c is PyTorch's
      // (c*side + h)*side + w, because nn.Flatten flattens conv3's N,C,H,W output in C,H,W order.
      const models::layers::ConvSpec& conv3 = models::layers::kConv3Spec;
      const int64_t rows = t.shape[0], in = t.shape[1];
      const int64_t side = conv3.out_side(), channels = conv3.out_c;
      data.resize(begin + t.count);
      for (int64_t r = 0; r < rows; ++r)
        for (int64_t h = 0; h < side; ++h)
          for (int64_t w = 0; w < side; ++w)
            for (int64_t c = 0; c < channels; ++c)
              data[begin + static_cast<size_t>(r * in + (c * side + h) * side + w)] =
                  src[r * in + (h * side + w) * channels + c];
    } else {
      data.insert(data.end(), src, src + t.count);
    }
    char entry[256];
    std::string dims;
    for (size_t d = 0; d < shape.size(); ++d)
      dims += (d ? "," : "") + std::to_string(shape[d]);
    std::snprintf(entry, sizeof(entry),
                  "%s\"%s\":{\"dtype\":\"F32\",\"shape\":[%s],"
                  "\"data_offsets\":[%zu,%zu]}",
                  i ? "," : "", t.name, dims.c_str(), begin * 4, data.size() * 4);
    header += entry;
  }
  if (!metadata.empty()) {
    header += ",\"__metadata__\":{";
    for (size_t m = 0; m < metadata.size(); ++m) {
      header += (m ? ",\"" : "\"") + metadata[m].first + "\":\"" + metadata[m].second + "\"";
    }
    header += "}";
  }
  header += "}";
  // Padding the header with spaces to a multiple of 8 keeps the data 8-byte aligned for mmap.
  while (header.size() % 8 != 0)
    header += ' ';
  out->clear();
  const uint64_t n = header.size();
  for (int b = 0; b < 8; ++b)
    out->push_back(static_cast<uint8_t>(n >> (8 * b)));
  out->insert(out->end(), header.begin(), header.end());
  const size_t at = out->size();
  out->resize(at + data.size() * 4);
  for (size_t k = 0; k < data.size(); ++k) {
    uint32_t bits;
    std::memcpy(&bits, &data[k], 4);
    store_u32(out->data() + at + 4 * k, bits);
  }
  return Status::Ok();
}

std::string emit_c_source(const std::vector<uint8_t>& bytes, const std::string& symbol) {
  std::string s;
  s.reserve(bytes.size() * 5 + 1024);
  s += "/* Generated by rlshape-export --emit-c: an rlsw weight file (docs/FORMAT.md), " +
       std::to_string(bytes.size()) +
       " B.\n   const and 64-byte aligned: the linker puts it in flash (.rodata) and\n"
       "   rls::WeightFile::open() reads it in place. Compiles as C or C++. */\n"
       "#include <stddef.h>\n#include <stdint.h>\n\n#ifdef __cplusplus\nextern \"C\" {\n"
       "#endif\nextern const uint8_t " +
       symbol + "[];\nextern const size_t " + symbol +
       "_size;\n__attribute__((aligned(64))) "
       "const uint8_t " +
       symbol + "[" + std::to_string(bytes.size()) + "] = {\n";
  static const char kHex[] = "0123456789abcdef";
  for (size_t i = 0; i < bytes.size(); ++i) {
    s += "0x";
    s += kHex[bytes[i] >> 4];
    s += kHex[bytes[i] & 15];
    s += (i + 1) % 16 == 0 ? ",\n" : ",";
  }
  s += "};\nconst size_t " + symbol + "_size = " + std::to_string(bytes.size()) +
       ";\n#ifdef __cplusplus\n}\n#endif\n";
  return s;
}

std::string emit_asm_source(const std::string& incbin_path, const std::string& symbol) {
  return "/* Generated by rlshape-export --emit-c: places an rlsw weight file in flash. */\n"
         "  .section .rodata." +
         symbol + ",\"a\"\n  .balign 64\n  .global " + symbol + "\n" + symbol + ":\n  .incbin \"" +
         incbin_path + "\"\n  .global " + symbol + "_end\n" + symbol +
         "_end:\n  .balign 8\n  .global " + symbol + "_size\n" + symbol + "_size:\n  .dc.a " +
         symbol + "_end - " + symbol + "\n" + "  .section .note.GNU-stack,\"\",%progbits\n";
}

}  // namespace rls::models
