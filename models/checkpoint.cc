#include "models/checkpoint.h"

#include <cstring>

#include "models/replay_references.h"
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

// The two ends of the one walk over the payload (walk_payload below): the writer puts each part
// into the checksummed sink, the reader fills the same part from the checksummed source, with the
// same sizes in the same order, so the file's layout is written down once. The reader also runs
// the check each part needs before the next is read, whose size may depend on it (kLoads).
class PayloadWriter {
 public:
  static constexpr bool kLoads = false;
  explicit PayloadWriter(ByteSink& sink) : sink_(sink) {}
  Status bytes(const void* data, size_t count) { return sink_.write(data, count); }
  template <typename T>
  Status value(const T& v) {
    return sink_.write(&v, sizeof(T));
  }

 private:
  ByteSink& sink_;
};

class PayloadReader {
 public:
  static constexpr bool kLoads = true;
  explicit PayloadReader(ByteSource& source) : source_(source) {}
  Status bytes(void* data, size_t count) { return source_.read(data, count); }
  template <typename T>
  Status value(T& v) {
    return source_.read(&v, sizeof(T));
  }

 private:
  ByteSource& source_;
};

// What a load applies or checks only once the whole payload is read and its CRC matched.
struct DeferredState {
  uint32_t potential_trained = 0;
  uint32_t current_slot = Replay::kNoSlot;
  int64_t replay_size = 0;
  int64_t replay_head = 0;
};

// The counters (the agent's, then the protocol's, as one array), the P flag, the agent's current
// state and the random streams. AgentT and ProtocolT are const for the writer.
template <typename Io, typename AgentT, typename ProtocolT>
Status walk_counters(Io& io, AgentT& agent, ProtocolT& protocol, DeferredState* tail) {
  auto& c = agent.counters();
  int64_t counters[10] = {c.env_steps,
                          c.grad_steps,
                          c.target_updates,
                          c.episodes,
                          c.loss_count,
                          protocol.epoch,
                          protocol.score,
                          protocol.first_success_epoch,
                          protocol.step_in_epoch,
                          protocol.env_state};
  RLS_RETURN_IF_ERROR(io.bytes(counters, sizeof(counters)));
  if constexpr (Io::kLoads) {
    for (int i = 0; i < 9; ++i) {  // env_state (the last) is the task's to check
      if (counters[i] < -1)
        return Status::Error(StatusCode::kDataLoss, "checkpoint: negative counter");
    }
    c = AgentCounters();
    c.env_steps = counters[0];
    c.grad_steps = counters[1];
    c.target_updates = counters[2];
    c.episodes = counters[3];
    c.loss_count = counters[4];
  }
  RLS_RETURN_IF_ERROR(io.value(c.loss_accumulator));
  if constexpr (Io::kLoads) {
    protocol.epoch = counters[5];
    protocol.score = counters[6];
    protocol.first_success_epoch = counters[7];
    protocol.step_in_epoch = counters[8];
    protocol.env_state = counters[9];
    if (protocol.score > protocol.epoch || protocol.first_success_epoch > protocol.epoch) {
      return Status::Error(StatusCode::kDataLoss, "checkpoint: score %lld after %lld epochs",
                           static_cast<long long>(protocol.score),
                           static_cast<long long>(protocol.epoch));
    }
  }
  tail->potential_trained = agent.potential_trained() ? 1 : 0;
  tail->current_slot = agent.current_slot();
  RLS_RETURN_IF_ERROR(io.value(tail->potential_trained));
  RLS_RETURN_IF_ERROR(io.value(tail->current_slot));
  if (Io::kLoads && tail->potential_trained > 1) {
    return Status::Error(StatusCode::kDataLoss, "checkpoint: bad P flag %u",
                         tail->potential_trained);
  }
  for (int i = 0; i < Agent::kStreamCount; ++i) {
    Rng::State state = agent.stream(i).save();
    RLS_RETURN_IF_ERROR(io.value(state.state));
    RLS_RETURN_IF_ERROR(io.value(state.increment));
    if constexpr (Io::kLoads) {
      // PCG32 streams have odd increments; Rng::restore would quietly make an even one odd.
      if ((state.increment & 1u) == 0) {
        return Status::Error(StatusCode::kDataLoss,
                             "checkpoint: random stream %d has an even increment", i);
      }
      agent.stream(i).restore(state);
    }
  }
  return Status::Ok();
}

