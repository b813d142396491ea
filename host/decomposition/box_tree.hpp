#pragma once
// Box decomposition data model: a tree of oriented boxes fitted to a point cloud by
// fit-and-split. Plain data; built by decompose() (host/decomposition/fit_and_split.hpp), written by
// the XML/JSON writers. Units: metres, cubic metres. Frames: all vectors in the cloud frame.
//
// Conventions (stable, consumers may rely on them):
//  * Box::axes rows a0, a1, a2 are unit vectors, right-handed (a0 x a1 = a2).
//    Box::extents(k) is the full side length along a_k (zero allowed for degenerate clouds).
//  * Corner i = center + sum_k s_k * extents(k)/2 * a_k with s_k = +1 if bit k of i is set, else -1.
//  * Face f = 2k + s: outward normal +a_k for s = 0, -a_k for s = 1 (order +a0,-a0,+a1,-a1,+a2,-a2).
//    In-plane axes: u = a_{(k+1)%3}, v = normal x u, so (u, v, normal) is right-handed.
//    dimensions = (side along u, side along v). Corners counter-clockwise seen from outside:
//    c-u-v, c+u-v, c+u+v, c-u+v (u, v scaled by half dimensions). Edge e joins corners[e] and
//    corners[(e+1)%4]; edge e is shared with face Face::edge_neighbour[e] of the same box.
//  * Box ids index BoxTree::boxes (boxes[id].id == id). The root has parent kNoBox and level 0.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace gk::host {

using BoxId = int;
inline constexpr BoxId kNoBox = -1;

// 2.5D projection of a box's points onto one of its faces. Depth is measured from the face plane
// inwards (along -normal), in metres, 0 at the face; a pixel keeps the smallest depth (what a sensor
// looking at the face would see). Pixel (col, row): col along the face's u axis from corners[0],
// row along v. Empty for faces of inner boxes unless requested.
struct ProjectionImage {
  int width = 0;                    // pixels along u
  int height = 0;                   // pixels along v
  double pixel_size = 0.0;          // metres per pixel (square pixels)
  double max_depth = 0.0;           // box depth along the normal (metres): normalisation of the grid
  std::vector<float> depth;         // row-major width*height; NaN = no point in that pixel
  static constexpr int kGrid = 15;  // the input of grasp-scoring networks: a 15x15 grid
  // Normalised depth grid, row-major 15x15: min depth / max_depth in [0, 1]; 1 where no point.
  std::array<float, kGrid * kGrid> grid{};
  std::string pgm_path;  // file written by write_projection_pgms(), empty if none

  bool empty() const { return width == 0 || height == 0; }
};

struct Face {
  int index = 0;  // 0..5, see the conventions above
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // outward unit normal
  Eigen::Vector3d u = Eigen::Vector3d::UnitY();       // in-plane unit axes
  Eigen::Vector3d v = Eigen::Vector3d::UnitZ();
  Eigen::Vector2d dimensions = Eigen::Vector2d::Zero();  // side lengths along u and v (metres)
  std::array<Eigen::Vector3d, 4> corners{};
  std::array<int, 4> edge_neighbour{};  // face index of this box across edge e
  // True when another leaf box covers this face (it touches or overlaps it), so a hand cannot
  // approach it. Computed for the leaves of the tree (annotate_faces()).
  bool occluded = false;
  // Edge e is blocked when the neighbouring face across it (edge_neighbour[e]) is occluded: fingers
  // closing over that edge would collide.
  std::array<bool, 4> blocked_edges{};
  ProjectionImage projection;  // filled for leaf faces
};

// A grasp hypothesis attached to a box, generic so that host/grasp can fill it without this module
// knowing its types. Writers emit every field; `attributes` carries extra named numbers.
struct HypothesisRecord {
  int face = -1;                                        // face index the approach is through
  std::string kind;                                     // e.g. "power", "pinch"
  Eigen::Vector3d position = Eigen::Vector3d::Zero();   // hand target position (metres)
  Eigen::Vector3d approach = Eigen::Vector3d::UnitZ();  // unit approach direction
  Eigen::Vector3d closing = Eigen::Vector3d::UnitX();   // unit finger-closing direction
  double score = std::numeric_limits<double>::quiet_NaN();
  std::map<std::string, double> attributes;
};

struct Box {
  BoxId id = kNoBox;
  int level = 0;  // root = 0
  BoxId parent = kNoBox;
  std::vector<BoxId> children;  // 0 or 2 (1 when the other half was dropped)
  bool leaf = true;             // leaf of the tree as built / as pruned
  std::size_t num_points = 0;
  double volume = 0.0;  // extents product (m^3)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // rows: unit axes a0, a1, a2
  Eigen::Vector3d extents = Eigen::Vector3d::Zero();   // full side lengths along a0, a1, a2
  std::array<Eigen::Vector3d, 8> corners{};
  std::array<Face, 6> faces{};

  // The split tried on this box (NaN when none was tried, e.g. too few points or depth limit).
  // split_gain is Theta* as evaluated during the build; split_volume = V(C1) + V(C2) of the best cut
  // (a dropped half counts 0). The split was accepted iff children is non-empty.
  double split_gain = std::numeric_limits<double>::quiet_NaN();
  double split_volume = std::numeric_limits<double>::quiet_NaN();
  std::size_t dropped_points = 0;  // points of halves dropped for having too few points

  std::vector<std::uint32_t> point_indices;  // into BoxTree::points
  std::vector<HypothesisRecord> hypotheses;  // filled by host/grasp, empty from decompose()
};

struct BoxTree {
  BoxId root_id = kNoBox;
  std::vector<Box> boxes;   // boxes[id].id == id
  Eigen::Matrix3Xd points;  // the decomposed cloud (columns, metres)
  double build_gain = 0.0;  // t the tree was built with
  std::size_t min_points = 0;

  const Box& box(BoxId id) const { return boxes.at(static_cast<std::size_t>(id)); }
  Box& box(BoxId id) { return boxes.at(static_cast<std::size_t>(id)); }
  const Box& root() const { return box(root_id); }
  bool empty() const { return root_id == kNoBox; }

  // Ids of boxes whose leaf flag is set, in ascending id order.
  std::vector<BoxId> leaves() const;
  // The leaves the decomposition would have with gain t <= build_gain (t above build_gain is
  // clamped). Exact: replays the acceptance test with stored volumes, no geometry.
  std::vector<BoxId> leaves_at(double t) const;
  // Sum of the leaf volumes.
  double leaf_volume() const;
};

// Fills center/axes/extents-derived fields: volume, corners and faces (geometry only; the occlusion,
// blocked edges and projections are left untouched).
void finish_box_geometry(Box& box);

}  // namespace gk::host
