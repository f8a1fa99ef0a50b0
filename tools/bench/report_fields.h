// The one table both reports are drawn from: every value of a run with its JSON key, how it is
// had from the BenchReport and where the text report shows it (line, column, width, precision).
// The JSON writes the table in its order; the text report fills each line's slots from it. A
// figure added here appears in both, and a key or a format is changed in one place.
#pragma once

#include <string>
#include <vector>

#include "tools/bench/json_writer.h"
#include "tools/bench/report.h"

namespace rls::tools::bench {

// One value as both reports need it: a JSON number, integer, string, true/false or null.
struct Value {
  enum class Type { kNumber, kInteger, kText, kFlag, kNull };
  Type type = Type::kNull;
  double number = kMissing;
  long long integer = 0;
  bool flag = false;
  std::string text;
};
Value as_number(double value);
Value as_integer(long long value);
Value as_text(std::string value);
Value as_flag(bool value);
Value as_null();
Value flag_if(bool known, bool value);  // null when not known

// The text report's lines that show values, in the order report.cc prints them.
enum class TextLine {
  kNone,  // the JSON only
  kTitle,
  kKernelTable,
  kLoad,
  kOpenblas,
  kOpenblasCore,
  kTorch,
  kTorchSetup,
  kFmaPeak,
  kFmaPeakAvx512,
  kStepHeading,
  kStepOff,
  kStepOn,
  kStepOffCpu,
  kStepOnCpu,
  kStepAvx2,
  kStepCpuThroughput,
  kStepThroughput,
  kTargetForward,
  kOnlineForward,
  kBackward,
  kOptimiser,
  kInference,
  kFileF32,
  kFileInt8,
  kEpochHeading,
  kAvx2Heading,
  kAvx2Inference,
  kAvx2FileF32,
  kAvx2FileInt8,
  kServe,
  kRow,  // a column of a table's row (the cases: GEMMs, convolutions, epochs)
};

// Where the text shows a value: slot `column` of `line`. A number prints as %*.*f (n.a. when
// missing), an integer as %*lld, text as %*s (a negative width aligns left), a flag as yes or no.
struct Cell {
  TextLine line = TextLine::kNone;
  int column = -1;
  int width = 0;
  int precision = 0;
  const char* yes = nullptr;
  const char* no = nullptr;
};
inline Cell at(TextLine line, int column, int width = 0, int precision = 0) {
  return {line, column, width, precision, nullptr, nullptr};
}
inline Cell flag_at(TextLine line, int column, const char* yes, const char* no) {
  return {line, column, 0, 0, yes, no};
}
inline Cell row_at(int column, int width = 0, int precision = 0) {
  return at(TextLine::kRow, column, width, precision);
}
constexpr Cell kJsonOnly{};
std::string cell_text(const Value& value, const Cell& cell);

struct Field {
  // The JSON key; dots name nested objects ("step_breakdown_ms.1t.backward"). Null: the text
  // report only (a ratio shown beside its parts, a description of what the JSON leaves null).
  const char* key;
  Value (*value)(const BenchReport&);
  Cell text;
  // Set for a key whose JSON value is an array or object of its own (the cases, the targets).
  void (*write_json)(const BenchReport&, Json&) = nullptr;
};
const std::vector<Field>& report_fields();

// A column of one of the report's tables of cases: the JSON key in each case's object and the
// slot in the text row (TextLine::kRow).
template <class Item>
struct Column {
  const char* key;
  Value (*value)(const BenchReport&, const Item&);
  Cell text;
};
const std::vector<Column<GemmResult>>& gemm_columns();
const std::vector<Column<ConvResult>>& conv_columns();
const std::vector<Column<EpochCase>>& epoch_columns();

void write_json_value(Json& j, const Value& value);

// The cases as a JSON array of objects, one key per column.
template <class Item>
void write_json_rows(const BenchReport& r, const std::vector<Item>& items,
                     const std::vector<Column<Item>>& columns, Json& j) {
  j.open('[');
  for (const Item& item : items) {
    j.open('{');
    for (const Column<Item>& column : columns) {
      if (column.key == nullptr) continue;
      j.key(column.key);
      write_json_value(j, column.value(r, item));
    }
    j.close('}');
  }
  j.close(']');
}

}  // namespace rls::tools::bench
