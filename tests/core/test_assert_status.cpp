// FULCRUM_ASSERT with an overridable handler, Status names and categories, InvalidInput messages.
#undef NDEBUG  // this TU checks the assertion macro itself, whatever the build type
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "fulcrum/core/assert.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"

namespace fulcrum::core {
namespace {

struct AssertFired : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void throwingHandler(const char* expression, const char* message, const char*, int) {
  throw AssertFired(std::string(expression) + " | " + message);
}

TEST(Assert, OverridableHandlerReceivesExpressionAndMessage) {
  const AssertHandler previous = setAssertHandler(&throwingHandler);
  try {
    FULCRUM_ASSERT(1 + 1 == 3, "arithmetic is broken");
    ADD_FAILURE() << "the handler was not called";
  } catch (const AssertFired& e) {
    EXPECT_NE(std::string(e.what()).find("1 + 1 == 3"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("arithmetic is broken"), std::string::npos);
  }
  FULCRUM_ASSERT(2 + 2 == 4, "not fired");
  setAssertHandler(previous);
}

TEST(Assert, NullHandlerRestoresDefault) {
  const AssertHandler previous = setAssertHandler(&throwingHandler);
  EXPECT_EQ(setAssertHandler(nullptr), &throwingHandler);
  EXPECT_NE(setAssertHandler(previous), nullptr);
}

TEST(Status, EveryCodeHasItsOwnNameAndCategory) {
  const Status all[] = {Status::kOk,           Status::kNonFiniteInput,   Status::kInvalidArgument,
                        Status::kOutOfRange,   Status::kNotNormalized,    Status::kUnreachable,
                        Status::kNoSolutionInLimits, Status::kSingular,   Status::kTooCloseToFulcrum, Status::kStepTooLarge,
                        Status::kNotConverged, Status::kRankDeficient,    Status::kStale,
                        Status::kLinkLost,     Status::kMalformed,        Status::kAuthenticationFailed,
                        Status::kReplayed,     Status::kNotReady,         Status::kCapacityExceeded,
                        Status::kThresholdReached};
  for (std::size_t i = 0; i < std::size(all); ++i) {
    EXPECT_STRNE(toString(all[i]), "unknown status");
    for (std::size_t j = 0; j < i; ++j) EXPECT_STRNE(toString(all[i]), toString(all[j]));
  }
  EXPECT_EQ(category(Status::kOk), StatusCategory::kOk);
  EXPECT_EQ(category(Status::kNonFiniteInput), StatusCategory::kInput);
  EXPECT_EQ(category(Status::kUnreachable), StatusCategory::kGeometry);
  EXPECT_EQ(category(Status::kNotConverged), StatusCategory::kNumerics);
  EXPECT_EQ(category(Status::kReplayed), StatusCategory::kData);
  EXPECT_EQ(category(Status::kCapacityExceeded), StatusCategory::kState);
  EXPECT_TRUE(isOk(Status::kOk));
  EXPECT_FALSE(isOk(Status::kSingular));
  static_assert(toString(Status::kSingular)[0] == 's', "toString is usable in constant expressions");
}

TEST(InvalidInput, MessageNamesTheItemFirst) {
  try {
    throw InvalidInput("knot.json:12: tasklet 'pull'", "duration bounds are reversed");
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "knot.json:12: tasklet 'pull': duration bounds are reversed");
    EXPECT_EQ(dynamic_cast<const InvalidInput&>(e).item(), "knot.json:12: tasklet 'pull'");
  }
}

}  // namespace
}  // namespace fulcrum::core
