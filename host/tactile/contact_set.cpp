#include "host/tactile/contact_set.hpp"

#include <cmath>
#include <limits>

namespace gk::host {

ContactSet::ContactSet(const ContactSetConfig& config)
    : config_(config),
      grid_(config.density_radius_m > config.merge_radius_m ? config.density_radius_m
                                                            : config.merge_radius_m) {
  if (config_.capacity == 0) config_.capacity = 1;
  points_.reserve(config_.capacity);
  density_.reserve(config_.capacity);
  sequence_.reserve(config_.capacity);
}

void ContactSet::clear() {
  points_.clear();
  density_.clear();
  sequence_.clear();
  grid_.clear();
}

double ContactSet::nearest_within_density_radius(const Eigen::Vector3d& p) const {
  double best = std::numeric_limits<double>::infinity();
  grid_.for_each_near(p, [&](std::uint32_t j) {
    const double d = (points_[j].position - p).norm();
    if (d < best) best = d;
  });
  return best <= grid_.cell() ? best : std::numeric_limits<double>::infinity();
}

void ContactSet::evict_one() {
  // The most redundant point: most neighbours, then the oldest.
  std::size_t victim = 0;
  for (std::size_t i = 1; i < points_.size(); ++i) {
    if (density_[i] > density_[victim] ||
        (density_[i] == density_[victim] && sequence_[i] < sequence_[victim])) {
      victim = i;
    }
  }
  const Eigen::Vector3d pv = points_[victim].position;
  const double r2 = config_.density_radius_m * config_.density_radius_m;
  grid_.for_each_near(pv, [&](std::uint32_t j) {
    if (j != victim && (points_[j].position - pv).squaredNorm() <= r2 && density_[j] > 0) --density_[j];
  });
  grid_.erase(static_cast<std::uint32_t>(victim), pv);
  const std::size_t last = points_.size() - 1;
  if (victim != last) {
    grid_.rename(static_cast<std::uint32_t>(last), static_cast<std::uint32_t>(victim),
                 points_[last].position);
    points_[victim] = points_[last];
    density_[victim] = density_[last];
    sequence_[victim] = sequence_[last];
  }
  points_.pop_back();
  density_.pop_back();
  sequence_.pop_back();
  ++counters_.evicted;
}

AddOutcome ContactSet::add(const TactileContact& c) {
  ++counters_.received;
  const double nn = c.normal.allFinite() ? c.normal.norm() : 0.0;
  if (!c.position.allFinite() || nn < 0.9 || nn > 1.1 || c.fingertip >= hal::kHandFingers ||
      !std::isfinite(c.normal_force_n)) {
    ++counters_.invalid;
    return AddOutcome::kInvalid;
  }
  const double m2 = config_.merge_radius_m * config_.merge_radius_m;
  bool duplicate = false;
  grid_.for_each_near(c.position, [&](std::uint32_t j) {
    duplicate = duplicate || (points_[j].position - c.position).squaredNorm() < m2;
  });
  if (duplicate) {
    ++counters_.merged;
    return AddOutcome::kMerged;
  }
  bool evicted = false;
  if (points_.size() >= config_.capacity) {
    evict_one();
    evicted = true;
  }
  TactileContact stored = c;
  stored.normal = c.normal / nn;
  const auto index = static_cast<std::uint32_t>(points_.size());
  const double r2 = config_.density_radius_m * config_.density_radius_m;
  std::uint32_t count = 0;
  grid_.for_each_near(c.position, [&](std::uint32_t j) {
    if ((points_[j].position - c.position).squaredNorm() <= r2) {
      ++density_[j];
      ++count;
    }
  });
  points_.push_back(stored);
  density_.push_back(count);
  sequence_.push_back(next_sequence_++);
  grid_.insert(index, c.position);
  ++counters_.stored;
  return evicted ? AddOutcome::kStoredAfterEviction : AddOutcome::kStored;
}

std::size_t ContactSet::add(const hal::ContactStream& batch) {
  std::size_t n = batch.count;
  if (n > batch.contacts.size()) {
    counters_.batch_overflow += n - batch.contacts.size();
    n = batch.contacts.size();
  }
  std::size_t stored = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const hal::Contact& h = batch.contacts[i];
    TactileContact c;
    c.position = Eigen::Vector3d(h.position_m[0], h.position_m[1], h.position_m[2]);
    c.normal = Eigen::Vector3d(h.normal[0], h.normal[1], h.normal[2]);
    c.normal_force_n = h.normal_force_n;
    c.fingertip = h.fingertip;
    c.time_ns = h.time_ns;
    const AddOutcome o = add(c);
    stored += (o == AddOutcome::kStored || o == AddOutcome::kStoredAfterEviction) ? 1 : 0;
  }
  return stored;
}

}  // namespace gk::host
