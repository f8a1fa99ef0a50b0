// The start of a run that rlshape-sim train's three algorithms share: the task, the workers and
// the one region of the plan's size (train_steps.h).
#include <cstdlib>
#include <memory>

#include "kernels/kernel_path.h"
#include "tools/sim/train_steps.h"

namespace rls::tools::sim::train {

int create_task(const RunOptions& options, std::unique_ptr<Task>* task) {
  *task = std::make_unique<Task>();
  const Status status = (*task)->create(options.task);
  if (!status.ok()) return fail(2, "%s", status.message());
  return kGoOn;
}

int start_workers(const RunOptions& options, ThreadPool* pool, RunnerRegistration* runner) {
  const Status status = pool->start(options.threads);
  if (!status.ok()) return fail(2, "%s", status.message());
  kernels::set_parallel_runner(pool);
  runner->registered = true;
  return kGoOn;
}

int take_region(const Plan& plan, std::unique_ptr<void, decltype(&std::free)>* region,
                Arena* arena) {
  if (!plan.status().ok()) return fail(1, "%s", plan.status().message());
  const size_t region_bytes = (plan.total_bytes() + 63) / 64 * 64;
  region->reset(std::aligned_alloc(64, region_bytes));
  if (!*region) return fail(1, "cannot allocate the %s B arena", grouped(region_bytes).text);
  *arena = Arena(region->get(), plan.total_bytes());
  return kGoOn;
}

}  // namespace rls::tools::sim::train
