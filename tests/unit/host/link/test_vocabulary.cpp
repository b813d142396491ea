// Pins the names of the host-link vocabulary (host/link/vocabulary.hpp): what users read in `gripkit run`,
// `grasp` and `demo` output and JSON. Every enumerator has its own name; values outside an enum are
// "unknown".
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "host/link/vocabulary.hpp"

namespace {

namespace hal = gk::hal;
namespace link = gk::host::link;

template <typename E>
std::vector<std::string> names(std::uint8_t count) {
  std::vector<std::string> out;
  for (std::uint8_t i = 0; i < count; ++i) out.push_back(link::to_string(static_cast<E>(i)));
  return out;
}

template <typename E>
void expect_names(std::uint8_t count, const std::vector<std::string>& want) {
  const std::vector<std::string> got = names<E>(count);
  EXPECT_EQ(got, want);
  EXPECT_EQ(std::set<std::string>(got.begin(), got.end()).size(), got.size()) << "names are unique";
  EXPECT_STREQ(link::to_string(static_cast<E>(count)), "unknown");
}

TEST(Vocabulary, GraspOutcomeNames) {
  expect_names<hal::GraspOutcome>(
      hal::kGraspOutcomeCount, {"none", "stable", "blocked", "reached", "empty", "lost", "timeout", "aborted",
                                "collision", "rejected", "fault"});
}

TEST(Vocabulary, GraspReasonNames) {
  expect_names<hal::GraspReason>(hal::kGraspReasonCount, {"none",
                                                          "invalid-command",
                                                          "outside-workspace",
                                                          "joint-limits",
                                                          "approach-mismatch",
                                                          "busy",
                                                          "arm-not-ready",
                                                          "safety-not-ready",
                                                          "safety-fault",
                                                          "trajectory-rejected",
                                                          "trajectory-failed",
                                                          "gripper-fault",
                                                          "gripper-timeout",
                                                          "step-timeout",
                                                          "refine-failed",
                                                          "unexpected-contact",
                                                          "no-object",
                                                          "object-lost",
                                                          "abort-requested",
                                                          "vision-lost"});
}

TEST(Vocabulary, SequencerPhaseNames) {
  expect_names<hal::SequencerPhase>(
      hal::kSequencerPhaseCount, {"idle", "pre-grasp", "approach", "servo", "close", "lift", "verify", "home",
                                  "reverify", "done", "explore", "fault"});
}

TEST(Vocabulary, GraspTypeAndDeviceNames) {
  expect_names<hal::GraspType>(hal::kGraspTypeCount, {"parallel-jaw", "power", "pinch"});
  expect_names<hal::DeviceId>(hal::kDeviceIdCount, {"firmware", "arm", "gripper", "hand", "ft", "host-link"});
}

TEST(Vocabulary, FaultCodeNamesAndPackedCodes) {
  expect_names<hal::FaultCode>(
      hal::kFaultCodeCount,
      {"none", "device-stale", "joint-position", "joint-velocity", "joint-torque", "ft-collision",
       "host-watchdog", "e-stop", "bus-passive", "bus-off", "invalid-input", "stop-timeout", "external"});
  EXPECT_EQ(hal::pack_fault_code(hal::FaultCode::kJointPosition, 3), 0x0203);
  EXPECT_EQ(hal::pack_fault_code(hal::FaultCode::kExternal, 11), 0x0C0B);
  EXPECT_EQ(hal::fault_index(0x0C0B), 11);
  EXPECT_STREQ(link::fault_name(0x0203), "joint-position");
  EXPECT_STREQ(link::fault_name(0x0600), "host-watchdog");
  EXPECT_STREQ(link::fault_name(0x0C0A), "external");
  EXPECT_STREQ(link::fault_name(0x0D00), "unknown");
  EXPECT_STREQ(link::fault_name(0xFF01), "unknown");
}

TEST(Vocabulary, ExploreNames) {
  expect_names<hal::ExploreOutcome>(hal::kExploreOutcomeCount,
                                    {"none", "held", "lost", "failed", "rejected", "stopped"});
  EXPECT_STREQ(link::to_string(hal::ExplorePhase::kSmallReconfiguration), "small-reconfiguration");
  EXPECT_STREQ(link::to_string(hal::ExploreReason::kTargetUnreachable), "target-unreachable");
  EXPECT_EQ(names<hal::ExplorePhase>(hal::kExplorePhaseCount).size(), hal::kExplorePhaseCount);
  EXPECT_STREQ(link::to_string(static_cast<hal::ExploreReason>(hal::kExploreReasonCount)), "unknown");
}

TEST(Vocabulary, FinalOutcomes) {
  for (std::uint8_t i = 0; i < hal::kGraspOutcomeCount; ++i) {
    const auto o = static_cast<hal::GraspOutcome>(i);
    const bool interim =
        o == hal::GraspOutcome::kNone || o == hal::GraspOutcome::kBlocked || o == hal::GraspOutcome::kReached;
    EXPECT_EQ(link::is_final(o), !interim) << link::to_string(o);
  }
}

}  // namespace
