// Object files and bare meshes: scaling, mass from density, materials, the set of config/objects and
// the errors of bad input.
#include "sim/trials/object_spec.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

#include "hal/base/units.hpp"
#include "sim/plant/surface_mesh.hpp"
#include "tests/unit/sim/trials/object_files.hpp"

namespace gk::sim {
namespace {

using test::load_error;
using test::obj_text;
using test::ScratchDir;

const std::string kObjectDir = std::string(GK_SOURCE_DIR) + "/config/objects";

TEST(ObjectSpec, ConfigObjectsLoadWithUniqueIdsAndPlausibleFigures) {
  const std::vector<ObjectSpec> set = load_objects(kObjectDir);
  ASSERT_GE(set.size(), 12u);
  for (const char* id : {"zwieback", "salt", "sprayer", "duck", "mug", "cup", "bunny", "homer", "teapot",
                         "fandisk", "l-bracket", "u-channel", "cup-wide"}) {
    bool found = false;
    for (const ObjectSpec& s : set) found = found || s.id == id;
    EXPECT_TRUE(found) << id;
  }
  for (const ObjectSpec& s : set) {
    SCOPED_TRACE(s.id);
    EXPECT_EQ(s.config.name, s.id);
    EXPECT_GT(s.size_m, 0.05);
    EXPECT_LT(s.size_m, 0.25);
    EXPECT_GT(s.config.mass_kg, 0.01);
    EXPECT_LT(s.config.mass_kg, 1.0);
    EXPECT_NEAR(s.density_kg_m3 * object_volume(s.config), s.config.mass_kg, 1e-9);
    EXPECT_LE(object_mesh_triangles(s.config), kMeshTriangleBudget);
    for (const ShapeConfig& p : s.config.parts) {
      EXPECT_TRUE(p.mesh_file.empty());  // meshes are carried in memory
      if (p.kind == ShapeKind::kMesh) {
        EXPECT_EQ(check_closed_mesh(p.mesh), "");
      }
    }
    // Standing on the table: the lowest point at z = 0, within a millimetre.
    EXPECT_NEAR(object_bounds(s.config).min().z(), 0.0, 1e-3);
  }
}

TEST(ObjectSpec, RealWorldDimensionsOfTheReportShapes) {
  const ObjectSpec zwieback = load_object(kObjectDir + "/zwieback.json");
  EXPECT_NEAR(object_bounds(zwieback.config).sizes().x(), 0.175, 1e-9);
  EXPECT_NEAR(object_bounds(zwieback.config).sizes().z(), 0.105, 1e-9);
  EXPECT_NEAR(zwieback.config.mass_kg, 0.25, 1e-12);
  const ObjectSpec salt = load_object(kObjectDir + "/salt.json");
  EXPECT_NEAR(object_bounds(salt.config).sizes().x(), 0.055, 1e-9);
  EXPECT_NEAR(object_bounds(salt.config).sizes().z(), 0.13, 1e-9);
  const ObjectSpec mug = load_object(kObjectDir + "/mug.json");
  EXPECT_EQ(mug.config.parts.size(), 4u);                        // body + handle of three boxes
  EXPECT_NEAR(object_bounds(mug.config).max().x(), 0.07, 1e-9);  // the handle sticks out to +x
  const ObjectSpec duck = load_object(kObjectDir + "/duck.json");
  EXPECT_DOUBLE_EQ(duck.config.material.corner_stiffness_n_per_m, 1e4);  // soft rubber
  EXPECT_DOUBLE_EQ(duck.friction, 0.8);
  const ObjectSpec bunny = load_object(kObjectDir + "/bunny.json");
  EXPECT_NEAR(bunny.size_m, 0.12, 1e-9);  // size_m rescales the committed mesh
}

TEST(ObjectSpec, BareMeshIsScaledToTheDefaultSizeCentredAndWeighsDensityTimesVolume) {
  ScratchDir dir;
  // A 2 x 1 x 0.5 box in file units, off-centre.
  SurfaceMesh box = make_box_mesh(Eigen::Vector3d(2.0, 1.0, 0.5));
  for (Eigen::Vector3d& v : box.vertices) v += Eigen::Vector3d(5, -3, 7);
  const std::string path = dir.write("brick.obj", obj_text(box));
  ObjectDefaults d;
  d.size_m = 0.1;
  d.density_kg_m3 = 800;
  d.friction = 0.7;
  const ObjectSpec s = load_object(path, d);
  EXPECT_EQ(s.id, "brick");
  EXPECT_EQ(s.source, path);
  const Eigen::AlignedBox3d b = object_bounds(s.config);
  EXPECT_NEAR(b.sizes().maxCoeff(), 0.1, 1e-9);  // longest side = size
  EXPECT_NEAR(b.sizes().y(), 0.05, 1e-9);
  EXPECT_NEAR(b.sizes().z(), 0.025, 1e-9);
  EXPECT_NEAR(b.min().z(), 0.0, 1e-12);
  EXPECT_NEAR(b.center().x(), 0.0, 1e-12);
  EXPECT_NEAR(b.center().y(), 0.0, 1e-12);
  EXPECT_NEAR(s.config.mass_kg, 800 * 0.1 * 0.05 * 0.025, 1e-9);
  EXPECT_NEAR(s.density_kg_m3, 800, 1e-6);
  EXPECT_DOUBLE_EQ(s.friction, 0.7);
  EXPECT_DOUBLE_EQ(s.config.material.mu_dynamic, 0.7);
}

TEST(ObjectSpec, DensityGivesTheMassOfABoxAndMassGivesTheDensity) {
  const ObjectSpec a = parse_object(
      R"({"id": "a", "parts": [{"box": [0.1, 0.2, 0.05]}], "density_kg_m3": 500})", "a.json", ".");
  EXPECT_NEAR(a.config.mass_kg, 0.5, 1e-12);
  const ObjectSpec b =
      parse_object(R"({"id": "b", "parts": [{"box": [0.1, 0.2, 0.05]}], "mass_kg": 0.25})", "b.json", ".");
  EXPECT_NEAR(b.density_kg_m3, 250, 1e-9);
  // Without either: the default density.
  const ObjectSpec c = parse_object(R"({"parts": [{"box": [0.1, 0.1, 0.1]}]})", "dir/c.json", ".");
  EXPECT_EQ(c.id, "c");  // the file stem
  EXPECT_NEAR(c.config.mass_kg, ObjectDefaults{}.density_kg_m3 * 1e-3, 1e-12);
  EXPECT_DOUBLE_EQ(c.friction, ObjectDefaults{}.friction);
}

TEST(ObjectSpec, PartsArePlacedByTheirPoseAndSizeRescalesTheWholeObject) {
  const ObjectSpec s = parse_object(R"({"id": "t", "size_m": 0.3, "density_kg_m3": 1000, "parts": [
      {"box": [0.1, 0.1, 0.1]},
      {"cylinder": {"radius": 0.02, "length": 0.05}, "pose": {"xyz": [0, 0, 0.1]}}]})",
                                    "t.json", ".");
  // Unscaled: 0.1 wide, 0.15 tall -> scaled by 2.
  const Eigen::AlignedBox3d b = object_bounds(s.config);
  EXPECT_NEAR(b.sizes().z(), 0.3, 1e-9);
  EXPECT_NEAR(b.sizes().x(), 0.2, 1e-9);
  EXPECT_NEAR(s.config.parts[1].pose.translation().z(), 0.25, 1e-9);  // cylinder centre: (0.1 + 0.025) x 2
  EXPECT_NEAR(s.config.mass_kg, 1000 * (0.008 + units::kPi * 0.04 * 0.04 * 0.1), 1e-9);
}

