// The report as JSON: every keyed field of report_fields() in its order (see BENCHMARKS.md).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "tools/bench/json_writer.h"
#include "tools/bench/report.h"
#include "tools/bench/report_fields.h"

namespace rls::tools::bench {

void write_json_value(Json& j, const Value& value) {
  switch (value.type) {
    case Value::Type::kNumber:
      j.number(value.number);
      break;
    case Value::Type::kInteger:
      j.integer(value.integer);
      break;
    case Value::Type::kText:
      j.string(value.text);
      break;
    case Value::Type::kFlag:
      j.boolean(value.flag);
      break;
    case Value::Type::kNull:
      j.null();
      break;
  }
}

namespace {

// Keeps the nested objects a dotted key names open while consecutive keys share them, so the
// table lists "step_breakdown_ms.1t.backward" flat and the JSON still nests it.
class NestedKeys {
 public:
  explicit NestedKeys(Json& j) : j_(j) {}
  ~NestedKeys() { close_to(0); }
  // Opens the objects `dotted` lies in and writes its last part as the key.
  void key(const std::string& dotted) {
    std::vector<std::string> parts;
    for (size_t start = 0;;) {
      const size_t dot = dotted.find('.', start);
      parts.push_back(dotted.substr(start, dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    size_t shared = 0;
    while (shared < open_.size() && shared + 1 < parts.size() && open_[shared] == parts[shared])
      ++shared;
    close_to(shared);
    for (size_t i = shared; i + 1 < parts.size(); ++i) {
      j_.key(parts[i].c_str());
      j_.open('{');
      open_.push_back(parts[i]);
    }
    j_.key(parts.back().c_str());
  }

 private:
  void close_to(size_t depth) {
    while (open_.size() > depth) {
      j_.close('}');
      open_.pop_back();
    }
  }
  Json& j_;
  std::vector<std::string> open_;
};

void write_fields(const BenchReport& r, Json& j) {
  j.open('{');
  {
    NestedKeys keys(j);
    for (const Field& field : report_fields()) {
      if (field.key == nullptr) continue;
      keys.key(field.key);
      if (field.write_json != nullptr) {
        field.write_json(r, j);
      } else {
        write_json_value(j, field.value(r));
      }
    }
  }
  j.close('}');
}

struct CloseFile {
  void operator()(std::FILE* file) const { std::fclose(file); }
};

}  // namespace

bool write_json(const BenchReport& r, const std::string& path) {
  std::unique_ptr<std::FILE, CloseFile> out(std::fopen(path.c_str(), "w"));
  if (out == nullptr) {
    std::fprintf(stderr, "rlshape-bench: cannot write %s\n", path.c_str());
    return false;
  }
  Json j(out.get());
  write_fields(r, j);
  std::fputc('\n', out.get());
  // Closed here, not by the deleter: a failed close is a failed write.
  const bool ok = std::fclose(out.release()) == 0;
  if (!ok) std::fprintf(stderr, "rlshape-bench: error writing %s\n", path.c_str());
  return ok;
}

}  // namespace rls::tools::bench
