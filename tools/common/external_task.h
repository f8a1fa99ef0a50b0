// `--task external --env-cmd "PROGRAM ARGS" [--env-timeout S]`: a task simulated by another
// program over the protocol of docs/PROTOCOL.md. This file holds what the command line needs of
// it: the command split into arguments (no shell), the time-out, the program's hello (asked once
// while the flags are read, so that a command can plan before it starts the program for the run),
// and the teacher's episodes recorded through the protocol. Host code (before startup, except
// record_external_demonstrations, which allocates nothing).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "env/external_environment.h"
#include "env/external_protocol.h"
#include "runtime/status.h"
#include "tools/common/flags.h"

namespace rls::tools {

// --env-timeout's default, in seconds: how long one reply may take (hello included).
constexpr double kDefaultEnvTimeoutSeconds = 10.0;

struct ExternalChoice {
  std::string command;            // --env-cmd as given
  std::vector<std::string> argv;  // split by split_command
  int timeout_ms = static_cast<int>(kDefaultEnvTimeoutSeconds * 1000);
  external::Hello hello;  // what the program said when asked
};

// Splits --env-cmd as docs/PROTOCOL.md states: arguments separated by spaces or tabs; a part in
// single quotes is taken as it stands (spaces included, no escapes), and may join other characters
// of its argument ("--name='a b'"). False with *error naming the problem (empty, an unmatched
// quote, a newline).
bool split_command(const std::string& text, std::vector<std::string>* args, std::string* error);

// "actions=4,states=25,flags=3,state-bytes=8,teacher-steps=7": the hello as a run's args record
// it (--env-hello), so that --resume refuses a program whose hello has changed.
std::string hello_text(const external::Hello& hello);

// "external program 'PROGRAM'": how every message names the program.
std::string program_label(const ExternalChoice& choice);
// The same with the program's file name only, for messages that travel in a Status (at most
// Status::kMessageCapacity bytes: a long path would cut off what went wrong).
std::string short_program_label(const ExternalChoice& choice);

// --env-cmd, --env-timeout and, on a resumed run, --env-hello: the command split, the program
// asked its hello. False after one line naming the flag, the program and the problem.
bool read_external_choice(const Flags& flags, ExternalChoice* choice);

// `episodes` episodes of the program's teacher from its start: at each step the teacher's action
// and the frame it was taken in, until a terminal step (or the hello's teacher_steps, which is an
// error: the teacher missed). episode_starts (optional) gets 1 at each episode's first pair. The
// environment is left reset.
Status record_external_demonstrations(ExternalEnvironment& env, int32_t episodes, uint8_t* frames,
                                      int32_t* actions, uint8_t* episode_starts, int32_t capacity,
                                      int32_t* count);

}  // namespace rls::tools
