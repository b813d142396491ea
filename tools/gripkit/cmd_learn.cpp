// gripkit learn: train, evaluate and cross-validate the learned grasp rankers (docs/learning.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "host/dataset/trial_file.hpp"
#include "host/learn/grasp_examples.hpp"
#include "host/learn/grasp_model.hpp"
#include "host/learn/ranking_metrics.hpp"
#include "tools/gripkit/command.hpp"
#include "tools/gripkit/json_output.hpp"
#include "tools/gripkit/learn_plot.hpp"
#include "tools/gripkit/learn_report.hpp"

namespace {

namespace hl = gk::host::learn;
namespace tl = gk::tools::learn;
using gk::tools::Failure;
using gk::tools::UsageError;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

hl::ExampleSet read_examples(const std::vector<std::string>& files) {
  try {
    return hl::load_examples(files);
  } catch (const std::runtime_error& e) {  // TrialFileError, or no face trial
    throw UsageError(e.what());
  }
}

hl::GraspModel read_model(const std::string& path) {
  try {
    return hl::GraspModel::load(path);
  } catch (const hl::ModelError& e) {
    throw UsageError(e.what());
  }
}

hl::ModelKind model_kind(const std::string& name) {
  hl::ModelKind k;
  if (!hl::parse_model_kind(name, &k))
    throw UsageError("learn: unknown model '" + name + "' (a4-mlp, success-mlp, cnn)");
  return k;
}

hl::Candidates candidates_of(const std::string& name) {
  if (name == "valid") return hl::Candidates::kValid;
  if (name == "all") return hl::Candidates::kAll;
  throw UsageError("learn: --candidates must be valid or all, not '" + name + "'");
}

// Keeps the examples whose object is (keep = true) or is not (keep = false) in `ids`; every id must occur.
std::vector<hl::GraspExample> select_objects(const std::vector<hl::GraspExample>& examples,
                                             const std::vector<std::string>& ids, bool keep) {
  const std::set<std::string> wanted(ids.begin(), ids.end());
  std::set<std::string> seen;
  std::vector<hl::GraspExample> out;
  for (const hl::GraspExample& e : examples) {
    const bool in = wanted.count(e.object_id) != 0;
    if (in) seen.insert(e.object_id);
    if (in == keep) out.push_back(e);
  }
  for (const std::string& id : wanted) {
    if (seen.count(id) == 0) throw UsageError("learn: no trial of object '" + id + "' in the dataset");
  }
  return out;
}

std::vector<const hl::GraspExample*> pointers(const std::vector<hl::GraspExample>& v) {
  std::vector<const hl::GraspExample*> p;
  for (const hl::GraspExample& e : v) p.push_back(&e);
  return p;
}

std::vector<hl::FeatureRow> rows_of(const std::vector<hl::GraspExample>& v) {
  std::vector<hl::FeatureRow> r;
  for (const hl::GraspExample& e : v) r.push_back(e.features);
  return r;
}

std::vector<double> model_scores(const hl::GraspModel& m, const std::vector<hl::GraspExample>& v) {
  std::vector<double> s;
  for (const hl::Prediction& p : m.predict(rows_of(v))) s.push_back(m.score(p));
  return s;
}

void add_train_options(CLI::App& cmd, hl::TrainOptions& o) {
  cmd.add_option("--epochs", o.epochs, "Training epochs")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd.add_option("--batch", o.batch_size, "Minibatch size")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  cmd.add_option("--lr", o.learning_rate, "Adam learning rate")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd.add_option("--weight-decay", o.weight_decay, "L2 weight decay")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd.add_option("--validation", o.validation_fraction,
                 "Share of the training objects held out for the validation loss; the best epoch is kept")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  cmd.add_flag("!--no-augment", o.flip_augment, "Success models: no training on mirrored grids");
  cmd.add_option("--seed", o.seed, "Seed of the initial weights, the batches and the validation objects")
      ->capture_default_str();
}

// ---- train ----

struct TrainArgs {
  std::vector<std::string> datasets;
  std::string model;
  std::string out;
  std::vector<std::string> exclude;
  hl::TrainOptions options;
  bool json = false;
  bool quiet = false;
};

void run_train(const TrainArgs& a) {
  const hl::ModelKind kind = model_kind(a.model);
  const hl::ExampleSet set = read_examples(a.datasets);
  const std::vector<hl::GraspExample> train = select_objects(set.examples, a.exclude, false);
  if (train.empty()) throw UsageError("learn train: no example left after --exclude-object");
  std::string origin = set.origin;
  for (const std::string& id : a.exclude) origin += ", without " + id;
  const auto t0 = Clock::now();
  const hl::GraspModel m =
      hl::GraspModel::train(kind, pointers(train), a.options, origin, [&](const hl::EpochReport& r) {
        if (!a.quiet) {
          std::fprintf(stderr, "learn train: %s epoch %d/%d  train loss %.4f  validation loss %.4f\n",
                       a.model.c_str(), r.epoch, a.options.epochs, r.train_loss, r.validation_loss);
        }
      });
  const double train_s = seconds_since(t0);
  try {
    m.save(a.out);
  } catch (const hl::ModelError& e) {
    throw Failure(e.what());
  }
  if (a.json) {
    nlohmann::json j = {{"model", a.model},
                        {"out", a.out},
                        {"examples", train.size()},
                        {"epochs", a.options.epochs},
                        {"epoch_kept", m.epochs_trained()},
                        {"parameters", m.parameter_count()},
                        {"train_s", train_s},
                        {"origin", origin}};
    std::printf("%s\n", j.dump(2).c_str());
  } else if (!a.quiet) {
    std::printf("learn train: %s on %zu examples, kept epoch %d of %d, %lld parameters, %.1f s -> %s\n",
                a.model.c_str(), train.size(), m.epochs_trained(), a.options.epochs,
                static_cast<long long>(m.parameter_count()), train_s, a.out.c_str());
  }
}

void setup_train(CLI::App& cmd) {
  auto a = std::make_shared<TrainArgs>();
  cmd.add_option("--dataset", a->datasets,
                 "Trial files (.h5, repeatable); their box-face trials are the examples")
      ->required();
  cmd.add_option("--model", a->model, "a4-mlp (the source's 228-30-3), success-mlp or cnn")->required();
  cmd.add_option("--out", a->out, "Model file to write (TorchScript archive, written atomically)")
      ->required();
  cmd.add_option("--exclude-object", a->exclude, "Leave this object out of training (repeatable)");
  add_train_options(cmd, a->options);
  cmd.add_flag("--json", a->json, "Print a JSON summary");
  cmd.add_flag("-q,--quiet", a->quiet, "No per-epoch progress");
  cmd.callback([a] { run_train(*a); });
}

// ---- eval ----

struct EvalArgs {
  std::vector<std::string> datasets;
  std::string model;
  std::vector<std::string> objects;
  std::string candidates = "valid";
  double fraction = 0.2;
  std::string json;
  std::string png;
  std::string scores;
};

// One line per example: key, object, seed, whether the planner ranked it, success, the model's score.
void write_scores_csv(const std::string& path, const std::vector<hl::GraspExample>& ex,
                      const std::vector<double>& s) {
  std::ofstream out(path);
  out << "key,object_id,seed,planner_rank,success,score\n";
  char line[64];
  for (std::size_t i = 0; i < ex.size(); ++i) {
    std::snprintf(line, sizeof line, "%.9g", s[i]);
    out << ex[i].key << ',' << ex[i].object_id << ',' << ex[i].seed << ',' << ex[i].planner_rank << ','
        << (ex[i].success ? 1 : 0) << ',' << line << '\n';
  }
  if (!out) throw Failure("learn eval: cannot write '" + path + "'");
}

void run_eval(const EvalArgs& a) {
  const hl::Candidates cand = candidates_of(a.candidates);
  const hl::GraspModel m = read_model(a.model);
  const hl::ExampleSet set = read_examples(a.datasets);
  const std::vector<hl::GraspExample> ex =
      a.objects.empty() ? set.examples : select_objects(set.examples, a.objects, true);
  const std::vector<tl::RankerScores> rankers = {{"heuristic", hl::heuristic_scores(ex)},
                                                 {"analytic eps", hl::analytic_eps_scores(ex)},
                                                 {hl::to_string(m.kind()), model_scores(m, ex)}};
  const std::vector<tl::RankerRow> rows = tl::compare_rankers(ex, rankers, cand, a.fraction);
  if (!a.scores.empty()) write_scores_csv(a.scores, ex, rankers.back().scores);
  std::printf("learn eval: %s (%s) on %zu examples, candidates %s\n%s", a.model.c_str(),
              hl::to_string(m.kind()), ex.size(), a.candidates.c_str(),
              tl::rows_markdown(rows, a.fraction).c_str());
  if (!a.json.empty()) {
    nlohmann::json j = {{"model", a.model},         {"kind", hl::to_string(m.kind())},
                        {"trained_on", m.origin()}, {"dataset", set.origin},
                        {"examples", ex.size()},    {"candidates", a.candidates},
                        {"fraction", a.fraction},   {"rankers", tl::rows_json(rows)}};
    gk::tools::write_json_file(a.json, j, "learn eval");
  }
  if (!a.png.empty()) {
    try {
      tl::write_rows_png(a.png, std::string("gripkit learn eval: ") + hl::to_string(m.kind()), rows);
    } catch (const std::runtime_error& e) {
      throw Failure(std::string("learn eval: ") + e.what());
    }
  }
}

void setup_eval(CLI::App& cmd) {
  auto a = std::make_shared<EvalArgs>();
  cmd.add_option("--dataset", a->datasets, "Trial files (.h5, repeatable)")->required();
  cmd.add_option("--model", a->model, "Model file written by gripkit learn train")->required();
  cmd.add_option("--object", a->objects, "Evaluate on this object only (repeatable; default: all)");
  cmd.add_option("--candidates", a->candidates, "valid (the hypotheses that passed the filters) or all")
      ->capture_default_str();
  cmd.add_option("--fraction", a->fraction, "Top fraction of each planner run's candidates")
      ->check(CLI::Range(0.01, 1.0))
      ->capture_default_str();
  cmd.add_option("--json", a->json, "Write the comparison as JSON to this file");
  cmd.add_option("--png", a->png, "Write ROC and precision-recall curves to this PNG");
  cmd.add_option("--scores", a->scores, "Write every example's key, labels and model score to this CSV");
  cmd.callback([a] { run_eval(*a); });
}

// ---- crossval ----

struct CrossvalArgs {
  std::vector<std::string> datasets;
  std::vector<std::string> models{"a4-mlp", "success-mlp", "cnn"};
  int folds = 0;
  double fraction = 0.2;
  hl::TrainOptions options;
  std::string json;
  std::string markdown;
  std::string figures;
  bool quiet = false;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Median wall time of one predict() call on a single row, and per row of one call on every row, in us.
std::pair<double, double> inference_us(const hl::GraspModel& m, const std::vector<hl::FeatureRow>& rows) {
  std::vector<double> single;
  for (int i = 0; i < 200; ++i) {
    const auto t0 = Clock::now();
    (void)m.predict({rows[static_cast<std::size_t>(i) % rows.size()]});
    single.push_back(seconds_since(t0) * 1e6);
  }
  std::vector<double> batch;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = Clock::now();
    (void)m.predict(rows);
    batch.push_back(seconds_since(t0) * 1e6 / static_cast<double>(rows.size()));
  }
  return {median(single), median(batch)};
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i] / n, my += y[i] / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : std::nan("");
}

