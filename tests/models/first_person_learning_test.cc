// Navigation as a robot sees it, through the agent's interface: the first-person maze
// (env/first_person_maze.h) on the built-in 3x3-cell maze "rooms3", whose teacher needs 16 actions
// (turns and moves) from the start. The teacher's demonstrations are recorded to .npy files and
// P is trained on the pairs loaded back from them, as a user trains on recorded demonstrations;
// then shaped DQN trains in epochs of 1,000 steps until a greedy test session from the start
// reaches the goal. The agent, the view cache and the teacher's search live in one exactly-planned
// region, and nothing after startup (loading the files, training P, the epochs) allocates.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "env/builtin_maps.h"
#include "env/first_person_maze.h"
#include "env/first_person_teacher.h"
#include "env/nav_map.h"
#include "models/agent.h"
#include "models/protocol.h"
#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/host/demo_folder.h"
#include "runtime/host/heap_guard.h"
#include "runtime/plan.h"
#include "tests/models/temp_demo_folder.h"

namespace rls::models {
namespace {

constexpr int32_t kDemoEpisodes = 5;
constexpr int32_t kRouteLength = 16;  // rooms3's first-person route, counted on its map by hand
constexpr int kMaxEpochs = 40;

struct Free {
  void operator()(uint8_t* p) const { std::free(p); }
};

TEST(FirstPersonLearning, ShapedDqnLearnsTheRoomsMazeFromRecordedDemonstrations) {
  const BuiltinMap* builtin = find_builtin_map("rooms3");
  ASSERT_NE(builtin, nullptr);
  NavMap map;
  ASSERT_TRUE(parse_nav_map(builtin->text, std::strlen(builtin->text), &map, nullptr).ok());
  auto maze = std::make_unique<FirstPersonMaze>();
  ASSERT_TRUE(FirstPersonMaze::create(map, maze.get()).ok());

  AgentConfig config;
  config.actions = maze->action_count();
  config.replay.capacity = 60000;
  config.replay.frame_capacity = maze->state_count();
  config.replay_start = 500;
  config.epsilon_decay_steps = 20000;
  config.seed = 1;
  config.max_demonstrations = kDemoEpisodes * kRouteLength;

  Plan plan;
  Agent::plan(config, plan);
  FirstPersonMaze::plan_view_cache(map, plan);
  FirstPersonTeacher::plan(map, plan);
  ASSERT_TRUE(plan.status().ok()) << plan.status().message();
  std::unique_ptr<uint8_t, Free> region(
      static_cast<uint8_t*>(std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64)));
  Arena arena(region.get(), plan.total_bytes());
  auto agent = std::make_unique<Agent>();
  Status status = agent->bind(config, arena);
  if (status.ok()) status = maze->bind_view_cache(arena);
  FirstPersonTeacher teacher;
  if (status.ok()) status = teacher.bind(*maze, arena);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(arena.high_water(), plan.total_bytes());
  ASSERT_EQ(teacher.route_length(), kRouteLength);

  std::vector<uint8_t> frames(static_cast<size_t>(config.max_demonstrations) * kFrameBytes);
  std::vector<int32_t> actions(static_cast<size_t>(config.max_demonstrations));
  int32_t count = 0;
  status = record_teacher_episodes(*maze, teacher, kDemoEpisodes, frames.data(), actions.data(),
                                   config.max_demonstrations, &count);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(count, config.max_demonstrations);
  TempDemoFolder folder("rls_first_person_demos");
  ASSERT_FALSE(folder.path().empty());
  status = write_demo_folder(folder.path().c_str(), frames.data(), actions.data(), count, nullptr);
  ASSERT_TRUE(status.ok()) << status.message();
  DemoFolder demos;
  status = check_demo_folder(folder.path().c_str(), maze->action_count(), &demos);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(demos.pairs, count);

  // Startup ends here.
  std::memset(agent->demonstration_frames(), 0xAA, frames.size());
  const uint64_t before = heap_guard::allocation_count();
  status = load_demo_folder(demos, maze->action_count(), agent->demonstration_frames(),
                            agent->demonstration_actions(), config.max_demonstrations);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(std::memcmp(agent->demonstration_frames(), frames.data(), frames.size()), 0);
  PotentialReport report;
  status = agent->train_potential(static_cast<int32_t>(demos.pairs), &report);
  ASSERT_TRUE(status.ok()) << status.message();
  // Every view of the map is its own (the tags on the wall faces), so P can fit every recorded
  // action, turns included.
  EXPECT_EQ(report.teacher_agreement, 1.0f);

  ProtocolConfig protocol;
  protocol.steps_per_epoch = 1000;
  protocol.test_steps = 100;
  ProtocolState state;
  EpochResult result;
  for (int epoch = 0; epoch < kMaxEpochs && state.score == 0; ++epoch) {
    status = run_epoch(*agent, *maze, protocol, state, nullptr, &result);
    if (!status.ok()) break;
  }
  const uint64_t allocations = heap_guard::allocation_count() - before;
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(allocations, 0u);
  ASSERT_EQ(state.score, 1) << "no greedy test session reached the goal in " << kMaxEpochs
                            << " epochs";
  std::printf("first-person rooms3: first success at epoch %lld in %d actions\n",
              static_cast<long long>(state.first_success_epoch), result.test_steps);
  EXPECT_GE(result.test_steps, teacher.route_length());
  bool success = false;
  int steps = 0;
  ASSERT_TRUE(agent->test_session(*maze, protocol.test_steps, &success, &steps).ok());
  EXPECT_TRUE(success);
  EXPECT_EQ(steps, result.test_steps);
}

}  // namespace
}  // namespace rls::models
