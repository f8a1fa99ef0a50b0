#include "env/external_protocol.h"

#include <cmath>
#include <cstring>

namespace rls::external {
namespace {

// Hello reply offsets (docs/PROTOCOL.md).
constexpr size_t kMagicAt = 4;
constexpr size_t kVersionAt = 8;
constexpr size_t kFieldsAt = 12;  // actions, width, height, channels, flags, state bytes, ...

bool is_request(uint8_t kind) {
  return kind >= static_cast<uint8_t>(Kind::kHello) && kind <= static_cast<uint8_t>(Kind::kClose);
}

}  // namespace

const char* kind_name(Kind kind) {
  switch (kind) {
    case Kind::kHello:
      return "hello";
    case Kind::kReset:
      return "reset";
    case Kind::kStep:
      return "step";
    case Kind::kTeacher:
      return "teacher";
    case Kind::kSave:
      return "save";
    case Kind::kRestore:
      return "restore";
    case Kind::kClose:
      return "close";
    case Kind::kError:
      return "error";
  }
  return "?";
}

bool Hello::operator==(const Hello& o) const {
  return version == o.version && actions == o.actions && width == o.width && height == o.height &&
         channels == o.channels && flags == o.flags && state_bytes == o.state_bytes &&
         states == o.states && teacher_steps == o.teacher_steps;
}

uint32_t read_u32(const uint8_t* b) {
  return static_cast<uint32_t>(b[0]) | static_cast<uint32_t>(b[1]) << 8 |
         static_cast<uint32_t>(b[2]) << 16 | static_cast<uint32_t>(b[3]) << 24;
}

void write_u32(uint32_t value, uint8_t* out) {
  out[0] = static_cast<uint8_t>(value);
  out[1] = static_cast<uint8_t>(value >> 8);
  out[2] = static_cast<uint8_t>(value >> 16);
  out[3] = static_cast<uint8_t>(value >> 24);
}

size_t request_bytes(Kind kind, const Hello& hello) {
  switch (kind) {
    case Kind::kHello:
      return kHelloRequestBytes;
    case Kind::kStep:
      return kStepRequestBytes;
    case Kind::kRestore:
      return kHeadBytes + hello.state_bytes;
    default:
      return kHeadBytes;
  }
}

size_t reply_bytes(Kind kind, const Hello& hello) {
  switch (kind) {
    case Kind::kHello:
      return kHelloReplyBytes;
    case Kind::kReset:
      return kResetReplyBytes;
    case Kind::kStep:
      return kStepReplyBytes;
    case Kind::kTeacher:
      return kTeacherReplyBytes;
    case Kind::kSave:
      return kHeadBytes + hello.state_bytes;
    case Kind::kError:
      return kErrorReplyBytes;
    case Kind::kRestore:
    case Kind::kClose:
      return kHeadBytes;
  }
  return kHeadBytes;
}

size_t max_request_bytes(const Hello& hello) {
  const size_t restore = kHeadBytes + hello.state_bytes;
  return restore > kStepRequestBytes ? restore : kStepRequestBytes;
}

size_t max_reply_bytes(const Hello& hello) {
  const size_t save = kHeadBytes + hello.state_bytes;
  return save > kStepReplyBytes ? save : kStepReplyBytes;
}

size_t write_head(Kind kind, uint8_t* out) {
  out[0] = static_cast<uint8_t>(kind);
  out[1] = out[2] = out[3] = 0;
  return kHeadBytes;
}

size_t write_request(Kind kind, uint32_t argument, const uint8_t* state, const Hello& hello,
                     uint8_t* out) {
  write_head(kind, out);
  if (kind == Kind::kHello || kind == Kind::kStep) {
    write_u32(argument, out + kHeadBytes);
  } else if (kind == Kind::kRestore && hello.state_bytes > 0) {
    std::memcpy(out + kHeadBytes, state, hello.state_bytes);
  }
  return request_bytes(kind, hello);
}

Status read_reply_head(const uint8_t* head, Kind expected, Kind* kind) {
  const bool known =
      head[0] == static_cast<uint8_t>(expected) || head[0] == static_cast<uint8_t>(Kind::kError);
  if (!known || head[1] != 0 || head[2] != 0 || head[3] != 0) {
    return Status::Error(
        StatusCode::kDataLoss,
        "its reply to %s begins %02x %02x %02x %02x, not the %s head %02x 00 00 00",
        kind_name(expected), head[0], head[1], head[2], head[3], kind_name(expected),
        static_cast<unsigned>(expected));
  }
  *kind = static_cast<Kind>(head[0]);
  return Status::Ok();
}

Status read_hello(const uint8_t* bytes, Hello* hello) {
  if (std::memcmp(bytes + kMagicAt, kHelloMagic, sizeof(kHelloMagic)) != 0) {
    return Status::Error(StatusCode::kDataLoss,
                         "its hello has magic %02x %02x %02x %02x, not \"RLSE\"", bytes[kMagicAt],
                         bytes[kMagicAt + 1], bytes[kMagicAt + 2], bytes[kMagicAt + 3]);
  }
  Hello h;
  h.version = read_u32(bytes + kVersionAt);
  uint32_t* fields[] = {&h.actions, &h.width,       &h.height, &h.channels,
                        &h.flags,   &h.state_bytes, &h.states, &h.teacher_steps};
  for (size_t i = 0; i < sizeof(fields) / sizeof(fields[0]); ++i)
    *fields[i] = read_u32(bytes + kFieldsAt + 4 * i);
  if (h.version != kProtocolVersion) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "it speaks protocol version %u, this build speaks %u", h.version,
                         kProtocolVersion);
  }
  if (h.actions < kMinActions || h.actions > kMaxActions) {
    return Status::Error(StatusCode::kOutOfRange, "its hello says %u actions, allowed %u..%u",
                         h.actions, kMinActions, kMaxActions);
  }
  if (h.width != kFrameSide || h.height != kFrameSide || h.channels != 1) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "its frames are %ux%ux%u, rlshape takes %dx%dx1 (uint8 greyscale)",
                         h.width, h.height, h.channels, kFrameSide, kFrameSide);
  }
  if ((h.flags & ~kKnownFlags) != 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "its hello sets unknown capability flags %08x", h.flags & ~kKnownFlags);
  }
  const bool saves = h.can_save_state();
  if (saves ? h.state_bytes < 1 || h.state_bytes > kMaxStateBytes : h.state_bytes != 0) {
    return Status::Error(StatusCode::kOutOfRange, "its hello says %u state bytes, allowed %s",
                         h.state_bytes,
                         saves ? "1..4096 with save/restore" : "0 without save/restore");
  }
  if (h.states == 1 || h.states > kMaxStates) {
    return Status::Error(StatusCode::kOutOfRange,
                         "its hello says %u distinct states, allowed 0 (not known) or 2..%u",
                         h.states, kMaxStates);
  }
  const bool teaches = h.has_teacher();
  if (teaches ? h.teacher_steps < 1 || h.teacher_steps > kMaxTeacherSteps : h.teacher_steps != 0) {
    return Status::Error(StatusCode::kOutOfRange, "its hello says %u teacher steps, allowed %s",
                         h.teacher_steps,
                         teaches ? "1..1000000 with a teacher" : "0 without a teacher");
  }
  *hello = h;
  return Status::Ok();
}

