// rlshape for an application: the agent and its epoch protocol over your own task. Including this
// header gives everything an embedder needs; link rlshape::models (CMake package rlshape, or the
// rls_models target in this build).
//
// 1. The task. Derive from rls::Environment (runtime/environment.h): action_count() (2..16),
//    reset() to the start state, step(action) -> {reward, terminal}, observe(frame) writing the
//    current state as 84x84 greyscale bytes (row-major, 0 black), state_id() (any small integer,
//    for logs). A test session counts as a success when an episode ends (terminal) with a
//    positive reward, so end episodes at the goal with reward > 0. save_state()/restore_state()
//    are needed only to resume an epoch stopped midway.
// 2. The configuration (models/agent.h: AgentConfig; defaults are the paper's values): actions =
//    env.action_count(); replay.frame_capacity = the number of distinct frames the task can show
//    (the replay keeps each distinct frame once; a run that meets more fails with kOutOfMemory
//    and the number); replay.capacity in transitions; max_demonstrations = the (frame, action)
//    pairs your teacher will record, when shaping is on (the default).
// 3. Memory, once, at startup: Agent::plan(config, plan) (add your own blocks to the same Plan),
//    check plan.status(), take one 64-byte aligned region of plan.total_bytes() (a static array
//    on a controller), Arena arena(region, bytes), then agent.bind(config, arena), which carves
//    every block and initialises the networks from config.seed. Agent holds about 7 KB of
//    inline tables: give it static storage or allocate it at startup, not on a small stack.
// 4. Shaping from demonstrations: run your teacher from the start, writing each state's frame
//    (env.observe) and the teacher's action into agent.demonstration_frames() (kFrameBytes each)
//    and agent.demonstration_actions() (with AgentConfig::history K > 1, also 1 at each episode's
//    first pair in agent.demonstration_episode_starts(): P learns from each pair's last K frames),
//    then agent.train_potential(count, &report). P is frozen from then on;
//    report.teacher_agreement says how well it learned the teacher.
// 5. Training: ProtocolConfig (steps per epoch, greedy test steps) and a ProtocolState, then
//    run_epoch(agent, env, protocol, state, stop_flag_or_null, &result) per epoch (models/
//    protocol.h); state.score counts successful test sessions, state.first_success_epoch the
//    first. Finer control: agent.train_step(), agent.test_session(); deployment:
//    agent.greedy_action(frames, &action) (the state's K frames, oldest first), or export Q and
//    run models/inference_network.h (forward(frame, episode_start, q) keeps the last K frames).
// 6. After bind() nothing allocates: on a host, link rlshape::heap_guard and call
//    rls::heap_guard::mark_startup_done() after step 3 to have every later allocation counted
//    (runtime/host/heap_guard.h). Errors are Status values whose messages carry the numbers;
//    nothing throws.
// 7. Speed: the kernels pick the CPU's best path (AVX-512, AVX2+FMA, NEON, scalar) at first use;
//    RLS_KERNELS=avx2|scalar or kernels::select_kernel_path() force one. For several threads,
//    start an rls::ThreadPool (runtime/host/thread_pool.h, rlshape::host) and pass it to
//    kernels::set_parallel_runner() before planning; results do not depend on the thread count.
#pragma once

#include "kernels/kernel_path.h"
#include "models/agent.h"
#include "models/protocol.h"
#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/status.h"
