// A tiny streaming JSON writer for the bench's report: commas and nesting only, numbers as %.6g,
// NaN as null.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "tools/bench/bench_util.h"

namespace rls::tools::bench {

class Json {
 public:
  explicit Json(std::FILE* out) : out_(out) {}
  void open(char bracket) {
    comma();
    std::fputc(bracket, out_);
    first_.push_back(true);
  }
  void close(char bracket) {
    first_.pop_back();
    std::fputc(bracket, out_);
  }
  Json& key(const char* name) {
    comma();
    string_value(name);
    std::fputs(": ", out_);
    pending_value_ = true;
    return *this;
  }
  void number(double value) {
    comma();
    if (present(value)) {
      std::fprintf(out_, "%.6g", value);
    } else {
      std::fputs("null", out_);
    }
  }
  void integer(long long value) {
    comma();
    std::fprintf(out_, "%lld", value);
  }
  void boolean(bool value) {
    comma();
    std::fputs(value ? "true" : "false", out_);
  }
  void null() {
    comma();
    std::fputs("null", out_);
  }
  void string(const std::string& value) {
    comma();
    string_value(value.c_str());
  }

 private:
  void comma() {
    if (pending_value_) {
      pending_value_ = false;
      return;
    }
    if (!first_.empty()) {
      if (!first_.back()) std::fputs(", ", out_);
      first_.back() = false;
    }
  }
  void string_value(const char* s) {
    std::fputc('"', out_);
    for (; *s != '\0'; ++s) {
      const unsigned char c = static_cast<unsigned char>(*s);
      if (c == '"' || c == '\\') {
        std::fputc('\\', out_);
        std::fputc(c, out_);
      } else if (c < 0x20) {
        std::fprintf(out_, "\\u%04x", c);
      } else {
        std::fputc(c, out_);
      }
    }
    std::fputc('"', out_);
  }
  std::FILE* out_;
  std::vector<bool> first_;
  bool pending_value_ = false;
};

}  // namespace rls::tools::bench
