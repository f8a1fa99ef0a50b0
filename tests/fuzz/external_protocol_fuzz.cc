// libFuzzer target for the external-simulator protocol's reader (env/external_protocol.h): the
// input is what a program might write to rlshape's stdin pipe. Its first 44 bytes are read as a
// hello; what read_hello accepts must hold only values in range and write back to the same bytes.
// The rest is read as the session's replies in the order its own head bytes name, each through
// the check rlshape makes: an accepted step has a finite reward, an accepted teacher action is in
// range, and an error text is printable and terminated.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "env/external_protocol.h"

namespace {

using rls::external::Hello;
using rls::external::Kind;

void require(bool condition) {
  if (!condition) __builtin_trap();
}

void check_hello(const uint8_t* bytes, const Hello& hello) {
  require(hello.version == rls::external::kProtocolVersion);
  require(hello.actions >= rls::external::kMinActions &&
          hello.actions <= rls::external::kMaxActions);
  require(hello.width == 84 && hello.height == 84 && hello.channels == 1);
  require(hello.state_bytes <= rls::external::kMaxStateBytes);
  require(hello.can_save_state() == (hello.state_bytes > 0));
  require(hello.has_teacher() == (hello.teacher_steps > 0));
  uint8_t again[rls::external::kHelloReplyBytes];
  rls::external::write_hello(hello, again);
  require(std::memcmp(again, bytes, sizeof again) == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < rls::external::kHelloReplyBytes) return 0;
  Hello hello;
  Kind kind = Kind::kHello;
  if (!rls::external::read_reply_head(data, Kind::kHello, &kind).ok()) return 0;
  if (kind != Kind::kHello || !rls::external::read_hello(data, &hello).ok()) return 0;
  check_hello(data, hello);
  size_t at = rls::external::kHelloReplyBytes;
  while (at + rls::external::kHeadBytes <= size) {
    // The reply this input claims to be; the client expects one kind and refuses the others.
    const uint8_t first = data[at];
    const bool request_kind = first >= 1 && first <= 7;
    const Kind expected = request_kind ? static_cast<Kind>(first) : Kind::kStep;
    const bool accepted = rls::external::read_reply_head(data + at, expected, &kind).ok();
    if (!request_kind && first != 0x7f) require(!accepted);
    if (!accepted) return 0;
    require(kind == expected || kind == Kind::kError);
    const size_t length = rls::external::reply_bytes(kind, hello);
    if (at + length > size) return 0;
    const uint8_t* reply = data + at;
    if (kind == Kind::kStep) {
      float reward = 0;
      bool terminal = false;
      if (rls::external::read_step_reply(reply, &reward, &terminal).ok()) {
        require(std::isfinite(reward));
      }
    } else if (kind == Kind::kTeacher) {
      int action = -2;
      if (rls::external::read_teacher_reply(reply, hello.actions, &action).ok()) {
        require(action >= -1 && action < static_cast<int>(hello.actions));
      }
    } else if (kind == Kind::kError) {
      char text[rls::external::kErrorTextBytes];
      rls::external::read_error_text(reply, text, sizeof text);
      const size_t n = std::strlen(text);
      require(n < sizeof text);
      for (size_t i = 0; i < n; ++i)
        require(text[i] >= 0x20 && text[i] < 0x7f);
    } else if (kind == Kind::kHello) {
      Hello again;
      if (rls::external::read_hello(reply, &again).ok()) check_hello(reply, again);
    }
    at += length;
  }
  return 0;
}
