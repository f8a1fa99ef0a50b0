#include "tools/common/external_task.h"

#include <cmath>

namespace rls::tools {

bool split_command(const std::string& text, std::vector<std::string>* args, std::string* error) {
  args->clear();
  std::string current;
  bool in_argument = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n' || c == '\r') {
      *error = "has a line break; give the program and its arguments on one line";
      return false;
    }
    if (c == ' ' || c == '\t') {
      if (in_argument) args->push_back(current);
      current.clear();
      in_argument = false;
      continue;
    }
    in_argument = true;
    if (c != '\'') {
      current += c;
      continue;
    }
    const size_t close = text.find('\'', i + 1);
    if (close == std::string::npos) {
      *error = "has a quote ' at character " + std::to_string(i + 1) + " that is never closed";
      return false;
    }
    current.append(text, i + 1, close - i - 1);
    i = close;
  }
  if (in_argument) args->push_back(current);
  if (args->empty() || (*args)[0].empty()) {
    *error = "names no program";
    return false;
  }
  return true;
}

std::string hello_text(const external::Hello& h) {
  return "actions=" + std::to_string(h.actions) + ",states=" + std::to_string(h.states) +
         ",flags=" + std::to_string(h.flags) + ",state-bytes=" + std::to_string(h.state_bytes) +
         ",teacher-steps=" + std::to_string(h.teacher_steps);
}

std::string program_label(const ExternalChoice& choice) {
  return "external program '" + (choice.argv.empty() ? choice.command : choice.argv[0]) + "'";
}

std::string short_program_label(const ExternalChoice& choice) {
  const std::string program = choice.argv.empty() ? choice.command : choice.argv[0];
  const size_t slash = program.rfind('/');
  return "external program '" + (slash == std::string::npos ? program : program.substr(slash + 1)) +
         "'";
}

bool read_external_choice(const Flags& flags, ExternalChoice* choice) {
  ExternalChoice& c = *choice;
  if (!flags.has("env-cmd")) {
    return flags.error("task", "external needs --env-cmd \"PROGRAM ARGS\" (docs/PROTOCOL.md)");
  }
  c.command = flags.text("env-cmd", "");
  std::string error;
  if (!split_command(c.command, &c.argv, &error)) {
    return flags.error("env-cmd", "'" + c.command + "' " + error);
  }
  double seconds = 0;
  if (!flags.real("env-timeout", 0.001, 3600.0, kDefaultEnvTimeoutSeconds, &seconds)) return false;
  c.timeout_ms = static_cast<int>(std::lround(seconds * 1000.0));
  std::vector<char*> argv;
  for (std::string& arg : c.argv)
    argv.push_back(arg.data());
  argv.push_back(nullptr);
  const Status status = ExternalEnvironment::probe(argv.data(), c.timeout_ms, &c.hello);
  if (!status.ok()) return flags.error("env-cmd", program_label(c) + ": " + status.message());
  if (flags.has("env-hello") && flags.text("env-hello", "") != hello_text(c.hello)) {
    return flags.error("env-cmd", program_label(c) + ": its hello now says " + hello_text(c.hello) +
                                      ", the run was made with " + flags.text("env-hello", ""));
  }
  return true;
}

Status record_external_demonstrations(ExternalEnvironment& env, int32_t episodes, uint8_t* frames,
                                      int32_t* actions, uint8_t* episode_starts, int32_t capacity,
                                      int32_t* count) {
  *count = 0;
  const int64_t limit = env.hello().teacher_steps;
  if (int64_t{episodes} * limit > capacity) {
    return Status::Error(StatusCode::kOutOfMemory,
                         "demonstrations: %d episodes of up to %lld steps, capacity %d", episodes,
                         static_cast<long long>(limit), capacity);
  }
  int32_t written = 0;
  for (int32_t episode = 0; episode < episodes; ++episode) {
    env.reset();
    bool terminal = false;
    for (int64_t step = 0; step < limit && !terminal; ++step) {
      int action = -1;
      RLS_RETURN_IF_ERROR(env.teacher_action(&action));
      if (action < 0) {
        return Status::Error(StatusCode::kFailedPrecondition,
                             "its teacher has no action at step %lld of episode %d, before a "
                             "terminal step",
                             static_cast<long long>(step), episode + 1);
      }
      env.observe(frames + static_cast<int64_t>(written) * kFrameBytes);
      if (episode_starts != nullptr) episode_starts[written] = step == 0 ? 1 : 0;
      actions[written++] = action;
      terminal = env.step(action).terminal;
      RLS_RETURN_IF_ERROR(env.fault());
    }
    if (!terminal) {
      return Status::Error(StatusCode::kFailedPrecondition,
                           "its teacher did not end episode %d within the %lld steps its hello "
                           "announces",
                           episode + 1, static_cast<long long>(limit));
    }
  }
  env.reset();
  RLS_RETURN_IF_ERROR(env.fault());
  *count = written;
  return Status::Ok();
}

}  // namespace rls::tools
