#include "tools/gripkit/bench_stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <random>
#include <stdexcept>
#include <utility>

namespace gk::tools::bench {

namespace {
// ceil(p n) as a 1-based rank in [1, n].
std::uint64_t rank_of(double p, std::uint64_t n) {
  if (p <= 0.0) return 1;
  if (p >= 1.0) return n;
  const double r = std::ceil(p * static_cast<double>(n) - 1e-9);
  const auto k = static_cast<std::uint64_t>(r);
  return std::clamp<std::uint64_t>(k, 1, n);
}
double round_to(double v, int decimals) {
  const double s = std::pow(10.0, decimals);
  return std::round(v * s) / s;
}
}  // namespace

double nearest_rank(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  return sorted[rank_of(p, sorted.size()) - 1];
}

Summary summarize(std::vector<double>& samples) {
  Summary s;
  if (samples.empty()) return s;
  std::sort(samples.begin(), samples.end());
  s.count = samples.size();
  s.min = samples.front();
  s.max = samples.back();
  s.p50 = nearest_rank(samples, 0.5);
  s.p99 = nearest_rank(samples, 0.99);
  s.p999 = nearest_rank(samples, 0.999);
  s.mean = std::accumulate(samples.begin(), samples.end(), 0.0) / static_cast<double>(samples.size());
  return s;
}

nlohmann::json to_json(const Summary& s, int decimals) {
  return {{"count", s.count},
          {"min", round_to(s.min, decimals)},
          {"p50", round_to(s.p50, decimals)},
          {"p99", round_to(s.p99, decimals)},
          {"p99_9", round_to(s.p999, decimals)},
          {"max", round_to(s.max, decimals)},
          {"mean", round_to(s.mean, decimals)}};
}

UsHistogram::UsHistogram(std::uint32_t max_us) : bins_(max_us == 0 ? 1 : max_us, 0) {}

void UsHistogram::add_us(std::uint64_t us, std::uint64_t count) {
  if (count == 0) return;
  if (us < bins_.size()) {
    bins_[us] += count;
  } else {
    overflow_ += count;
  }
  count_ += count;
  sum_ += us * count;
  min_ = std::min(min_, us);
  max_ = std::max(max_, us);
}

void UsHistogram::add_ns(std::int64_t ns) {
  add_us(ns > 0 ? static_cast<std::uint64_t>(ns / 1000) : 0);
}

void UsHistogram::add_overflow(std::uint64_t count, std::uint64_t max_us) {
  if (count == 0) return;
  const std::uint64_t at = bins_.size();
  overflow_ += count;
  count_ += count;
  sum_ += at * count;
  min_ = std::min<std::uint64_t>(min_, at);
  max_ = std::max(max_, std::max<std::uint64_t>(max_us, at));
}

void UsHistogram::merge(const UsHistogram& o) {
  if (o.bins_.size() != bins_.size()) throw std::invalid_argument("histograms with different max_us");
  for (std::size_t i = 0; i < bins_.size(); ++i) bins_[i] += o.bins_[i];
  overflow_ += o.overflow_;
  count_ += o.count_;
  sum_ += o.sum_;
  if (o.count_) {
    min_ = std::min(min_, o.min_);
    max_ = std::max(max_, o.max_);
  }
}

double UsHistogram::percentile_us(double p) const {
  if (count_ == 0) return 0.0;
  if (p >= 1.0) return static_cast<double>(max_);
  const std::uint64_t rank = rank_of(p, count_);
  std::uint64_t seen = 0;
  for (std::size_t us = 0; us < bins_.size(); ++us) {
    seen += bins_[us];
    if (seen >= rank) return static_cast<double>(us);
  }
  return static_cast<double>(max_);  // in the overflow bucket
}

std::uint64_t UsHistogram::count_at_or_above(std::uint64_t us) const {
  std::uint64_t n = overflow_;
  for (std::size_t i = static_cast<std::size_t>(std::min<std::uint64_t>(us, bins_.size())); i < bins_.size();
       ++i) {
    n += bins_[i];
  }
  return n;
}

Summary UsHistogram::summary() const {
  Summary s;
  s.count = count_;
  s.min = static_cast<double>(min_us());
  s.p50 = percentile_us(0.5);
  s.p99 = percentile_us(0.99);
  s.p999 = percentile_us(0.999);
  s.max = static_cast<double>(max_);
  s.mean = mean_us();
  return s;
}

nlohmann::json UsHistogram::to_json() const {
  nlohmann::json bins = nlohmann::json::array();
  for (std::size_t us = 0; us < bins_.size(); ++us) {
    if (bins_[us]) bins.push_back({us, bins_[us]});
  }
  return {{"max_us", bins_.size()}, {"overflow", overflow_}, {"max_seen_us", max_}, {"bins", bins}};
}

UsHistogram UsHistogram::from_json(const nlohmann::json& j) {
  UsHistogram h(j.at("max_us").get<std::uint32_t>());
  for (const auto& b : j.at("bins")) h.add_us(b.at(0).get<std::uint64_t>(), b.at(1).get<std::uint64_t>());
  h.add_overflow(j.at("overflow").get<std::uint64_t>(), j.value("max_seen_us", std::uint64_t{0}));
  return h;
}

CyclictestResult parse_cyclictest(std::string_view json_text, std::string_view stdout_text,
                                  std::uint32_t max_us) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("cyclictest JSON does not parse: ") + e.what());
  }
  if (!j.is_object() || !j.contains("thread") || !j["thread"].contains("0"))
    throw std::runtime_error("cyclictest JSON has no thread \"0\"");
  const nlohmann::json& t = j["thread"]["0"];
  CyclictestResult r;
  r.histogram = UsHistogram(max_us);
  std::uint64_t in_range = 0;
  if (t.contains("histogram")) {
    for (const auto& [k, v] : t["histogram"].items()) {
      char* end = nullptr;
      const unsigned long long us = std::strtoull(k.c_str(), &end, 10);
      if (end == k.c_str() || *end != '\0')
        throw std::runtime_error("cyclictest histogram key '" + k + "' is not a number");
      r.histogram.add_us(us, v.get<std::uint64_t>());
      in_range += v.get<std::uint64_t>();
    }
  }
  r.cycles = t.value("cycles", std::uint64_t{0});
  r.min_us = t.value("min", std::uint64_t{0});
  r.max_us = t.value("max", std::uint64_t{0});
  r.avg_us = t.value("avg", 0.0);
  r.return_code = j.value("return_code", 0);
  r.version = j.value("rt_test_version:", j.value("rt_test_version", std::string()));
  if (j.contains("sysinfo")) r.realtime_kernel = j["sysinfo"].value("realtime", 0) != 0;

  // "# Histogram Overflows: 00001" (stdout); otherwise cycles - in-range samples.
  std::uint64_t overflows = r.cycles > in_range ? r.cycles - in_range : 0;
  const std::string_view key = "# Histogram Overflows:";
  if (const auto pos = stdout_text.find(key); pos != std::string_view::npos) {
    overflows = std::strtoull(std::string(stdout_text.substr(pos + key.size(), 32)).c_str(), nullptr, 10);
  }
  r.histogram.add_overflow(overflows, r.max_us);
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<int> segment_order(int series, std::uint64_t segment) {
  std::vector<int> order(static_cast<std::size_t>(std::max(series, 0)));
  if (order.empty()) return order;
  const auto k = static_cast<std::uint64_t>(series);
  for (std::uint64_t j = 0; j < k; ++j) order[j] = static_cast<int>((j + segment % k) % k);
  if ((segment / k) % 2 == 1) std::reverse(order.begin(), order.end());
  return order;
}

