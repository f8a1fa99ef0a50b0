// rlshape-sim plan: the memory plan of a training run (every block, its bytes, the total),
// computed from the same options as `train`, without allocating or running anything.
#include <cstdio>

#include "kernels/kernel_path.h"
#include "kernels/kernel_table.h"
#include "models/a2c.h"
#include "models/a3c.h"
#include "models/agent.h"
#include "runtime/host/thread_pool.h"
#include "runtime/plan.h"
#include "tools/common/flags.h"
#include "tools/common/kernel_choice.h"
#include "tools/common/run_options.h"
#include "tools/common/task.h"
#include "tools/sim/a3c_plan.h"
#include "tools/sim/commands.h"

namespace rls::tools::sim {

int plan_main(int argc, char** argv) {
  Flags flags("rlshape-sim plan", run_flag_specs(false));
  if (!flags.parse(argc, argv)) return 2;
  if (flags.help_requested()) {
    flags.print_help(stdout, "rlshape-sim plan [the options of train]",
                     "Prints the memory plan of a training run: each arena block and the total.");
    return 0;
  }
  RunOptions options;
  if (!read_run_options(flags, &options)) return 2;
  // The path before the plan: kernel scratch sizes depend on it.
  if (!apply_kernel_choice("rlshape-sim plan",
                           options.kernels.empty() ? nullptr : options.kernels.c_str())) {
    return 2;
  }
  const bool a2c = options.algo == Algo::kA2c;
  const bool a3c = options.algo == Algo::kA3c;
  Status status = a2c   ? models::A2c::validate(options.a2c)
                  : a3c ? models::A3c::validate(options.a2c)
                        : models::Agent::validate(options.agent);
  if (!status.ok()) {
    std::fprintf(stderr, "rlshape-sim plan: %s\n", status.message());
    return 2;
  }
  // Scratch sizes count the GEMM workers, so the plan is made with the run's pool in place.
  ThreadPool pool;
  status = pool.start(options.threads);
  if (!status.ok()) {
    std::fprintf(stderr, "rlshape-sim plan: %s\n", status.message());
    return 2;
  }
  kernels::set_parallel_runner(&pool);
  Plan plan;
  if (a2c) {
    models::A2c::plan(options.a2c, plan);
  } else if (!a3c) {
    models::Agent::plan(options.agent, plan);
  }
  Task task;
  status = task.create(options.task);
  if (!status.ok()) {
    std::fprintf(stderr, "rlshape-sim plan: %s\n", status.message());
    return 2;
  }
  if (a3c) {
    // A3C's learners run their kernels without the pool (--threads is refused for it).
    kernels::set_parallel_runner(nullptr);
    plan_a3c_run(options.a2c, task, plan);
  } else {
    task.plan(plan);
  }
  kernels::set_parallel_runner(nullptr);
  if (!plan.status().ok()) {
    std::fprintf(stderr, "rlshape-sim plan: %s\n", plan.status().message());
    return 1;
  }
  if (a3c) {
    std::printf("memory plan: %s, a3c, shaping %s, %d learner threads, rollouts of %d\n",
                task_description(options.task).c_str(), options.a2c.shaping ? "on" : "off",
                options.a2c.actors, options.a2c.rollout);
    Plan learner;
    models::A3c::plan_learner(options.a2c, learner);
    std::printf("each learner's block (a3c.learners holds %d), %s B a task's:\n",
                options.a2c.actors, grouped(a3c_task_bytes(task)).text);
    learner.print(stdout);
    std::printf("the run:\n");
  } else if (a2c) {
    std::printf("memory plan: %s, a2c, shaping %s, %d actors, rollouts of %d, %d thread%s\n",
                task_description(options.task).c_str(), options.a2c.shaping ? "on" : "off",
                options.a2c.actors, options.a2c.rollout, options.threads,
                options.threads == 1 ? "" : "s");
  } else {
    std::printf("memory plan: %s, shaping %s, replay %s transitions, batch %d, %d thread%s\n",
                task_description(options.task).c_str(), options.agent.shaping ? "on" : "off",
                grouped(static_cast<uint64_t>(options.agent.replay.capacity)).text,
                options.agent.batch, options.threads, options.threads == 1 ? "" : "s");
  }
  plan.print(stdout);
  char table_line[1024];
  kernels::kernel_table_describe(kernels::kernel_table(), table_line, sizeof table_line);
  std::printf("kernel table %s\n", table_line);
  return 0;
}

}  // namespace rls::tools::sim
