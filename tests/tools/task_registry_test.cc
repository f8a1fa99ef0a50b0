// The task registry: the built-in tasks' list and flags as the commands show them, and a task added
// the way docs/DESIGN.md "Adding a task" shows (corridor_task.cc, one register_task line) going
// through the paths the commands take: --task parsing, the run's texts, the memory plan and bind,
// the shared recorder, P and DQN training, a greedy test, and the int8 calibration's states, with
// no heap allocation after startup.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "models/agent.h"
#include "models/protocol.h"
#include "runtime/heap_guard.h"
#include "tools/common/task.h"
#include "tools/common/task_calibration.h"
#include "tools/common/task_registry.h"

namespace rls::sim {

extern const TaskDescriptor kCorridorTask;  // tests/tools/corridor_task.cc

namespace {

struct Free {
  void operator()(uint8_t* p) const { std::free(p); }
};

bool parse(const std::vector<std::string>& args, TaskChoice* choice) {
  Flags flags("test", task_flag_specs());
  std::vector<std::string> storage = args;
  storage.insert(storage.begin(), "test");
  std::vector<char*> argv;
  for (std::string& arg : storage)
    argv.push_back(arg.data());
  return flags.parse(static_cast<int>(argv.size()), argv.data()) && read_task_choice(flags, choice);
}

TEST(TaskRegistry, ListsTheBuiltInTasksAndTheirFlagsInOrder) {
  ASSERT_GE(task_list().size(), 4u);
  EXPECT_EQ(task_list()[0], &kGridTask);
  EXPECT_EQ(task_list()[3], &kExternalTask);
  EXPECT_EQ(find_task("maze"), &kMazeTask);
  EXPECT_EQ(find_task("nosuch"), nullptr);
  std::string names;
  for (const FlagSpec& spec : task_flag_specs())
    names += std::string(spec.name) + " ";
  EXPECT_EQ(names.rfind("task grid map wall-tags map-crc32 views-crc32 env-cmd env-timeout "
                        "env-hello ",
                        0),
            0u)
      << names;
  TaskChoice choice;
  ASSERT_TRUE(parse({"--task", "first-person", "--map", "example"}, &choice));
  EXPECT_EQ(choice.kind, TaskKind::kFirstPerson);
  EXPECT_EQ(task_description(choice), "first-person example (5x5)");
}

// The external task's descriptor says what the commands refuse or do otherwise for it, and its
// exported metadata names the program and its hello, not a map it does not have.
TEST(TaskRegistry, TheExternalTaskDescribesItsLimitsAndNamesItsProgram) {
  const TaskDescriptor* external = find_task("external");
  ASSERT_NE(external, nullptr);
  EXPECT_FALSE(external->states_can_be_chosen);
  EXPECT_TRUE(external->single_environment);
  for (const char* name : {"grid", "maze", "first-person"}) {
    EXPECT_TRUE(find_task(name)->states_can_be_chosen) << name;
    EXPECT_FALSE(find_task(name)->single_environment) << name;
  }
  TaskChoice choice;
  choice.task = external;
  choice.external.command = "/opt/sims/corridor.py 8";
  choice.external.argv = {"/opt/sims/corridor.py", "8"};
  choice.external.hello.actions = 2;
  choice.external.hello.states = 8;
  const TaskArguments metadata = external->metadata(choice);
  ASSERT_EQ(metadata.size(), 3u);
  EXPECT_EQ(metadata[0], (std::pair<std::string, std::string>("task", "external")));
  EXPECT_EQ(metadata[1], (std::pair<std::string, std::string>("env_program", "corridor.py")));
  EXPECT_EQ(metadata[2].first, "env_hello");
  EXPECT_EQ(metadata[2].second, hello_text(choice.external.hello));
  EXPECT_EQ(metadata[2].second.rfind("actions=2,states=8,", 0), 0u) << metadata[2].second;
}

TEST(TaskRegistry, AnAddedTaskTrainsRecordsAndEvaluatesThroughTheCommandsPaths) {
  register_task(&kCorridorTask);  // the one line
  EXPECT_EQ(task_choices(), "grid|maze|first-person|external|corridor");
  // Its states can be chosen (the descriptor's default): eval, aliasing and serve list it.
  EXPECT_EQ(chosen_state_task_choices(), "grid|maze|first-person|corridor");
  EXPECT_TRUE(kCorridorTask.states_can_be_chosen);
  EXPECT_FALSE(kCorridorTask.single_environment);
  TaskChoice choice;
  ASSERT_TRUE(parse({"--task", "corridor", "--corridor", "6"}, &choice));
  EXPECT_EQ(choice.kind, TaskKind::kOther);
  EXPECT_EQ(task_description(choice), "corridor 6");
  EXPECT_EQ(choice.task->identity(choice), " task=corridor 6");
  EXPECT_FALSE(parse({"--task", "corridor", "--corridor", "13"}, &choice));
  ASSERT_TRUE(parse({"--task", "corridor", "--corridor", "6"}, &choice));
  int32_t route = 0;
  ASSERT_TRUE(teacher_route_length(choice, &route).ok());
  EXPECT_EQ(route, 5);

  // int8 calibration's states: every cell, each its own frame.
  std::vector<uint8_t> states;
  int count = 0, total = 0;
  ASSERT_TRUE(exporter::render_task_states(choice, 0, &states, &count, &total).ok());
  EXPECT_EQ(count, 6);
  EXPECT_EQ(total, 6);

  // One plan for the agent and the task, as train's.
  constexpr int32_t kEpisodes = 3;
  auto task = std::make_unique<Task>();
  ASSERT_TRUE(task->create(choice).ok());
  models::AgentConfig config;
  config.actions = task->action_count();
  config.replay.capacity = 5000;
  config.replay.frame_capacity = task->state_count();
  config.replay_start = 64;
  config.epsilon_decay_steps = 1000;
  config.max_demonstrations = kEpisodes * route;
  Plan plan;
  models::Agent::plan(config, plan);
  task->plan(plan);
  ASSERT_TRUE(plan.status().ok()) << plan.status().message();
  std::unique_ptr<uint8_t, Free> region(
      static_cast<uint8_t*>(std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64)));
  Arena arena(region.get(), plan.total_bytes());
  auto agent = std::make_unique<models::Agent>();
  ASSERT_TRUE(agent->bind(config, arena).ok());
  ASSERT_TRUE(task->bind(arena).ok());
  std::vector<uint8_t> starts(static_cast<size_t>(config.max_demonstrations));

