// Another program's task over docs/PROTOCOL.md (`--task external --env-cmd "PROGRAM ARGS"`): its
// environment is env/external_environment.h, its flags and recorder tools/common/external_task.h.
#include <memory>
#include <string>

#include "runtime/crc32.h"
#include "runtime/host/demo_folder.h"
#include "tools/common/files.h"
#include "tools/common/task.h"
#include "tools/common/tasks/builtin_tasks.h"

namespace rls::tools {
namespace {

// A Status from the program, its message led by the program's name.
Status named(const ExternalChoice& choice, const Status& status) {
  if (status.ok()) return status;
  return Status::Error(status.code(), "%s: %s", short_program_label(choice).c_str(),
                       status.message());
}

}  // namespace

Status ExternalTaskModel::create(const TaskChoice& choice) {
  choice_ = choice.external;
  return Status::Ok();  // the program starts in bind()
}

Status ExternalTaskModel::bind(Arena& arena) {
  RLS_RETURN_IF_ERROR(external_.bind(choice_.hello, arena));
  argv_.clear();
  for (std::string& arg : choice_.argv)
    argv_.push_back(arg.data());
  argv_.push_back(nullptr);
  return named(choice_, external_.start(argv_.data(), choice_.timeout_ms));
}

Status ExternalTaskModel::place_state(int32_t) {
  return Status::Error(StatusCode::kUnimplemented,
                       "task: an external program cannot be put in a chosen state");
}

int ExternalTaskModel::teacher_action() {
  int action = -1;
  // A failure is kept in fault(); the caller sees -1, as at the goal.
  static_cast<void>(external_.teacher_action(&action));
  return action;
}

Status ExternalTaskModel::record(int32_t episodes, uint8_t* frames, int32_t* actions,
                                 uint8_t* episode_starts, int32_t capacity, int32_t* count) {
  // Its episodes may differ in length: the recorder marks each start itself.
  return named(choice_, record_external_demonstrations(external_, episodes, frames, actions,
                                                       episode_starts, capacity, count));
}

Status ExternalTaskModel::fault() const {
  return named(choice_, external_.fault());
}

namespace {

std::vector<FlagSpec> external_flags() {
  return {
      {"env-cmd", "\"PROGRAM ARGS\"",
       "--task external: the simulator to start, no shell: split at spaces, 'single quotes' "
       "keep spaces (docs/PROTOCOL.md)"},
      {"env-timeout", "S", "--task external: seconds one reply may take (default 10)"},
      {"env-hello", "TEXT", "the hello the program must give (a run's args record it)"},
  };
}

bool read_external(const Flags& flags, TaskChoice* choice) {
  for (const char* flag : {"grid", "map", "map-crc32", "views-crc32", "wall-tags"}) {
    if (flags.has(flag)) return flags.error(flag, "is not for --task external (the program's)");
  }
  return read_external_choice(flags, &choice->external);
}

std::unique_ptr<TaskModel> make_external() {
  return std::make_unique<ExternalTaskModel>();
}

std::string external_description(const TaskChoice& choice) {
  return "external '" + choice.external.command + "' (" +
         std::to_string(choice.external.hello.actions) + " actions)";
}

TaskArguments external_arguments(const TaskChoice& choice) {
  return {{"env-hello", hello_text(choice.external.hello)}};
}

// A program by its command and what it says of itself: rlshape cannot see its content.
std::string external_identity(const TaskChoice& choice) {
  return " task=external env=" + choice.external.command +
         " hello=" + hello_text(choice.external.hello);
}

std::string external_summary(const TaskChoice& choice, bool episode_restarted) {
  const external::Hello& hello = choice.external.hello;
  const bool saves = hello.can_save_state() && hello.state_bytes <= sizeof(int64_t);
  return std::string("  \"task\": \"external\",\n") + "  \"env_cmd\": \"" +
         json_escape(choice.external.command) + "\",\n" + "  \"env_hello\": \"" +
         hello_text(hello) + "\",\n" + "  \"env_saves_state\": " + (saves ? "true" : "false") +
         ",\n" + "  \"episode_restarted_on_resume\": " + (episode_restarted ? "true" : "false") +
         ",\n";
}

// What rlshape knows of the program: its name (no directory, so no machine's path goes into a
// shipped file) and the hello the run recorded. No map and no map CRC: it has none.
TaskArguments external_metadata(const TaskChoice& choice) {
  const std::string& program =
      choice.external.argv.empty() ? choice.external.command : choice.external.argv[0];
  const size_t slash = program.rfind('/');
  return {{"task", "external"},
          {"env_program", slash == std::string::npos ? program : program.substr(slash + 1)},
          {"env_hello", hello_text(choice.external.hello)}};
}

std::string external_where(const TaskChoice& choice) {
  return "the " + task_description(choice);
}

// Every run starts the program itself (its hello is recorded by each run's args); the program
// stands for the map, its command's CRC32 for the map's.
TaskRunNames external_experiment(const TaskChoice& choice) {
  const std::string& command = choice.external.command;
  return {{"--task", "external", "--env-cmd", command, "--env-timeout",
           std::to_string(choice.external.timeout_ms / 1000.0)},
          "external",
          command,
          crc32_text(rls::crc32(command.data(), command.size())).text};
}

Status external_route_length(const TaskChoice& choice, int32_t* length) {
  if (!choice.external.hello.has_teacher()) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "%s has no teacher (its hello says so): P needs demonstrations, give "
                         "--demos FOLDER (frames.npy, actions.npy) or --shaping off",
                         short_program_label(choice.external).c_str());
  }
  *length = static_cast<int32_t>(choice.external.hello.teacher_steps);
  return Status::Ok();
}

// Its hello may say it has none: there is nothing to record then.
std::string external_no_teacher(const TaskChoice& choice) {
  if (choice.external.hello.has_teacher()) return "";
  return program_label(choice.external) + " has no teacher (its hello says so)";
}

}  // namespace

const TaskDescriptor kExternalTask = {
    "external",
    0,
    external_flags,
    read_external,
    make_external,
    external_description,
    external_arguments,
    external_identity,
    external_summary,
    external_metadata,
    external_where,
    task_description,
    "cell",
    external_experiment,
    external_route_length,
    false,    // states_can_be_chosen
    true,     // single_environment
    nullptr,  // picture: its frames are the program's
    external_no_teacher,
};

}  // namespace rls::tools