Status read_step_reply(const uint8_t* bytes, float* reward, bool* terminal) {
  float value = 0;
  const uint32_t bits = read_u32(bytes + kHeadBytes);
  std::memcpy(&value, &bits, sizeof(value));  // little-endian bits, whatever the host
  if (!std::isfinite(value)) {
    return Status::Error(StatusCode::kOutOfRange,
                         "its step reply has reward %g (bits %08x), "
                         "not a finite number",
                         static_cast<double>(value), bits);
  }
  const uint8_t* flags = bytes + 8;
  if (flags[0] > 1 || flags[1] != 0 || flags[2] != 0 || flags[3] != 0) {
    return Status::Error(StatusCode::kDataLoss,
                         "its step reply has terminal bytes %02x %02x %02x %02x, not 0|1 00 00 00",
                         flags[0], flags[1], flags[2], flags[3]);
  }
  *reward = value;
  *terminal = flags[0] == 1;
  return Status::Ok();
}

Status read_teacher_reply(const uint8_t* bytes, uint32_t actions, int* action) {
  const int32_t value = static_cast<int32_t>(read_u32(bytes + kHeadBytes));
  if (value < -1 || value >= static_cast<int64_t>(actions)) {
    return Status::Error(StatusCode::kOutOfRange,
                         "its teacher says action %d, allowed -1 (none) or 0..%u", value,
                         actions - 1);
  }
  *action = value;
  return Status::Ok();
}

