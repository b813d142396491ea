#pragma once
// Dynamic potential field for tactile exploration (Bierbaum et al.; docs/references.md).
//
// Field. Phi(x) = sum_i w_i / sqrt(|x - p_i|^2 + eps^2), w_i = s_i q_i with charge q_i > 0 and sign
//   s_i = -1 for an attractive source (Phi has a well there) and s_i = +1 for a repulsive one (a hill).
//   eps (softening_m) bounds Phi and its gradient near a source: |grad| <= 2 q / (3 sqrt(3) eps^2),
//   reached at r = eps / sqrt(2). Analytic gradient:
//     grad Phi(x) = -sum_i w_i (x - p_i) / (|x - p_i|^2 + eps^2)^(3/2).
// Robot control points (RCPs): 0..3 the fingertip sphere centres (hand finger order, 3 = thumb), 4 the
//   TCP. Each moves with v_k = -gain_k grad Phi(x_k), scaled down to |v_k| <= max_speed_k. In explore
//   mode the fingertips also repel each other as point sources of fingertip_repulsion_charge (same
//   softened 1/r law), so that they do not pile up on one spot.
// Updates (each step, in this order):
//   1. a sensing RCP (fingertips by default) in contact inserts a contact: a repulsive source of charge
//      contact_charge at the contact point, unless an earlier contact lies within min_contact_spacing_m
//      (merged, counted). Attractors within contact_clear_radius_m of a new contact are deleted (the
//      surface there is explored), and so are those in the cylinder of that radius that runs from the
//      contact contact_clear_depth_m into the object (along -normal): they lie inside the object and
//      can never be reached; left there they would hold the fingertips pressed on explored surface.
//      A new contact with no other contact within isolation_radius_m is
//      isolated: 8 attractors of cubic_charge go to the corners of a cube of half edge cube_half_edge_m
//      centred at it ("8 cubic charges").
//   2. reconfiguration observer (reconfiguration.hpp) on the measured RCP speeds.
//   3. velocities. Explore: field descent. Small reconfiguration: the attractors are inverted (their sign
//      flips for the duration) and each RCP gets a dither of dither_speed_m_s along a fixed
//      golden-spiral direction that changes with each reconfiguration (inversion alone keeps exact
//      symmetries). Large reconfiguration: each RCP returns to its initial position (captured at the
//      first step after init_from_box, or set by set_home) with a P law, speed-limited. When it starts,
//      the attractors within unreachable_radius_m of each sensing RCP are deleted: the RCP stood next to
//      them through all the failed small reconfigurations, so they are taken as unreachable (behind the
//      object, under the table); without this the return would lead back into the same minimum.
//   4. consumption: an attractor within consume_radius_m of a sensing RCP that is *not* in contact is
//      deleted (it was reached and nothing is there: "an attractive source with no contact nearby is
//      deleted"). Explore mode only.
//   While an RCP is in contact, the component of its velocity into the surface (along -normal) is
//   removed: motion is tangential, lifting off stays allowed. The TCP (explore and small
//   reconfiguration) adds tcp_follow x the fingertips' mean velocity and loses its component into the
//   surface of every touching fingertip (the arm never presses a tip into the object).
//   Floors (set_floors): no RCP descends below its floor (TCP; fingertip centres), see the config.
// Initial field: init_from_box() puts attractors on a uniform grid over the exploration box (rough
//   object pose and size), grid_total_charge shared between them so that the field strength does not
//   depend on the resolution. The spacing grows (bounded loop) until the grid fits max_grid_attractors.
// Host attractors (ExploreCommand, from the exploration supervisor): set_host_attractors() replaces all
// previous host
//   attractors.
// Capacity: kPfMaxSources sources and kPfMaxContacts contacts, compile-time. A source or contact that
//   does not fit is dropped and counted (sources_rejected / contacts_rejected); nothing else changes.
//
// Storage: attractors and repulsors in two structures of arrays of float (x, y, z, q), padded to whole
//   blocks of kPfLanes with q = 0, so the inner loop runs fixed-size Eigen arrays (vectorised sqrt/div,
//   no tail, no sign select). Both share the capacity: attractors + repulsors <= kPfMaxSources. The
//   inversion of a small reconfiguration flips the sign of the attractor sum; nothing is rewritten.
// Units: m, s, m/s. Charges are dimensionless; the gain is m/s per (charge/m^2).
// Ownership: PotentialField owns its arrays inline (about 190 kB): give it static or member storage.
// Real-time: step() @rt_safe, no heap, no clock, bounded: O(n_sources x 5) for the field plus, for each
//   inserted contact (at most max_contact_insertions_per_tick), O(n_contacts + n_sources). configure,
//   init_from_box and set_host_attractors are O(n_sources) too and may run on the tick.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/control/math_types.hpp"
#include "firmware/control/reconfiguration.hpp"
#include "hal/base/counters.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::fw {

