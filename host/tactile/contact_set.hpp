#pragma once
// The host's store of tactile contacts (oriented points) from the firmware's ContactStream.
//
// Capacity is fixed at construction (storage reserved once). Policy on a full set, "drop the least
// informative point":
//  - a contact within merge_radius_m of a stored one is a duplicate: it is dropped (counted `merged`),
//    full or not; a sliding fingertip streams the same spot at 333 Hz and adds nothing;
//  - otherwise, when the set is full, the stored point with the most neighbours within density_radius_m
//    is evicted (ties: the oldest), and the new one is stored (counted `evicted`). Dense regions thin out,
//    isolated points, which carry the most shape information, stay; a full set keeps accepting new areas.
//  - a contact with a non-finite position, a normal that is not unit length (within 10 %) or a fingertip
//    index out of range is rejected (counted `invalid`). A ContactStream whose count exceeds its array is
//    read up to the array and the excess counted (`batch_overflow`).
// Nothing outside the reserved storage is ever written.
// Units: m, N, ns. Not real-time (host code): one insertion is O(neighbours), an eviction O(size).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hal/api/devices/host_messages.hpp"
#include "hal/base/time.hpp"
#include "host/tactile/point_grid.hpp"

namespace gk::host {

struct TactileContact {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // base frame
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // object's outward normal (fingertip orientation)
  double normal_force_n = 0.0;
  std::uint8_t fingertip = 0;
  TimeNs time_ns = 0;
};

struct ContactSetConfig {
  std::size_t capacity = 4096;
  double merge_radius_m = 0.002;
  double density_radius_m = 0.01;
};

struct ContactSetCounters {
  std::uint64_t received = 0;
  std::uint64_t stored = 0;  // accepted (including those that evicted another)
  std::uint64_t merged = 0;
  std::uint64_t evicted = 0;
  std::uint64_t invalid = 0;
  std::uint64_t batch_overflow = 0;  // contacts claimed by a ContactStream count beyond its array
};

enum class AddOutcome : std::uint8_t { kStored, kStoredAfterEviction, kMerged, kInvalid };

class ContactSet {
 public:
  explicit ContactSet(const ContactSetConfig& config = {});

  AddOutcome add(const TactileContact& c);
  // Every contact of a batch (see the policy above). Returns how many were stored.
  std::size_t add(const hal::ContactStream& batch);
  void clear();

  std::size_t size() const { return points_.size(); }
  std::size_t capacity() const { return config_.capacity; }
  const std::vector<TactileContact>& points() const { return points_; }
  // Number of other stored points within density_radius_m of point i.
  std::uint32_t neighbours(std::size_t i) const { return density_[i]; }
  const ContactSetCounters& counters() const { return counters_; }
  const ContactSetConfig& config() const { return config_; }
  // Distance from p to the nearest stored point (infinity when empty); looks only within the density
  // radius, beyond it returns infinity.
  double nearest_within_density_radius(const Eigen::Vector3d& p) const;

 private:
  void evict_one();

  ContactSetConfig config_;
  std::vector<TactileContact> points_;
  std::vector<std::uint32_t> density_;
  std::vector<std::uint64_t> sequence_;  // arrival order (the oldest has the smallest)
  std::uint64_t next_sequence_ = 0;
  PointGrid grid_;
  ContactSetCounters counters_;
};

}  // namespace gk::host
