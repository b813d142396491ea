#pragma once
// Writers of a box tree: XML (pugixml) and JSON (nlohmann). Both list every box flat
// with its parent/children ids (root first, breadth-first ids). Hypotheses: each box's generic
// HypothesisRecord list is written, and an optional hook may add anything per box (host/grasp uses it).
// Not real-time.

#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "host/decomposition/box_tree.hpp"

namespace pugi {
class xml_node;
}

namespace gk::host {

struct BoxTreeWriteOptions {
  bool faces = true;            // write the 6 faces (always for leaves when true; inner boxes too)
  bool inner_faces = true;      // also write faces of inner boxes
  bool projection_grid = true;  // write the 15x15 grid of leaf faces
  // Called once per box after the standard fields; may add children to the box's node.
  std::function<void(const Box&, pugi::xml_node&)> xml_hook;
  std::function<void(const Box&, nlohmann::json&)> json_hook;
};

// <BoxDecomposition> document as a string / into a file (throws std::runtime_error naming the file).
std::string box_tree_xml(const BoxTree& tree, const BoxTreeWriteOptions& options = {});
void write_box_tree_xml(const BoxTree& tree, const std::string& path,
                        const BoxTreeWriteOptions& options = {});

// {"root_id", "gain", "min_points", "num_points", "leaves": [...], "boxes": [{id, parent, level, leaf,
//  children, num_points, volume, center, axes, extents, split_gain, corners, faces, hypotheses}]}
nlohmann::json box_tree_json(const BoxTree& tree, const BoxTreeWriteOptions& options = {});
void write_box_tree_json(const BoxTree& tree, const std::string& path,
                         const BoxTreeWriteOptions& options = {});

}  // namespace gk::host
