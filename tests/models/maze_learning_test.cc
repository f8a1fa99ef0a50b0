// The second task through the agent's interface: the example maze (env/maze.h), whose walls turn
// the open grid's 7-move route into 9 moves. The BFS teacher's demonstrations are recorded to
// .npy files (runtime/host/demo_folder.h) and P is trained on the pairs loaded back from them, as a
// user trains on recorded demonstrations; then shaped DQN trains in epochs of 1,000 steps until a
// greedy test session from the start reaches the goal, at most 10 epochs. The agent, its
// demonstrations and the teacher's search all live in one exactly-planned region, and nothing
// after startup (loading the files, training P, the epochs) makes a heap allocation.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "env/maze.h"
#include "env/maze_teacher.h"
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
constexpr int kMaxEpochs = 10;

struct Free {
  void operator()(uint8_t* p) const { std::free(p); }
};

TEST(MazeLearning, ShapedDqnFindsTheRouteAroundTheWalls) {
  Maze maze;
  AgentConfig config;
  config.actions = maze.action_count();
  config.replay.capacity = 20000;
  config.replay.frame_capacity = maze.cell_count();
  config.replay_start = 200;
  config.epsilon_decay_steps = 4000;
  config.seed = 1;
  config.max_demonstrations = kDemoEpisodes * 9;  // the teacher's route, checked below

  // One plan for everything: the agent's blocks and the teacher's table.
  Plan plan;
  Agent::plan(config, plan);
  MazeTeacher::plan(maze, plan);
  ASSERT_TRUE(plan.status().ok()) << plan.status().message();
  std::unique_ptr<uint8_t, Free> region(
      static_cast<uint8_t*>(std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64)));
  Arena arena(region.get(), plan.total_bytes());
  auto agent = std::make_unique<Agent>();
  Status status = agent->bind(config, arena);
  ASSERT_TRUE(status.ok()) << status.message();
  MazeTeacher teacher;
  status = teacher.bind(maze, arena);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(arena.high_water(), plan.total_bytes());
  ASSERT_EQ(maze_demonstration_pair_count(teacher, kDemoEpisodes), config.max_demonstrations);

  // The teacher's pairs in memory: what the recorded files must give back.
  std::vector<uint8_t> frames(static_cast<size_t>(config.max_demonstrations) * kFrameBytes);
  std::vector<int32_t> actions(static_cast<size_t>(config.max_demonstrations));
  int32_t count = 0;
  status = collect_maze_demonstrations(maze, teacher, kDemoEpisodes, frames.data(), actions.data(),
                                       config.max_demonstrations, &count);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(count, config.max_demonstrations);

  // Recorded, then checked whole (headers, sizes, every action in range, the CRCs).
  TempDemoFolder folder("rls_maze_demos");
  ASSERT_FALSE(folder.path().empty());
  status = write_demo_folder(folder.path().c_str(), frames.data(), actions.data(), count, nullptr);
  ASSERT_TRUE(status.ok()) << status.message();
  DemoFolder demos;
  status = check_demo_folder(folder.path().c_str(), maze.action_count(), &demos);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(demos.pairs, count);

  // Startup ends here: loading the files into the agent's planned blocks, P's training and the
  // epochs allocate nothing.
  std::memset(agent->demonstration_frames(), 0xAA, frames.size());
  std::memset(agent->demonstration_actions(), 0xFF, actions.size() * sizeof(int32_t));
  const uint64_t before = heap_guard::allocation_count();
  status = load_demo_folder(demos, maze.action_count(), agent->demonstration_frames(),
                            agent->demonstration_actions(), config.max_demonstrations);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(std::memcmp(agent->demonstration_frames(), frames.data(), frames.size()), 0)
      << "the loaded frames differ from the teacher's";
  EXPECT_EQ(
      std::memcmp(agent->demonstration_actions(), actions.data(), actions.size() * sizeof(int32_t)),
      0)
      << "the loaded actions differ from the teacher's";
  PotentialReport report;
  status = agent->train_potential(static_cast<int32_t>(demos.pairs), &report);
  ASSERT_TRUE(status.ok()) << status.message();
  // P must tell the teacher's turns apart (RIGHT along the bottom, FORWARD up x = 4, LEFT at the
  // top) from the frames alone.
  EXPECT_EQ(report.teacher_agreement, 1.0f);

  ProtocolConfig protocol;
  protocol.steps_per_epoch = 1000;
  protocol.test_steps = 100;
  ProtocolState state;
  EpochResult result;
  for (int epoch = 0; epoch < kMaxEpochs && state.score == 0; ++epoch) {
    status = run_epoch(*agent, maze, protocol, state, nullptr, &result);
    if (!status.ok()) break;
  }
  const uint64_t allocations = heap_guard::allocation_count() - before;
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(allocations, 0u);
  ASSERT_EQ(state.score, 1) << "no greedy test session reached the goal in " << kMaxEpochs
                            << " epochs";
  std::printf("maze: first success at epoch %lld in %d moves\n",
              static_cast<long long>(state.first_success_epoch), result.test_steps);
  // No success can be shorter than the teacher's shortest route.
  EXPECT_GE(result.test_steps, teacher.route_length());
  // The greedy policy is fixed now: it reaches the goal again, in the same moves.
  bool success = false;
  int steps = 0;
  ASSERT_TRUE(agent->test_session(maze, protocol.test_steps, &success, &steps).ok());
  EXPECT_TRUE(success);
  EXPECT_EQ(steps, result.test_steps);
}

}  // namespace
}  // namespace rls::models
