// The report as a table for people: each line's layout here, its values from report_fields().
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tools/bench/report.h"
#include "tools/bench/report_fields.h"

namespace rls::tools::bench {

std::string cell_text(const Value& value, const Cell& cell) {
  char buffer[256];
  switch (value.type) {
    case Value::Type::kNumber:
      if (present(value.number)) {
        std::snprintf(buffer, sizeof(buffer), "%*.*f", cell.width, cell.precision, value.number);
      } else {
        std::snprintf(buffer, sizeof(buffer), "%*s", cell.width, "n.a.");
      }
      return buffer;
    case Value::Type::kInteger:
      std::snprintf(buffer, sizeof(buffer), "%*lld", cell.width, value.integer);
      return buffer;
    case Value::Type::kText: {
      // Padded by hand: a kernel table's description outgrows any buffer.
      const size_t width = static_cast<size_t>(cell.width < 0 ? -cell.width : cell.width);
      if (value.text.size() >= width) return value.text;
      const std::string pad(width - value.text.size(), ' ');
      return cell.width < 0 ? value.text + pad : pad + value.text;
    }
    case Value::Type::kFlag:
      return value.flag ? cell.yes : cell.no;
    case Value::Type::kNull:
      break;
  }
  return "";
}

namespace {

using L = TextLine;
using R = const BenchReport&;

constexpr int kBlankWidth = 8;  // a slot a line leaves empty, as wide as the table's columns

// A line's or a row's slots in column order; a slot no value fills prints blank.
using Slots = std::vector<std::optional<std::string>>;

void set_slot(Slots& slots, int column, std::string text) {
  if (slots.size() <= static_cast<size_t>(column)) slots.resize(static_cast<size_t>(column) + 1);
  slots[static_cast<size_t>(column)] = std::move(text);
}

// Each '@' of `layout` in turn takes the next slot's text. Slots beyond the layout's are left
// out (a shorter row of the same table).
std::string fill(const char* layout, const Slots& slots) {
  std::string out;
  size_t slot = 0;
  for (const char* c = layout; *c != '\0'; ++c) {
    if (*c != '@') {
      out += *c;
    } else if (slot < slots.size() && slots[slot].has_value()) {
      out += *slots[slot++];
    } else {
      out += std::string(kBlankWidth, ' ');
      ++slot;
    }
  }
  return out;
}

Slots line_slots(R r, TextLine line) {
  Slots slots;
  if (line == L::kNone) return slots;  // a line of fixed text
  for (const Field& field : report_fields()) {
    if (field.text.line == line)
      set_slot(slots, field.text.column, cell_text(field.value(r), field.text));
  }
  return slots;
}

template <class Item>
void print_rows(R r, const std::vector<Item>& items, const std::vector<Column<Item>>& columns,
                const char* layout) {
  for (const Item& item : items) {
    Slots slots;
    for (const Column<Item>& column : columns) {
      if (column.text.line == L::kRow)
        set_slot(slots, column.text.column, cell_text(column.value(r, item), column.text));
    }
    std::fputs(fill(layout, slots).c_str(), stdout);
  }
}

void print_gemm_table(R r) {
  std::printf("GEMMs of the step (batch 32), GFLOP/s    [op: N/T of A,B]\n");
  std::printf("%-10s %6s %5s %6s %2s %7s | %8s %8s %6s | %8s %8s %6s | %8s %8s %6s | %8s | %s\n",
              "gemm", "m", "n", "k", "op", "MFLOP", "rls 1t", "blas 1t", "ratio", "rls 2t",
              "blas 2t", "ratio", "rls cpu", "blas cpu", "ratio", "avx2 1t", "2t==1t");
  print_rows(r, r.gemm, gemm_columns(), "@ @ @ @ @ @ | @ @ @ | @ @ @ | @ @ @ | @ | @\n");
  std::printf("\n");
}

void print_conv_table(R r) {
  std::printf("Convolution kernels as the network calls them (im2col/col2im included)\n");
  std::printf("%-22s %7s | %8s %8s | %8s %8s | %7s | %s\n", "kernel", "MFLOP", "ms 1t", "GFLOP/s",
              "ms 2t", "GFLOP/s", "speedup", "2t==1t");
  print_rows(r, r.conv, conv_columns(), "@ @ | @ @ | @ @ | @ | @\n");
  std::printf("\n");
}

void print_step_heading(R) {
  std::printf("%-22s %8s %8s %8s | %8s %8s | %8s\n", "", "rls 1t", "rls 2t", "speedup", "torch 1t",
              "torch 2t", "rls/torch 1t");
}

void print_epoch_table(R r) {
  std::printf("%-24s %8s %8s | %13s %10s %7s %s\n", "case", "wall", "CPU", "epsilon", "grad steps",
              "Q' upd", "test");
  print_rows(r, r.epoch.cases, epoch_columns(), "@ @ @ | @ - @ @ @ @@\n");
}

void print_avx2_epochs(R r) {
  print_rows(r, r.epoch_avx2.cases, epoch_columns(), "@ @ @ s\n");
}

void print_determinism(R r) {
  std::printf("\nDeterminism (2 threads vs 1): ");
  if (r.step.checked) {
    std::printf("weights after %d steps %s (crc %08x/%08x off, %08x/%08x on)",
                r.step.determinism_steps, r.step.deterministic ? "identical" : "DIFFER",
                r.step.weights_crc[0][0], r.step.weights_crc[0][1], r.step.weights_crc[1][0],
                r.step.weights_crc[1][1]);
  } else {
    std::printf("steps not checked");
  }
  if (!r.gemm.empty() || !r.conv.empty()) {
    std::printf("; GEMM/conv outputs %s", gemm_threads_identical(r) ? "identical" : "DIFFER");
  }
  if (present(r.inference.ms[0])) {
    std::printf("; inference %s", r.inference.threads_identical ? "identical" : "DIFFERS");
  }
  if (r.epoch.checked) {
    std::printf("; 15x15 epoch %s", r.epoch.threads_identical ? "identical" : "DIFFERS");
  }
  if (r.epoch_avx2.checked) {
    std::printf("; 15x15 epoch on avx2+fma %s",
                r.epoch_avx2.threads_identical ? "identical" : "DIFFERS");
  }
  std::printf("\n");
}

void print_targets(R r) {
  std::printf("\nTargets\n");
  for (const Target& t : targets(r)) {
    std::printf("  %-54s %s  %-12s (CPU time: %s)\n", t.what,
                cell_text(as_number(t.value), at(L::kNone, 0, 8, 3)).c_str(),
                !t.measured() ? "not measured" : (t.met() ? "met" : "MISSED"),
                cell_text(as_number(t.value_cpu), at(L::kNone, 0, 0, 3)).c_str());
  }
}

bool always(R) {
  return true;
}
bool openblas_linked(R r) {
  return !r.openblas.empty();
}
bool torch_ran(R r) {
  return r.torch.ran;
}
bool has_gemms(R r) {
  return !r.gemm.empty();
}
bool has_convs(R r) {
  return !r.conv.empty();
}
bool has_epochs(R r) {
  return !r.epoch.cases.empty();
}
bool avx2_beside(R r) {
  return r.avx2_beside;
}
bool serve_ran(R r) {
  return r.serve.ran;
}

// One line of the text, or a table printed whole (print set instead of layout).
struct TextLayout {
  TextLine line;
  const char* label;   // printed as %-22s before the layout; null: none
  const char* layout;  // '@' marks each slot, in column order
  bool (*shown)(R) = always;
  void (*print)(R) = nullptr;
};

const TextLayout kLayout[] = {
    {L::kTitle, nullptr, "rlshape-bench: kernel path @, @, @ hardware threads\n"},
    {L::kKernelTable, nullptr, "kernel table @\n"},
    {L::kLoad, nullptr,
     "load average (1 min) @ at start, @ at end; medians of @ samples after @ warm-up\n"},
    {L::kOpenblas, nullptr, "OpenBLAS: @\n"},
    {L::kOpenblasCore, nullptr, "          core type @; OPENBLAS_CORETYPE/OPENBLAS_L2_SIZE @\n",
     openblas_linked},
    {L::kTorch, nullptr, "PyTorch:  @\n"},
    {L::kTorchSetup, nullptr,
     "          OPENBLAS_CORETYPE/L2_SIZE unset, OPENBLAS_NUM_THREADS=1, malloc never trims; 1t "
     "pinned to CPU @\n",
     torch_ran},
    {L::kNone, nullptr, "\n"},
    {L::kFmaPeak, nullptr, "FMA peak GFLOP/s  AVX2/vector 1t @  2t @  (1t CPU time @)\n"},
    {L::kFmaPeakAvx512, nullptr, "                  AVX-512     1t @  2t @  (1t CPU time @)\n\n"},
    {L::kNone, nullptr, nullptr, has_gemms, print_gemm_table},
    {L::kNone, nullptr, nullptr, has_convs, print_conv_table},
    {L::kStepHeading, nullptr, "Training step (batch 32, @ GFLOP of GEMMs), ms\n"},
    {L::kNone, nullptr, nullptr, always, print_step_heading},
    {L::kStepOff, "step, shaping off", "@ @ @ | @ @ | @\n"},
    {L::kStepOn, "step, shaping on", "@ @ @ | @ @ | @\n"},
    {L::kStepOffCpu, "step off, 1t CPU time", "@ @ @ | @ @ | @\n"},
    {L::kStepOnCpu, "step on, 1t CPU time", "@ @ @ | @ @ | @\n"},
    {L::kStepAvx2, "step off, avx2+fma 1t", "@ @ @   (CPU time @)\n"},
    {L::kStepCpuThroughput, "step off, 1t CPU time",
     "@ GFLOP/s, @ of the @ FMA peak over CPU time\n"},
    {L::kStepThroughput, "step throughput", "@ @  GFLOP/s; of FMA peak @ @\n"},
    {L::kTargetForward, "  Q'(s') forward", "@ @ @\n"},
    {L::kOnlineForward, "  Q(s) forward", "@ @ @\n"},
    {L::kBackward, "  Q backward", "@ @ @\n"},
    {L::kOptimiser, "  optimiser", "@ @ @\n"},
    {L::kInference, "inference, 1 frame", "@ @ @   (1t over CPU time @)\n"},
    {L::kFileF32, "  rlsw f32 file (1t)", "@ @ @   (CPU time @)\n"},
    {L::kFileInt8, "  rlsw int8 file (1t)", "@ @ @   (CPU time @)\n"},
    {L::kEpochHeading, nullptr,
     "\nOne epoch of the real loop (@ steps, shaping on, after @ warm-up epochs), s\n", has_epochs},
    {L::kNone, nullptr, nullptr, has_epochs, print_epoch_table},
    {L::kAvx2Heading, nullptr, "\nThe same on the avx2+fma path (this run, beside @)\n",
     avx2_beside},
    {L::kAvx2Inference, "inference, 1 frame", "@ @ @   (1t over CPU time @)\n", avx2_beside},
    {L::kAvx2FileF32, "  rlsw f32 file (1t)", "@\n", avx2_beside},
    {L::kAvx2FileInt8, "  rlsw int8 file (1t)", "@\n", avx2_beside},
    {L::kNone, nullptr, nullptr, avx2_beside, print_avx2_epochs},
    {L::kServe, nullptr,
     "\nThe 15x15 grid through rlshape-sim serve: @ environment steps/s (in-process @/s), @\n",
     serve_ran},
    {L::kNone, nullptr, nullptr, always, print_determinism},
    {L::kNone, nullptr, nullptr, always, print_targets},
};

}  // namespace

void print_report(const BenchReport& r) {
  for (const TextLayout& line : kLayout) {
    if (!line.shown(r)) continue;
    if (line.print != nullptr) {
      line.print(r);
      continue;
    }
    if (line.label != nullptr) std::printf("%-22s ", line.label);
    std::fputs(fill(line.layout, line_slots(r, line.line)).c_str(), stdout);
  }
}

}  // namespace rls::tools::bench
