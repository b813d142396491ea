// XML and JSON writers of the box tree.
#include "host/decomposition/box_tree_io.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <sstream>
#include <stdexcept>

namespace gk::host {
namespace {

void xyz(pugi::xml_node n, const Eigen::Vector3d& v) {
  n.append_attribute("x") = v.x();
  n.append_attribute("y") = v.y();
  n.append_attribute("z") = v.z();
}

std::string join_ids(const std::vector<BoxId>& ids) {
  std::ostringstream ss;
  for (std::size_t i = 0; i < ids.size(); ++i) ss << (i ? " " : "") << ids[i];
  return ss.str();
}

nlohmann::json vec(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

// NaN is not JSON; write null.
nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << text;
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace

std::string box_tree_xml(const BoxTree& tree, const BoxTreeWriteOptions& options) {
  pugi::xml_document doc;
  auto decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  auto root = doc.append_child("BoxDecomposition");
  root.append_attribute("version") = 1;
  root.append_attribute("rootID") = tree.root_id;
  root.append_attribute("gain") = tree.build_gain;
  root.append_attribute("minPoints") = static_cast<unsigned long long>(tree.min_points);
  root.append_attribute("numPoints") = static_cast<long long>(tree.points.cols());
  root.append_attribute("numBoxes") = static_cast<unsigned long long>(tree.boxes.size());
  root.append_attribute("units") = "m";
  for (const Box& b : tree.boxes) {
    auto n = root.append_child("Box");
    n.append_attribute("ID") = b.id;
    n.append_attribute("level") = b.level;
    n.append_attribute("parent") = b.parent;
    n.append_attribute("leaf") = b.leaf;
    n.append_attribute("numPoints") = static_cast<unsigned long long>(b.num_points);
    n.append_attribute("volume") = b.volume;
    if (std::isfinite(b.split_gain)) n.append_attribute("splitGain") = b.split_gain;
    n.append_child("Children").text() = join_ids(b.children).c_str();
    xyz(n.append_child("Center"), b.center);
    auto axes = n.append_child("Axes");
    for (int k = 0; k < 3; ++k) xyz(axes.append_child("Axis"), b.axes.row(k).transpose());
    xyz(n.append_child("Dimensions"), b.extents);
    auto corners = n.append_child("Corners");
    for (int i = 0; i < 8; ++i) {
      auto c = corners.append_child("Corner");
      c.append_attribute("index") = i;
      xyz(c, b.corners[static_cast<std::size_t>(i)]);
    }
    if (options.faces && (b.leaf || options.inner_faces)) {
      auto faces = n.append_child("Faces");
      for (const Face& f : b.faces) {
        auto fn = faces.append_child("Face");
        fn.append_attribute("index") = f.index;
        fn.append_attribute("occluded") = f.occluded;
        xyz(fn.append_child("Center"), f.center);
        xyz(fn.append_child("Normal"), f.normal);
        auto dims = fn.append_child("Dimensions");
        dims.append_attribute("u") = f.dimensions(0);
        dims.append_attribute("v") = f.dimensions(1);
        auto fc = fn.append_child("Corners");
        for (const auto& c : f.corners) xyz(fc.append_child("Corner"), c);
        std::string blocked;
        for (int e = 0; e < 4; ++e)
          blocked += std::string(e ? " " : "") + (f.blocked_edges[static_cast<std::size_t>(e)] ? "1" : "0");
        fn.append_child("BlockedEdges").text() = blocked.c_str();
        if (!f.projection.empty()) {
          auto pn = fn.append_child("Projection");
          pn.append_attribute("image") = f.projection.pgm_path.c_str();
          pn.append_attribute("width") = f.projection.width;
          pn.append_attribute("height") = f.projection.height;
          pn.append_attribute("pixelSize") = f.projection.pixel_size;
          pn.append_attribute("maxDepth") = f.projection.max_depth;
          if (options.projection_grid) {
            std::ostringstream ss;
            ss.precision(4);
            for (std::size_t i = 0; i < f.projection.grid.size(); ++i)
              ss << (i ? " " : "") << f.projection.grid[i];
            auto g = pn.append_child("Grid");
            g.append_attribute("size") = ProjectionImage::kGrid;
            g.text() = ss.str().c_str();
          }
        }
      }
    }
    auto hyps = n.append_child("Hypotheses");
    for (const HypothesisRecord& h : b.hypotheses) {
      auto hn = hyps.append_child("Hypothesis");
      hn.append_attribute("face") = h.face;
      hn.append_attribute("kind") = h.kind.c_str();
      if (std::isfinite(h.score)) hn.append_attribute("score") = h.score;
      xyz(hn.append_child("Position"), h.position);
      xyz(hn.append_child("Approach"), h.approach);
      xyz(hn.append_child("Closing"), h.closing);
      for (const auto& [k, v] : h.attributes) {
        auto a = hn.append_child("Attribute");
        a.append_attribute("name") = k.c_str();
        a.append_attribute("value") = v;
      }
    }
    if (options.xml_hook) options.xml_hook(b, n);
  }
  std::ostringstream ss;
  doc.save(ss, "  ");
  return ss.str();
}

void write_box_tree_xml(const BoxTree& tree, const std::string& path, const BoxTreeWriteOptions& options) {
  write_text(path, box_tree_xml(tree, options));
}

nlohmann::json box_tree_json(const BoxTree& tree, const BoxTreeWriteOptions& options) {
  nlohmann::json j;
  j["root_id"] = tree.root_id;
  j["gain"] = tree.build_gain;
  j["min_points"] = tree.min_points;
  j["num_points"] = tree.points.cols();
  j["leaves"] = tree.leaves();
  j["boxes"] = nlohmann::json::array();
  for (const Box& b : tree.boxes) {
    nlohmann::json jb;
    jb["id"] = b.id;
    jb["parent"] = b.parent;
    jb["level"] = b.level;
    jb["leaf"] = b.leaf;
    jb["children"] = b.children;
    jb["num_points"] = b.num_points;
    jb["volume"] = b.volume;
    jb["center"] = vec(b.center);
    jb["axes"] = nlohmann::json::array();
    for (int k = 0; k < 3; ++k) jb["axes"].push_back(vec(b.axes.row(k).transpose()));
    jb["extents"] = vec(b.extents);
    jb["split_gain"] = number(b.split_gain);
    jb["corners"] = nlohmann::json::array();
    for (const auto& c : b.corners) jb["corners"].push_back(vec(c));
    if (options.faces && (b.leaf || options.inner_faces)) {
      jb["faces"] = nlohmann::json::array();
      for (const Face& f : b.faces) {
        nlohmann::json jf;
        jf["index"] = f.index;
        jf["center"] = vec(f.center);
        jf["normal"] = vec(f.normal);
        jf["dimensions"] = {f.dimensions(0), f.dimensions(1)};
        jf["occluded"] = f.occluded;
        jf["blocked_edges"] = f.blocked_edges;
        jf["corners"] = nlohmann::json::array();
        for (const auto& c : f.corners) jf["corners"].push_back(vec(c));
        if (!f.projection.empty()) {
          nlohmann::json jp;
          jp["image"] = f.projection.pgm_path;
          jp["width"] = f.projection.width;
          jp["height"] = f.projection.height;
          jp["pixel_size"] = f.projection.pixel_size;
          jp["max_depth"] = f.projection.max_depth;
          if (options.projection_grid) jp["grid"] = f.projection.grid;
          jf["projection"] = jp;
        }
        jb["faces"].push_back(jf);
      }
    }
    jb["hypotheses"] = nlohmann::json::array();
    for (const HypothesisRecord& h : b.hypotheses) {
      nlohmann::json jh;
      jh["face"] = h.face;
      jh["kind"] = h.kind;
      jh["position"] = vec(h.position);
      jh["approach"] = vec(h.approach);
      jh["closing"] = vec(h.closing);
      jh["score"] = number(h.score);
      jh["attributes"] = h.attributes;
      jb["hypotheses"].push_back(jh);
    }
    if (options.json_hook) options.json_hook(b, jb);
    j["boxes"].push_back(std::move(jb));
  }
  return j;
}

void write_box_tree_json(const BoxTree& tree, const std::string& path, const BoxTreeWriteOptions& options) {
  write_text(path, box_tree_json(tree, options).dump(1) + "\n");
}

}  // namespace gk::host
