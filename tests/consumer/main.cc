// An application outside rlshape, built only against its installed package (headers under
// <prefix>/include/rlshape, the static libraries, the CMake config): its own task, a 4x4 room
// crossed from the top-left corner to the bottom-right one and seen as a lit square on black,
// with its own teacher, whose demonstrations it records to .npy files (runtime/host/demo_folder.h)
// in a fresh folder under $TMPDIR (else the current directory); the shaped agent is trained
// through models/rlshape.h on the pairs loaded back from those files. It exits 0 only if the
// loaded pairs and episode starts are the recorded ones, the untrained greedy policy fails, the
// trained one reaches the goal within the budget, and nothing was allocated after startup. It also
// plans the installed maze's teacher into the same arena, so that rlshape::env is linked and
// checked too.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "env/maze.h"
#include "env/maze_teacher.h"
#include "models/rlshape.h"
#include "runtime/host/demo_folder.h"
#include "runtime/host/heap_guard.h"

namespace {

constexpr int kSide = 4;
constexpr int kCellPixels = rls::kFrameSide / kSide;  // 21
constexpr int kRoute = 2 * (kSide - 1);               // every shortest route: 6 moves
constexpr int kDemoEpisodes = 5;
// Measured while writing it (AVX2, seeds 1-6): first successes at epochs 1 to 13; seed 2 (used
// here) at epoch 2 on AVX2 and AVX-512 alike. The budget leaves room for other kernel paths'
// rounding to take another course.
constexpr int kEpochs = 20;

// Actions: 0 left, 1 right, 2 down (the next row of the frame), 3 up. Bumping into a wall costs
// -1 and the square stays; reaching the far corner gives +1 and ends the episode.
class Room final : public rls::Environment {
 public:
  int action_count() const override { return 4; }
  void reset() override {
    x_ = 0;
    y_ = 0;
  }
  rls::StepResult step(int action) override {
    static const int kDx[] = {-1, 1, 0, 0};
    static const int kDy[] = {0, 0, 1, -1};
    if (action < 0 || action > 3) return {-1.0f, false};
    const int x = x_ + kDx[action];
    const int y = y_ + kDy[action];
    if (x < 0 || y < 0 || x >= kSide || y >= kSide) return {-1.0f, false};
    x_ = x;
    y_ = y;
    if (at_goal()) return {1.0f, true};
    return {0.0f, false};
  }
  void observe(uint8_t* frame) const override {
    std::memset(frame, 0, rls::kFrameBytes);
    for (int row = y_ * kCellPixels; row < (y_ + 1) * kCellPixels; ++row)
      std::memset(frame + row * rls::kFrameSide + x_ * kCellPixels, 255, kCellPixels);
  }
  int32_t state_id() const override { return y_ * kSide + x_; }

  bool at_goal() const { return x_ == kSide - 1 && y_ == kSide - 1; }
  int x() const { return x_; }

 private:
  int x_ = 0;
  int y_ = 0;
};

// Along the top row, then down the far side.
int teacher_action(const Room& room) {
  return room.x() < kSide - 1 ? 1 : 2;
}

struct Free {
  void operator()(void* p) const { std::free(p); }
};

int fail(const char* what, const rls::Status& status) {
  std::fprintf(stderr, "rlshape-consumer: %s: %s\n", what, status.message());
  return 1;
}

// A fresh folder for the recorded demonstrations, removed with its files at exit.
class DemoDir {
 public:
  DemoDir() {
    const char* parent = std::getenv("TMPDIR");
    std::snprintf(path_, sizeof(path_), "%s%srlshape-consumer-demos-XXXXXX",
                  parent != nullptr ? parent : "", parent != nullptr ? "/" : "");
    made_ = ::mkdtemp(path_) != nullptr;
  }
  ~DemoDir() {
    if (!made_) return;
    for (const char* name : {rls::kDemoFramesFile, rls::kDemoActionsFile, rls::kDemoEpisodesFile}) {
      char file[rls::kDemoMaxPath + 16];
      std::snprintf(file, sizeof(file), "%s/%s", path_, name);
      std::remove(file);
    }
    ::rmdir(path_);
  }
  bool made() const { return made_; }
  const char* path() const { return path_; }

