// XML / JSON writers (with hypothesis hooks), PGM projections and the PNG rendering.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <sstream>

#include "host/decomposition/box_tree_io.hpp"
#include "host/decomposition/face_annotation.hpp"
#include "host/decomposition/fit_and_split.hpp"
#include "host/decomposition/render.hpp"
#include "host/perception/mesh_sampling.hpp"
#include "host/perception/synthetic.hpp"

namespace gk::host {
namespace {

class Outputs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tree_ = new BoxTree(decompose(sample_surface(synthetic::l_shape(), 6000, 1)));
    HypothesisRecord h;
    h.face = 2;
    h.kind = "power";
    h.score = 0.5;
    h.attributes["width"] = 0.05;
    tree_->box(tree_->leaves().front()).hypotheses.push_back(h);
  }
  static void TearDownTestSuite() {
    delete tree_;
    tree_ = nullptr;
  }
  static BoxTree* tree_;
  std::filesystem::path dir_ =
      std::filesystem::temp_directory_path() / ("gk_outputs_" + std::to_string(::getpid()));
  void TearDown() override { std::filesystem::remove_all(dir_); }
};
BoxTree* Outputs::tree_ = nullptr;

TEST_F(Outputs, XmlHasTheReportFieldsAndCallsTheHook) {
  int calls = 0;
  BoxTreeWriteOptions o;
  o.xml_hook = [&calls](const Box& b, pugi::xml_node& n) {
    ++calls;
    n.append_child("Extra").append_attribute("id") = b.id;
  };
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(box_tree_xml(*tree_, o).c_str()));
  const auto root = doc.child("BoxDecomposition");
  ASSERT_TRUE(root);
  EXPECT_EQ(root.attribute("rootID").as_int(), tree_->root_id);
  std::size_t boxes = 0;
  for (auto b : root.children("Box")) {
    const Box& src = tree_->box(b.attribute("ID").as_int());
    EXPECT_EQ(b.attribute("leaf").as_bool(), src.leaf);
    EXPECT_EQ(b.attribute("parent").as_int(), src.parent);
    EXPECT_NEAR(b.attribute("volume").as_double(), src.volume, 1e-15);
    EXPECT_EQ(std::distance(b.child("Corners").children("Corner").begin(),
                            b.child("Corners").children("Corner").end()),
              8);
    EXPECT_NEAR(b.child("Dimensions").attribute("x").as_double(), src.extents.x(), 1e-15);
    std::size_t faces = 0;
    for (auto f : b.child("Faces").children("Face")) {
      ++faces;
      EXPECT_TRUE(f.child("Normal"));
      EXPECT_EQ(std::distance(f.child("Corners").children().begin(), f.child("Corners").children().end()), 4);
      EXPECT_EQ(std::string(f.child("BlockedEdges").text().get()).size(), 7u);
      if (src.leaf) {
        std::istringstream grid(f.child("Projection").child("Grid").text().get());
        double v;
        int n = 0;
        while (grid >> v) ++n;
        EXPECT_EQ(n, 225);
      }
    }
    EXPECT_EQ(faces, 6u);
    EXPECT_TRUE(b.child("Extra"));
    ++boxes;
  }
  EXPECT_EQ(boxes, tree_->boxes.size());
  EXPECT_EQ(calls, static_cast<int>(tree_->boxes.size()));
  const auto hyp = root.find_child_by_attribute("Box", "ID", std::to_string(tree_->leaves().front()).c_str())
                       .child("Hypotheses")
                       .child("Hypothesis");
  EXPECT_STREQ(hyp.attribute("kind").value(), "power");
  EXPECT_DOUBLE_EQ(hyp.child("Attribute").attribute("value").as_double(), 0.05);
}

TEST_F(Outputs, JsonHasTheCliFields) {
  BoxTreeWriteOptions o;
  o.json_hook = [](const Box& b, nlohmann::json& j) { j["hook"] = b.id; };
  const nlohmann::json j = box_tree_json(*tree_, o);
  EXPECT_EQ(j["root_id"], tree_->root_id);
  ASSERT_EQ(j["boxes"].size(), tree_->boxes.size());
  for (const auto& b : j["boxes"]) {
    for (const char* key :
         {"id", "parent", "level", "leaf", "center", "axes", "extents", "volume", "num_points", "children"}) {
      EXPECT_TRUE(b.contains(key)) << key;
    }
    EXPECT_EQ(b["axes"].size(), 3u);
    EXPECT_EQ(b["hook"], b["id"]);
  }
  EXPECT_EQ(j["leaves"].size(), tree_->leaves().size());
  const auto& leaf = j["boxes"][static_cast<std::size_t>(tree_->leaves().front())];
  EXPECT_EQ(leaf["hypotheses"][0]["kind"], "power");
  EXPECT_EQ(leaf["faces"][0]["projection"]["grid"].size(), 225u);
}

TEST_F(Outputs, ProjectionPgmsAndPng) {
  BoxTree tree = *tree_;
  write_projection_pgms(tree, (dir_ / "pgm").string());
  std::size_t files = 0;
  for (const Box& b : tree.boxes) {
    for (const Face& f : b.faces) {
      if (!b.leaf) {
        EXPECT_TRUE(f.projection.pgm_path.empty());
        continue;
      }
      ASSERT_TRUE(std::filesystem::exists(f.projection.pgm_path));
      std::ifstream in(f.projection.pgm_path, std::ios::binary);
      std::string magic;
      int w = 0, h = 0, maxval = 0;
      in >> magic >> w >> h >> maxval;
      EXPECT_EQ(magic, "P5");
      EXPECT_EQ(w, f.projection.width);
      EXPECT_EQ(h, f.projection.height);
      EXPECT_EQ(std::filesystem::file_size(f.projection.pgm_path),
                static_cast<std::uintmax_t>(w * h) + std::to_string(w).size() + std::to_string(h).size() + 9);
      ++files;
    }
  }
  EXPECT_EQ(files, 6 * tree.leaves().size());
  EXPECT_NE(box_tree_xml(tree).find(".pgm"), std::string::npos);

  RenderOptions ro;
  ro.width = 200;
  ro.height = 150;
  RenderSegment s;
  s.a = tree.root().center;
  s.b = s.a + Eigen::Vector3d(0, 0, 0.1);
  ro.segments.push_back(s);
  const auto rgb = render_rgb(tree, ro);
  ASSERT_EQ(rgb.size(), 200u * 150u * 3u);
  std::size_t coloured = 0;
  for (std::size_t i = 0; i < rgb.size(); i += 3)
    coloured += !(rgb[i] == 255 && rgb[i + 1] == 255 && rgb[i + 2] == 255);
  EXPECT_GT(coloured, 500u);
  const auto png = (dir_ / "tree.png").string();
  render_png(tree, png, ro);
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  EXPECT_THROW(render_png(tree, (dir_ / "missing" / "x.png").string(), ro), std::runtime_error);
  EXPECT_THROW(write_box_tree_xml(tree, (dir_ / "missing" / "x.xml").string()), std::runtime_error);
}

}  // namespace
}  // namespace gk::host
