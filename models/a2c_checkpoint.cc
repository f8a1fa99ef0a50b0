#include "models/a2c_checkpoint.h"

#include <cmath>
#include <cstring>

#include "runtime/checksum_stream.h"

namespace rls::models {
namespace {

constexpr char kMagic[8] = {'R', 'L', 'S', 'A', '2', 'C', 'K', '1'};
constexpr int kNameBytes = 32;
constexpr int kMaxFields = 64;

struct Fields {
  CheckpointField fields[kMaxFields];
  int count = 0;
  void add(const char* name, double value) {
    if (count < kMaxFields) fields[count++] = CheckpointField{name, value};
  }
};

// Everything that changes the meaning or the size of what follows, then the task's.
Status build_fields(const A2cConfig& c, const CheckpointField* task, int task_count, Fields* list) {
  if (task_count < 0 || task_count > kMaxFields / 2) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "a2c checkpoint: %d task fields, allowed 0..%d", task_count,
                         kMaxFields / 2);
  }
  list->add("actions", c.actions);
  list->add("history", c.history);
  list->add("actors", c.actors);
  list->add("rollout", c.rollout);
  list->add("gamma", c.gamma);
  list->add("value_coef", c.loss.value_coef);
  list->add("entropy_coef", c.loss.entropy_coef);
  list->add("advantage_norm", c.loss.normalise_advantage ? 1 : 0);
  list->add("max_grad_norm", c.max_grad_norm);
  list->add("optimizer", static_cast<double>(c.optimizer.kind));
  list->add("learning_rate", c.optimizer.learning_rate);
  list->add("rmsprop_rho", c.optimizer.rho);
  list->add("rmsprop_epsilon", c.optimizer.epsilon);
  list->add("shaping", c.shaping ? 1 : 0);
  list->add("max_demonstrations", c.max_demonstrations);
  list->add("seed", static_cast<double>(c.seed));
  for (int i = 0; i < task_count; ++i)
    list->add(task[i].name, task[i].value);
  return Status::Ok();
}

template <typename T>
Status put(ByteSink& sink, const T& value) {
  return sink.write(&value, sizeof(T));
}
template <typename T>
Status get(ByteSource& source, T* value) {
  return source.read(value, sizeof(T));
}

Status put_name(ByteSink& sink, const char* text) {
  char name[kNameBytes] = {};
  std::strncpy(name, text, kNameBytes - 1);
  return sink.write(name, sizeof(name));
}

Status get_name(ByteSource& source, char (&name)[kNameBytes]) {
  RLS_RETURN_IF_ERROR(source.read(name, sizeof(name)));
  name[kNameBytes - 1] = '\0';
  return Status::Ok();
}

// The same fields, in the same order, with the same values.
Status check_fields(ByteSource& source, const Fields& expected) {
  uint32_t count = 0;
  RLS_RETURN_IF_ERROR(get(source, &count));
  if (count != static_cast<uint32_t>(expected.count)) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "a2c checkpoint: %u configuration fields in the file, %d in this run",
                         count, expected.count);
  }
  for (int i = 0; i < expected.count; ++i) {
    char name[kNameBytes];
    double value = 0;
    RLS_RETURN_IF_ERROR(get_name(source, name));
    RLS_RETURN_IF_ERROR(get(source, &value));
    const CheckpointField& want = expected.fields[i];
    if (std::strcmp(name, want.name) != 0) {
      return Status::Error(StatusCode::kFailedPrecondition,
                           "a2c checkpoint: field %d is '%s', expected '%s'", i, name, want.name);
    }
    if (!(value == want.value)) {
      return Status::Error(StatusCode::kFailedPrecondition,
                           "a2c checkpoint: %s is %.9g in the file but %.9g in this run", name,
                           value, want.value);
    }
  }
  return Status::Ok();
}

}  // namespace

