// The protocol codec against docs/PROTOCOL.md's bytes, written out by hand here.
#include "env/external_protocol.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

namespace rls::external {
namespace {

// The hello of a 4-action task with teacher and 8-byte save/restore, 25 states, 7 teacher steps.
const uint8_t kHello[44] = {0x01, 0,  0, 0, 'R', 'L', 'S', 'E', 1, 0, 0, 0, 4, 0, 0,
                            0,    84, 0, 0, 0,   84,  0,   0,   0, 1, 0, 0, 0, 3, 0,
                            0,    0,  8, 0, 0,   0,   25,  0,   0, 0, 7, 0, 0, 0};

TEST(ExternalProtocol, HelloBytesBothWays) {
  Hello hello;
  ASSERT_TRUE(read_hello(kHello, &hello).ok());
  EXPECT_EQ(hello.actions, 4u);
  EXPECT_TRUE(hello.has_teacher());
  EXPECT_TRUE(hello.can_save_state());
  EXPECT_EQ(hello.state_bytes, 8u);
  EXPECT_EQ(hello.states, 25u);
  EXPECT_EQ(hello.teacher_steps, 7u);
  uint8_t written[44];
  EXPECT_EQ(write_hello(hello, written), 44u);
  EXPECT_EQ(std::memcmp(written, kHello, 44), 0);
}

TEST(ExternalProtocol, HelloRefusals) {
  struct Case {
    int offset;
    uint8_t value;
    const char* message;
  };
  const Case cases[] = {
      {4, 'X', "magic"},          {8, 2, "version 2"},      {12, 1, "1 actions"},
      {12, 17, "17 actions"},     {16, 64, "64x84x1"},      {24, 3, "84x84x3"},
      {28, 7, "unknown"},         {32, 0, "0 state bytes"}, {36, 1, "1 distinct"},
      {40, 0, "0 teacher steps"},
  };
  for (const Case& c : cases) {
    uint8_t bytes[44];
    std::memcpy(bytes, kHello, 44);
    bytes[c.offset] = c.value;
    Hello hello;
    hello.actions = 99;
    const Status status = read_hello(bytes, &hello);
    EXPECT_FALSE(status.ok()) << c.message;
    EXPECT_NE(std::strstr(status.message(), c.message), nullptr) << status.message();
    EXPECT_EQ(hello.actions, 99u) << "a refused hello leaves the output untouched";
  }
}

TEST(ExternalProtocol, RequestBytes) {
  Hello hello;
  ASSERT_TRUE(read_hello(kHello, &hello).ok());
  uint8_t out[16];
  EXPECT_EQ(write_request(Kind::kHello, 1, nullptr, hello, out), 8u);
  const uint8_t hello_request[8] = {1, 0, 0, 0, 1, 0, 0, 0};
  EXPECT_EQ(std::memcmp(out, hello_request, 8), 0);
  EXPECT_EQ(write_request(Kind::kStep, 0x01020304, nullptr, hello, out), 8u);
  const uint8_t step[8] = {3, 0, 0, 0, 4, 3, 2, 1};
  EXPECT_EQ(std::memcmp(out, step, 8), 0);
  const uint8_t state[8] = {9, 8, 7, 6, 5, 4, 3, 2};
  EXPECT_EQ(write_request(Kind::kRestore, 0, state, hello, out), 12u);
  EXPECT_EQ(out[0], 6);
  EXPECT_EQ(std::memcmp(out + 4, state, 8), 0);
  EXPECT_EQ(write_request(Kind::kClose, 0, nullptr, hello, out), 4u);
  EXPECT_EQ(out[0], 7);
  EXPECT_EQ(reply_bytes(Kind::kSave, hello), 12u);
  EXPECT_EQ(reply_bytes(Kind::kStep, hello), 7068u);
  EXPECT_EQ(reply_bytes(Kind::kReset, hello), 7060u);
  EXPECT_EQ(max_reply_bytes(hello), 7068u);
}

TEST(ExternalProtocol, StepReply) {
  std::vector<uint8_t> bytes(kStepReplyBytes, 0);
  bytes[0] = 3;
  // -1.0f is 0xbf800000.
  bytes[4] = 0x00, bytes[5] = 0x00, bytes[6] = 0x80, bytes[7] = 0xbf;
  bytes[8] = 1;
  float reward = 0;
  bool terminal = false;
  ASSERT_TRUE(read_step_reply(bytes.data(), &reward, &terminal).ok());
  EXPECT_EQ(reward, -1.0f);
  EXPECT_TRUE(terminal);
  std::vector<uint8_t> frame(kFrameBytes, 200);
  std::vector<uint8_t> written(kStepReplyBytes);
  write_step_reply(-1.0f, true, frame.data(), written.data());
  EXPECT_EQ(std::memcmp(written.data(), bytes.data(), 12), 0);
  EXPECT_EQ(written[12], 200);
  bytes[8] = 2;
  EXPECT_NE(std::strstr(read_step_reply(bytes.data(), &reward, &terminal).message(), "terminal"),
            nullptr);
  bytes[8] = 0;
  bytes[7] = 0x7f, bytes[6] = 0xc0;  // a NaN
  EXPECT_NE(std::strstr(read_step_reply(bytes.data(), &reward, &terminal).message(), "finite"),
            nullptr);
  bytes[6] = 0x80;  // +infinity
  EXPECT_FALSE(read_step_reply(bytes.data(), &reward, &terminal).ok());
}

TEST(ExternalProtocol, HeadsTeacherAndError) {
  Kind kind = Kind::kHello;
  const uint8_t step_head[4] = {3, 0, 0, 0};
  EXPECT_TRUE(read_reply_head(step_head, Kind::kStep, &kind).ok());
  EXPECT_FALSE(read_reply_head(step_head, Kind::kReset, &kind).ok());
  const uint8_t error_head[4] = {0x7f, 0, 0, 0};
  ASSERT_TRUE(read_reply_head(error_head, Kind::kReset, &kind).ok());
  EXPECT_EQ(kind, Kind::kError);
  const uint8_t dirty[4] = {3, 0, 1, 0};
  EXPECT_FALSE(read_reply_head(dirty, Kind::kStep, &kind).ok());
  EXPECT_FALSE(read_request_head(error_head, &kind).ok());
  EXPECT_TRUE(read_request_head(step_head, &kind).ok());

  const uint8_t teacher[8] = {4, 0, 0, 0, 0xff, 0xff, 0xff, 0xff};
  int action = 7;
  ASSERT_TRUE(read_teacher_reply(teacher, 4, &action).ok());
  EXPECT_EQ(action, -1);
  const uint8_t teacher4[8] = {4, 0, 0, 0, 4, 0, 0, 0};
  EXPECT_FALSE(read_teacher_reply(teacher4, 4, &action).ok());

  uint8_t error[kErrorReplyBytes];
  write_error_reply("bad\tstate", error);
  char text[64];
  read_error_text(error, text, sizeof text);
  EXPECT_STREQ(text, "bad?state");
}

}  // namespace
}  // namespace rls::external
