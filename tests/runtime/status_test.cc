#include "runtime/status.h"

#include <gtest/gtest.h>

#include <string>

namespace rls {
namespace {

TEST(Status, OkAndError) {
  EXPECT_TRUE(Status::Ok().ok());
  Status error = Status::Error(StatusCode::kOutOfRange, "grid %d outside 2..%d", 1, 1000);
  EXPECT_FALSE(error.ok());
  EXPECT_EQ(error.code(), StatusCode::kOutOfRange);
  EXPECT_STREQ(error.message(), "grid 1 outside 2..1000");
}

TEST(Status, ErrorWithOkCodeIsStillAnError) {
  EXPECT_FALSE(Status::Error(StatusCode::kOk, "oops").ok());
}

TEST(Status, LongMessagesAreTruncatedNotOverflowed) {
  std::string long_text(1000, 'x');
  Status error = Status::Error(StatusCode::kDataLoss, "%s", long_text.c_str());
  EXPECT_EQ(std::string(error.message()).size(), Status::kMessageCapacity - 1);
}

TEST(Status, GroupedNumbers) {
  EXPECT_STREQ(grouped(0).text, "0");
  EXPECT_STREQ(grouped(999).text, "999");
  EXPECT_STREQ(grouped(1000).text, "1,000");
  EXPECT_STREQ(grouped(1234567).text, "1,234,567");
  EXPECT_STREQ(grouped(18446744073709551615ull).text, "18,446,744,073,709,551,615");
}

Status fails_then_unreached(int* reached) {
  RLS_RETURN_IF_ERROR(Status::Error(StatusCode::kIoError, "first"));
  *reached = 1;
  return Status::Ok();
}

TEST(Status, ReturnIfErrorPropagates) {
  int reached = 0;
  Status status = fails_then_unreached(&reached);
  EXPECT_EQ(status.code(), StatusCode::kIoError);
  EXPECT_EQ(reached, 0);
}

}  // namespace
}  // namespace rls