Status save_a2c_checkpoint(A2c& learner, const A2cProtocolState& protocol,
                           const CheckpointField* task_fields, int task_field_count,
                           ByteSink& out) {
  Fields fields;
  RLS_RETURN_IF_ERROR(build_fields(learner.config(), task_fields, task_field_count, &fields));
  RLS_RETURN_IF_ERROR(out.write(kMagic, sizeof(kMagic)));
  RLS_RETURN_IF_ERROR(put(out, kA2cCheckpointVersion));
  ChecksumSink sink(out);
  RLS_RETURN_IF_ERROR(put(sink, static_cast<uint32_t>(fields.count)));
  for (int i = 0; i < fields.count; ++i) {
    RLS_RETURN_IF_ERROR(put_name(sink, fields.fields[i].name));
    RLS_RETURN_IF_ERROR(put(sink, fields.fields[i].value));
  }
  A2c::StateSection sections[A2c::kMaxStateSections];
  const int count = learner.state_sections(sections);
  RLS_RETURN_IF_ERROR(put(sink, static_cast<uint32_t>(count)));
  for (int i = 0; i < count; ++i) {
    RLS_RETURN_IF_ERROR(put_name(sink, sections[i].name));
    RLS_RETURN_IF_ERROR(put(sink, static_cast<uint64_t>(sections[i].bytes)));
    RLS_RETURN_IF_ERROR(sink.write(sections[i].data, sections[i].bytes));
  }
  RLS_RETURN_IF_ERROR(put(sink, learner.optimizer().step_count()));
  RLS_RETURN_IF_ERROR(put(sink, protocol));
  return put(out, sink.crc());
}

Status load_a2c_checkpoint(A2c& learner, A2cProtocolState* protocol,
                           const CheckpointField* task_fields, int task_field_count,
                           ByteSource& in) {
  Fields fields;
  RLS_RETURN_IF_ERROR(build_fields(learner.config(), task_fields, task_field_count, &fields));
  char magic[sizeof(kMagic)];
  RLS_RETURN_IF_ERROR(in.read(magic, sizeof(magic)));
  if (std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) {
    return Status::Error(StatusCode::kDataLoss, "a2c checkpoint: not an A2C checkpoint (magic)");
  }
  uint32_t version = 0;
  RLS_RETURN_IF_ERROR(get(in, &version));
  if (version != kA2cCheckpointVersion) {
    return Status::Error(StatusCode::kDataLoss, "a2c checkpoint: version %u, this build reads %u",
                         version, kA2cCheckpointVersion);
  }
  ChecksumSource source(in);
  RLS_RETURN_IF_ERROR(check_fields(source, fields));
  A2c::StateSection sections[A2c::kMaxStateSections];
  const int count = learner.state_sections(sections);
  uint32_t file_count = 0;
  RLS_RETURN_IF_ERROR(get(source, &file_count));
  if (file_count != static_cast<uint32_t>(count)) {
    return Status::Error(StatusCode::kDataLoss, "a2c checkpoint: %u sections, expected %d",
                         file_count, count);
  }
  for (int i = 0; i < count; ++i) {
    char name[kNameBytes];
    uint64_t bytes = 0;
    RLS_RETURN_IF_ERROR(get_name(source, name));
    RLS_RETURN_IF_ERROR(get(source, &bytes));
    if (std::strcmp(name, sections[i].name) != 0 || bytes != sections[i].bytes) {
      return Status::Error(StatusCode::kDataLoss,
                           "a2c checkpoint: section %d is '%s' of %llu B, expected '%s' of %zu B",
                           i, name, static_cast<unsigned long long>(bytes), sections[i].name,
                           sections[i].bytes);
    }
    RLS_RETURN_IF_ERROR(source.read(sections[i].data, sections[i].bytes));
  }
  uint64_t steps = 0;
  RLS_RETURN_IF_ERROR(get(source, &steps));
  learner.optimizer().set_step_count(steps);
  A2cProtocolState state;
  RLS_RETURN_IF_ERROR(get(source, &state));
  const uint32_t computed = source.crc();
  uint32_t stored = 0;
  RLS_RETURN_IF_ERROR(get(in, &stored));
  if (stored != computed) {
    return Status::Error(StatusCode::kDataLoss,
                         "a2c checkpoint: CRC32 %08x in the file, %08x computed", stored, computed);
  }
  uint8_t extra = 0;
  if (in.read(&extra, 1).ok()) {
    return Status::Error(StatusCode::kDataLoss, "a2c checkpoint: bytes after the end");
  }
  if (state.epoch < 0 || state.score < 0 || state.score > state.epoch || state.sampled_score < 0 ||
      state.sampled_score > state.epoch || state.first_success_epoch < -1 ||
      state.first_success_epoch > state.epoch) {
    return Status::Error(StatusCode::kDataLoss, "a2c checkpoint: protocol state out of range");
  }
  RLS_RETURN_IF_ERROR(learner.check_loaded_state());
  *protocol = state;
  return Status::Ok();
}

}  // namespace rls::models
