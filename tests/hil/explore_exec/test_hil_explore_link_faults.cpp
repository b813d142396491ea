// Lockstep HIL: an affordance execution disturbed on the arm's or the hand's link must not end in a
// failure without a fault report. The explore-box carton with a kinematic prior and a short firmware
// exploration (600 steps of one hand tick, as bench_fault_matrix runs it); the fault is injected 40 % into
// the execution's approach, close or lift of the clean run (the times below are those of bench_fault_matrix,
// docs/fault-matrix.md). A 50 ms loss of every arm frame, or a permanent 5 ms delay on the hand bus, makes
// the grasp fail; the firmware then reports external fault "grasp failed, arm/hand" (0x0C0B / 0x0C0C).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sim/lockstep/hil_session.hpp"
#include "sim/scenarios/explore/explore_session.hpp"
#include "tests/hil/hil_rig.hpp"

namespace gk::hiltest {
namespace {

struct LinkCase {
  const char* name;  // the test's name
  const char* fault;
  const char* firmware_outcome;  // the execution's ExploreStatus outcome
  const char* report;            // the fault report's name (device)
};

explore::ExploreRunResult run_with(const std::string& fault) {
  sim::Scenario s = sim::load_scenario("explore-box");
  if (!fault.empty()) {
    std::vector<sim::ValueCorruption> corruptions;
    std::vector<std::string> reserved;
    std::string error;
    EXPECT_TRUE(sim::add_fault(s, fault, corruptions, reserved, error)) << error;
  }
  explore::ExploreRunOptions o;
  o.params = cell_params();
  o.kinematic_prior = true;
  o.steps = 600;
  o.step_s = 0.003;
  return explore::run_exploration(s, o);
}

bool has_report(const explore::ExploreRunResult& r, const std::string& name) {
  for (const std::string& f : r.faults) {
    if (f.rfind(name + " at ", 0) == 0) return true;
  }
  return false;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : "; ") + x;
  return s.empty() ? "none" : s;
}

class HilExploreLinkFault : public ::testing::TestWithParam<LinkCase> {};

TEST_P(HilExploreLinkFault, FailedExecutionIsReported) {
  const LinkCase& c = GetParam();
  const explore::ExploreRunResult r = run_with(c.fault);
  EXPECT_FALSE(r.outcome.success) << c.fault << " is expected to make this grasp fail";
  EXPECT_EQ(r.outcome.firmware_outcome, c.firmware_outcome) << r.outcome.detail;
  EXPECT_TRUE(has_report(r, c.report)) << "reports: " << joined(r.faults);
}

INSTANTIATE_TEST_SUITE_P(
    Links, HilExploreLinkFault,
    ::testing::Values(LinkCase{"ArmBurstInApproach", "burst:arm@6.108:0.05", "failed", "external (arm)"},
                      LinkCase{"HandDelayInClose", "delay:hand@11.787:0.005", "failed", "external (hand)"},
                      LinkCase{"ArmBurstInLift", "burst:arm@14.108:0.05", "failed", "external (arm)"},
                      LinkCase{"HandDelayInLift", "delay:hand@14.108:0.005", "lost", "external (hand)"}),
    [](const ::testing::TestParamInfo<LinkCase>& i) { return std::string(i.param.name); });

// The clean run holds the carton and reports nothing: the link watch does not fire on its own.
TEST(HilExploreLinkFault, CleanRunReportsNothing) {
  const explore::ExploreRunResult r = run_with("");
  EXPECT_TRUE(r.outcome.success) << r.outcome.detail;
  EXPECT_EQ(r.outcome.firmware_outcome, "held");
  EXPECT_TRUE(r.faults.empty()) << "reports: " << joined(r.faults);
}

}  // namespace
}  // namespace gk::hiltest