TEST(ObjectSpec, ListsMixFilesAndDirectoriesInOrderAndRefuseDuplicateIds) {
  ScratchDir dir;
  dir.write("b.json", R"({"id": "bee", "parts": [{"sphere": 0.03}]})");
  dir.write("a.obj", obj_text(make_box_mesh(Eigen::Vector3d(1, 1, 1))));
  dir.write("notes.txt", "not an object");
  const std::vector<ObjectSpec> set = load_objects(kObjectDir + "/salt.json, " + dir.path());
  ASSERT_EQ(set.size(), 3u);
  EXPECT_EQ(set[0].id, "salt");
  EXPECT_EQ(set[1].id, "a");  // directory entries sorted by name; notes.txt is not an object file
  EXPECT_EQ(set[2].id, "bee");
  const std::string dup = dir.write("c.json", R"({"id": "bee", "parts": [{"sphere": 0.02}]})");
  EXPECT_EQ(load_error(dir.path()), dup + ": duplicate object id 'bee' (also in " + dir.path() + "/b.json)");
  EXPECT_NE(
      load_error(kObjectDir + "/salt.json," + kObjectDir + "/salt.json").find("duplicate object id 'salt'"),
      std::string::npos);
  EXPECT_NE(load_error("a,,b").find("empty item"), std::string::npos);
}

TEST(ObjectSpec, EmptyListIsTheObjectDirectory) {
  ScratchDir dir;
  dir.write("only.json", R"({"parts": [{"box": [0.05, 0.05, 0.05]}]})");
  ASSERT_EQ(setenv("GRIPKIT_OBJECT_DIR", dir.path().c_str(), 1), 0);
  const std::vector<ObjectSpec> set = load_objects("");
  unsetenv("GRIPKIT_OBJECT_DIR");
  ASSERT_EQ(set.size(), 1u);
  EXPECT_EQ(set[0].id, "only");
}

