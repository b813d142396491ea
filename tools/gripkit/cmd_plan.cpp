// gripkit plan: reads a cloud, decomposes it into boxes, generates grasp hypotheses on the leaf boxes,
// filters and ranks them (docs/grasp-planning.md).
//
//   gripkit plan --input F --task pick|show [--viewpoint x,y,z] [--gain T] [--aperture M]
//                [--no-filter NAME]... [--json OUT] ...
// Exit: 0 with at least one valid hypothesis, 1 when every hypothesis was rejected (the message and
// the JSON say which filter removed each), 2 for bad input.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/decomposition/fit_and_split.hpp"
#include "host/grasp/grasp_planner.hpp"
#include "host/learn/grasp_features.hpp"
#include "host/learn/grasp_model.hpp"
#include "host/perception/cloud_io.hpp"
#include "host/pipeline/pick_report.hpp"
#include "tools/gripkit/command.hpp"

namespace {

using gk::tools::Failure;
using gk::tools::UsageError;
using json = nlohmann::ordered_json;
namespace grasp = gk::host::grasp;
namespace pipeline = gk::host::pipeline;

struct PlanOptions {
  std::string input;
  std::string task = "pick";
  std::string viewpoint;
  double gain = 0.9;
  double aperture = 0.069;
  std::vector<std::string> no_filter;
  std::string json_out;
  std::string table = "auto";
  std::string base = "auto";
  std::size_t min_points = 50;
  int cone_edges = 8;
  double friction = 0.5;
  int restarts = 8;
  unsigned seed = 1;
  std::string outermost = "centroid";
  std::string ranker = "heuristic";
  std::string model;
  int top = 5;
};

namespace learn = gk::host::learn;

// Re-orders result.ranking (the valid hypotheses) by a trained model's score, best first; ties keep the
// planner's order. --ranker a4 needs an a4-mlp model, learned a success-mlp or cnn one.
void rerank(grasp::PlanResult& result, const gk::host::BoxTree& tree, const PlanOptions& o) {
  if (o.model.empty()) throw UsageError("plan: --ranker " + o.ranker + " needs --model FILE");
  learn::GraspModel model = [&] {
    try {
      return learn::GraspModel::load(o.model);
    } catch (const learn::ModelError& e) {
      throw UsageError(e.what());
    }
  }();
  const bool a4 = model.kind() == learn::ModelKind::kA4Mlp;
  if (a4 != (o.ranker == "a4")) {
    throw UsageError("plan: --ranker " + o.ranker + " needs " + (a4 ? "a success-mlp or cnn" : "an a4-mlp") +
                     " model, " + o.model + " is " + learn::to_string(model.kind()));
  }
  std::vector<learn::FeatureRow> rows;
  for (int id : result.ranking) {
    const grasp::GraspHypothesis& h = result.hypotheses[static_cast<size_t>(id)];
    rows.push_back(learn::grasp_features(learn::grasp_face(tree.box(h.box), h, result.ranking), h.grasp,
                                         h.opening_width));
  }
  const std::vector<learn::Prediction> p = model.predict(rows);
  std::vector<std::pair<double, int>> scored;
  for (size_t i = 0; i < p.size(); ++i) scored.emplace_back(model.score(p[i]), result.ranking[i]);
  std::stable_sort(scored.begin(), scored.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (size_t i = 0; i < scored.size(); ++i) result.ranking[i] = scored[i].second;
}

std::vector<double> parse_numbers(const std::string& text, const std::string& what, size_t min_count,
                                  size_t max_count) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      const double v = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
      out.push_back(v);
    } catch (const std::exception&) {
      throw UsageError(what + ": '" + item + "' is not a number (expected " + std::to_string(min_count) +
                       (max_count > min_count ? "-" + std::to_string(max_count) : "") +
                       " comma-separated values)");
    }
  }
  if (out.size() < min_count || out.size() > max_count) {
    throw UsageError(what + ": expected " + std::to_string(min_count) +
                     (max_count > min_count ? " to " + std::to_string(max_count) : "") +
                     " comma-separated values, got '" + text + "'");
  }
  return out;
}