namespace {

// A segment's histogram as its non-empty bins; overflow samples sit at the segment's max_us().
struct SparseSegment {
  std::vector<std::pair<std::uint32_t, std::uint64_t>> bins;
  std::uint64_t count = 0;
  std::uint64_t max_us = 0;
};

SparseSegment sparse_of(const UsHistogram& h) {
  SparseSegment s;
  for (std::size_t us = 0; us < h.bins().size(); ++us) {
    if (h.bins()[us]) s.bins.emplace_back(static_cast<std::uint32_t>(us), h.bins()[us]);
  }
  s.count = h.count();
  s.max_us = h.max_us();
  return s;
}

// The p-quantile of the merge of the picked segments, by UsHistogram::percentile_us's rule.
double pooled_quantile(const std::vector<SparseSegment>& segs, const std::vector<std::size_t>& pick, double p,
                       std::vector<std::uint64_t>& dense) {
  std::fill(dense.begin(), dense.end(), 0);
  std::uint64_t count = 0, max_us = 0;
  for (std::size_t i : pick) {
    for (const auto& [us, c] : segs[i].bins) dense[us] += c;
    count += segs[i].count;
    max_us = std::max(max_us, segs[i].max_us);
  }
  if (count == 0) return 0.0;
  if (p >= 1.0) return static_cast<double>(max_us);
  const std::uint64_t rank = rank_of(p, count);
  std::uint64_t seen = 0;
  for (std::size_t us = 0; us < dense.size(); ++us) {
    seen += dense[us];
    if (seen >= rank) return static_cast<double>(us);
  }
  return static_cast<double>(max_us);
}

double percentile_sorted(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return nearest_rank(v, p);
}

}  // namespace

