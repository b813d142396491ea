// Pins the firmware's mapping of its sequencer and supervisor enums to the host-link wire vocabulary
// (firmware/runtime/conversions.hpp, fault_codes.hpp): every enumerator maps, the wire values on CAN stay
// what they are, and each concept keeps its wire name.
#include <gtest/gtest.h>

#include <cstdint>
#include <set>

#include "firmware/runtime/conversions.hpp"
#include "firmware/runtime/fault_codes.hpp"
#include "host/link/vocabulary.hpp"

namespace {

namespace fw = gk::fw;
namespace hal = gk::hal;
namespace link = gk::host::link;

TEST(WireMapping, EveryGraspReasonKeepsItsWireValue) {
  std::set<hal::GraspReason> seen;
  for (std::uint8_t i = 0; i < fw::kGraspReasonCount; ++i) {
    const hal::GraspReason w = fw::to_wire(static_cast<fw::GraspReason>(i));
    EXPECT_EQ(static_cast<std::uint8_t>(w), i);
    EXPECT_STRNE(link::to_string(w), "unknown") << int{i};
    seen.insert(w);
  }
  EXPECT_EQ(seen.size(), hal::kGraspReasonCount);
  EXPECT_EQ(static_cast<int>(fw::to_wire(fw::GraspReason::kVisionLost)), 19);
  EXPECT_STREQ(link::to_string(fw::to_wire(fw::GraspReason::kVisionLost)), "vision-lost");
  EXPECT_STREQ(link::to_string(fw::to_wire(fw::GraspReason::kSafetyNotReady)), "safety-not-ready");
}

TEST(WireMapping, EveryFaultCodeKeepsItsWireValue) {
  std::set<hal::FaultCode> seen;
  for (std::uint8_t i = 0; i < fw::kFaultCodeCount; ++i) {
    const auto code = static_cast<fw::FaultCode>(i);
    const hal::FaultCode w = fw::to_wire(code);
    EXPECT_EQ(static_cast<std::uint8_t>(w), i);
    EXPECT_EQ(fw::fault_code(code, 7), (i << 8) | 7);
    seen.insert(w);
  }
  EXPECT_EQ(seen.size(), hal::kFaultCodeCount);
  EXPECT_EQ(fw::fault_code(fw::FaultCode::kJointPosition, 3), 0x0203);
  EXPECT_EQ(fw::fault_code(fw::FaultCode::kExternal, fw::kExternalGraspVision), 0x0C0A);
  EXPECT_STREQ(link::fault_name(fw::fault_code(fw::FaultCode::kHostWatchdog, 0)), "host-watchdog");
}

TEST(WireMapping, PhasesAndOutcomesCarryTheWireNames) {
  EXPECT_EQ(fw::to_wire(fw::SequencerPhase::kServo), hal::SequencerPhase::kServo);
  EXPECT_EQ(static_cast<int>(hal::SequencerPhase::kServo), 3);
  EXPECT_STREQ(fw::to_string(fw::SequencerPhase::kServo), link::to_string(hal::SequencerPhase::kServo));
  EXPECT_EQ(fw::to_wire(fw::GraspOutcome::kStable), hal::GraspOutcome::kStable);
  EXPECT_EQ(static_cast<int>(hal::GraspOutcome::kStable), 1);
  EXPECT_STREQ(fw::to_string(fw::GraspOutcome::kStable), link::to_string(hal::GraspOutcome::kStable));
  EXPECT_EQ(fw::to_wire(fw::GraspOutcome::kRunning), hal::GraspOutcome::kNone);  // running is not on the wire
  // Every phase and outcome the firmware has maps to the wire value of the same name.
  for (std::uint8_t i = 0; i <= static_cast<std::uint8_t>(fw::SequencerPhase::kDone); ++i) {
    const auto p = static_cast<fw::SequencerPhase>(i);
    EXPECT_STREQ(fw::to_string(p), link::to_string(fw::to_wire(p))) << int{i};
  }
  for (std::uint8_t i = 0; i <= static_cast<std::uint8_t>(fw::GraspOutcome::kAborted); ++i) {
    const auto o = static_cast<fw::GraspOutcome>(i);
    if (o == fw::GraspOutcome::kRunning) continue;
    EXPECT_STREQ(fw::to_string(o), link::to_string(fw::to_wire(o))) << int{i};
  }
}

TEST(WireMapping, GraspTypes) {
  EXPECT_EQ(fw::to_grasp_type(hal::GraspType::kParallelJaw), fw::GraspType::kPinch);
  EXPECT_EQ(fw::to_grasp_type(hal::GraspType::kPinch), fw::GraspType::kPinch);
  EXPECT_EQ(fw::to_grasp_type(hal::GraspType::kPower), fw::GraspType::kPower);
}

}  // namespace