inline constexpr std::size_t kPfMaxSources = 8192;
inline constexpr std::size_t kPfMaxContacts = 4096;
inline constexpr std::size_t kPfLanes = 8;  // floats per block of the inner loop
inline constexpr int kRcpCount = 5;
inline constexpr int kRcpTcp = 4;  // RCPs 0..3: fingertips (index, middle, ring, thumb)
inline constexpr int kRcpFingertips = 4;
static_assert(kPfMaxSources % kPfLanes == 0 && kPfMaxContacts % kPfLanes == 0);

// std::array of fixed-size Eigen values set to zero (Eigen's default constructor leaves them unset).
template <typename T, std::size_t N>
std::array<T, N> zero_array() {
  std::array<T, N> a;
  for (T& v : a) v.setZero();
  return a;
}

enum class SourceKind : std::uint8_t {
  kGridAttractor = 0,  // initial grid
  kCubicAttractor,     // 8 cubic charges of an isolated contact
  kHostAttractor,      // ExploreCommand from the host
  kUserAttractor,      // add_source()
  kContactRepulsor,    // a contact
  kUserRepulsor,       // add_source()
};
constexpr bool is_attractive(SourceKind k) {
  return k <= SourceKind::kUserAttractor;
}
const char* to_string(SourceKind k);

// Why an exploration box was rejected.
enum class BoxReason : std::uint8_t {
  kOk = 0,
  kNonFinite,       // a non-finite centre, size or orientation
  kBadOrientation,  // quaternion not unit length (1e-6)
  kEmpty,           // an edge of (almost) zero length (< 1e-6 m)
  kInverted,        // an edge of negative length
  kOutOfWorkspace,  // a corner outside [workspace_min_m, workspace_max_m]
  kNotConfigured,   // configure() never succeeded
};
const char* to_string(BoxReason r);

struct ExplorationBox {
  Vec3 centre_m = Vec3::Zero();         // base frame
  Quat orientation = Quat::Identity();  // box axes in the base frame
  Vec3 size_m = Vec3::Zero();           // edge lengths along the box axes
};

struct FieldInitResult {
  Status status = Status::kInvalid;  // kOk, kInvalid (reason), kOutOfRange (outside the workspace)
  BoxReason reason = BoxReason::kNotConfigured;
  std::uint32_t attractors = 0;
  double spacing_m = 0.0;  // grid spacing actually used
  std::array<int, 3> points_per_axis{};
};

struct PotentialFieldConfig {
  // Field.
  double softening_m = 0.01;                 // eps
  double grid_spacing_m = 0.01;              // requested spacing of the initial grid
  std::uint32_t max_grid_attractors = 4096;  // <= kPfMaxSources
  double grid_total_charge = 1.0;
  double contact_charge = 0.002;
  double cubic_charge = 0.006;
  double host_charge = 0.02;
  Vec3 workspace_min_m = Vec3(-1.5, -1.5, -0.5);  // boxes and host attractors must lie inside
  Vec3 workspace_max_m = Vec3(1.5, 1.5, 1.5);
  // Motion, per RCP (0..3 fingertips, 4 TCP).
  std::array<double, kRcpCount> gain{2e-3, 2e-3, 2e-3, 2e-3, 5e-4};
  std::array<double, kRcpCount> max_speed_m_s{0.05, 0.05, 0.05, 0.05, 0.02};
  std::array<bool, kRcpCount> senses_contact{true, true, true, true, false};
  double fingertip_repulsion_charge = 0.002;  // fingertips repel each other (explore mode), 0: off
  // The TCP as a control point (explore and small reconfiguration): v = gain[4] (tcp_repulsion_scale
  // x repulsion - attraction) + tcp_follow x the fingertips' mean velocity (the arm carries the
  // fingers where the field pulls them), without the component into a touching fingertip's surface.
  double tcp_repulsion_scale = 1.0;
  double tcp_follow = 0.0;
  bool tcp_tangential_to_tips = true;  // false: the TCP may move into a touching tip's surface (the VMC
                                       // flexes that finger instead)
  // Floors (set_floors): below its floor an RCP is pushed up at floor_gain_per_s x depth; above it,
  // descent is limited to floor_gain_per_s x height (it slows down onto the floor).
  double floor_gain_per_s = 5.0;
  // Updates.
  double consume_radius_m = 0.012;
  double contact_clear_radius_m = 0.01;
  double contact_clear_depth_m = 0.04;  // the cleared column under a contact (0: a ball only)
  double min_contact_spacing_m = 0.004;
  double isolation_radius_m = 0.03;
  double cube_half_edge_m = 0.02;
  std::uint8_t max_contact_insertions_per_tick = kRcpFingertips;
  // Reconfiguration.
  ReconfigurationConfig reconfiguration{};
  double speed_window_s = 0.0;  // > 0: the observer's RCP speeds are displacements over this window
                                // (jitter of a real hand cancels); 0: per step
  double dither_speed_m_s = 0.01;
  double large_gain_per_s = 2.0;       // P gain of the return to the initial configuration
  double large_tolerance_m = 0.01;     // all RCPs within this of home ends a large reconfiguration
  double unreachable_radius_m = 0.03;  // attractors this close to a sensing RCP when a large one starts
                                       // are deleted as unreachable (0: keep them)
};