  const uint64_t before = heap_guard::allocation_count();
  int32_t pairs = 0;
  Status status = task->collect_demonstrations(kEpisodes, agent->demonstration_frames(),
                                               agent->demonstration_actions(), starts.data(),
                                               config.max_demonstrations, &pairs);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(pairs, kEpisodes * route);
  for (int32_t i = 0; i < pairs; ++i) {
    EXPECT_EQ(agent->demonstration_actions()[i], 1) << i;
    EXPECT_EQ(starts[static_cast<size_t>(i)], i % route == 0 ? 1 : 0) << i;
  }
  models::PotentialReport report;
  ASSERT_TRUE(agent->train_potential(pairs, &report).ok());
  models::ProtocolConfig protocol;
  protocol.steps_per_epoch = 300;
  protocol.test_steps = 20;
  models::ProtocolState state;
  models::EpochResult result;
  for (int epoch = 0; epoch < 15 && status.ok() && state.score == 0; ++epoch)
    status = models::run_epoch(*agent, task->environment(), protocol, state, nullptr, &result);
  ASSERT_TRUE(status.ok()) << status.message();
  bool success = false;
  int steps = 0;
  ASSERT_TRUE(agent->test_session(task->environment(), protocol.test_steps, &success, &steps).ok());
  EXPECT_EQ(heap_guard::allocation_count() - before, 0u);
  EXPECT_EQ(report.teacher_agreement, 1.0f);
  std::printf("corridor: greedy test %s in %d steps (route %d)\n",
              success ? "reached the goal" : "failed", steps, route);
  EXPECT_TRUE(success);
  EXPECT_GE(steps, route);
}

}  // namespace
}  // namespace rls::sim