RatioSpread ratio_spread(const std::vector<UsHistogram>& a, const std::vector<UsHistogram>& b, double p,
                         int resamples, std::uint64_t seed) {
  if (a.size() != b.size()) throw std::invalid_argument("ratio_spread: series with different segment counts");
  RatioSpread r;
  if (a.empty()) return r;
  std::vector<SparseSegment> sa, sb;
  std::uint32_t bound = 1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sa.push_back(sparse_of(a[i]));
    sb.push_back(sparse_of(b[i]));
    bound = std::max({bound, a[i].max_us_bound(), b[i].max_us_bound()});
  }
  std::vector<std::uint64_t> dense(bound, 0);
  std::vector<double> seg_ratio(a.size(), -1.0);  // -1: no ratio in this segment
  std::vector<double> valid;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double qb = b[i].percentile_us(p);
    if (qb > 0.0) {
      seg_ratio[i] = a[i].percentile_us(p) / qb;
      valid.push_back(seg_ratio[i]);
    }
  }
  std::vector<std::size_t> all(a.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  r.pooled = ratio(pooled_quantile(sa, all, p, dense), pooled_quantile(sb, all, p, dense));
  r.segments = valid.size();
  if (!valid.empty()) {
    r.segment_median = median(valid);
    r.segment_p25 = percentile_sorted(valid, 0.25);
    r.segment_p75 = percentile_sorted(valid, 0.75);
    r.segment_min = *std::min_element(valid.begin(), valid.end());
    r.segment_max = *std::max_element(valid.begin(), valid.end());
  }
  if (resamples <= 0) return r;
  r.resamples = resamples;
  std::mt19937_64 rng(seed);
  std::vector<double> pooled_rep, median_rep;
  pooled_rep.reserve(static_cast<std::size_t>(resamples));
  std::vector<std::size_t> pick(a.size());
  std::vector<double> picked_ratios;
  for (int k = 0; k < resamples; ++k) {
    picked_ratios.clear();
    for (std::size_t& i : pick) {
      i = static_cast<std::size_t>(rng() % a.size());
      if (seg_ratio[i] >= 0.0) picked_ratios.push_back(seg_ratio[i]);
    }
    pooled_rep.push_back(ratio(pooled_quantile(sa, pick, p, dense), pooled_quantile(sb, pick, p, dense)));
    if (!picked_ratios.empty()) median_rep.push_back(median(picked_ratios));
  }
  r.pooled_ci_low = percentile_sorted(pooled_rep, 0.025);
  r.pooled_ci_high = percentile_sorted(pooled_rep, 0.975);
  if (!median_rep.empty()) {
    r.median_ci_low = percentile_sorted(median_rep, 0.025);
    r.median_ci_high = percentile_sorted(median_rep, 0.975);
  }
  return r;
}

nlohmann::json to_json(const RatioSpread& r) {
  auto r3 = [](double v) { return round_to(v, 3); };
  return {{"pooled", r3(r.pooled)},
          {"pooled_ci95", {r3(r.pooled_ci_low), r3(r.pooled_ci_high)}},
          {"segment_median", r3(r.segment_median)},
          {"segment_median_ci95", {r3(r.median_ci_low), r3(r.median_ci_high)}},
          {"segment_iqr", {r3(r.segment_p25), r3(r.segment_p75)}},
          {"segment_range", {r3(r.segment_min), r3(r.segment_max)}},
          {"segments", r.segments},
          {"bootstrap_resamples", r.resamples}};
}

}  // namespace gk::tools::bench
