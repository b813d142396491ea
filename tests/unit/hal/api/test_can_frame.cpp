#include <gtest/gtest.h>

#include "hal/api/can_bus.hpp"
#include "hal/api/can_frame.hpp"
#include "hal/api/can_timing.hpp"

namespace gk::hal {
namespace {

TEST(CanFrame, FdLengths) {
  EXPECT_EQ(fd_dlc_to_len(9), 12);
  EXPECT_EQ(fd_dlc_to_len(15), 64);
  EXPECT_EQ(len_to_fd_dlc(13), 10);  // 13 bytes need the 16-byte DLC
  EXPECT_TRUE(is_valid_fd_len(48));
  EXPECT_FALSE(is_valid_fd_len(13));
}

TEST(CanFrame, WellFormed) {
  CanFrame f;
  f.id = 0x800;
  EXPECT_FALSE(is_well_formed(f));  // too wide for 11 bits
  f.extended = true;
  EXPECT_TRUE(is_well_formed(f));
  f.len = 9;
  EXPECT_FALSE(is_well_formed(f));
  f.fd = true;
  EXPECT_FALSE(is_well_formed(f));  // 9 is not an FD length
  f.len = 12;
  EXPECT_TRUE(is_well_formed(f));
  f.rtr = true;
  EXPECT_FALSE(is_well_formed(f));
}

TEST(CanTiming, ClassicWorstCaseMatchesReference) {
  // Worst-case bit-stuffed frame lengths, bits: SFF 0 B = 55, 6 B = 115, 8 B = 135, EFF 8 B = 160.
  EXPECT_EQ(classic_worst_case_bits(0, false), 55u);
  EXPECT_EQ(classic_worst_case_bits(6, false), 115u);
  EXPECT_EQ(classic_worst_case_bits(8, false), 135u);
  EXPECT_EQ(classic_worst_case_bits(8, true), 160u);
  CanFrame f;
  f.len = 8;
  EXPECT_EQ(frame_duration_ns(f, {}), 135'000);
}

TEST(CanTiming, FdWithinTenPercentOfReference) {
  CanFrame f;
  f.fd = f.brs = true;
  f.len = 64;
  const auto d = frame_duration_ns(f, {1'000'000, 5'000'000});
  EXPECT_NEAR(static_cast<double>(d), 169'000.0, 16'900.0);
  f.len = 8;
  EXPECT_NEAR(static_cast<double>(frame_duration_ns(f, {1'000'000, 5'000'000})), 56'000.0, 5'600.0);
}

TEST(CanFilter, MaskAndInvert) {
  CanFilter flt{0x180, 0x780};
  CanFrame f;
  f.id = 0x183;
  EXPECT_TRUE(flt.accepts(f));
  f.id = 0x203;
  EXPECT_FALSE(flt.accepts(f));
  flt.invert = true;
  EXPECT_TRUE(flt.accepts(f));
  EXPECT_TRUE(filters_accept({}, f));
}

TEST(BusErrorState, Thresholds) {
  EXPECT_EQ(error_state_from_counters(0, 0), BusErrorState::kErrorActive);
  EXPECT_EQ(error_state_from_counters(96, 0), BusErrorState::kErrorWarning);
  EXPECT_EQ(error_state_from_counters(0, 128), BusErrorState::kErrorPassive);
  EXPECT_EQ(error_state_from_counters(256, 0), BusErrorState::kBusOff);
}

}  // namespace
}  // namespace gk::hal
