// Grasp-wrench-space quality. See grasp_quality.hpp.
#include "host/quality/grasp_quality.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace gk::host::quality {

ObjectFrame object_frame_from_points(const std::vector<Eigen::Vector3d>& points) {
  ObjectFrame frame;
  if (points.empty()) return frame;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    sum += p;
    ++count;
  }
  if (count == 0) return frame;
  frame.centre = sum / count;
  for (const auto& p : points) {
    if (p.allFinite()) frame.radius = std::max(frame.radius, (p - frame.centre).norm());
  }
  return frame;
}

bool friction_cone_edges(const Contact& contact, int cone_edges, std::vector<Eigen::Vector3d>& edges) {
  edges.clear();
  const double len = contact.normal.norm();
  if (!contact.position.allFinite() || !contact.normal.allFinite() || !(len > 1e-12) ||
      !std::isfinite(contact.mu) || contact.mu < 0.0) {
    return false;
  }
  const Eigen::Vector3d n = contact.normal / len;
  if (contact.mu == 0.0) {
    edges.push_back(n);
    return true;
  }
  // Tangent basis: deterministic, from the world axis least aligned with n.
  Eigen::Index axis = 0;
  n.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d t1 = n.cross(Eigen::Vector3d::Unit(axis)).normalized();
  const Eigen::Vector3d t2 = n.cross(t1);
  const int m = std::max(cone_edges, 3);
  edges.reserve(static_cast<size_t>(m));
  for (int k = 0; k < m; ++k) {
    const double a = 2.0 * std::numbers::pi * k / m;
    edges.push_back(n + contact.mu * (std::cos(a) * t1 + std::sin(a) * t2));
  }
  return true;
}

double effective_torque_scale(const ObjectFrame& frame, const QualityParams& params) {
  if (std::isfinite(params.torque_scale) && params.torque_scale > 0.0) return params.torque_scale;
  if (std::isfinite(frame.radius) && frame.radius > 0.0) return frame.radius;
  return 1.0;
}

namespace {

// Per valid contact: its primitive wrenches.
std::vector<std::vector<Wrench>> wrenches_per_contact(const std::vector<Contact>& contacts,
                                                      const ObjectFrame& frame, const QualityParams& params,
                                                      int& dropped) {
  const double scale = effective_torque_scale(frame, params);
  const Eigen::Vector3d centre = frame.centre.allFinite() ? frame.centre : Eigen::Vector3d::Zero();
  std::vector<std::vector<Wrench>> out;
  std::vector<Eigen::Vector3d> edges;
  dropped = 0;
  for (const auto& c : contacts) {
    if (!friction_cone_edges(c, params.cone_edges, edges)) {
      ++dropped;
      continue;
    }
    const Eigen::Vector3d r = c.position - centre;
    std::vector<Wrench> ws;
    ws.reserve(edges.size());
    for (const auto& f : edges) {
      Wrench w;
      w.head<3>() = f;
      w.tail<3>() = r.cross(f) / scale;
      ws.push_back(w);
    }
    out.push_back(std::move(ws));
  }
  return out;
}

}  // namespace

std::vector<Wrench> primitive_wrenches(const std::vector<Contact>& contacts, const ObjectFrame& frame,
                                       const QualityParams& params, int* dropped) {
  int d = 0;
  auto per = wrenches_per_contact(contacts, frame, params, d);
  if (dropped != nullptr) *dropped = d;
  std::vector<Wrench> all;
  for (auto& ws : per) all.insert(all.end(), ws.begin(), ws.end());
  return all;
}

GraspQuality evaluate_grasp(const std::vector<Contact>& contacts, const ObjectFrame& frame,
                            const QualityParams& params) {
  GraspQuality q;
  q.torque_scale = effective_torque_scale(frame, params);
  auto per = wrenches_per_contact(contacts, frame, params, q.contacts_dropped);
  q.contacts_used = static_cast<int>(per.size());

  std::vector<Wrench> points;
  if (params.norm == WrenchNorm::kL1) {
    for (auto& ws : per) points.insert(points.end(), ws.begin(), ws.end());
  } else {
    // Minkowski sum of conv({0} u cone_i): every choice of one point (or the origin) per contact.
    double count = 1.0;
    for (const auto& ws : per) count *= static_cast<double>(ws.size() + 1);
    if (count > params.max_linf_points) {
      q.diagnosis =
          "Linf Minkowski sum too large (" + std::to_string(static_cast<long long>(count)) + " points)";
      return q;
    }
    points.push_back(Wrench::Zero());
    for (const auto& ws : per) {
      std::vector<Wrench> next;
      next.reserve(points.size() * (ws.size() + 1));
      for (const auto& p : points) {
        next.push_back(p);
        for (const auto& w : ws) next.push_back(p + w);
      }
      points = std::move(next);
    }
    if (per.empty()) points.clear();
  }
  q.wrench_count = static_cast<int>(points.size());
  if (params.compute_volume) {
    const WrenchHull hull = compute_wrench_hull(points, params.hull);
    q.wrench_rank = hull.affine_rank;
    q.hull_method = hull.method_used;
    q.diagnosis = hull.diagnosis;
    q.volume = hull.volume;
    q.epsilon = inner_ball_radius(hull);
  } else {
    const InnerRadius r = origin_inner_radius(points, params.hull);
    q.wrench_rank = r.affine_rank;
    q.hull_method = r.method_used;
    q.diagnosis = r.diagnosis;
    q.volume = -1.0;
    q.epsilon = r.radius;
  }
  q.force_closure = q.epsilon > params.force_closure_tolerance;
  if (!q.force_closure) q.epsilon = 0.0;
  if (q.diagnosis.empty() && !q.force_closure) q.diagnosis = "origin not strictly inside the wrench hull";
  return q;
}

}  // namespace gk::host::quality
