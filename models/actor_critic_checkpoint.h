// The sectioned checkpoint both actor-critics write (models/a2c_checkpoint.h,
// models/a3c_checkpoint.h), as templates over the learner: the configuration fields by name, the
// learner's state sections, the optimiser's step count, the protocol state and a CRC32. Each
// algorithm gives its own magic and name, so one's file is refused by the other's loader.
#pragma once

#include <cmath>
#include <cstring>

#include "models/a2c.h"
#include "models/a2c_protocol.h"
#include "models/checkpoint.h"
#include "runtime/byte_stream.h"
#include "runtime/checksum_stream.h"
#include "runtime/status.h"

namespace rls::models::sectioned {

constexpr int kNameBytes = 32;
constexpr int kMaxFields = 64;

struct Format {
  const char* name;  // "a2c": the errors' prefix
  char magic[8];
  uint32_t version;
};

struct Fields {
  CheckpointField fields[kMaxFields];
  int count = 0;
  void add(const char* name, double value) {
    if (count < kMaxFields) fields[count++] = CheckpointField{name, value};
  }
};

// Everything that changes the meaning or the size of what follows, then the task's.
inline Status build_fields(const Format& f, const A2cConfig& c, const CheckpointField* task,
                           int task_count, Fields* list) {
  if (task_count < 0 || task_count > kMaxFields / 2) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "%s checkpoint: %d task fields, allowed 0..%d", f.name, task_count,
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

inline Status put_name(ByteSink& sink, const char* text) {
  char name[kNameBytes] = {};
  std::strncpy(name, text, kNameBytes - 1);
  return sink.write(name, sizeof(name));
}

inline Status get_name(ByteSource& source, char (&name)[kNameBytes]) {
  RLS_RETURN_IF_ERROR(source.read(name, sizeof(name)));
  name[kNameBytes - 1] = '\0';
  return Status::Ok();
}

// The same fields, in the same order, with the same values.
inline Status check_fields(const Format& f, ByteSource& source, const Fields& expected) {
  uint32_t count = 0;
  RLS_RETURN_IF_ERROR(get(source, &count));
  if (count != static_cast<uint32_t>(expected.count)) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "%s checkpoint: %u configuration fields in the file, %d in this run",
                         f.name, count, expected.count);
  }
  for (int i = 0; i < expected.count; ++i) {
    char name[kNameBytes];
    double value = 0;
    RLS_RETURN_IF_ERROR(get_name(source, name));
    RLS_RETURN_IF_ERROR(get(source, &value));
    const CheckpointField& want = expected.fields[i];
    if (std::strcmp(name, want.name) != 0) {
      return Status::Error(StatusCode::kFailedPrecondition,
                           "%s checkpoint: field %d is '%s', expected '%s'", f.name, i, name,
                           want.name);
    }
    if (!(value == want.value)) {
      return Status::Error(StatusCode::kFailedPrecondition,
                           "%s checkpoint: %s is %.9g in the file but %.9g in this run", f.name,
                           name, value, want.value);
    }
  }
  return Status::Ok();
}

// The magic and the version, before the checksummed part.
inline Status check_header(const Format& f, ByteSource& in) {
  char magic[sizeof(f.magic)];
  RLS_RETURN_IF_ERROR(in.read(magic, sizeof(magic)));
  if (std::memcmp(magic, f.magic, sizeof(magic)) != 0) {
    return Status::Error(StatusCode::kDataLoss, "%s checkpoint: not an %s checkpoint (magic)",
                         f.name, f.name);
  }
  uint32_t version = 0;
  RLS_RETURN_IF_ERROR(get(in, &version));
  if (version != f.version) {
    return Status::Error(StatusCode::kDataLoss, "%s checkpoint: version %u, this build reads %u",
                         f.name, version, f.version);
  }
  return Status::Ok();
}

// After the checksummed part: the CRC, nothing more, and a protocol state a run reaches.
inline Status check_end(const Format& f, uint32_t computed, ByteSource& in,
                        const A2cProtocolState& state) {
  uint32_t stored = 0;
  RLS_RETURN_IF_ERROR(get(in, &stored));
  if (stored != computed) {
    return Status::Error(StatusCode::kDataLoss,
                         "%s checkpoint: CRC32 %08x in the file, %08x computed", f.name, stored,
                         computed);
  }
  uint8_t extra = 0;
  if (in.read(&extra, 1).ok()) {
    return Status::Error(StatusCode::kDataLoss, "%s checkpoint: bytes after the end", f.name);
  }
  if (state.epoch < 0 || state.score < 0 || state.score > state.epoch || state.sampled_score < 0 ||
      state.sampled_score > state.epoch || state.first_success_epoch < -1 ||
      state.first_success_epoch > state.epoch) {
    return Status::Error(StatusCode::kDataLoss, "%s checkpoint: protocol state out of range",
                         f.name);
  }
  return Status::Ok();
}

