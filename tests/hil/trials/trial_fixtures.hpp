#pragma once
// Shared inputs of the grasp-trial HIL tests: the cell's firmware parameters, a box standing on the table
// and a top-down grasp of it.

#include <gtest/gtest.h>

#include <string>

#include "firmware/runtime/config/config_loader.hpp"
#include "sim/trials/grasp_trial.hpp"

namespace gk::trialtest {

using gk::sim::trials::TrialGrasp;
using gk::sim::trials::TrialObject;
using gk::sim::trials::TrialOptions;

inline TrialOptions cell_options() {
  TrialOptions o;
  const std::string cell = std::string(GK_SOURCE_DIR) + "/config/firmware/sim-cell.json";
  const gk::fw::LoadResult loaded = gk::fw::load_params_file(cell.c_str(), o.params);
  EXPECT_TRUE(loaded.ok) << loaded.message.data();
  return o;
}

// A 55 x 80 x 100 mm box standing on the table at (0.5, 0).
inline TrialObject box(double mu = 0.5) {
  TrialObject o;
  o.id = "box";
  gk::sim::ShapeConfig part;
  part.kind = gk::sim::ShapeKind::kBox;
  part.size = Eigen::Vector3d(0.08, 0.055, 0.10);
  o.config.parts = {part};
  o.config.mass_kg = 0.2;
  o.config.material.mu_static = o.config.material.mu_dynamic = mu;
  o.config.pose = Eigen::Translation3d(0.5, 0.0, 0.05) * Eigen::Isometry3d::Identity();
  o.size_m = 0.10;
  return o;
}

// Top-down: TCP z = world -z, jaws closing along world y, pads 25 mm below the top face.
inline TrialGrasp top_down(double x = 0.5, double y = 0.0) {
  TrialGrasp g;
  Eigen::Matrix3d r;
  r.col(0) = -Eigen::Vector3d::UnitX();
  r.col(1) = Eigen::Vector3d::UnitY();
  r.col(2) = -Eigen::Vector3d::UnitZ();
  g.grasp.linear() = r;
  g.grasp.translation() = Eigen::Vector3d(x, y, 0.075);
  g.opening_m = 0.069;
  return g;
}

}  // namespace gk::trialtest