struct RcpInput {
  Vec3 position_m = Vec3::Zero();
  bool valid = true;  // false: no usable position this tick (its velocity is zero)
  bool contact = false;
  Vec3 contact_point_m = Vec3::Zero();  // on the object surface, base frame
  Vec3 contact_normal = Vec3::UnitZ();  // object's outward normal (towards the RCP), unit
};

struct PotentialFieldInputs {
  std::array<RcpInput, kRcpCount> rcp{};
};

enum class FieldMode : std::uint8_t {
  kIdle = 0,  // no field yet (init_from_box not done): zero velocities
  kExplore,
  kSmallReconfiguration,
  kLargeReconfiguration,
  kExhausted,  // no attractor left: zero velocities until new attractors arrive
};
const char* to_string(FieldMode m);

struct PotentialFieldOutputs {
  std::array<Vec3, kRcpCount> velocity_m_s = zero_array<Vec3, kRcpCount>();
  FieldMode mode = FieldMode::kIdle;
  ReconfigurationEvent event = ReconfigurationEvent::kNone;
  std::uint8_t contacts_inserted = 0;     // this step
  std::uint8_t cubic_sets = 0;            // this step
  std::uint16_t attractors_consumed = 0;  // this step (reached or cleared by a contact)
  std::uint8_t invalid_inputs = 0;        // RCP inputs ignored this step
};

struct PotentialFieldCounters {
  Counter contacts_inserted;
  Counter contacts_merged;      // within min_contact_spacing of an earlier contact
  Counter contacts_rejected;    // contact list or field full
  Counter attractors_consumed;  // reached without contact
  Counter attractors_cleared;   // near a new contact
  Counter attractors_pruned;  // unreachable: next to a fingertip stuck through failed small reconfigurations
  Counter cubic_sets;
  Counter sources_rejected;  // field full (any kind)
  Counter invalid_inputs;    // non-finite position, contact point or normal
  Counter host_updates;
  Counter host_attractors_rejected;  // non-finite or outside the workspace
};

// One source, as stored (float).
struct SourceView {
  Vec3 position_m = Vec3::Zero();
  double weight = 0.0;  // signed w_i as used now (inverted during a small reconfiguration)
  SourceKind kind = SourceKind::kGridAttractor;
};

class PotentialField {
 public:
  PotentialField();  // default config, empty field
  PotentialField(const PotentialField&) = delete;
  PotentialField& operator=(const PotentialField&) = delete;

  // Checks and adopts a config; clears the field. kInvalid keeps the old config (and the field).
  Status configure(const PotentialFieldConfig& config);
  const PotentialFieldConfig& config() const { return config_; }

  // Clears sources, contacts and reconfiguration state, lays the attractor grid and starts (kExplore).
  FieldInitResult init_from_box(const ExplorationBox& box);
  // Starts exploring with the sources present (for fields built with add_source): kExplore, or
  // kExhausted without attractors; resets the observer and the home capture. kInvalid if not configured.
  Status start();
  // Removes every source and contact and stops (kIdle: zero velocities).
  void clear();

