// FeedbackGap: a gap between two consecutive feedback updates above the threshold is a disturbance;
// repeated reads of the same update, the first update and regular updates are not.
#include "firmware/runtime/feedback_gap.hpp"

#include <gtest/gtest.h>

namespace gk::fw {
namespace {

constexpr DurationNs kPeriod = ms(3);

FeedbackGap watch() {
  FeedbackGap g;
  g.configure(kPeriod * 5 / 2);  // 2.5 periods
  return g;
}

TEST(FeedbackGap, RegularUpdatesAndTheFirstUpdateAreNoGap) {
  FeedbackGap g = watch();
  EXPECT_FALSE(g.update(0)) << "never heard";
  EXPECT_FALSE(g.update(ms(100))) << "the first update has nothing before it";
  for (int i = 1; i <= 20; ++i) EXPECT_FALSE(g.update(ms(100) + i * kPeriod));
}

TEST(FeedbackGap, TheSameUpdateReadTwiceIsNoGap) {
  FeedbackGap g = watch();
  EXPECT_FALSE(g.update(ms(10)));
  EXPECT_FALSE(g.update(ms(10)));
  EXPECT_FALSE(g.update(ms(10)));
}

TEST(FeedbackGap, AGapAboveTheThresholdIsReportedOnceWhenTheNextUpdateArrives) {
  FeedbackGap g = watch();
  EXPECT_FALSE(g.update(ms(10)));
  EXPECT_FALSE(g.update(ms(10) + kPeriod * 5 / 2)) << "exactly the threshold is no gap";
  const TimeNs last = ms(10) + kPeriod * 5 / 2;
  EXPECT_TRUE(g.update(last + kPeriod + ms(5))) << "one period plus a 5 ms delay";
  EXPECT_FALSE(g.update(last + 2 * kPeriod + ms(5))) << "regular again";
}

TEST(FeedbackGap, ConfigureForgetsThePreviousUpdate) {
  FeedbackGap g = watch();
  EXPECT_FALSE(g.update(ms(10)));
  g.configure(kPeriod);
  EXPECT_FALSE(g.update(ms(500))) << "the first update after configure";
  EXPECT_TRUE(g.update(ms(500) + kPeriod + 1));
}

}  // namespace
}  // namespace gk::fw
