// The external-simulator protocol of docs/PROTOCOL.md as bytes: every message rlshape and a
// simulator program exchange, written into and read from caller-given buffers. No I/O and no
// memory of its own, so that the same code serves the client (env/external_environment.h), the
// server (`rlshape-sim serve`) and the fuzz target, and so that every check on untrusted bytes is
// here, in one place. All integers are little-endian whatever the host.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/environment.h"
#include "runtime/status.h"

namespace rls::external {

constexpr uint32_t kProtocolVersion = 1;

// The first byte of every message. A reply carries its request's kind, or kError.
enum class Kind : uint8_t {
  kHello = 1,
  kReset = 2,
  kStep = 3,
  kTeacher = 4,
  kSave = 5,
  kRestore = 6,
  kClose = 7,
  kError = 0x7f,
};
const char* kind_name(Kind kind);

// The hello's capability flags.
constexpr uint32_t kHasTeacher = 1u << 0;
constexpr uint32_t kCanSaveState = 1u << 1;
constexpr uint32_t kKnownFlags = kHasTeacher | kCanSaveState;

constexpr size_t kHeadBytes = 4;
constexpr size_t kHelloRequestBytes = 8;
constexpr size_t kStepRequestBytes = 8;
constexpr size_t kHelloReplyBytes = 44;
constexpr size_t kResetReplyBytes = kHeadBytes + kFrameBytes;
constexpr size_t kStepReplyBytes = 12 + kFrameBytes;
constexpr size_t kStepFrameOffset = 12;
constexpr size_t kResetFrameOffset = kHeadBytes;
constexpr size_t kTeacherReplyBytes = 8;
constexpr size_t kErrorReplyBytes = 128;
constexpr size_t kErrorTextBytes = kErrorReplyBytes - kHeadBytes;
// The largest saved state a program may announce: rlshape plans its buffers from the hello.
constexpr uint32_t kMaxStateBytes = 4096;
constexpr uint32_t kMinActions = 2;
constexpr uint32_t kMaxActions = 16;
constexpr uint32_t kMaxStates = 1u << 28;
constexpr uint32_t kMaxTeacherSteps = 1000000;
constexpr char kHelloMagic[4] = {'R', 'L', 'S', 'E'};

// What a program says of itself in its hello.
struct Hello {
  uint32_t version = kProtocolVersion;
  uint32_t actions = 0;
  uint32_t width = kFrameSide;
  uint32_t height = kFrameSide;
  uint32_t channels = 1;
  uint32_t flags = 0;
  uint32_t state_bytes = 0;    // the size of every saved state; 0 without kCanSaveState
  uint32_t states = 0;         // distinct observations at most; 0: not known
  uint32_t teacher_steps = 0;  // the most steps a teacher episode takes; 0 without a teacher

  bool has_teacher() const { return (flags & kHasTeacher) != 0; }
  bool can_save_state() const { return (flags & kCanSaveState) != 0; }
  bool operator==(const Hello& other) const;
  bool operator!=(const Hello& other) const { return !(*this == other); }
};

// The size of a whole request or reply of `kind` in a session with `hello` (a restore request and
// a save reply carry hello.state_bytes).
size_t request_bytes(Kind kind, const Hello& hello);
size_t reply_bytes(Kind kind, const Hello& hello);
// The largest request and reply of the session: what the client's planned buffers hold.
size_t max_request_bytes(const Hello& hello);
size_t max_reply_bytes(const Hello& hello);

// --- rlshape's side -----------------------------------------------------------------------------

// A request of `kind` into `out` (request_bytes(kind, hello) bytes); `argument` is the hello's
// version or the step's action, `state` a restore's hello.state_bytes bytes. Returns the size.
size_t write_request(Kind kind, uint32_t argument, const uint8_t* state, const Hello& hello,
                     uint8_t* out);

// A reply's first kHeadBytes: *kind is `expected` or kError; anything else (another kind, a
// reserved byte not 0) is kDataLoss naming the bytes.
Status read_reply_head(const uint8_t* head, Kind expected, Kind* kind);

// A whole kHelloReplyBytes hello: the magic, a version this build speaks, an 84x84x1 frame, only
// known flags, and every count in its range.
Status read_hello(const uint8_t* bytes, Hello* hello);

// A whole step reply: *reward finite, the terminal byte 0 or 1, reserved bytes 0. The frame is at
// bytes + kStepFrameOffset.
Status read_step_reply(const uint8_t* bytes, float* reward, bool* terminal);

// A whole teacher reply: *action in 0..actions-1, or -1 where the teacher has none.
Status read_teacher_reply(const uint8_t* bytes, uint32_t actions, int* action);

// A whole head-only reply (reset's head is checked by read_reply_head; restore's is all head).
// The error reply's text, printable ASCII only (anything else becomes '?'), NUL-terminated in
// `text` of `capacity` bytes.
void read_error_text(const uint8_t* bytes, char* text, size_t capacity);

// --- the program's side (rlshape-sim serve, test programs) ---------------------------------------

// A request's head: *kind one of the request kinds (not kError), reserved bytes 0.
Status read_request_head(const uint8_t* head, Kind* kind);
uint32_t read_u32(const uint8_t* bytes);
void write_u32(uint32_t value, uint8_t* out);

size_t write_hello(const Hello& hello, uint8_t* out);
size_t write_reset_reply(const uint8_t* frame, uint8_t* out);
size_t write_step_reply(float reward, bool terminal, const uint8_t* frame, uint8_t* out);
size_t write_teacher_reply(int action, uint8_t* out);
size_t write_head(Kind kind, uint8_t* out);
// kErrorReplyBytes: the text cut to kErrorTextBytes - 1 bytes, NUL-padded.
size_t write_error_reply(const char* text, uint8_t* out);

}  // namespace rls::external