json vec(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

json pose_json(const Eigen::Isometry3d& p) {
  const Eigen::Quaterniond q(p.rotation());
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json::array({p(r, 0), p(r, 1), p(r, 2)}));
  return json{{"position", vec(p.translation())},
              {"quaternion_wxyz", json::array({q.w(), q.x(), q.y(), q.z()})},
              {"rotation", rows}};
}

// The planner's description of a hypothesis (host/pipeline/pick_report.hpp) plus its rank (null: not valid).
json hypothesis_json(const grasp::GraspHypothesis& h, int rank) {
  json j = pipeline::hypothesis_json(h);
  j["rank"] = rank >= 0 ? json(rank) : json(nullptr);
  return j;
}

void run_plan(const PlanOptions& o) {
  grasp::PlannerConfig config;
  if (!grasp::parse_task(o.task, &config.task))
    throw UsageError("--task: '" + o.task + "' is not pick or show");
  if (!(o.gain > 0.0 && o.gain <= 1.0))
    throw UsageError("--gain: " + std::to_string(o.gain) + " is outside (0, 1]");
  if (!(o.aperture > 0.0) || !std::isfinite(o.aperture))
    throw UsageError("--aperture: must be a positive width in metres");
  if (o.cone_edges < 3 || o.cone_edges > 64) throw UsageError("--cone-edges: must be 3..64");
  if (!(o.friction >= 0.0) || !std::isfinite(o.friction)) throw UsageError("--friction: must be >= 0");
  if (o.restarts < 0 || o.restarts > 100) throw UsageError("--restarts: must be 0..100");
  for (const auto& name : o.no_filter) {
    grasp::FilterKind f;
    if (!grasp::parse_filter(name, &f)) {
      throw UsageError("--no-filter: unknown filter '" + name +
                       "' (task, visibility, occlusion, graspability, reachability)");
    }
    config.enable(f, false);
  }
  if (!o.viewpoint.empty()) {
    const auto v = parse_numbers(o.viewpoint, "--viewpoint", 3, 3);
    config.viewpoint = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  if (o.outermost == "robot")
    config.outermost = grasp::OutermostReference::kRobotBase;
  else if (o.outermost != "centroid")
    throw UsageError("--outermost: '" + o.outermost + "' is not centroid or robot");

  // Cloud.
  gk::host::LoadedCloud cloud;
  try {
    cloud = gk::host::load_cloud(o.input);
  } catch (const gk::host::InputError& e) {
    throw UsageError(e.what());
  }
  const Eigen::Matrix3Xd& pts = cloud.points;
  const Eigen::Vector3d lo = pts.rowwise().minCoeff();
  const Eigen::Vector3d centroid = pts.rowwise().mean();

  // Table and arm base.
  std::string table_text;
  if (o.table == "auto") {
    config.table_z = lo.z();
    table_text = "z = " + std::to_string(lo.z()) + " (lowest point)";
  } else if (o.table != "none") {
    config.table_z = parse_numbers(o.table, "--table-z", 1, 1)[0];
    table_text = "z = " + std::to_string(*config.table_z);
  } else {
    table_text = "none";
  }
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  if (o.base == "auto") {
    base.translation() = Eigen::Vector3d(centroid.x() - 0.5, centroid.y(), config.table_z.value_or(lo.z()));
  } else {
    const auto b = parse_numbers(o.base, "--base", 3, 4);
    base.translation() = Eigen::Vector3d(b[0], b[1], b[2]);
    if (b.size() == 4)
      base.linear() = Eigen::AngleAxisd(b[3] * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  config.reach.base_in_world = base;
  config.reach.restarts = o.restarts;
  config.reach.seed = o.seed;
  config.gripper.max_aperture = o.aperture;
  config.gripper.friction = o.friction;
  config.quality.cone_edges = o.cone_edges;

  // Decomposition.
  gk::host::DecomposeOptions dopt;
  dopt.gain = o.gain;
  dopt.min_points = o.min_points;
  gk::host::BoxTree tree;
  try {
    tree = gk::host::decompose(pts, dopt);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("decomposition: ") + e.what());
  }
  grasp::PlanResult result = grasp::plan_grasps(tree, config);
  if (o.ranker != "heuristic") rerank(result, tree, o);

  std::vector<int> rank_of(result.hypotheses.size(), -1);
  for (size_t i = 0; i < result.ranking.size(); ++i)
    rank_of[static_cast<size_t>(result.ranking[i])] = static_cast<int>(i);

  if (!o.json_out.empty()) {
    json boxes = json::array();
    for (auto id : result.leaves) {
      const auto& b = tree.box(id);
      json faces = json::array();
      for (const auto& f : b.faces) {
        faces.push_back({{"index", f.index},
                         {"center", vec(f.center)},
                         {"normal", vec(f.normal)},
                         {"dimensions", json::array({f.dimensions(0), f.dimensions(1)})},
                         {"occluded", f.occluded}});
      }
      boxes.push_back({{"id", b.id},
                       {"level", b.level},
                       {"points", b.num_points},
                       {"volume", b.volume},
                       {"center", vec(b.center)},
                       {"extents", vec(b.extents)},
                       {"axes", json::array({vec(b.axes.row(0).transpose()), vec(b.axes.row(1).transpose()),
                                             vec(b.axes.row(2).transpose())})},
                       {"faces", faces}});
    }
    json filters = json::object();
    for (auto f : grasp::kAllFilters) {
      const auto i = static_cast<size_t>(f);
      filters[grasp::to_string(f)] = {{"enabled", config.enabled(f)},
                                      {"applied", result.applied[i]},
                                      {"rejected", result.rejected_by[i]}};
    }
    json hyps = json::array();
    for (const auto& h : result.hypotheses)
      hyps.push_back(hypothesis_json(h, rank_of[static_cast<size_t>(h.id)]));
    json doc{
        {"input", o.input},
        {"points", pts.cols()},
        {"task", grasp::to_string(config.task)},
        {"parameters",
         {{"gain", o.gain},
          {"min_points", o.min_points},
          {"aperture", o.aperture},
          {"viewpoint", config.viewpoint ? vec(*config.viewpoint) : json(nullptr)},
          {"table_z", config.table_z ? json(*config.table_z) : json(nullptr)},
          {"base", pose_json(base)},
          {"cone_edges", o.cone_edges},
          {"friction", o.friction},
          {"ik_restarts", o.restarts},
          {"seed", o.seed},
          {"outermost", o.outermost},
          {"gripper_frame", "z = approach, y = closing direction, x = y cross z; origin between the pads"}}},
        {"decomposition", {{"boxes", tree.boxes.size()}, {"leaves", boxes}}},
        {"target_box", result.target_box},
        {"filters", filters},
        {"valid", result.ranking.size()},
        {"ranking", result.ranking},
        {"ranker", o.ranker},
        {"hypotheses", hyps}};
    const std::string text = doc.dump(2) + "\n";
    if (o.json_out == "-") {
      std::fwrite(text.data(), 1, text.size(), stdout);
    } else {
      std::ofstream f(o.json_out);
      if (!f || !(f << text)) throw Failure("--json: cannot write " + o.json_out);
    }
  }

  FILE* out = o.json_out == "-" ? stderr : stdout;
  std::fprintf(out, "plan: %s (%ld points, %s), task %s\n", o.input.c_str(), static_cast<long>(pts.cols()),
               cloud.source.c_str(), grasp::to_string(config.task));
  std::fprintf(out, "decomposition: gain %.3f, %zu boxes, %zu leaves; task box %d; table %s\n", o.gain,
               tree.boxes.size(), result.leaves.size(), result.target_box, table_text.c_str());
  std::fprintf(out, "hypotheses: %zu generated, %zu valid; rejected by %s; ranked by %s\n",
               result.hypotheses.size(), result.ranking.size(), result.rejection_summary().c_str(),
               o.ranker == "heuristic" ? "the planner's score" : o.model.c_str());
  if (result.ranking.empty()) {
    for (const auto& h : result.hypotheses) {
      std::fprintf(out, "  #%d box %d face %d orient %d: %s: %s%s\n", h.id, h.box, h.face, h.orientation,
                   grasp::to_string(h.rejections.front().filter), h.rejections.front().reason.c_str(),
                   h.rejections.size() > 1
                       ? (" (+" + std::to_string(h.rejections.size() - 1) + " more)").c_str()
                       : "");
    }
    throw Failure("no valid grasp hypothesis: all " + std::to_string(result.hypotheses.size()) +
                  " rejected (" + result.rejection_summary() + ")");
  }
  for (int r = 0; r < std::min<int>(o.top, static_cast<int>(result.ranking.size())); ++r) {
    const auto& h = result.hypotheses[static_cast<size_t>(result.ranking[static_cast<size_t>(r)])];
    const Eigen::Vector3d p = h.grasp.translation();
    std::fprintf(
        out,
        "%s #%d box %d face %d orient %d %s: score %.4f (eps %.4f, vol %.3g, fc %s, reach %.3f) "
        "at (%.3f, %.3f, %.3f) approach (%.2f, %.2f, %.2f) closing (%.2f, %.2f, %.2f) opening %.3f m\n",
        r == 0 ? "best" : "    ", h.id, h.box, h.face, h.orientation, grasp::to_string(h.type), h.score.total,
        h.score.epsilon, h.score.volume, h.score.force_closure ? "yes" : "no", h.score.reach_rating, p.x(),
        p.y(), p.z(), h.approach.x(), h.approach.y(), h.approach.z(), h.closing.x(), h.closing.y(),
        h.closing.z(), h.opening_width);
  }
}

void add_plan(CLI::App& app) {
  auto opts = std::make_shared<PlanOptions>();
  auto* cmd = app.add_subcommand(
      "plan", "Plan grasps on a point cloud: box decomposition, hypotheses, filters, ranking");
  cmd->footer(
      "Frames: the cloud frame is the world, z up. Gripper frame: z = approach, y = closing direction.\n"
      "Filters: task, visibility (needs --viewpoint), occlusion, graspability, reachability.\n"
      "Exit: 0 plan found, 1 every hypothesis rejected (reasons listed), 2 bad input.");
  cmd->add_option("--input,-i", opts->input, "Point cloud (.pcd .ply .xyz) or mesh (.obj .stl)")->required();
  cmd->add_option("--task", opts->task,
                  "pick (largest box, power grasp) or show (outermost box, pinch grasp)")
      ->check(CLI::IsMember({"pick", "show"}))
      ->capture_default_str();
  cmd->add_option("--viewpoint", opts->viewpoint, "x,y,z (m): keep faces oriented towards it");
  cmd->add_option("--gain", opts->gain, "Decomposition gain threshold t in (0, 1]")->capture_default_str();
  cmd->add_option("--min-points", opts->min_points, "Drop boxes with fewer points")->capture_default_str();
  cmd->add_option("--aperture", opts->aperture, "Gripper aperture (m)")->capture_default_str();
  cmd->add_option("--no-filter", opts->no_filter, "Switch a filter off (repeatable)");
  cmd->add_option("--json", opts->json_out,
                  "Write every hypothesis, its scores and rejections as JSON ('-': stdout)");
  cmd->add_option("--table-z", opts->table, "Support plane: auto (lowest point), none, or z in m")
      ->capture_default_str();
  cmd->add_option(
         "--base", opts->base,
         "Arm base x,y,z[,yaw_deg] (m, deg); auto = 0.5 m behind the centroid along -x, on the table")
      ->capture_default_str();
  cmd->add_option("--outermost", opts->outermost, "show task: outermost from the centroid or the robot")
      ->check(CLI::IsMember({"centroid", "robot"}))
      ->capture_default_str();
  cmd->add_option("--cone-edges", opts->cone_edges, "Friction cone edges")->capture_default_str();
  cmd->add_option("--friction", opts->friction, "Pad friction coefficient")->capture_default_str();
  cmd->add_option("--restarts", opts->restarts, "IK random restarts")->capture_default_str();
  cmd->add_option("--seed", opts->seed, "IK restart seed")->capture_default_str();
  cmd->add_option("--top", opts->top, "Ranked hypotheses to print")->capture_default_str();
  cmd->add_option(
         "--ranker", opts->ranker,
         "heuristic (the planner's score), a4 (the 228-30-3 network's rule) or learned (a success model)")
      ->check(CLI::IsMember({"heuristic", "a4", "learned"}))
      ->capture_default_str();
  cmd->add_option("--model", opts->model, "Model file of gripkit learn train, for --ranker a4 or learned");
  cmd->callback([opts] { run_plan(*opts); });
}

}  // namespace
GK_REGISTER_COMMAND(plan, add_plan);
