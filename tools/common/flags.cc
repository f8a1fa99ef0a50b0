#include "tools/common/flags.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace rls::tools {

const FlagSpec* Flags::find(const std::string& name) const {
  for (const FlagSpec& spec : specs_) {
    if (name == spec.name) return &spec;
  }
  return nullptr;
}

bool Flags::parse(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      help_ = true;
      continue;
    }
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) {
      if (errors_ != nullptr)
        std::fprintf(errors_, "%s: unexpected argument '%s' (flags start with --)\n",
                     command_.c_str(), arg.c_str());
      return false;
    }
    std::string name = arg.substr(2);
    std::string value;
    bool inline_value = false;
    const size_t equals = name.find('=');
    if (equals != std::string::npos) {
      value = name.substr(equals + 1);
      name = name.substr(0, equals);
      inline_value = true;
    }
    const FlagSpec* spec = find(name);
    if (spec == nullptr) {
      if (errors_ != nullptr)
        std::fprintf(errors_, "%s: unknown flag --%s (see %s --help)\n", command_.c_str(),
                     name.c_str(), command_.c_str());
      return false;
    }
    if (spec->value == nullptr) {
      if (inline_value) {
        if (errors_ != nullptr)
          std::fprintf(errors_, "%s: --%s takes no value\n", command_.c_str(), name.c_str());
        return false;
      }
      value = "1";
    } else if (!inline_value) {
      if (i + 1 >= argc) {
        if (errors_ != nullptr)
          std::fprintf(errors_, "%s: --%s needs a value (%s)\n", command_.c_str(), name.c_str(),
                       spec->value);
        return false;
      }
      value = argv[++i];
    }
    if (values_.count(name) != 0) {
      if (errors_ != nullptr)
        std::fprintf(errors_, "%s: --%s given twice\n", command_.c_str(), name.c_str());
      return false;
    }
    values_[name] = value;
    order_.emplace_back(name, value);
  }
  return true;
}

void Flags::print_help(std::FILE* out, const char* usage, const char* description) const {
  std::fprintf(out, "usage: %s\n\n%s\n\noptions:\n", usage, description);
  for (const FlagSpec& spec : specs_) {
    std::string left = std::string("--") + spec.name;
    if (spec.value != nullptr) left += std::string(" ") + spec.value;
    std::fprintf(out, "  %-30s %s\n", left.c_str(), spec.help);
  }
  std::fprintf(out, "  %-30s %s\n", "--help", "print this help");
}

std::string Flags::text(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

bool Flags::error(const std::string& name, const std::string& message) const {
  if (errors_ != nullptr)
    std::fprintf(errors_, "%s: --%s %s\n", command_.c_str(), name.c_str(), message.c_str());
  return false;
}

bool Flags::integer(const std::string& name, int64_t low, int64_t high, int64_t fallback,
                    int64_t* out) const {
  auto it = values_.find(name);
  if (it == values_.end()) {
    *out = fallback;
    return true;
  }
  const std::string& text = it->second;
  errno = 0;
  char* end = nullptr;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE) {
    return error(name, "'" + text + "' is not an integer (allowed " + std::to_string(low) + ".." +
                           std::to_string(high) + ")");
  }
  if (value < low || value > high) {
    return error(name, text + " is outside " + std::to_string(low) + ".." + std::to_string(high));
  }
  *out = value;
  return true;
}

bool Flags::real(const std::string& name, double low, double high, double fallback,
                 double* out) const {
  auto it = values_.find(name);
  if (it == values_.end()) {
    *out = fallback;
    return true;
  }
  const std::string& text = it->second;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  char range[96];
  std::snprintf(range, sizeof(range), "%g..%g", low, high);
  if (text.empty() || *end != '\0' || !std::isfinite(value)) {
    return error(name, "'" + text + "' is not a number (allowed " + range + ")");
  }
  if (value < low || value > high) return error(name, text + " is outside " + range);
  *out = value;
  return true;
}

bool Flags::choice(const std::string& name, const std::vector<std::string>& allowed,
                   const std::string& fallback, std::string* out) const {
  auto it = values_.find(name);
  if (it == values_.end()) {
    *out = fallback;
    return true;
  }
  for (const std::string& option : allowed) {
    if (it->second == option) {
      *out = option;
      return true;
    }
  }
  std::string list;
  for (const std::string& option : allowed)
    list += (list.empty() ? "" : "|") + option;
  return error(name, "'" + it->second + "' is not one of " + list);
}

bool Flags::on_off(const std::string& name, bool fallback, bool* out) const {
  auto it = values_.find(name);
  if (it == values_.end()) {
    *out = fallback;
    return true;
  }
  const std::string& v = it->second;
  if (v == "on" || v == "true" || v == "1") {
    *out = true;
    return true;
  }
  if (v == "off" || v == "false" || v == "0") {
    *out = false;
    return true;
  }
  return error(name, "'" + v + "' is not on|off");
}

}  // namespace rls::tools