void read_error_text(const uint8_t* bytes, char* text, size_t capacity) {
  if (capacity == 0) return;
  size_t n = 0;
  for (size_t i = kHeadBytes; i < kErrorReplyBytes && n + 1 < capacity; ++i) {
    const uint8_t c = bytes[i];
    if (c == 0) break;
    text[n++] = c >= 0x20 && c < 0x7f ? static_cast<char>(c) : '?';
  }
  text[n] = '\0';
}

Status read_request_head(const uint8_t* head, Kind* kind) {
  if (!is_request(head[0]) || head[1] != 0 || head[2] != 0 || head[3] != 0) {
    return Status::Error(StatusCode::kDataLoss,
                         "a request begins %02x %02x %02x %02x, not a kind 01..07 and 00 00 00",
                         head[0], head[1], head[2], head[3]);
  }
  *kind = static_cast<Kind>(head[0]);
  return Status::Ok();
}

size_t write_hello(const Hello& h, uint8_t* out) {
  write_head(Kind::kHello, out);
  std::memcpy(out + kMagicAt, kHelloMagic, sizeof(kHelloMagic));
  write_u32(h.version, out + kVersionAt);
  const uint32_t fields[] = {h.actions, h.width,       h.height, h.channels,
                             h.flags,   h.state_bytes, h.states, h.teacher_steps};
  for (size_t i = 0; i < sizeof(fields) / sizeof(fields[0]); ++i)
    write_u32(fields[i], out + kFieldsAt + 4 * i);
  return kHelloReplyBytes;
}

size_t write_reset_reply(const uint8_t* frame, uint8_t* out) {
  write_head(Kind::kReset, out);
  std::memcpy(out + kResetFrameOffset, frame, kFrameBytes);
  return kResetReplyBytes;
}

size_t write_step_reply(float reward, bool terminal, const uint8_t* frame, uint8_t* out) {
  write_head(Kind::kStep, out);
  uint32_t bits = 0;
  std::memcpy(&bits, &reward, sizeof(bits));
  write_u32(bits, out + kHeadBytes);
  out[8] = terminal ? 1 : 0;
  out[9] = out[10] = out[11] = 0;
  std::memcpy(out + kStepFrameOffset, frame, kFrameBytes);
  return kStepReplyBytes;
}

size_t write_teacher_reply(int action, uint8_t* out) {
  write_head(Kind::kTeacher, out);
  write_u32(static_cast<uint32_t>(static_cast<int32_t>(action)), out + kHeadBytes);
  return kTeacherReplyBytes;
}

size_t write_error_reply(const char* text, uint8_t* out) {
  write_head(Kind::kError, out);
  std::memset(out + kHeadBytes, 0, kErrorTextBytes);
  const size_t length = std::strlen(text);
  std::memcpy(out + kHeadBytes, text, length < kErrorTextBytes - 1 ? length : kErrorTextBytes - 1);
  return kErrorReplyBytes;
}

}  // namespace rls::external