template <typename Learner>
Status save(const Format& f, Learner& learner, const A2cProtocolState& protocol,
            const CheckpointField* task_fields, int task_field_count, ByteSink& out) {
  Fields fields;
  RLS_RETURN_IF_ERROR(build_fields(f, learner.config(), task_fields, task_field_count, &fields));
  RLS_RETURN_IF_ERROR(out.write(f.magic, sizeof(f.magic)));
  RLS_RETURN_IF_ERROR(put(out, f.version));
  ChecksumSink sink(out);
  RLS_RETURN_IF_ERROR(put(sink, static_cast<uint32_t>(fields.count)));
  for (int i = 0; i < fields.count; ++i) {
    RLS_RETURN_IF_ERROR(put_name(sink, fields.fields[i].name));
    RLS_RETURN_IF_ERROR(put(sink, fields.fields[i].value));
  }
  typename Learner::StateSection sections[Learner::kMaxStateSections];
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

// Reads the sections in place, then the learner's own check_loaded_state().
template <typename Learner>
Status load(const Format& f, Learner& learner, A2cProtocolState* protocol,
            const CheckpointField* task_fields, int task_field_count, ByteSource& in) {
  Fields fields;
  RLS_RETURN_IF_ERROR(build_fields(f, learner.config(), task_fields, task_field_count, &fields));
  RLS_RETURN_IF_ERROR(check_header(f, in));
  ChecksumSource source(in);
  RLS_RETURN_IF_ERROR(check_fields(f, source, fields));
  typename Learner::StateSection sections[Learner::kMaxStateSections];
  const int count = learner.state_sections(sections);
  uint32_t file_count = 0;
  RLS_RETURN_IF_ERROR(get(source, &file_count));
  if (file_count != static_cast<uint32_t>(count)) {
    return Status::Error(StatusCode::kDataLoss, "%s checkpoint: %u sections, expected %d", f.name,
                         file_count, count);
  }
  for (int i = 0; i < count; ++i) {
    char name[kNameBytes];
    uint64_t bytes = 0;
    RLS_RETURN_IF_ERROR(get_name(source, name));
    RLS_RETURN_IF_ERROR(get(source, &bytes));
    if (std::strcmp(name, sections[i].name) != 0 || bytes != sections[i].bytes) {
      return Status::Error(StatusCode::kDataLoss,
                           "%s checkpoint: section %d is '%s' of %llu B, expected '%s' of %zu B",
                           f.name, i, name, static_cast<unsigned long long>(bytes),
                           sections[i].name, sections[i].bytes);
    }
    RLS_RETURN_IF_ERROR(source.read(sections[i].data, sections[i].bytes));
  }
  uint64_t steps = 0;
  RLS_RETURN_IF_ERROR(get(source, &steps));
  learner.optimizer().set_step_count(steps);
  A2cProtocolState state;
  RLS_RETURN_IF_ERROR(get(source, &state));
  RLS_RETURN_IF_ERROR(check_end(f, source.crc(), in, state));
  RLS_RETURN_IF_ERROR(learner.check_loaded_state());
  *protocol = state;
  return Status::Ok();
}

// A section read without its learner: its name, where its bytes go and how many the file must
// hold; `found` is set when the file had it.
struct WantedSection {
  const char* name;
  void* data;
  size_t bytes;
  bool found;
};

// Reads a checkpoint without binding its learner (export and eval, which need its networks but
// not its environments): the magic, version, configuration fields, CRC, end and protocol state
// are checked as load() checks them; the sections named in `wanted` are copied (their sizes
// checked) and every other is read through a small buffer for the CRC. The caller checks `found`
// for those it needs.
inline Status read_sections(const Format& f, const A2cConfig& config,
                            const CheckpointField* task_fields, int task_field_count,
                            ByteSource& in, WantedSection* wanted, int wanted_count,
                            A2cProtocolState* protocol) {
  Fields fields;
  RLS_RETURN_IF_ERROR(build_fields(f, config, task_fields, task_field_count, &fields));
  RLS_RETURN_IF_ERROR(check_header(f, in));
  ChecksumSource source(in);
  RLS_RETURN_IF_ERROR(check_fields(f, source, fields));
  for (int w = 0; w < wanted_count; ++w)
    wanted[w].found = false;
  uint32_t count = 0;
  RLS_RETURN_IF_ERROR(get(source, &count));
  if (count > static_cast<uint32_t>(kMaxFields)) {
    return Status::Error(StatusCode::kDataLoss, "%s checkpoint: %u sections, at most %d", f.name,
                         count, kMaxFields);
  }
  for (uint32_t i = 0; i < count; ++i) {
    char name[kNameBytes];
    uint64_t bytes = 0;
    RLS_RETURN_IF_ERROR(get_name(source, name));
    RLS_RETURN_IF_ERROR(get(source, &bytes));
    WantedSection* section = nullptr;
    for (int w = 0; w < wanted_count; ++w) {
      if (std::strcmp(name, wanted[w].name) == 0) section = &wanted[w];
    }
    if (section != nullptr) {
      if (section->found || bytes != section->bytes) {
        return Status::Error(StatusCode::kDataLoss,
                             "%s checkpoint: section '%s' of %llu B, expected one of %zu B", f.name,
                             name, static_cast<unsigned long long>(bytes), section->bytes);
      }
      RLS_RETURN_IF_ERROR(source.read(section->data, section->bytes));
      section->found = true;
      continue;
    }
    uint8_t skip[4096];
    while (bytes > 0) {
      const size_t n = bytes < sizeof(skip) ? static_cast<size_t>(bytes) : sizeof(skip);
      RLS_RETURN_IF_ERROR(source.read(skip, n));
      bytes -= n;
    }
  }
  uint64_t steps = 0;
  RLS_RETURN_IF_ERROR(get(source, &steps));
  A2cProtocolState state;
  RLS_RETURN_IF_ERROR(get(source, &state));
  RLS_RETURN_IF_ERROR(check_end(f, source.crc(), in, state));
  if (protocol != nullptr) *protocol = state;
  return Status::Ok();
}

}  // namespace rls::models::sectioned
