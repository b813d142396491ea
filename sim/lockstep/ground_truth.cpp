#include "sim/lockstep/ground_truth.hpp"

#include <algorithm>

namespace gk::sim {
namespace {

Eigen::Isometry3d object_in_tcp(const Plant& plant, int object) {
  return plant.tcp_pose().inverse() * plant.object_pose(object);
}

}  // namespace

ObjectRise::ObjectRise(const Plant& plant, int object)
    : object_(object), start_z_m_(plant.object_pose(object).translation().z()) {}

void ObjectRise::restart(const Plant& plant) {
  start_z_m_ = plant.object_pose(object_).translation().z();
}

double ObjectRise::rise_m(const Plant& plant) const {
  return plant.object_pose(object_).translation().z() - start_z_m_;
}

void LiftProbe::sample(const Plant& plant, TimeNs) {
  final_rise_m_ = rise_.rise_m(plant);
  if (window_open_) lift_m_ = std::max(lift_m_, final_rise_m_);
}

std::vector<GroundTruthFigure> LiftProbe::figures() const {
  return {{"lift_m", lift_m_}, {"final_rise_m", final_rise_m_}};
}

void HoldProbe::sample(const Plant& plant, TimeNs now_ns) {
  const Eigen::Vector3d in_tcp = object_in_tcp(plant, rise_.object()).translation();
  const bool lifted = rise_.rise_m(plant) >= criteria_.min_rise_m;
  if (lifted && !since_ns_) {
    since_ns_ = now_ns;
    start_in_tcp_ = in_tcp;
  }
  if (!since_ns_) return;
  const bool with_tcp = (in_tcp - start_in_tcp_).norm() <= criteria_.max_drift_m;
  if (!lifted || !with_tcp) {
    since_ns_.reset();
  } else {
    held_s_ = std::max(held_s_, to_seconds(now_ns - *since_ns_));
  }
}

std::vector<GroundTruthFigure> HoldProbe::figures() const {
  return {{"held_s", held_s_}, {"holding", holding() ? 1.0 : 0.0}};
}

void SlipProbe::mark(const Plant& plant) {
  if (!start_) start_ = object_in_tcp(plant, object_);
}

void SlipProbe::sample(const Plant& plant, TimeNs) {
  if (start_) end_ = object_in_tcp(plant, object_);
}

std::optional<double> SlipProbe::slip_m() const {
  if (!start_ || !end_) return std::nullopt;
  return (end_->translation() - start_->translation()).norm();
}

std::optional<double> SlipProbe::slip_deg() const {
  if (!start_ || !end_) return std::nullopt;
  const Eigen::Isometry3d d = start_->inverse() * *end_;
  return Eigen::AngleAxisd(d.rotation()).angle() * 180.0 / 3.14159265358979323846;
}

std::vector<GroundTruthFigure> SlipProbe::figures() const {
  return {{"slip_m", slip_m()}, {"slip_deg", slip_deg()}};
}

}  // namespace gk::sim
