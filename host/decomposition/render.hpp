#pragma once
// A picture of a box tree: the cloud (coloured by leaf box) and the leaf-box wireframes, seen from a
// chosen direction, orthographic or pinhole, drawn with OpenCV. Extra segments (e.g. grasp approach
// directions added by host/grasp) are drawn on top. Not real-time.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "host/decomposition/box_tree.hpp"

namespace gk::host {

struct RenderSegment {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  std::array<std::uint8_t, 3> rgb{220, 30, 30};
  int thickness = 2;
};

struct RenderOptions {
  int width = 800;
  int height = 600;
  Eigen::Vector3d view_direction = Eigen::Vector3d(-1.0, -0.7, -0.5);  // the camera looks along this
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  bool perspective = false;        // pinhole camera at 2.5 cloud radii, else orthographic
  double fov_y = 0.6;              // rad, perspective only
  int point_radius = 1;            // px
  std::size_t max_points = 80000;  // larger clouds are drawn with a stride
  bool inner_boxes = false;        // also draw the wireframes of inner boxes (thin, grey)
  std::vector<BoxId> leaves;       // boxes drawn as leaves; empty = the tree's leaf flags
  std::vector<RenderSegment> segments;
};

// RGB pixels, row-major, width * height * 3.
std::vector<std::uint8_t> render_rgb(const BoxTree& tree, const RenderOptions& options = {});

// Writes a PNG; throws std::runtime_error naming the file on failure.
void render_png(const BoxTree& tree, const std::string& path, const RenderOptions& options = {});

}  // namespace gk::host