TEST(ObjectSpec, BadInputGivesOneLineNamingTheFileAndTheProblem) {
  ScratchDir dir;
  const auto err = [&](const std::string& name, const std::string& text) {
    return load_error(dir.write(name, text));
  };
  const std::string missing = dir.path() + "/missing.json";
  EXPECT_EQ(load_error(missing), missing + ": cannot open: No such file or directory");
  const std::string not_mesh = dir.write("junk.stl", "this is not a mesh at all");
  EXPECT_EQ(load_error(not_mesh).rfind(not_mesh + ": not a mesh: ", 0), 0u) << load_error(not_mesh);
  // A box with one face missing.
  const std::string open = dir.write("open.obj", obj_text(make_box_mesh(Eigen::Vector3d(1, 1, 1)), 3));
  EXPECT_EQ(load_error(open).rfind(open + ": not a closed surface (", 0), 0u) << load_error(open);
  EXPECT_NE(load_error(open).find("gripkit objects import"), std::string::npos);
  // Too fine for contact.
  const std::string fine =
      dir.write("fine.obj", obj_text(make_ellipsoid_mesh(Eigen::Vector3d(0.05, 0.05, 0.05), 96)));
  EXPECT_NE(load_error(fine).find("more than the contact budget of 4000"), std::string::npos)
      << load_error(fine);
  const std::string via_json = dir.write("fine.json", R"({"parts": [{"mesh": "fine.obj"}]})");
  EXPECT_EQ(load_error(via_json).rfind(via_json + ": parts[0].mesh has ", 0), 0u) << load_error(via_json);

  const std::string unknown =
      dir.write("u.json", R"({"parts": [{"box": [0.1, 0.1, 0.1]}], "colour": "red"})");
  EXPECT_EQ(load_error(unknown), unknown + ": colour: unknown field");
  const std::string odd_key =
      dir.write("v.json", R"({"parts": [{"box": [0.1, 0.1, 0.1], "a\nb": 1}], "c\nd": 1})");
  EXPECT_EQ(load_error(odd_key), odd_key + ": c d: unknown field");
  const std::string part_field =
      dir.write("p.json", R"({"parts": [{"box": [0.1, 0.1, 0.1], "mass_kg": 1}]})");
  EXPECT_EQ(load_error(part_field), part_field + ": parts[0].mass_kg: unknown field");
  EXPECT_NE(err("j.json", "{").find(": not valid JSON: "), std::string::npos);
  EXPECT_NE(err("big.json", R"({"size_m": 1e999})").find(": not valid JSON: "), std::string::npos);
  EXPECT_NE(err("k.json", R"({"parts": []})").find("parts: expected a non-empty array"), std::string::npos);
  EXPECT_NE(err("l.json", R"({"parts": [{"box": [0.1, 0.1, 0.1]}], "mass_kg": 1, "density_kg_m3": 2})")
                .find("at most one of mass_kg, density_kg_m3"),
            std::string::npos);
  EXPECT_NE(
      err("m.json", R"({"parts": [{"box": [0.1, 0.1, -1]}]})").find("parts[0].box: box extents must be > 0"),
      std::string::npos);
  EXPECT_NE(err("s.json", R"({"parts": [{"ellipsoid": [1e200, 1e200, 1e200]}]})").find("larger than 2 m"),
            std::string::npos);
  EXPECT_NE(
      err("w.json", R"({"primitive": {"kind": "l", "aspect": 20}})").find("primitive.aspect: must be in"),
      std::string::npos);
  EXPECT_NE(err("n.json", R"({"primitive": {"kind": "torus"}})").find("unknown kind 'torus'"),
            std::string::npos);
  EXPECT_NE(err("o.json", R"({"id": "a b", "parts": [{"sphere": 0.1}]})").find("id 'a b'"),
            std::string::npos);
  EXPECT_NE(err("q.json", R"({"parts": [{"sphere": 0.1}], "friction": 0})").find("friction: must be > 0"),
            std::string::npos);
  EXPECT_NE(err("r.json", R"({"parts": [{"mesh": "nowhere.obj"}]})").find("does not exist"),
            std::string::npos);
  EXPECT_NE(load_error(dir.path() + "/empty_dir_does_not_exist/").find("cannot open"), std::string::npos);
  // Every message is one line.
  for (const std::string& name : {std::string("j.json"), std::string("fine.obj"), std::string("open.obj")})
    EXPECT_EQ(load_error(dir.path() + "/" + name).find('\n'), std::string::npos) << name;
}

}  // namespace
}  // namespace gk::sim
