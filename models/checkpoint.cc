#include "models/checkpoint.h"

#include <cstring>

#include "runtime/checksum_stream.h"

namespace rls::models {
namespace {

constexpr char kMagic[8] = {'R', 'L', 'S', 'C', 'K', 'P', 'T', '1'};
constexpr char kEndMagic[8] = {'R', 'L', 'S', 'C', 'K', 'E', 'N', 'D'};
constexpr int kFieldNameBytes = 32;
constexpr int kMaxFields = 64;

template <typename T>
Status put(ByteSink& sink, const T& value) {
  return sink.write(&value, sizeof(T));
}
template <typename T>
Status get(ByteSource& source, T* value) {
  return source.read(value, sizeof(T));
}

struct FieldList {
  CheckpointField fields[kMaxFields];
  int count = 0;
  void add(const char* name, double value) {
    if (count < kMaxFields) fields[count++] = CheckpointField{name, value};
  }
};

// Everything that changes the meaning or the size of what follows in the file.
void agent_fields(const AgentConfig& c, FieldList& list) {
  list.add("actions", c.actions);
  list.add("batch", c.batch);
  list.add("gamma", c.gamma);
  list.add("huber_delta", c.huber_delta);
  list.add("replay_capacity", static_cast<double>(c.replay.capacity));
  list.add("replay_frame_capacity", c.replay.frame_capacity);
  list.add("replay_start", static_cast<double>(c.replay_start));
  list.add("epsilon_start", c.epsilon_start);
  list.add("epsilon_end", c.epsilon_end);
  list.add("epsilon_decay_steps", static_cast<double>(c.epsilon_decay_steps));
  list.add("train_every", c.train_every);
  list.add("target_update", static_cast<double>(c.target_update));
  list.add("target_period", static_cast<double>(c.target_period));
  list.add("adaptive_rule", static_cast<double>(c.adaptive_rule));
  list.add("adaptive_threshold", c.adaptive_threshold);
  list.add("optimizer", static_cast<double>(c.q_optimizer.kind));
  list.add("learning_rate", c.q_optimizer.learning_rate);
  list.add("shaping", c.shaping ? 1 : 0);
  list.add("init_q_from_p", c.init_q_from_p ? 1 : 0);
  list.add("max_demonstrations", c.max_demonstrations);
  list.add("seed", static_cast<double>(c.seed));
  // Only a history above one frame is written, so a one-frame checkpoint keeps its bytes; a
  // file without the field is a one-frame run's, and loading it into another fails on the count.
  if (c.history > 1) {
    list.add("history", c.history);
    list.add("replay_stack_capacity", c.replay.stack_capacity);
  }
}

Status build_fields(const Agent& agent, const CheckpointField* task, int task_count,
                    FieldList* list) {
  if (task_count < 0 || task_count > kMaxFields / 2) {
    return Status::Error(StatusCode::kInvalidArgument, "checkpoint: %d task fields, allowed 0..%d",
                         task_count, kMaxFields / 2);
  }
  agent_fields(agent.config(), *list);
  for (int i = 0; i < task_count; ++i)
    list->add(task[i].name, task[i].value);
  return Status::Ok();
}

Status put_floats(ByteSink& sink, const float* data, size_t count) {
  return sink.write(data, count * sizeof(float));
}

// Each state slot's count must be its references: one per transition end and one for the
// agent's current state. A count too low would free a state still in use once a transition is
// overwritten, one too high would hold its slot forever. Checked in place (no memory to spare):
// every reference taken off, every count then zero, every reference put back. At K = 1 the
// states are the frame slots; above, the stack slots (whose frames check_stack_references
// checks).
Status check_reference_counts(const Replay::View& view, size_t size, uint32_t current_slot) {
  const bool stacks = view.history > 1;
  uint32_t* ref_counts = stacks ? view.stack_ref_counts : view.ref_counts;
  const size_t frames = static_cast<size_t>(stacks ? view.stack_capacity : view.frame_capacity);
  bool underflow = false;
  size_t taken = 0;  // transitions whose references are off
  for (; taken < size && !underflow; ++taken) {
    uint32_t& a = ref_counts[view.frame_index[taken]];
    if (a == 0) {
      underflow = true;
      break;
    }
    --a;
    uint32_t& b = ref_counts[view.next_frame_index[taken]];
    if (b == 0) {
      ++a;
      underflow = true;
      break;
    }
    --b;
  }
  bool current_taken = false;
  if (!underflow && current_slot != Replay::kNoSlot) {
    if (ref_counts[current_slot] == 0) {
      underflow = true;
    } else {
      --ref_counts[current_slot];
      current_taken = true;
    }
  }
  size_t extra_slot = frames;
  for (size_t slot = 0; !underflow && slot < frames && extra_slot == frames; ++slot) {
    if (ref_counts[slot] != 0) extra_slot = slot;
  }
  const uint32_t extra = extra_slot < frames ? ref_counts[extra_slot] : 0;
  if (current_taken) ++ref_counts[current_slot];
  for (size_t i = 0; i < taken; ++i) {
    ++ref_counts[view.frame_index[i]];
    ++ref_counts[view.next_frame_index[i]];
  }
  if (underflow) {
    return Status::Error(StatusCode::kDataLoss,
                         "checkpoint: %s slot counts fewer references than the transitions "
                         "make (transition %zu)",
                         stacks ? "stack" : "frame", taken);
  }
  if (extra_slot < frames) {
    return Status::Error(StatusCode::kDataLoss,
                         "checkpoint: %s slot %zu counts %u references more than it has",
                         stacks ? "stack" : "frame", extra_slot, extra);
  }
  return Status::Ok();
}

// K > 1: each frame slot's count must be the number of live stacks' entries that name it.
Status check_stack_references(const Replay::View& view) {
  const size_t history = static_cast<size_t>(view.history);
  const size_t stacks = static_cast<size_t>(view.stack_capacity);
  const uint32_t frames = static_cast<uint32_t>(view.frame_capacity);
  bool underflow = false;
  size_t taken = 0;  // entries whose references are off, in stack order
  for (size_t s = 0; s < stacks && !underflow; ++s) {
    if (view.stack_ref_counts[s] == 0) continue;
    for (size_t c = 0; c < history; ++c) {
      const uint32_t f = view.stack_frames[s * history + c];
      if (f >= frames || view.ref_counts[f] == 0) {
        underflow = true;
        break;
      }
      --view.ref_counts[f];
      ++taken;
    }
  }
  size_t extra_slot = frames;
  for (size_t f = 0; !underflow && f < frames && extra_slot == frames; ++f) {
    if (view.ref_counts[f] != 0) extra_slot = f;
  }
  const uint32_t extra = extra_slot < frames ? view.ref_counts[extra_slot] : 0;
  for (size_t s = 0; s < stacks && taken > 0; ++s) {
    if (view.stack_ref_counts[s] == 0) continue;
    for (size_t c = 0; c < history && taken > 0; ++c, --taken)
      ++view.ref_counts[view.stack_frames[s * history + c]];
  }
  if (underflow) {
    return Status::Error(StatusCode::kDataLoss,
                         "checkpoint: a frame slot counts fewer references than its stacks make");
  }
  if (extra_slot < frames) {
    return Status::Error(StatusCode::kDataLoss,
                         "checkpoint: frame slot %zu counts %u references more than its stacks "
                         "make",
                         extra_slot, extra);
  }
  return Status::Ok();
}

}  // namespace

Status save_checkpoint(const Agent& agent, const ProtocolState& protocol,
                       const CheckpointField* task_fields, int task_field_count, ByteSink& out) {
  FieldList fields;
  RLS_RETURN_IF_ERROR(build_fields(agent, task_fields, task_field_count, &fields));
  RLS_RETURN_IF_ERROR(out.write(kMagic, sizeof(kMagic)));
  RLS_RETURN_IF_ERROR(put(out, kCheckpointVersion));
  RLS_RETURN_IF_ERROR(put(out, uint32_t{0}));

  ChecksumSink sink(out);
  RLS_RETURN_IF_ERROR(put(sink, static_cast<uint32_t>(fields.count)));
  for (int i = 0; i < fields.count; ++i) {
    char name[kFieldNameBytes] = {};
    std::strncpy(name, fields.fields[i].name, kFieldNameBytes - 1);
    RLS_RETURN_IF_ERROR(sink.write(name, sizeof(name)));
    RLS_RETURN_IF_ERROR(put(sink, fields.fields[i].value));
  }
  const AgentCounters& c = agent.counters();
  const int64_t counters[] = {c.env_steps,
                              c.grad_steps,
                              c.target_updates,
                              c.episodes,
                              c.loss_count,
                              protocol.epoch,
                              protocol.score,
                              protocol.first_success_epoch,
                              protocol.step_in_epoch,
                              protocol.env_state};
  RLS_RETURN_IF_ERROR(sink.write(counters, sizeof(counters)));
  RLS_RETURN_IF_ERROR(put(sink, c.loss_accumulator));
  RLS_RETURN_IF_ERROR(put(sink, static_cast<uint32_t>(agent.potential_trained() ? 1 : 0)));
  RLS_RETURN_IF_ERROR(put(sink, agent.current_slot()));
  for (int i = 0; i < Agent::kStreamCount; ++i) {
    const Rng::State state = agent.stream(i).save();
    RLS_RETURN_IF_ERROR(put(sink, state.state));
    RLS_RETURN_IF_ERROR(put(sink, state.increment));
  }

  const Optimizer& optimizer = agent.q_optimizer();
  RLS_RETURN_IF_ERROR(put(sink, optimizer.step_count()));
  RLS_RETURN_IF_ERROR(put_floats(sink, optimizer.state(), optimizer.state_count()));
  const size_t parameters = agent.q().parameter_count();
  RLS_RETURN_IF_ERROR(put_floats(sink, agent.q().parameters(), parameters));
  RLS_RETURN_IF_ERROR(put_floats(sink, agent.q_target().parameters(), parameters));
  if (uses_potential(agent.config())) {
    RLS_RETURN_IF_ERROR(put_floats(sink, agent.p().parameters(), parameters));
  }

  const Replay::View replay = agent.replay().view();
  const size_t size = static_cast<size_t>(replay.size);
  const size_t frames = static_cast<size_t>(replay.frame_capacity);
  RLS_RETURN_IF_ERROR(put(sink, replay.size));
  RLS_RETURN_IF_ERROR(put(sink, replay.head));
  RLS_RETURN_IF_ERROR(sink.write(replay.frame_index, size * sizeof(uint32_t)));
  RLS_RETURN_IF_ERROR(sink.write(replay.next_frame_index, size * sizeof(uint32_t)));
  RLS_RETURN_IF_ERROR(sink.write(replay.actions, size));
  RLS_RETURN_IF_ERROR(sink.write(replay.rewards, size * sizeof(float)));
  RLS_RETURN_IF_ERROR(sink.write(replay.terminals, size));
  RLS_RETURN_IF_ERROR(sink.write(replay.ref_counts, frames * sizeof(uint32_t)));
  if (replay.potentials != nullptr)
    RLS_RETURN_IF_ERROR(put_floats(sink, replay.potentials, frames));
  // Only live frames: a young replay of a big grid is mostly empty slots.
  for (size_t slot = 0; slot < frames; ++slot) {
    if (replay.ref_counts[slot] == 0) continue;
    RLS_RETURN_IF_ERROR(sink.write(replay.frames + slot * kFrameBytes, kFrameBytes));
  }
  if (replay.history > 1) {
    const size_t stacks = static_cast<size_t>(replay.stack_capacity);
    const size_t history = static_cast<size_t>(replay.history);
    RLS_RETURN_IF_ERROR(sink.write(replay.stack_ref_counts, stacks * sizeof(uint32_t)));
    RLS_RETURN_IF_ERROR(put_floats(sink, replay.stack_potentials, stacks));
    for (size_t slot = 0; slot < stacks; ++slot) {
      if (replay.stack_ref_counts[slot] == 0) continue;
      RLS_RETURN_IF_ERROR(
          sink.write(replay.stack_frames + slot * history, history * sizeof(uint32_t)));
    }
  }

  const uint32_t crc = sink.crc();
  const uint64_t payload = sink.size();
  RLS_RETURN_IF_ERROR(put(out, crc));
  RLS_RETURN_IF_ERROR(put(out, payload));
  return out.write(kEndMagic, sizeof(kEndMagic));
}

Status load_checkpoint(Agent& agent, ProtocolState* protocol, const CheckpointField* task_fields,
                       int task_field_count, ByteSource& in) {
  char magic[8];
  RLS_RETURN_IF_ERROR(in.read(magic, sizeof(magic)));
  if (std::memcmp(magic, kMagic, sizeof(magic)) != 0) {
    return Status::Error(StatusCode::kDataLoss,
                         "checkpoint: not an rlshape checkpoint (bad magic)");
  }
  uint32_t version = 0;
  uint32_t reserved = 0;
  RLS_RETURN_IF_ERROR(get(in, &version));
  RLS_RETURN_IF_ERROR(get(in, &reserved));
  if (version != kCheckpointVersion) {
    return Status::Error(StatusCode::kDataLoss,
                         "checkpoint: format version %u, this build reads %u", version,
                         kCheckpointVersion);
  }
  // Outside the CRC: a damaged reserved word would pass unseen if it were not checked here.
  if (reserved != 0) {
    return Status::Error(StatusCode::kDataLoss, "checkpoint: reserved word %08x, expected 0",
                         reserved);
  }

  FieldList expected;
  RLS_RETURN_IF_ERROR(build_fields(agent, task_fields, task_field_count, &expected));
  ChecksumSource source(in);
  uint32_t field_count = 0;
  RLS_RETURN_IF_ERROR(get(source, &field_count));
  // Compared name by name first, so a file with a field more or less (a run with a history
  // above one frame holds two more) is refused by the field's name, not only by the count.
  const int common = field_count < static_cast<uint32_t>(expected.count)
                         ? static_cast<int>(field_count)
                         : expected.count;
  for (int i = 0; i < common; ++i) {
    char name[kFieldNameBytes];
    double value = 0;
    RLS_RETURN_IF_ERROR(source.read(name, sizeof(name)));
    RLS_RETURN_IF_ERROR(get(source, &value));
    // The writer's form exactly: the name, then zeros to the end of its 32 bytes (so a name
    // damaged after its NUL is not taken for the right one).
    size_t length = 0;
    while (length < sizeof(name) && name[length] != '\0')
      ++length;
    bool padded = length < sizeof(name);
    for (size_t k = length; padded && k < sizeof(name); ++k)
      padded = name[k] == '\0';
    name[kFieldNameBytes - 1] = '\0';
    if (!padded || std::strncmp(name, expected.fields[i].name, kFieldNameBytes - 1) != 0) {
      return Status::Error(StatusCode::kDataLoss, "checkpoint: field %d is '%s', expected '%s'", i,
                           name, expected.fields[i].name);
    }
    // Bit for bit, as the writer stores it: -0 is not a 0 any writer wrote.
    const double wanted = expected.fields[i].value;
    if (std::memcmp(&value, &wanted, sizeof(value)) != 0) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "checkpoint: %s is %.9g in the file but %.9g in this run", name, value,
                           expected.fields[i].value);
    }
  }
  if (field_count != static_cast<uint32_t>(expected.count)) {
    return Status::Error(StatusCode::kDataLoss, "checkpoint: %u configuration fields, expected %d",
                         field_count, expected.count);
  }
  int64_t counters[10];
  RLS_RETURN_IF_ERROR(source.read(counters, sizeof(counters)));
  for (int i = 0; i < 9; ++i) {  // env_state (the last) is the task's to check
    if (counters[i] < -1)
      return Status::Error(StatusCode::kDataLoss, "checkpoint: negative counter");
  }
  AgentCounters& c = agent.counters();
  c = AgentCounters();
  c.env_steps = counters[0];
  c.grad_steps = counters[1];
  c.target_updates = counters[2];
  c.episodes = counters[3];
  c.loss_count = counters[4];
  RLS_RETURN_IF_ERROR(get(source, &c.loss_accumulator));
  protocol->epoch = counters[5];
  protocol->score = counters[6];
  protocol->first_success_epoch = counters[7];
  protocol->step_in_epoch = counters[8];
  protocol->env_state = counters[9];
  if (protocol->score > protocol->epoch || protocol->first_success_epoch > protocol->epoch) {
    return Status::Error(StatusCode::kDataLoss, "checkpoint: score %lld after %lld epochs",
                         static_cast<long long>(protocol->score),
                         static_cast<long long>(protocol->epoch));
  }
  uint32_t trained = 0;
  uint32_t current_slot = 0;
  RLS_RETURN_IF_ERROR(get(source, &trained));
  RLS_RETURN_IF_ERROR(get(source, &current_slot));
  if (trained > 1)
    return Status::Error(StatusCode::kDataLoss, "checkpoint: bad P flag %u", trained);
  for (int i = 0; i < Agent::kStreamCount; ++i) {
    Rng::State state;
    RLS_RETURN_IF_ERROR(get(source, &state.state));
    RLS_RETURN_IF_ERROR(get(source, &state.increment));
    // PCG32 streams have odd increments; Rng::restore would quietly make an even one odd.
    if ((state.increment & 1u) == 0) {
      return Status::Error(StatusCode::kDataLoss,
                           "checkpoint: random stream %d has an even increment", i);
    }
    agent.stream(i).restore(state);
  }

  Optimizer& optimizer = agent.q_optimizer();
  uint64_t optimizer_steps = 0;
  RLS_RETURN_IF_ERROR(get(source, &optimizer_steps));
  optimizer.set_step_count(optimizer_steps);
  RLS_RETURN_IF_ERROR(source.read(optimizer.state(), optimizer.state_count() * sizeof(float)));
  const size_t parameter_bytes = agent.q().parameter_count() * sizeof(float);
  RLS_RETURN_IF_ERROR(source.read(agent.q().parameters(), parameter_bytes));
  RLS_RETURN_IF_ERROR(source.read(agent.q_target().parameters(), parameter_bytes));
  if (uses_potential(agent.config())) {
    RLS_RETURN_IF_ERROR(source.read(agent.p().parameters(), parameter_bytes));
  }

  Replay& replay = agent.replay();
  const Replay::View view = replay.view();
  int64_t size = 0;
  int64_t head = 0;
  RLS_RETURN_IF_ERROR(get(source, &size));
  RLS_RETURN_IF_ERROR(get(source, &head));
  if (size < 0 || size > replay.capacity()) {
    return Status::Error(StatusCode::kDataLoss, "checkpoint: replay holds %lld of %lld transitions",
                         static_cast<long long>(size), static_cast<long long>(replay.capacity()));
  }
  const size_t n = static_cast<size_t>(size);
  const size_t frames = static_cast<size_t>(view.frame_capacity);
  RLS_RETURN_IF_ERROR(source.read(view.frame_index, n * sizeof(uint32_t)));
  RLS_RETURN_IF_ERROR(source.read(view.next_frame_index, n * sizeof(uint32_t)));
  RLS_RETURN_IF_ERROR(source.read(view.actions, n));
  RLS_RETURN_IF_ERROR(source.read(view.rewards, n * sizeof(float)));
  RLS_RETURN_IF_ERROR(source.read(view.terminals, n));
  RLS_RETURN_IF_ERROR(source.read(view.ref_counts, frames * sizeof(uint32_t)));
  if (view.potentials != nullptr) {
    RLS_RETURN_IF_ERROR(source.read(view.potentials, frames * sizeof(float)));
  }
  for (size_t slot = 0; slot < frames; ++slot) {
    if (view.ref_counts[slot] == 0) continue;
    RLS_RETURN_IF_ERROR(source.read(view.frames + slot * kFrameBytes, kFrameBytes));
  }
  const size_t states = static_cast<size_t>(view.history > 1 ? view.stack_capacity : frames);
  if (view.history > 1) {
    const size_t history = static_cast<size_t>(view.history);
    RLS_RETURN_IF_ERROR(source.read(view.stack_ref_counts, states * sizeof(uint32_t)));
    RLS_RETURN_IF_ERROR(source.read(view.stack_potentials, states * sizeof(float)));
    for (size_t slot = 0; slot < states; ++slot) {
      if (view.stack_ref_counts[slot] == 0) continue;
      RLS_RETURN_IF_ERROR(
          source.read(view.stack_frames + slot * history, history * sizeof(uint32_t)));
    }
  }

  uint32_t stored_crc = 0;
  uint64_t stored_size = 0;
  char end_magic[8];
  const uint64_t payload = source.size();
  RLS_RETURN_IF_ERROR(get(in, &stored_crc));
  RLS_RETURN_IF_ERROR(get(in, &stored_size));
  RLS_RETURN_IF_ERROR(in.read(end_magic, sizeof(end_magic)));
  if (std::memcmp(end_magic, kEndMagic, sizeof(end_magic)) != 0 || stored_size != payload) {
    return Status::Error(StatusCode::kDataLoss, "checkpoint: trailer damaged (payload %llu B)",
                         static_cast<unsigned long long>(payload));
  }
  // A fuzz build skips the comparison (cmake/RlsFuzz.cmake): mutations must reach the checks
  // below.