 private:
  char path_[rls::kDemoMaxPath] = {};
  bool made_ = false;
};

// The teacher's episodes as a recorder would keep them, then written as frames.npy,
// actions.npy and episode_starts.npy: the form any tool (np.save included) can hand an rlshape
// user.
rls::Status record_demonstrations(Room& room, const char* dir, std::vector<uint8_t>* frames,
                                  std::vector<int32_t>* actions, std::vector<uint8_t>* starts) {
  for (int episode = 0; episode < kDemoEpisodes; ++episode) {
    room.reset();
    for (uint8_t first = 1; !room.at_goal(); first = 0) {
      frames->resize(frames->size() + rls::kFrameBytes);
      room.observe(frames->data() + frames->size() - rls::kFrameBytes);
      starts->push_back(first);
      actions->push_back(teacher_action(room));
      room.step(actions->back());
    }
  }
  return rls::write_demo_folder(dir, frames->data(), actions->data(),
                                static_cast<int64_t>(actions->size()), starts->data());
}

}  // namespace

int main() {
  Room room;
  rls::models::AgentConfig config;
  config.actions = room.action_count();
  config.replay.capacity = 5000;
  config.replay.frame_capacity = kSide * kSide;
  config.replay_start = 100;
  config.epsilon_decay_steps = 1500;
  config.max_demonstrations = kDemoEpisodes * kRoute;
  config.seed = 2;

  rls::Maze maze;  // the installed maze, to check rlshape::env as well
  rls::Plan plan;
  rls::models::Agent::plan(config, plan);
  rls::MazeTeacher::plan(maze, plan);
  if (!plan.status().ok()) return fail("plan", plan.status());
  std::unique_ptr<uint8_t, Free> region(
      static_cast<uint8_t*>(std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64)));
  rls::Arena arena(region.get(), plan.total_bytes());
  auto agent = std::make_unique<rls::models::Agent>();
  rls::Status status = agent->bind(config, arena);
  if (!status.ok()) return fail("bind", status);
  rls::MazeTeacher maze_teacher;
  status = maze_teacher.bind(maze, arena);
  if (!status.ok()) return fail("maze teacher", status);
  if (maze_teacher.route_length() != 9) {
    std::fprintf(stderr, "rlshape-consumer: maze route %d moves, expected 9\n",
                 maze_teacher.route_length());
    return 1;
  }

  // Recorded to files, then the folder checked whole before startup ends, as rlshape-sim train
  // --demos does: headers, sizes, every action in range, each file's CRC32.
  DemoDir dir;
  if (!dir.made()) {
    std::fprintf(stderr, "rlshape-consumer: cannot make a folder for the demonstrations\n");
    return 1;
  }
  std::vector<uint8_t> recorded_frames;
  std::vector<int32_t> recorded_actions;
  std::vector<uint8_t> recorded_starts;
  status = record_demonstrations(room, dir.path(), &recorded_frames, &recorded_actions,
                                 &recorded_starts);
  if (!status.ok()) return fail("record", status);
  rls::DemoFolder demos;
  status = rls::check_demo_folder(dir.path(), room.action_count(), &demos);
  if (!status.ok()) return fail("check the recorded folder", status);
  if (demos.pairs > config.max_demonstrations) {
    std::fprintf(stderr, "rlshape-consumer: %lld recorded pairs, room for %d\n",
                 static_cast<long long>(demos.pairs), config.max_demonstrations);
    return 1;
  }
  std::vector<uint8_t> loaded_starts(static_cast<size_t>(config.max_demonstrations));
  std::printf("rlshape-consumer: arena %s B (high water %s B), kernels %s\n",
              rls::grouped(plan.total_bytes()).text, rls::grouped(arena.high_water()).text,
              rls::kernels::kernel_path_name(rls::kernels::active_kernel_path()));
  std::fflush(stdout);
  rls::heap_guard::mark_startup_done();

  // The files into the agent's planned blocks, allocating nothing; they must give back exactly
  // the recorded pairs.
  status = rls::load_demo_folder(demos, room.action_count(), agent->demonstration_frames(),
                                 agent->demonstration_actions(), config.max_demonstrations);
  if (!status.ok()) return fail("load the recorded folder", status);
  const int32_t count = static_cast<int32_t>(demos.pairs);
  if (count != static_cast<int32_t>(recorded_actions.size()) ||
      std::memcmp(agent->demonstration_frames(), recorded_frames.data(), recorded_frames.size()) !=
          0 ||
      std::memcmp(agent->demonstration_actions(), recorded_actions.data(),
                  recorded_actions.size() * sizeof(int32_t)) != 0) {
    std::fprintf(stderr, "rlshape-consumer: the loaded demonstrations are not the recorded ones\n");
    return 1;
  }
  status = rls::load_demo_episode_starts(demos, loaded_starts.data(), config.max_demonstrations);
  if (!status.ok()) return fail("load the recorded episode starts", status);
  if (!demos.has_episodes || demos.episodes != kDemoEpisodes ||
      std::memcmp(loaded_starts.data(), recorded_starts.data(), recorded_starts.size()) != 0) {
    std::fprintf(stderr, "rlshape-consumer: the loaded episode starts are not the recorded ones\n");
    return 1;
  }
  rls::models::PotentialReport report;
  status = agent->train_potential(count, &report);
  if (!status.ok()) return fail("train P", status);

  rls::models::ProtocolConfig protocol;
  protocol.steps_per_epoch = 500;
  protocol.test_steps = 50;
  bool success = false;
  int steps = 0;
  status = agent->test_session(room, protocol.test_steps, &success, &steps);
  if (!status.ok()) return fail("untrained test", status);
  const bool untrained_success = success;

  rls::models::ProtocolState state;
  rls::models::EpochResult result;
  while (state.epoch < kEpochs && state.score == 0) {
    status = rls::models::run_epoch(*agent, room, protocol, state, nullptr, &result);
    if (!status.ok()) return fail("epoch", status);
  }
  status = agent->test_session(room, protocol.test_steps, &success, &steps);
  if (!status.ok()) return fail("trained test", status);
  const uint64_t allocations = rls::heap_guard::allocations_since_startup();

  std::printf(
      "rlshape-consumer: P agrees with the teacher on %.0f%% of %d pairs (from %s); first success "
      "at epoch %lld of %d (%lld steps), greedy route %d moves; %llu allocations after "
      "startup\n",
      100.0 * static_cast<double>(report.teacher_agreement), count, rls::kDemoFramesFile,
      static_cast<long long>(state.first_success_epoch), kEpochs,
      static_cast<long long>(result.env_steps), steps,
      static_cast<unsigned long long>(allocations));
  int failures = 0;
  if (untrained_success) {
    std::fprintf(stderr, "rlshape-consumer: the untrained policy already reaches the goal\n");
    ++failures;
  }
  if (state.first_success_epoch < 0 || !success || steps < kRoute) {
    std::fprintf(stderr, "rlshape-consumer: no greedy route to the goal after %lld epochs\n",
                 static_cast<long long>(state.epoch));
    ++failures;
  }
  if (!rls::heap_guard::active() || allocations != 0) {
    std::fprintf(stderr, "rlshape-consumer: heap guard %s, %llu allocations after startup\n",
                 rls::heap_guard::active() ? "active" : "not linked",
                 static_cast<unsigned long long>(allocations));
    ++failures;
  }
  if (failures != 0) return 1;
  std::printf("rlshape-consumer: PASS\n");
  return 0;
}
