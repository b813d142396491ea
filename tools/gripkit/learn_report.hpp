#pragma once
// How the rankers of `gripkit learn eval` and `crossval` compare: top-1 and top-fraction success among
// each planner run's candidates, the gain over the planner's heuristic order, and the ROC and
// precision-recall of their scores against success, as JSON, Markdown rows and a PNG. Not real-time code.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "host/learn/ranking_metrics.hpp"

namespace gk::tools::learn {

struct RankerScores {
  std::string name;            // "heuristic", "analytic eps", "a4-mlp", ...
  std::vector<double> scores;  // one per example, higher = better
};

struct RankerRow {
  std::string name;
  host::learn::TopResult top;
  host::learn::Gain gain;      // top fraction, over the first ranker (the heuristic)
  host::learn::Curves curves;  // success among the candidates
};

// Rows in `rankers` order; rankers[0] is the baseline of the gains.
std::vector<RankerRow> compare_rankers(const std::vector<host::learn::GraspExample>& examples,
                                       const std::vector<RankerScores>& rankers,
                                       host::learn::Candidates candidates, double fraction);

nlohmann::json rows_json(const std::vector<RankerRow>& rows);
// A Markdown table: ranker, top-1, top fraction, gain, ROC AUC, average precision.
std::string rows_markdown(const std::vector<RankerRow>& rows, double fraction);
// ROC and precision-recall panels, one curve per ranker.
void write_rows_png(const std::string& path, const std::string& title, const std::vector<RankerRow>& rows);

const char* to_string(host::learn::Candidates c);  // "valid", "all"

}  // namespace gk::tools::learn