void run_crossval(const CrossvalArgs& a) {
  std::vector<hl::ModelKind> kinds;
  for (const std::string& m : a.models) kinds.push_back(model_kind(m));
  const hl::ExampleSet set = read_examples(a.datasets);
  const std::vector<hl::GraspExample>& ex = set.examples;
  std::vector<std::string> ids = hl::object_ids(set);
  if (ids.size() < 2)
    throw UsageError("learn crossval: needs at least 2 objects, the dataset has " +
                     std::to_string(ids.size()));
  const int folds =
      a.folds == 0 ? static_cast<int>(ids.size()) : std::min<int>(a.folds, static_cast<int>(ids.size()));
  std::mt19937_64 rng(a.options.seed);
  if (a.folds != 0) std::shuffle(ids.begin(), ids.end(), rng);
  std::map<std::string, int> fold_of;
  for (std::size_t i = 0; i < ids.size(); ++i) fold_of[ids[i]] = static_cast<int>(i) % folds;

  std::vector<tl::RankerScores> rankers = {{"heuristic", hl::heuristic_scores(ex)},
                                           {"analytic eps", hl::analytic_eps_scores(ex)}};
  nlohmann::json models_json = nlohmann::json::array();
  std::vector<tl::Panel> loss_panels;
  std::vector<std::pair<std::string, std::pair<double, double>>> inference;
  std::string a4_fit;
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    std::vector<double> held_out(ex.size(), 0.0);
    std::vector<hl::Prediction> predictions(ex.size());
    std::vector<double> train_s;
    std::vector<int> kept;
    tl::Curve train_curve{"training loss", {}, {}, tl::curve_colour(1)};
    tl::Curve val_curve{"validation loss", {}, {}, tl::curve_colour(3)};
    std::optional<hl::GraspModel> last;
    for (int f = 0; f < folds; ++f) {
      std::vector<hl::GraspExample> train, test;
      for (const hl::GraspExample& e : ex) (fold_of[e.object_id] == f ? test : train).push_back(e);
      const auto t0 = Clock::now();
      hl::GraspModel m = hl::GraspModel::train(kinds[k], pointers(train), a.options, set.origin,
                                               [&](const hl::EpochReport& r) {
                                                 if (f != 0) return;
                                                 train_curve.x.push_back(r.epoch);
                                                 train_curve.y.push_back(r.train_loss);
                                                 val_curve.x.push_back(r.epoch);
                                                 val_curve.y.push_back(r.validation_loss);
                                               });
      train_s.push_back(seconds_since(t0));
      kept.push_back(m.epochs_trained());
      const std::vector<hl::Prediction> p = m.predict(rows_of(test));
      std::size_t j = 0;
      for (std::size_t i = 0; i < ex.size(); ++i) {
        if (fold_of[ex[i].object_id] != f) continue;
        predictions[i] = p[j];
        held_out[i] = m.score(p[j]);
        ++j;
      }
      if (!a.quiet) {
        std::fprintf(stderr, "learn crossval: %s fold %d/%d (%zu held-out examples): %.1f s, kept epoch %d\n",
                     a.models[k].c_str(), f + 1, folds, test.size(), train_s.back(), kept.back());
      }
      last = std::move(m);
    }
    rankers.push_back({a.models[k], held_out});
    inference.emplace_back(a.models[k], inference_us(*last, rows_of(ex)));
    loss_panels.push_back({a.models[k] + ", first fold", "epoch", "loss", {train_curve, val_curve}, false});
    nlohmann::json mj = {{"model", a.models[k]},
                         {"parameters", last->parameter_count()},
                         {"train_s_median", median(train_s)},
                         {"train_s_total", std::accumulate(train_s.begin(), train_s.end(), 0.0)},
                         {"epoch_kept_median", median(std::vector<double>(kept.begin(), kept.end()))},
                         {"inference_us_single", inference.back().second.first},
                         {"inference_us_per_row_batched", inference.back().second.second}};
    if (kinds[k] == hl::ModelKind::kA4Mlp) {  // how well the source's network learns its own targets
      std::vector<double> pe, te, pv, tv, pf;
      std::vector<bool> tf;
      for (std::size_t i = 0; i < ex.size(); ++i) {
        pe.push_back(predictions[i].eps_l1);
        te.push_back(ex[i].eps_l1);
        pv.push_back(predictions[i].vol_l1);
        tv.push_back(ex[i].vol_l1);
        pf.push_back(predictions[i].force_closure);
        tf.push_back(ex[i].force_closure);
      }
      const hl::Curves fc = hl::score_curves(pf, tf);
      mj["held_out_eps_r"] = pearson(pe, te);
      mj["held_out_vol_r"] = pearson(pv, tv);
      mj["held_out_force_closure_auc"] = fc.roc_auc;
      char line[256];
      std::snprintf(
          line, sizeof line,
          "The 228-30-3 network on held-out objects: Pearson r of predicted and measured eps_l1 %.3f, of "
          "vol_l1 %.3f; ROC AUC of its force-closure output against measured force closure %.3f (%d of %zu "
          "force closure).\n",
          mj["held_out_eps_r"].get<double>(), mj["held_out_vol_r"].get<double>(), fc.roc_auc, fc.positives,
          ex.size());
      a4_fit = line;
    }
    models_json.push_back(mj);
  }

  nlohmann::json j = {{"dataset", set.origin},
                      {"examples", ex.size()},
                      {"objects", ids.size()},
                      {"folds", folds},
                      {"leave_one_object_out", folds == static_cast<int>(ids.size())},
                      {"fraction", a.fraction},
                      {"models", models_json}};
  std::string md;
  char head[512];
  std::snprintf(
      head, sizeof head,
      "%zu examples (box-face trials) on %zu objects; %s: every example is scored by a model trained "
      "without its object.\n\n",
      ex.size(), ids.size(),
      folds == static_cast<int>(ids.size()) ? "leave-one-object-out"
                                            : (std::to_string(folds) + " folds by object").c_str());
  md += head;
  for (hl::Candidates c : {hl::Candidates::kValid, hl::Candidates::kAll}) {
    const std::vector<tl::RankerRow> rows = tl::compare_rankers(ex, rankers, c, a.fraction);
    j[std::string("candidates_") + tl::to_string(c)] = tl::rows_json(rows);
    md += std::string("### Candidates: ") +
          (c == hl::Candidates::kValid ? "the hypotheses that passed the planner's filters"
                                       : "every hypothesis") +
          "\n\n" + tl::rows_markdown(rows, a.fraction) + "\n";
    if (!a.figures.empty()) {
      std::filesystem::create_directories(a.figures);
      tl::write_rows_png(
          (std::filesystem::path(a.figures) / (std::string("learning-roc-") + tl::to_string(c) + ".png"))
              .string(),
          std::string("held-out success, candidates: ") + tl::to_string(c), rows);
    }
  }
  if (!a.figures.empty()) {
    tl::write_panels_png((std::filesystem::path(a.figures) / "learning-curves.png").string(),
                         "training and validation loss per epoch (first fold)", loss_panels);
  }
  md += a4_fit +
        "\n| model | parameters | training s per fold (median) | kept epoch (median) | inference per "
        "hypothesis, "
        "one at a time (us) | per hypothesis, batched (us) |\n|---|---:|---:|---:|---:|---:|\n";
  for (const nlohmann::json& mj : models_json) {
    char row[256];
    std::snprintf(row, sizeof row, "| %s | %lld | %.2f | %.0f | %.1f | %.2f |\n",
                  mj["model"].get<std::string>().c_str(),
                  static_cast<long long>(mj["parameters"].get<std::int64_t>()),
                  mj["train_s_median"].get<double>(), mj["epoch_kept_median"].get<double>(),
                  mj["inference_us_single"].get<double>(), mj["inference_us_per_row_batched"].get<double>());
    md += row;
  }
  std::printf("%s", md.c_str());
  if (!a.json.empty()) gk::tools::write_json_file(a.json, j, "learn crossval");
  if (!a.markdown.empty()) {
    std::ofstream out(a.markdown);
    out << md;
    if (!out) throw Failure("learn crossval: cannot write '" + a.markdown + "'");
  }
}