// The optimiser's step count and state, then the parameters of Q, Q' and (where it exists) P.
template <typename Io, typename AgentT>
Status walk_networks(Io& io, AgentT& agent) {
  auto& optimizer = agent.q_optimizer();
  uint64_t optimizer_steps = optimizer.step_count();
  RLS_RETURN_IF_ERROR(io.value(optimizer_steps));
  if constexpr (Io::kLoads) optimizer.set_step_count(optimizer_steps);
  RLS_RETURN_IF_ERROR(io.bytes(optimizer.state(), optimizer.state_count() * sizeof(float)));
  const size_t parameter_bytes = agent.q().parameter_count() * sizeof(float);
  RLS_RETURN_IF_ERROR(io.bytes(agent.q().parameters(), parameter_bytes));
  RLS_RETURN_IF_ERROR(io.bytes(agent.q_target().parameters(), parameter_bytes));
  if (uses_potential(agent.config())) {
    RLS_RETURN_IF_ERROR(io.bytes(agent.p().parameters(), parameter_bytes));
  }
  return Status::Ok();
}

// The replay: its size and head, the transitions, each frame slot's count (and cached potential),
// the live frames only (a young replay of a big grid is mostly empty slots), and at K > 1 the
// stack slots likewise.
template <typename Io, typename AgentT>
Status walk_replay(Io& io, AgentT& agent, DeferredState* tail) {
  const Replay::View view = agent.replay().view();
  tail->replay_size = view.size;
  tail->replay_head = view.head;
  RLS_RETURN_IF_ERROR(io.value(tail->replay_size));
  RLS_RETURN_IF_ERROR(io.value(tail->replay_head));
  const int64_t capacity = agent.replay().capacity();
  if (Io::kLoads && (tail->replay_size < 0 || tail->replay_size > capacity)) {
    return Status::Error(StatusCode::kDataLoss, "checkpoint: replay holds %lld of %lld transitions",
                         static_cast<long long>(tail->replay_size),
                         static_cast<long long>(capacity));
  }
  const size_t n = static_cast<size_t>(tail->replay_size);
  const size_t frames = static_cast<size_t>(view.frame_capacity);
  RLS_RETURN_IF_ERROR(io.bytes(view.frame_index, n * sizeof(uint32_t)));
  RLS_RETURN_IF_ERROR(io.bytes(view.next_frame_index, n * sizeof(uint32_t)));
  RLS_RETURN_IF_ERROR(io.bytes(view.actions, n));
  RLS_RETURN_IF_ERROR(io.bytes(view.rewards, n * sizeof(float)));
  RLS_RETURN_IF_ERROR(io.bytes(view.terminals, n));
  RLS_RETURN_IF_ERROR(io.bytes(view.ref_counts, frames * sizeof(uint32_t)));
  if (view.potentials != nullptr) {
    RLS_RETURN_IF_ERROR(io.bytes(view.potentials, frames * sizeof(float)));
  }
  for (size_t slot = 0; slot < frames; ++slot) {
    if (view.ref_counts[slot] == 0) continue;
    RLS_RETURN_IF_ERROR(io.bytes(view.frames + slot * kFrameBytes, kFrameBytes));
  }
  if (view.history > 1) {
    const size_t stacks = static_cast<size_t>(view.stack_capacity);
    const size_t history = static_cast<size_t>(view.history);
    RLS_RETURN_IF_ERROR(io.bytes(view.stack_ref_counts, stacks * sizeof(uint32_t)));
    RLS_RETURN_IF_ERROR(io.bytes(view.stack_potentials, stacks * sizeof(float)));
    for (size_t slot = 0; slot < stacks; ++slot) {
      if (view.stack_ref_counts[slot] == 0) continue;
      RLS_RETURN_IF_ERROR(io.bytes(view.stack_frames + slot * history, history * sizeof(uint32_t)));
    }
  }
  return Status::Ok();
}

