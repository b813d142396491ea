#include "tools/gripkit/learn_report.hpp"

#include <cmath>
#include <cstdio>

#include "tools/gripkit/learn_plot.hpp"

namespace gk::tools::learn {

namespace hl = host::learn;

namespace {

std::string percent(const hl::Rate& r) {
  char b[64];
  std::snprintf(b, sizeof b, "%zu/%zu = %.1f %% [%.1f, %.1f]", r.successes, r.trials, 100 * r.rate,
                100 * r.low, 100 * r.high);
  return b;
}

std::string fixed(const char* f, double v) {
  if (!std::isfinite(v)) return "—";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

nlohmann::json rate_json(const hl::Rate& r) {
  return {
      {"successes", r.successes}, {"trials", r.trials}, {"rate", r.rate}, {"low", r.low}, {"high", r.high}};
}

nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace

const char* to_string(hl::Candidates c) {
  return c == hl::Candidates::kValid ? "valid" : "all";
}

std::vector<RankerRow> compare_rankers(const std::vector<hl::GraspExample>& examples,
                                       const std::vector<RankerScores>& rankers, hl::Candidates candidates,
                                       double fraction) {
  const std::vector<std::size_t> idx = hl::candidate_indices(examples, candidates);
  std::vector<bool> labels;
  for (std::size_t i : idx) labels.push_back(examples[i].success);
  std::vector<RankerRow> rows;
  for (const RankerScores& r : rankers) {
    RankerRow row;
    row.name = r.name;
    row.top = hl::top_success(examples, r.scores, candidates, fraction);
    row.gain = hl::top_fraction_gain(examples, r.scores, rankers.front().scores, candidates, fraction);
    std::vector<double> s;
    for (std::size_t i : idx) s.push_back(r.scores[i]);
    row.curves = hl::score_curves(s, labels);
    rows.push_back(std::move(row));
  }
  return rows;
}

nlohmann::json rows_json(const std::vector<RankerRow>& rows) {
  nlohmann::json j = nlohmann::json::array();
  for (const RankerRow& r : rows) {
    j.push_back({{"ranker", r.name},
                 {"runs", r.top.runs},
                 {"top1", rate_json(r.top.top1)},
                 {"top_fraction", rate_json(r.top.top_fraction)},
                 {"gain_over_first", {{"gain", r.gain.gain}, {"low", r.gain.low}, {"high", r.gain.high}}},
                 {"roc_auc", finite_or_null(r.curves.roc_auc)},
                 {"average_precision", finite_or_null(r.curves.average_precision)},
                 {"positives", r.curves.positives},
                 {"negatives", r.curves.negatives}});
  }
  return j;
}

std::string rows_markdown(const std::vector<RankerRow>& rows, double fraction) {
  const std::string pct = fixed("%.0f", 100 * fraction);
  std::string md = "| ranker | top-1 success | top " + pct + " % success | gain over " + rows.front().name +
                   " (top " + pct +
                   " %, points) | ROC AUC | average precision |\n|---|---|---|---|---:|---:|\n";
  for (const RankerRow& r : rows) {
    md += "| " + r.name + " | " + percent(r.top.top1) + " | " + percent(r.top.top_fraction) + " | " +
          fixed("%+.1f", 100 * r.gain.gain) + " [" + fixed("%+.1f", 100 * r.gain.low) + ", " +
          fixed("%+.1f", 100 * r.gain.high) + "] | " + fixed("%.3f", r.curves.roc_auc) + " | " +
          fixed("%.3f", r.curves.average_precision) + " |\n";
  }
  return md;
}

void write_rows_png(const std::string& path, const std::string& title, const std::vector<RankerRow>& rows) {
  Panel roc{"ROC: success among the candidates", "false-positive rate", "true-positive rate", {}, true};
  Panel pr{"precision-recall", "recall", "precision", {}, true};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const hl::Curves& c = rows[i].curves;
    roc.curves.push_back(
        {rows[i].name + " (AUC " + fixed("%.3f", c.roc_auc) + ")", c.fpr, c.tpr, curve_colour(i)});
    pr.curves.push_back({rows[i].name + " (AP " + fixed("%.3f", c.average_precision) + ")", c.recall,
                         c.precision, curve_colour(i)});
  }
  if (!rows.empty()) {
    const hl::Curves& c = rows.front().curves;
    const double base =
        c.positives + c.negatives > 0 ? static_cast<double>(c.positives) / (c.positives + c.negatives) : 0.0;
    roc.curves.push_back({"chance", {0.0, 1.0}, {0.0, 1.0}, {170, 170, 170}, true});
    pr.curves.push_back({"chance (success rate " + fixed("%.3f", base) + ")",
                         {0.0, 1.0},
                         {base, base},
                         {170, 170, 170},
                         true});
  }
  write_panels_png(path, title, {roc, pr});
}

}  // namespace gk::tools::learn
