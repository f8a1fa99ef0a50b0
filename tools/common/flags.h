// A small command-line parser for the tools' commands (rlshape-sim's subcommands, rlshape-export,
// rlshape-bench): --name value or --name=value, and bare --name for switches. Every error is one
// line naming the flag and what is allowed; the caller exits 2 on it.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace rls::tools {

struct FlagSpec {
  const char* name;   // without the dashes
  const char* value;  // placeholder shown in --help ("N", "on|off"); null for a switch
  const char* help;
};

class Flags {
 public:
  Flags(std::string command, std::vector<FlagSpec> specs)
      : command_(std::move(command)), specs_(std::move(specs)) {}

  // False (after printing the error) on an unknown flag, a missing value or a positional argument.
  // "--help" sets help_requested().
  bool parse(int argc, char** argv);
  bool help_requested() const { return help_; }
  void print_help(std::FILE* out, const char* usage, const char* description) const;

  bool has(const std::string& name) const { return values_.count(name) != 0; }
  std::string text(const std::string& name, const std::string& fallback) const;
  // Typed values with their allowed range; false after printing "<command>: --name ...".
  bool integer(const std::string& name, int64_t low, int64_t high, int64_t fallback,
               int64_t* out) const;
  bool real(const std::string& name, double low, double high, double fallback, double* out) const;
  bool choice(const std::string& name, const std::vector<std::string>& allowed,
              const std::string& fallback, std::string* out) const;
  // on|off (also true/false, 1/0).
  bool on_off(const std::string& name, bool fallback, bool* out) const;

  // Reports a bad value of a flag in the standard one-line form; always returns false.
  bool error(const std::string& name, const std::string& message) const;
  const std::string& command() const { return command_; }
  // Where the errors go (stderr by default); null silences them, e.g. for another run's file.
  void set_error_stream(std::FILE* stream) { errors_ = stream; }
  // The flags as given, in order, for saving a run's arguments.
  const std::vector<std::pair<std::string, std::string>>& given() const { return order_; }

 private:
  const FlagSpec* find(const std::string& name) const;

  std::string command_;
  std::vector<FlagSpec> specs_;
  std::map<std::string, std::string> values_;
  std::vector<std::pair<std::string, std::string>> order_;
  bool help_ = false;
  std::FILE* errors_ = stderr;
};

}  // namespace rls::tools