// The payload after the configuration fields, in file order: the one list of what a checkpoint
// holds, walked by save (PayloadWriter, a const agent) and by load (PayloadReader).
template <typename Io, typename AgentT, typename ProtocolT>
Status walk_payload(Io& io, AgentT& agent, ProtocolT& protocol, DeferredState* tail) {
  RLS_RETURN_IF_ERROR(walk_counters(io, agent, protocol, tail));
  RLS_RETURN_IF_ERROR(walk_networks(io, agent));
  return walk_replay(io, agent, tail);
}

Status write_fields(const FieldList& fields, ByteSink& sink) {
  RLS_RETURN_IF_ERROR(put(sink, static_cast<uint32_t>(fields.count)));
  for (int i = 0; i < fields.count; ++i) {
    char name[kFieldNameBytes] = {};
    std::strncpy(name, fields.fields[i].name, kFieldNameBytes - 1);
    RLS_RETURN_IF_ERROR(sink.write(name, sizeof(name)));
    RLS_RETURN_IF_ERROR(put(sink, fields.fields[i].value));
  }
  return Status::Ok();
}

// The file's configuration fields against the run's, name by name and bit for bit.
Status check_fields(const FieldList& expected, ByteSource& source) {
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
  return Status::Ok();
}

Status read_header(ByteSource& in) {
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
  return Status::Ok();
}

// The trailer after the payload, read from `in` past the checksum: the CRC32 and the size of the
// payload `source` read, and the end magic.
Status read_trailer(ByteSource& in, const ChecksumSource& source) {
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
  // after it.
#ifndef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  const uint32_t crc = source.crc();
  if (stored_crc != crc) {
    return Status::Error(StatusCode::kDataLoss, "checkpoint: CRC32 %08x in the file, %08x computed",
                         stored_crc, crc);
  }
#else
  (void)stored_crc;
#endif
  return Status::Ok();
}

// The replay's indices rebuilt and every reference the loaded payload makes checked, then the
// agent's current state and P flag set.
Status restore_replay(Agent& agent, const DeferredState& tail) {
  Replay& replay = agent.replay();
  RLS_RETURN_IF_ERROR(replay.restore(tail.replay_size, tail.replay_head));
  const Replay::View view = replay.view();
  const size_t n = static_cast<size_t>(tail.replay_size);
  const size_t states =
      static_cast<size_t>(view.history > 1 ? view.stack_capacity : view.frame_capacity);
  const uint32_t* state_refs = view.history > 1 ? view.stack_ref_counts : view.ref_counts;
  const uint32_t current_slot = tail.current_slot;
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
  RLS_RETURN_IF_ERROR(check_replay_references(view, n, current_slot));
  agent.set_current_slot(current_slot);
  agent.set_potential_trained(tail.potential_trained == 1);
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
  RLS_RETURN_IF_ERROR(write_fields(fields, sink));
  PayloadWriter writer(sink);
  DeferredState written;  // filled by the walk, needed only by a load
  RLS_RETURN_IF_ERROR(walk_payload(writer, agent, protocol, &written));

  const uint32_t crc = sink.crc();
  const uint64_t payload = sink.size();
  RLS_RETURN_IF_ERROR(put(out, crc));
  RLS_RETURN_IF_ERROR(put(out, payload));
  return out.write(kEndMagic, sizeof(kEndMagic));
}

Status load_checkpoint(Agent& agent, ProtocolState* protocol, const CheckpointField* task_fields,
                       int task_field_count, ByteSource& in) {
  RLS_RETURN_IF_ERROR(read_header(in));
  FieldList expected;
  RLS_RETURN_IF_ERROR(build_fields(agent, task_fields, task_field_count, &expected));
  ChecksumSource source(in);
  RLS_RETURN_IF_ERROR(check_fields(expected, source));
  PayloadReader reader(source);
  DeferredState tail;
  RLS_RETURN_IF_ERROR(walk_payload(reader, agent, *protocol, &tail));
  RLS_RETURN_IF_ERROR(read_trailer(in, source));
  return restore_replay(agent, tail);
}

}  // namespace rls::models
