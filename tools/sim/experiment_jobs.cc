#include "tools/sim/experiment_jobs.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include "tools/common/files.h"
#include "tools/common/run_dir.h"

extern char** environ;

namespace rls::tools::sim {
namespace {

constexpr const char* kCommand = "rlshape-sim experiment";

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_experiment_stop_signal(int) {
  g_stop = 1;
}

// Ctrl-C or SIGTERM: every running train gets SIGTERM (it finishes its step, writes its
// checkpoint and exits), nothing new starts, and the experiment ends when they have.
// No SA_RESTART: the signal must wake the blocking waitpid. The handlers stay for the rest of
// the command, so that a signal during the collection after the runs still counts.
void catch_stop_signals() {
  struct sigaction action = {};
  action.sa_handler = on_experiment_stop_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

class SpawnActions {
 public:
  SpawnActions() { posix_spawn_file_actions_init(&actions_); }
  ~SpawnActions() { posix_spawn_file_actions_destroy(&actions_); }
  SpawnActions(const SpawnActions&) = delete;
  SpawnActions& operator=(const SpawnActions&) = delete;
  posix_spawn_file_actions_t* get() { return &actions_; }

 private:
  posix_spawn_file_actions_t actions_;
};

pid_t spawn(const ExperimentRun& run, const std::string& log_path) {
  SpawnActions actions;
  posix_spawn_file_actions_addopen(actions.get(), STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(actions.get(), STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> argv;
  for (const std::string& arg : run.argv)
    argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, argv[0], actions.get(), nullptr, argv.data(), environ);
  return error == 0 ? pid : -1;
}

class Scheduler {
 public:
  Scheduler(std::vector<ExperimentRun*> pending, int64_t epochs, int64_t jobs)
      : pending_(std::move(pending)), total_(pending_.size()), epochs_(epochs), jobs_(jobs) {}

  int run() {
    catch_stop_signals();
    while (!pending_.empty() || !running_.empty()) {
      if (g_stop && !stopping_ && !stop()) break;
      const bool waiting = start_ready();
      std::fflush(stdout);
      if (running_.empty()) {
        if (pending_.empty()) break;
        ::sleep(2);  // every remaining run waits for another process
        continue;
      }
      if (!wait_for_one(waiting)) break;
    }
    return failed_;
  }

 private:
  // The first stop signal; false when no train is left to wait for.
  bool stop() {
    stopping_ = true;
    std::printf("stopping: %zu running train(s) write their checkpoints\n", running_.size());
    std::fflush(stdout);
    for (const auto& [pid, run] : running_)
      ::kill(pid, SIGTERM);
    pending_.clear();
    return !running_.empty();
  }

  bool busy(const ExperimentRun& run) const {
    bool busy = run_is_locked(run.dir);
    for (const auto& [pid, other] : running_)
      busy |= absolute_path(other->dir) == absolute_path(run.dir);
    return busy;
  }

  // Starts pending runs up to J running; returns whether one waits for another process.
  bool start_ready() {
    bool waiting = false;
    for (auto it = pending_.begin();
         it != pending_.end() && static_cast<int64_t>(running_.size()) < jobs_;) {
      ExperimentRun* run = *it;
      if (run_finished(*run, epochs_)) {  // finished meanwhile by the process it waited for
        std::printf("[%d/%zu] %s seed %d finished by another process\n", ++done_, total_,
                    run->curve.c_str(), run->seed);
        it = pending_.erase(it);
        continue;
      }
      if (busy(*run)) {
        if (waiting_reported_.insert(run->dir).second) {
          std::printf("waiting for %s seed %d: %s is being trained by another process\n",
                      run->curve.c_str(), run->seed,
                      run->reused_from.empty() ? run->dir.c_str() : run->reused_from.c_str());
        }
        waiting = true;
        ++it;
        continue;
      }
      const pid_t pid = spawn(*run, run->dir + ".log");
      if (pid < 0) {
        std::fprintf(stderr, "%s: cannot start %s\n", kCommand, run->argv[0].c_str());
        ++failed_;
      } else {
        running_[pid] = run;
      }
      it = pending_.erase(it);
    }
    return waiting;
  }

  // Waits for a train to end (polls while a run waits for another process); false when there
  // is none to wait for.
  bool wait_for_one(bool waiting) {
    int wait_status = 0;
    const pid_t pid = ::waitpid(-1, &wait_status, waiting ? WNOHANG : 0);
    if (pid == 0) {
      ::sleep(1);
      return true;
    }
    if (pid < 0) return errno == EINTR;  // a stop signal: handled at the top
    auto it = running_.find(pid);
    if (it == running_.end()) return true;
    ExperimentRun* run = it->second;
    running_.erase(it);
    report_end(*run, wait_status);
    return true;
  }

  void report_end(const ExperimentRun& run, int wait_status) {
    const bool ok = WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 0;
    failed_ += ok ? 0 : 1;
    const bool stopped = WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 130;
    if (stopped && stopping_) failed_ -= 1;  // asked to stop: it checkpointed, not a failure
    std::printf("[%d/%zu] %s seed %d %s (log %s.log)\n", ++done_, total_, run.curve.c_str(),
                run.seed,
                ok                     ? "done"
                : stopped && stopping_ ? "stopped"
                                       : "FAILED",
                run.dir.c_str());
    std::fflush(stdout);
  }

  std::vector<ExperimentRun*> pending_;
  const size_t total_;
  const int64_t epochs_;
  const int64_t jobs_;
  std::map<pid_t, ExperimentRun*> running_;
  std::set<std::string> waiting_reported_;
  int done_ = 0;
  int failed_ = 0;
  bool stopping_ = false;
};

}  // namespace

bool run_finished(const ExperimentRun& run, int64_t epochs) {
  return summarised_epochs(run.dir) >= epochs;
}

int run_pending(std::vector<ExperimentRun*> pending, int64_t epochs, int64_t jobs) {
  return Scheduler(std::move(pending), epochs, jobs).run();
}

bool experiment_stop_requested() {
  return g_stop != 0;
}

}  // namespace rls::tools::sim
