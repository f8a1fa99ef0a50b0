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
#include "runtime/host/heap_guard.h"
#include "tools/common/first_person_sheet.h"
#include "tools/common/grid_sheet.h"
#include "tools/common/task.h"
#include "tools/common/task_calibration.h"
#include "tools/common/task_registry.h"

namespace rls::tools {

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
  EXPECT_EQ(choice.task, &kFirstPersonTask);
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

// The descriptors' pictures: which tasks render and the firmware draw (the others refused by
// name), the state render's --cell K [--heading H] puts each map task in, checked against where
// the environment then stands, and each sheet with its lines against the sheet renderers and the
// teacher's search called directly.
TEST(TaskRegistry, TheBuiltInTasksGiveTheirPictures) {
  EXPECT_EQ(kExternalTask.picture, nullptr);
  for (const TaskDescriptor* task : {&kGridTask, &kMazeTask, &kFirstPersonTask})
    ASSERT_NE(task->picture, nullptr) << task->name;
  EXPECT_EQ(kGridTask.picture->firmware, FirmwareFrames::kGridDigits);
  EXPECT_EQ(kMazeTask.picture->firmware, FirmwareFrames::kNone);
  EXPECT_EQ(kFirstPersonTask.picture->firmware, FirmwareFrames::kMapRaycast);
  EXPECT_FALSE(kMazeTask.picture->headings);
  EXPECT_TRUE(kFirstPersonTask.picture->headings);
  EXPECT_EQ(task_names([](const TaskDescriptor& t) { return t.picture != nullptr; }),
            "grid, maze and first-person");
  EXPECT_EQ(task_names(
                [](const TaskDescriptor& t) {
                  return t.picture != nullptr && t.picture->firmware != FirmwareFrames::kNone;
                },
                "the "),
            "the grid and the first-person");

  for (const char* name : {"maze", "first-person"}) {
    SCOPED_TRACE(name);
    TaskChoice choice;
    ASSERT_TRUE(parse({"--task", name, "--map", "example"}, &choice));
    const TaskPicture& picture = *choice.task->picture;
    auto task = std::make_unique<Task>();
    ASSERT_TRUE(task->create(choice).ok());
    const NavMap& map = choice.map;
    int views = 0;
    for (int32_t cell = 1; cell <= map.cell_count(); ++cell) {
      const int32_t x = (cell - 1) / map.height, y = (cell - 1) % map.height;
      if (map.blocked(x, y)) continue;
      for (int32_t heading = 0; heading < (picture.headings ? kHeadingCount : 1); ++heading) {
        ASSERT_TRUE(task->environment().restore_state(picture.cell_state(cell, heading)).ok())
            << cell << " " << heading;
        ++views;
        if (picture.headings) {
          EXPECT_EQ(task->first_person().x(), x) << cell;
          EXPECT_EQ(task->first_person().y(), y) << cell;
          EXPECT_EQ(task->first_person().heading(), heading) << cell;
        } else {
          EXPECT_EQ(task->maze().x(), x) << cell;
          EXPECT_EQ(task->maze().y(), y) << cell;
        }
      }
    }
    EXPECT_EQ(views, task->state_count());

    SheetImage sheet, expected;
    std::string lines;
    ASSERT_TRUE(picture.sheet(choice, *task, &sheet, &lines).ok());
    std::string expected_lines;
    if (picture.headings) {
      Plan plan;
      FirstPersonTeacher::plan(map, plan);
      std::vector<uint8_t> region(plan.total_bytes() + 64);
      Arena arena(region.data(), region.size());
      FirstPersonTeacher teacher;
      ASSERT_TRUE(teacher.bind(task->first_person(), arena).ok());
      ASSERT_TRUE(render_first_person_sheet(task->first_person(), teacher, &expected).ok());
      ViewAliasing aliasing;
      ASSERT_TRUE(measure_view_aliasing(task->first_person(), teacher, &aliasing).ok());
      char text[400];
      std::snprintf(text, sizeof text,
                    "the first-person example (5x5), %d views (4 a floor cell), teacher's route "
                    "of %d actions, %dx%d RGB\nviews: %d distinct of %d states; %d states share "
                    "their view with another, %d of them with one where the teacher acts "
                    "otherwise\n",
                    views, teacher.route_length(), expected.width, expected.height,
                    aliasing.distinct, aliasing.states, aliasing.shared, aliasing.conflicting);
      expected_lines = text;
    } else {
      ASSERT_TRUE(
          render_maze_sheet(task->maze(), &expected.rgb, &expected.width, &expected.height).ok());
      expected_lines = "the maze example (5x5), every cell's 84x84 view, start green, goal red, " +
                       std::to_string(expected.width) + "x" + std::to_string(expected.height) +
                       " RGB\n";
    }
    EXPECT_EQ(lines, expected_lines);
    EXPECT_EQ(sheet.width, expected.width);
    EXPECT_EQ(sheet.height, expected.height);
    EXPECT_TRUE(sheet.rgb == expected.rgb);
  }
}

// Whether a choice has a teacher to record is the descriptor's question: an external program's
// hello may deny one, and record's refusal names the program; the others always have one.
TEST(TaskRegistry, TheExternalTaskSaysWhenItsChoiceHasNoTeacher) {
  TaskChoice choice;
  choice.task = &kExternalTask;
  choice.external.command = "/opt/sims/corridor.py 8";
  choice.external.argv = {"/opt/sims/corridor.py", "8"};
  choice.external.hello.actions = 2;
  ASSERT_NE(kExternalTask.no_teacher, nullptr);
  EXPECT_EQ(kExternalTask.no_teacher(choice),
            program_label(choice.external) + " has no teacher (its hello says so)");
  choice.external.hello.flags = external::kHasTeacher;
  choice.external.hello.teacher_steps = 7;
  EXPECT_EQ(kExternalTask.no_teacher(choice), "");
  for (const TaskDescriptor* task : {&kGridTask, &kMazeTask, &kFirstPersonTask, &kCorridorTask})
    EXPECT_EQ(task->no_teacher, nullptr) << task->name;
}

TEST(TaskRegistry, AnAddedTaskTrainsRecordsAndEvaluatesThroughTheCommandsPaths) {
  register_task(&kCorridorTask);  // the one line
  EXPECT_EQ(task_choices(), "grid|maze|first-person|external|corridor");
  // Its states can be chosen (the descriptor's default): eval, aliasing and serve list it.
  EXPECT_EQ(chosen_state_task_choices(), "grid|maze|first-person|corridor");
  EXPECT_TRUE(kCorridorTask.states_can_be_chosen);
  EXPECT_FALSE(kCorridorTask.single_environment);
  // It gives no picture (the descriptor's default): render and the firmware's table refuse it.
  EXPECT_EQ(kCorridorTask.picture, nullptr);
  EXPECT_EQ(task_names([](const TaskDescriptor& t) { return t.picture != nullptr; }),
            "grid, maze and first-person");
  TaskChoice choice;
  ASSERT_TRUE(parse({"--task", "corridor", "--corridor", "6"}, &choice));
  EXPECT_EQ(choice.task, &kCorridorTask);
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
  ASSERT_TRUE(tools::render_task_states(choice, 0, &states, &count, &total).ok());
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
}  // namespace rls::tools
