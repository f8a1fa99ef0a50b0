// The interface kernels split work through. A null runner, or one worker, means "run inline":
// firmware has no threads, and a host pool (runtime/host/thread_pool.h) is optional.
#pragma once

namespace rls {

using ParallelTask = void (*)(void* context, int worker, int worker_count);

class ParallelRunner {
 public:
  virtual int worker_count() const = 0;
  // Calls task(context, w, worker_count()) once for every w in [0, worker_count()) and returns
  // when all calls have finished. Worker 0 is the calling thread.
  virtual void run(ParallelTask task, void* context) = 0;
  // For a task whose workers take their work from a queue they share (each worker first its own
  // part, then whatever another has not reached): calls task(context, w, worker_count()) on the
  // calling thread, as worker 0, and on each other worker that starts before worker 0 has
  // returned from it; workers that start later are skipped, since the queue is empty by then.
  // A pool whose thread the host has descheduled is then not waited for. Returns when every call
  // made has finished.
  virtual void run_shared(ParallelTask task, void* context) { run(task, context); }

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

// run_shared() on `runner`, or inline as the only worker when runner is null.
inline void parallel_run_shared(ParallelRunner* runner, ParallelTask task, void* context) {
  if (runner == nullptr || runner->worker_count() <= 1) {
    task(context, 0, 1);
    return;
  }
  runner->run_shared(task, context);
}

}  // namespace rls