void setup_crossval(CLI::App& cmd) {
  auto a = std::make_shared<CrossvalArgs>();
  cmd.add_option("--dataset", a->datasets, "Trial files (.h5, repeatable)")->required();
  cmd.add_option("--models", a->models, "Models to cross-validate")->delimiter(',')->capture_default_str();
  cmd.add_option("--folds", a->folds, "Folds by object; 0 = leave one object out")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd.add_option("--fraction", a->fraction, "Top fraction of each planner run's candidates")
      ->check(CLI::Range(0.01, 1.0))
      ->capture_default_str();
  add_train_options(cmd, a->options);
  cmd.add_option("--json", a->json, "Write the results as JSON to this file");
  cmd.add_option("--markdown", a->markdown, "Write the tables as Markdown to this file");
  cmd.add_option("--figures", a->figures, "Write learning-roc-{valid,all}.png and learning-curves.png here");
  cmd.add_flag("-q,--quiet", a->quiet, "No per-fold progress");
  cmd.callback([a] { run_crossval(*a); });
}

void add_learn(CLI::App& app) {
  auto* learn =
      app.add_subcommand("learn", "Learned grasp ranking on box-face projections (docs/learning.md)");
  learn->require_subcommand(1);
  setup_train(
      *learn->add_subcommand("train", "Train a grasp ranker on trial files, with per-epoch progress"));
  setup_eval(*learn->add_subcommand(
      "eval", "Compare a trained ranker with the planner's heuristic and analytic eps"));
  setup_crossval(*learn->add_subcommand(
      "crossval",
      "Cross-validate rankers by object (leave-one-object-out by default): success of the top-1 and top "
      "fraction on unseen objects, with intervals"));
}

}  // namespace

GK_REGISTER_COMMAND(learn, add_learn);
