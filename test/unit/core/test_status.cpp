#include <gtest/gtest.h>

#include <cstring>

#include "core/status.hpp"
#include "no_allocation.hpp"

namespace visforce {
namespace {

TEST(Status, EveryStatusHasAReadableName) {
  for (int i = 0; i <= static_cast<int>(Status::io_error); ++i) {
    const char* name = to_string(static_cast<Status>(i));
    ASSERT_NE(name, nullptr);
    EXPECT_STRNE(name, "unknown_status") << "status " << i << " has no name";
    EXPECT_GT(std::strlen(name), 1u);
  }
  EXPECT_STREQ(to_string(Status::ill_conditioned), "ill_conditioned");
}

TEST(Result, CarriesAValueOrAnError) {
  const Result<double> good = 2.5;
  ASSERT_TRUE(good.ok());
  EXPECT_DOUBLE_EQ(good.value(), 2.5);
  EXPECT_EQ(good.error(), Status::ok);

  const Result<double> bad = Status::singular;
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(bad.error(), Status::singular);
  EXPECT_DOUBLE_EQ(bad.value_or(-1.0), -1.0);
}

TEST(Result, WorksWithAModuleSpecificErrorEnum) {
  enum class ParseError : unsigned char { none, bad_unit };
  const Result<int, ParseError> r = ParseError::bad_unit;
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error(), ParseError::bad_unit);
}

TEST(Result, DoesNotAllocate) {
  EXPECT_NO_ALLOCATION({
    Result<double> r = 1.0;
    r = Status::stale;
    (void)r;
  });
}

}  // namespace
}  // namespace visforce
