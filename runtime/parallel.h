// The interface kernels split work through. A null runner, or one worker, means "run inline":
// firmware has no threads, and a host pool (runtime/thread_pool.h) is optional.
#pragma once

namespace rls {

using ParallelTask = void (*)(void* context, int worker, int worker_count);

class ParallelRunner {
 public:
  virtual int worker_count() const = 0;
  // Calls task(context, w, worker_count()) once for every w in [0, worker_count()) and returns
  // when all calls have finished. Worker 0 is the calling thread.
  virtual void run(ParallelTask task, void* context) = 0;

 protected:
  // Not virtual: nothing is deleted through the interface, and a virtual destructor would pull
  // operator delete into heap-free firmware.
  ~ParallelRunner() = default;
};

// Runs a task on `runner`, or inline as the only worker when runner is null.
inline void parallel_run(ParallelRunner* runner, ParallelTask task, void* context) {
  if (runner == nullptr || runner->worker_count() <= 1) {
    task(context, 0, 1);
    return;
  }
  runner->run(task, context);
}

}  // namespace rls