#ifndef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  // The trailer was read from `in`, past the checksum: source.crc() is still the payload's.
  const uint32_t crc = source.crc();
  if (stored_crc != crc) {
    return Status::Error(StatusCode::kDataLoss, "checkpoint: CRC32 %08x in the file, %08x computed",
                         stored_crc, crc);
  }
#endif
  RLS_RETURN_IF_ERROR(replay.restore(size, head));
  const uint32_t* state_refs = view.history > 1 ? view.stack_ref_counts : view.ref_counts;
  if (current_slot != Replay::kNoSlot &&
      (current_slot >= states || state_refs[current_slot] == 0)) {
    return Status::Error(StatusCode::kDataLoss, "checkpoint: current %s slot %u is not live",
                         view.history > 1 ? "stack" : "frame", current_slot);
  }
  for (size_t i = 0; i < n; ++i) {
    if (view.actions[i] >= agent.config().actions) {
      return Status::Error(StatusCode::kDataLoss,
                           "checkpoint: transition %zu has action %u, the agent has %d", i,
                           view.actions[i], agent.config().actions);
    }
  }
  RLS_RETURN_IF_ERROR(check_reference_counts(view, n, current_slot));
  if (view.history > 1) RLS_RETURN_IF_ERROR(check_stack_references(view));
  agent.set_current_slot(current_slot);
  agent.set_potential_trained(trained == 1);
  return Status::Ok();
}

}  // namespace rls::models
