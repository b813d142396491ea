#include "sim/trials/contact_labels.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <map>

#include "host/quality/grasp_quality.hpp"

namespace gk::sim::trials {

namespace {

constexpr int kOtherLink = 16;

std::array<double, 3> to_array(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// Indices of the extreme samples of one patch along its two principal directions (at most 4).
std::vector<std::size_t> patch_extremes(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() <= 4) {
    std::vector<std::size_t> all(points.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    return all;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  std::vector<std::size_t> out;
  for (int axis = 2; axis >= 1; --axis) {  // the two largest principal directions
    const Eigen::Vector3d d = eig.eigenvectors().col(axis);
    std::size_t lo = 0, hi = 0;
    for (std::size_t i = 1; i < points.size(); ++i) {
      if ((points[i] - mean).dot(d) < (points[lo] - mean).dot(d)) lo = i;
      if ((points[i] - mean).dot(d) > (points[hi] - mean).dot(d)) hi = i;
    }
    for (std::size_t i : {lo, hi})
      if (std::find(out.begin(), out.end(), i) == out.end()) out.push_back(i);
  }
  return out;
}

}  // namespace

int contact_link(const RobotContact& c) {
  if (c.jaw >= 0) return c.jaw;
  if (c.fingertip >= 0) return 4 * c.fingertip + 3;
  return kOtherLink;
}

ContactLabels contact_labels(const std::vector<RobotContact>& contacts, const Eigen::Isometry3d& object_pose,
                             const SurfaceMesh& surface, double mu) {
  ContactLabels out;
  const Eigen::Isometry3d world_to_object = object_pose.inverse();
  std::map<int, std::vector<std::size_t>> parts;  // link -> indices into out.contacts
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> normals;
  for (const RobotContact& c : contacts) {
    host::dataset::TrialContact t;
    const Eigen::Vector3d p = world_to_object * c.point;
    const Eigen::Vector3d n = world_to_object.linear() * c.normal;
    t.position_m = to_array(p);
    t.normal = to_array(n);
    t.force_n = to_array(world_to_object.linear() * c.force_n);
    t.link = contact_link(c);
    parts[t.link].push_back(out.contacts.size());
    out.contacts.push_back(t);
    positions.push_back(p);
    normals.push_back(n);
  }
  if (out.contacts.empty()) return out;

  std::vector<host::quality::Contact> reduced;
  for (const auto& [link, indices] : parts) {
    std::vector<Eigen::Vector3d> patch;
    for (std::size_t i : indices) patch.push_back(positions[i]);
    for (std::size_t k : patch_extremes(patch)) {
      host::quality::Contact q;
      q.position = positions[indices[k]];
      q.normal = -normals[indices[k]];  // the metric wants the inward normal
      q.mu = mu;
      reduced.push_back(q);
    }
  }
  host::quality::ObjectFrame frame;
  frame.centre = compute_mass_properties(surface).centroid;
  for (const Eigen::Vector3d& v : surface.vertices)
    frame.radius = std::max(frame.radius, (v - frame.centre).norm());
  const host::quality::GraspQuality q = host::quality::evaluate_grasp(reduced, frame);
  out.eps_l1 = q.epsilon;
  out.vol_l1 = q.volume;
  out.force_closure = q.force_closure;
  return out;
}

}  // namespace gk::sim::trials