  // Inserts one source (charge > 0; the sign comes from the kind). kFull when the field is full
  // (counted), kInvalid for a non-finite point or charge.
  Status add_source(const Vec3& position_m, double charge, SourceKind kind);
  // Replaces all host attractors by these. Points that are non-finite or outside the
  // workspace are skipped and counted; kFull if some did not fit; kInvalid if points is null and count > 0.
  Status set_host_attractors(const Vec3* points, std::size_t count);
  // Initial configuration for large reconfigurations (otherwise the first step's positions).
  void set_home(const std::array<Vec3, kRcpCount>& positions);
  // Lowest base-frame z of the TCP and of the fingertip centres (keeps the hand off the table).
  // Default (and after clear()): none. Non-finite values switch a floor off.
  void set_floors(double tcp_floor_z_m, double tip_floor_z_m);

  PotentialFieldOutputs step(const Tick& tick, const PotentialFieldInputs& in);

  // Evaluation. potential/gradient: double precision reference over the stored sources.
  // descent_fast: -grad Phi by the float block loop that step() uses.
  double potential(const Vec3& x) const;
  Vec3 gradient(const Vec3& x) const;
  Vec3 descent_fast(const Vec3& x) const;

  // Introspection.
  std::size_t source_count() const { return att_.n + rep_.n; }
  std::size_t attractor_count() const { return att_.n; }
  std::size_t repulsor_count() const { return rep_.n; }
  // i in [0, source_count()): attractors first, then repulsors.
  SourceView source(std::size_t i) const;
  std::size_t contact_count() const { return m_; }
  Vec3 contact(std::size_t i) const;
  FieldMode mode() const { return mode_; }
  bool attractors_inverted() const { return mode_ == FieldMode::kSmallReconfiguration; }
  const ReconfigurationObserver& observer() const { return observer_; }
  const PotentialFieldCounters& counters() const { return counters_; }
  const std::array<Vec3, kRcpCount>& home() const { return home_; }

 private:
  // One set of sources (attractors or repulsors) as SoA float arrays, padded with q = 0 to whole blocks.
  struct SourceArrays {
    alignas(32) std::array<float, kPfMaxSources> x{};
    alignas(32) std::array<float, kPfMaxSources> y{};
    alignas(32) std::array<float, kPfMaxSources> z{};
    alignas(32) std::array<float, kPfMaxSources> q{};  // charge magnitude (> 0); 0 in the padding
    std::array<SourceKind, kPfMaxSources> kind{};
    std::size_t n = 0;
  };

  bool push(SourceArrays& a, const Vec3& p, double charge, SourceKind kind);
  static void remove(SourceArrays& a, std::size_t i);
  // sum_i q_i (x - p_i) / (|x - p_i|^2 + eps^2)^(3/2) over one set, and the smallest |x - p_i|^2.
  void block_sum(const SourceArrays& a, const float p[3], float out[3], float* min_r2) const;
  // Deletes the attractors within radius of x (optionally only those of one kind). Returns how many.
  std::uint16_t remove_attractors_near(const Vec3& x, double radius_m);
  // Ball of radius_m around x, plus (normal given) the cylinder of that radius from x to depth_m along
  // -normal.
  std::uint16_t remove_attractors_in(const Vec3& x, double radius_m, const Vec3* normal, double depth_m);
  std::uint16_t remove_attractors_of_kind(SourceKind kind);
  float nearest_contact_r2(const Vec3& x) const;
  bool insert_contact(const Vec3& point, const Vec3& normal, PotentialFieldOutputs* out);
  bool room() const { return att_.n + rep_.n < kPfMaxSources; }
  void reset_state();

  PotentialFieldConfig config_{};
  bool configured_ = false;
  SourceArrays att_{};
  SourceArrays rep_{};
  // Contacts (positions only) for the spacing and isolation queries; padding far away.
  alignas(32) std::array<float, kPfMaxContacts> cx_{};
  alignas(32) std::array<float, kPfMaxContacts> cy_{};
  alignas(32) std::array<float, kPfMaxContacts> cz_{};
  std::size_t m_ = 0;

  FieldMode mode_ = FieldMode::kIdle;
  ReconfigurationObserver observer_{};
  bool home_set_ = false;
  std::array<Vec3, kRcpCount> home_ = zero_array<Vec3, kRcpCount>();
  double tcp_floor_z_ = -1e30;
  double tip_floor_z_ = -1e30;
  bool have_prev_ = false;
  std::array<Vec3, kRcpCount> prev_ = zero_array<Vec3, kRcpCount>();
  std::array<Vec3, kRcpCount> anchor_ = zero_array<Vec3, kRcpCount>();  // speed window start positions
  double window_s_ = 0.0;
  double window_tcp_speed_ = 1.0;
  double window_tip_speed_ = 1.0;
  PotentialFieldCounters counters_{};
};

}  // namespace gk::fw
