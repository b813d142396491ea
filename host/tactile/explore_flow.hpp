#pragma once
// The exploration supervisor as the host runs it, independent of the transport:
//
//   control step 0                       Start (the rough object box)
//   every interval_steps, while exploring   Attractors: the centres of the 10 largest faces of the contact
//                                        triangulation (ExplorationSupervisor::command_now; none without
//                                        enough contacts)
//   control step `steps` (the budget)    Stop; normals, faces and affordances of the contact set
//                                        (find_affordances, then a second pass with the curved-surface
//                                        face settings when the first finds no executable pair)
//   steps + settle_steps                 Execute the best executable affordance (none: the flow ends)
//
// The caller feeds contacts as they arrive (ContactStream batches or single samples) and calls step()
// once per control step (hand-rate tick) with the step index counted from the Start; it sends the
// returned actions. Attractor updates and both analysis passes are recorded for the report.
// Units: m, rad; base frame of the firmware. Host code (allocates). Not thread-safe.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "firmware/control/potential_field.hpp"
#include "hal/api/devices/host_messages.hpp"
#include "host/tactile/affordances.hpp"
#include "host/tactile/contact_set.hpp"
#include "host/tactile/exploration_supervisor.hpp"

namespace gk::host {

struct ExploreFlowConfig {
  fw::ExplorationBox box{};                  // rough object estimate, base frame
  std::uint32_t steps = 2000;                // exploration budget, control steps
  std::uint32_t interval_steps = 100;        // between two attractor updates
  std::uint32_t settle_steps = 100;          // after Stop, before Execute (the caller may release the object)
  ExplorationSupervisorConfig supervisor{};  // faces = 10; its interval_ns is not used (step-driven here)
  ContactSetConfig contacts{};
  AffordanceConfig affordance{};
  bool curved_retry = true;  // second analysis pass with curved_affordance_config()
  double lift_height_m = 0.10;
  // Contacts known before this exploration (an earlier run, another explorer); added at the Start like
  // streamed ones.
  std::vector<TactileContact> prior_contacts;
};

// Face settings for curved objects (a sphere has no plane patch of the default minimum size): wider
// normal angle (20 degrees) and plane tolerance (6 mm); the filters are unchanged.
AffordanceConfig curved_affordance_config(const AffordanceConfig& base);

struct ExploreAction {
  enum class Kind : std::uint8_t { kStart, kAttractors, kStop, kExecute };
  Kind kind = Kind::kStart;
  std::uint32_t id = 0;
  fw::ExplorationBox box{};                 // kStart
  std::vector<Eigen::Vector3d> attractors;  // kAttractors
  GraspAffordance affordance{};             // kExecute
  double lift_height_m = 0.0;               // kExecute
};
const char* to_string(ExploreAction::Kind k);

enum class ExploreFlowPhase : std::uint8_t { kIdle, kExploring, kSettling, kExecuting, kDone };
const char* to_string(ExploreFlowPhase p);

struct AttractorUpdate {
  std::uint64_t step = 0;
  std::uint32_t id = 0;
  std::size_t contacts = 0;  // contact set size when computed
  std::vector<Eigen::Vector3d> attractors;
};

struct ExploreAnalysis {
  std::string pass;  // "default" or "curved"
  AffordanceConfig config;
  AffordanceResult result;
};

class ExploreFlow {
 public:
  explicit ExploreFlow(const ExploreFlowConfig& config);

  void add_contacts(const hal::ContactStream& batch);
  void add_contact(const TactileContact& c);
  // One control step (index since the Start, increasing). The actions to send now, in order.
  std::vector<ExploreAction> step(std::uint64_t control_step);

  ExploreFlowPhase phase() const { return phase_; }
  const ContactSet& contacts() const { return contacts_; }
  const ExplorationSupervisor& supervisor() const { return supervisor_; }
  const std::vector<AttractorUpdate>& updates() const { return updates_; }
  // The analysis passes run at the budget (empty before), and the one whose best pair is executed (or
  // the last pass when none has one).
  const std::vector<ExploreAnalysis>& analyses() const { return analyses_; }
  const ExploreAnalysis* chosen() const;
  // The affordance sent for execution (null when none).
  const GraspAffordance* executed() const { return executed_ ? &*executed_ : nullptr; }
  std::vector<OrientedPoint> oriented_points() const;
  const ExploreFlowConfig& config() const { return config_; }

 private:
  void analyse();

  ExploreFlowConfig config_;
  ContactSet contacts_;
  ExplorationSupervisor supervisor_;
  ExploreFlowPhase phase_ = ExploreFlowPhase::kIdle;
  std::uint32_t next_id_ = 1;
  std::vector<AttractorUpdate> updates_;
  std::vector<ExploreAnalysis> analyses_;
  std::size_t chosen_ = 0;
  std::optional<GraspAffordance> executed_;
};

}  // namespace gk::host
