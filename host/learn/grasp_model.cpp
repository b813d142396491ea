// The only translation unit that includes libtorch (its headers are heavy): the networks, training,
// inference and the model file.
#include "host/learn/grasp_model.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <system_error>

namespace gk::host::learn {

namespace {

constexpr const char* kFormat = "gripkit grasp model";
constexpr std::int64_t kFormatVersion = 1;
constexpr int kExtraCount = kFeatureCount - kGridCells;  // face sizes and grasp features after the grid

struct NetImpl : torch::nn::Module {
  ModelKind kind;
  torch::nn::Sequential mlp{nullptr};
  torch::nn::Sequential conv{nullptr};
  torch::nn::Sequential head{nullptr};

  explicit NetImpl(ModelKind k) : kind(k) {
    namespace nn = torch::nn;
    switch (k) {
      case ModelKind::kA4Mlp:
        mlp = register_module(
            "mlp", nn::Sequential(nn::Linear(kSourceFeatureCount, 30), nn::Sigmoid(), nn::Linear(30, 3)));
        break;
      case ModelKind::kSuccessMlp:
        mlp = register_module("mlp", nn::Sequential(nn::Linear(kFeatureCount, 64), nn::ReLU(),
                                                    nn::Linear(64, 32), nn::ReLU(), nn::Linear(32, 1)));
        break;
      case ModelKind::kCnn:
        conv = register_module("conv",
                               nn::Sequential(nn::Conv2d(nn::Conv2dOptions(1, 16, 3).padding(1)), nn::ReLU(),
                                              nn::Conv2d(nn::Conv2dOptions(16, 32, 3).padding(1)), nn::ReLU(),
                                              nn::MaxPool2d(nn::MaxPool2dOptions(2)),  // 15 -> 7
                                              nn::Conv2d(nn::Conv2dOptions(32, 32, 3)), nn::ReLU(),  // 7 -> 5
                                              nn::Flatten()));
        head = register_module(
            "head", nn::Sequential(nn::Linear(32 * 5 * 5 + kExtraCount, 64), nn::ReLU(), nn::Linear(64, 1)));
        break;
    }
  }

  // x: [N, kFeatureCount] standardised features -> a4: [N, 3] (eps_z, vol_z, fc logit); else [N, 1] logit.
  torch::Tensor forward(const torch::Tensor& x) {
    if (kind == ModelKind::kA4Mlp) return mlp->forward(x.narrow(1, 0, kSourceFeatureCount));
    if (kind == ModelKind::kSuccessMlp) return mlp->forward(x);
    const torch::Tensor image = x.narrow(1, 0, kGridCells).reshape({-1, 1, kGridSide, kGridSide});
    return head->forward(torch::cat({conv->forward(image), x.narrow(1, kGridCells, kExtraCount)}, 1));
  }
};
TORCH_MODULE(Net);

torch::Tensor feature_tensor(const std::vector<FeatureRow>& rows) {
  torch::Tensor t = torch::empty({static_cast<std::int64_t>(rows.size()), kFeatureCount});
  float* out = t.data_ptr<float>();
  for (const FeatureRow& r : rows) out = std::copy(r.begin(), r.end(), out);
  return t;
}

// The grid of a row mirrored along u (columns), v (rows) or both.
FeatureRow mirrored(const FeatureRow& r, bool along_u, bool along_v) {
  FeatureRow m = r;
  for (int row = 0; row < kGridSide; ++row) {
    for (int col = 0; col < kGridSide; ++col) {
      const int src_row = along_v ? kGridSide - 1 - row : row;
      const int src_col = along_u ? kGridSide - 1 - col : col;
      m[static_cast<std::size_t>(row * kGridSide + col)] =
          r[static_cast<std::size_t>(src_row * kGridSide + src_col)];
    }
  }
  return m;
}

bool predicts_success(ModelKind k) {
  return k != ModelKind::kA4Mlp;
}

}  // namespace

const char* to_string(ModelKind kind) {
  switch (kind) {
    case ModelKind::kA4Mlp:
      return "a4-mlp";
    case ModelKind::kSuccessMlp:
      return "success-mlp";
    case ModelKind::kCnn:
      return "cnn";
  }
  return "?";
}

bool parse_model_kind(const std::string& name, ModelKind* out) {
  for (ModelKind k : {ModelKind::kA4Mlp, ModelKind::kSuccessMlp, ModelKind::kCnn}) {
    if (name == to_string(k)) {
      *out = k;
      return true;
    }
  }
  return false;
}

struct GraspModel::Impl {
  ModelKind kind = ModelKind::kA4Mlp;
  Net net{nullptr};
  torch::Tensor input_mean, input_std;    // [kFeatureCount]
  torch::Tensor target_mean, target_std;  // [2]: eps_l1, vol_l1 (a4-mlp; zeros and ones otherwise)
  std::string origin;
  int epochs_kept = 0;
};

GraspModel::GraspModel(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

GraspModel GraspModel::train(ModelKind kind, const std::vector<const GraspExample*>& examples,
                             const TrainOptions& options, const std::string& origin,
                             const std::function<void(const EpochReport&)>& on_epoch) {
  if (examples.empty()) throw std::invalid_argument("no training examples");
  at::set_num_threads(1);
  torch::manual_seed(options.seed);

  // Validation objects: a seeded draw of validation_fraction of the distinct objects.
  std::vector<std::string> ids;
  {
    std::set<std::string> s;
    for (const GraspExample* e : examples) s.insert(e->object_id);
    ids.assign(s.begin(), s.end());
  }
  std::mt19937_64 rng(options.seed);
  std::shuffle(ids.begin(), ids.end(), rng);
  std::size_t n_val =
      static_cast<std::size_t>(std::lround(options.validation_fraction * static_cast<double>(ids.size())));
  if (options.validation_fraction > 0.0 && ids.size() >= 2)
    n_val = std::clamp<std::size_t>(n_val, 1, ids.size() - 1);
  else
    n_val = 0;
  const std::set<std::string> val_ids(ids.begin(), ids.begin() + static_cast<std::ptrdiff_t>(n_val));

  std::vector<FeatureRow> train_rows, val_rows;
  std::vector<std::array<float, 3>> train_targets, val_targets;  // eps, vol, fc | success
  const bool success = predicts_success(kind);
  for (const GraspExample* e : examples) {
    const std::array<float, 3> t =
        success ? std::array<float, 3>{e->success ? 1.0f : 0.0f, 0.0f, 0.0f}
                : std::array<float, 3>{e->eps_l1, e->vol_l1, e->force_closure ? 1.0f : 0.0f};
    if (val_ids.count(e->object_id) != 0) {
      val_rows.push_back(e->features);
      val_targets.push_back(t);
      continue;
    }
    train_rows.push_back(e->features);
    train_targets.push_back(t);
    if (success && options.flip_augment) {
      for (auto [u, v] : {std::pair{true, false}, std::pair{false, true}, std::pair{true, true}}) {
        train_rows.push_back(mirrored(e->features, u, v));
        train_targets.push_back(t);
      }
    }
  }

  auto impl = std::make_shared<Impl>();
  impl->kind = kind;
  impl->origin = origin;
  impl->net = Net(kind);
  torch::Tensor x = feature_tensor(train_rows);
  impl->input_mean = x.mean(0);
  impl->input_std = x.std(0, /*unbiased=*/false).clamp_min(1e-6);
  if (kind == ModelKind::kCnn) {  // one scale for the whole image, so it stays an image
    const torch::Tensor grid = x.narrow(1, 0, kGridCells);
    impl->input_mean.narrow(0, 0, kGridCells).fill_(grid.mean().item<float>());
    impl->input_std.narrow(0, 0, kGridCells).fill_(std::max(grid.std(false).item<float>(), 1e-6f));
  }
  auto targets = [](const std::vector<std::array<float, 3>>& v) {
    torch::Tensor t = torch::empty({static_cast<std::int64_t>(v.size()), 3});
    float* p = t.data_ptr<float>();
    for (const auto& a : v) p = std::copy(a.begin(), a.end(), p);
    return t;
  };
  torch::Tensor y = targets(train_targets);
  impl->target_mean = torch::zeros({2});
  impl->target_std = torch::ones({2});
  if (!success) {
    impl->target_mean = y.narrow(1, 0, 2).mean(0);
    impl->target_std = y.narrow(1, 0, 2).std(0, false).clamp_min(1e-9);
  }
  auto standardise = [&](const torch::Tensor& raw_x, const torch::Tensor& raw_y) {
    torch::Tensor sx = (raw_x - impl->input_mean) / impl->input_std;
    torch::Tensor sy = raw_y.clone();
    if (!success) sy.narrow(1, 0, 2).sub_(impl->target_mean).div_(impl->target_std);
    return std::pair{sx, sy};
  };
  auto [tx, ty] = standardise(x, y);
  torch::Tensor vx, vy;
  if (!val_rows.empty()) std::tie(vx, vy) = standardise(feature_tensor(val_rows), targets(val_targets));

  // Success is rare: weight the positives by negatives / positives (at most 50).
  const double positives = success ? ty.select(1, 0).sum().item<double>() : 0.0;
  const double negatives = static_cast<double>(ty.size(0)) - positives;
  const torch::Tensor pos_weight =
      torch::full({1}, success && positives > 0.0 ? std::min(50.0, negatives / positives) : 1.0);
  namespace F = torch::nn::functional;
  auto loss_of = [&](const torch::Tensor& out, const torch::Tensor& t) {
    if (success) {
      return F::binary_cross_entropy_with_logits(
          out.select(1, 0), t.select(1, 0),
          F::BinaryCrossEntropyWithLogitsFuncOptions().pos_weight(pos_weight));
    }
    return F::mse_loss(out.narrow(1, 0, 2), t.narrow(1, 0, 2)) +
           F::binary_cross_entropy_with_logits(out.select(1, 2), t.select(1, 2));
  };

  torch::optim::Adam opt(impl->net->parameters(),
                         torch::optim::AdamOptions(options.learning_rate).weight_decay(options.weight_decay));
  std::map<std::string, torch::Tensor> best;
  double best_loss = std::numeric_limits<double>::infinity();
  const std::int64_t n = tx.size(0);
  for (int epoch = 1; epoch <= options.epochs; ++epoch) {
    impl->net->train();
    const torch::Tensor order = torch::randperm(n, torch::kLong);
    double sum = 0.0;
    for (std::int64_t start = 0; start < n; start += options.batch_size) {
      const torch::Tensor idx = order.narrow(0, start, std::min<std::int64_t>(options.batch_size, n - start));
      opt.zero_grad();
      torch::Tensor loss = loss_of(impl->net->forward(tx.index_select(0, idx)), ty.index_select(0, idx));
      loss.backward();
      opt.step();
      sum += loss.item<double>() * static_cast<double>(idx.size(0));
    }
    EpochReport report;
    report.epoch = epoch;
    report.train_loss = sum / static_cast<double>(n);
    report.validation_loss = std::numeric_limits<double>::quiet_NaN();
    impl->net->eval();
    if (vx.defined()) {
      torch::NoGradGuard no_grad;
      report.validation_loss = loss_of(impl->net->forward(vx), vy).item<double>();
    }
    const double kept_loss = vx.defined() ? report.validation_loss : -static_cast<double>(epoch);
    if (kept_loss < best_loss) {
      best_loss = kept_loss;
      impl->epochs_kept = epoch;
      for (const auto& p : impl->net->named_parameters()) best[p.key()] = p.value().detach().clone();
    }
    if (on_epoch) on_epoch(report);
  }
  {
    torch::NoGradGuard no_grad;
    for (auto& p : impl->net->named_parameters()) p.value().copy_(best.at(p.key()));
  }
  impl->net->eval();
  return GraspModel(std::move(impl));
}

void GraspModel::save(const std::filesystem::path& path) const {
  const Impl& m = *impl_;
  const std::filesystem::path tmp = path.string() + ".tmp";
  try {
    torch::serialize::OutputArchive ar;
    ar.write("format", c10::IValue(std::string(kFormat)));
    ar.write("format_version", c10::IValue(kFormatVersion));
    ar.write("kind", c10::IValue(std::string(to_string(m.kind))));
    ar.write("feature_layout", c10::IValue(std::string(kFeatureLayout)));
    ar.write("origin", c10::IValue(m.origin));
    ar.write("epochs_kept", c10::IValue(static_cast<std::int64_t>(m.epochs_kept)));
    ar.write("input_mean", m.input_mean, /*is_buffer=*/true);
    ar.write("input_std", m.input_std, true);
    ar.write("target_mean", m.target_mean, true);
    ar.write("target_std", m.target_std, true);
    torch::serialize::OutputArchive net;
    m.net->save(net);
    ar.write("net", net);
    ar.save_to(tmp.string());
  } catch (const c10::Error& e) {
    throw ModelError(path.string() + ": cannot write the model (" + e.what_without_backtrace() + ")");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw ModelError(path.string() + ": cannot write the model (" + ec.message() + ")");
}

GraspModel GraspModel::load(const std::filesystem::path& path) {
  at::set_num_threads(1);
  const std::string name = path.string();
  if (!std::filesystem::is_regular_file(path)) throw ModelError(name + ": no such model file");
  auto impl = std::make_shared<Impl>();
  try {
    torch::serialize::InputArchive ar;
    ar.load_from(name);
    auto text = [&](const char* key) {
      c10::IValue v;
      if (!ar.try_read(key, v) || !v.isString())
        throw ModelError(name + ": not a gripkit grasp model (no " + key + ")");
      return v.toStringRef();
    };
    if (text("format") != kFormat) throw ModelError(name + ": not a gripkit grasp model");
    c10::IValue version;
    ar.read("format_version", version);
    if (!version.isInt() || version.toInt() != kFormatVersion)
      throw ModelError(name + ": model format version " +
                       (version.isInt() ? std::to_string(version.toInt()) : "?") +
                       ", this gripkit reads version " + std::to_string(kFormatVersion));
    const std::string layout = text("feature_layout");
    if (layout != kFeatureLayout)
      throw ModelError(name + ": input layout '" + layout + "' differs from this gripkit's '" +
                       kFeatureLayout + "'");
    if (!parse_model_kind(text("kind"), &impl->kind))
      throw ModelError(name + ": unknown model kind " + text("kind"));
    impl->origin = text("origin");
    c10::IValue kept;
    ar.read("epochs_kept", kept);
    impl->epochs_kept = kept.isInt() ? static_cast<int>(kept.toInt()) : 0;
    ar.read("input_mean", impl->input_mean, true);
    ar.read("input_std", impl->input_std, true);
    ar.read("target_mean", impl->target_mean, true);
    ar.read("target_std", impl->target_std, true);
    if (impl->input_mean.numel() != kFeatureCount || impl->input_std.numel() != kFeatureCount)
      throw ModelError(name + ": normalisation has " + std::to_string(impl->input_mean.numel()) +
                       " inputs, the layout " + std::to_string(kFeatureCount));
    impl->net = Net(impl->kind);
    torch::serialize::InputArchive net;
    ar.read("net", net);
    impl->net->load(net);
  } catch (const c10::Error& e) {
    throw ModelError(name + ": not a readable gripkit grasp model (" + e.what_without_backtrace() + ")");
  }
  impl->net->eval();
  return GraspModel(std::move(impl));
}

std::vector<Prediction> GraspModel::predict(const std::vector<FeatureRow>& rows) const {
  std::vector<Prediction> out(rows.size());
  if (rows.empty()) return out;
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;  // forward() is not const in libtorch
  const torch::Tensor y = m.net->forward((feature_tensor(rows) - m.input_mean) / m.input_std).contiguous();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto a = y.accessor<float, 2>();
  const float eps_std = m.target_std[0].item<float>(), eps_mean = m.target_mean[0].item<float>();
  const float vol_std = m.target_std[1].item<float>(), vol_mean = m.target_mean[1].item<float>();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto r = static_cast<std::int64_t>(i);
    Prediction& p = out[i];
    if (predicts_success(m.kind)) {
      p = {nan, nan, nan, 1.0f / (1.0f + std::exp(-a[r][0]))};
    } else {
      p.eps_l1 = a[r][0] * eps_std + eps_mean;
      p.vol_l1 = a[r][1] * vol_std + vol_mean;
      p.force_closure = 1.0f / (1.0f + std::exp(-a[r][2]));
      p.success = nan;
    }
  }
  return out;
}

double GraspModel::score(const Prediction& p) const {
  if (predicts_success(impl_->kind)) return p.success;
  const double vol_z =
      (p.vol_l1 - impl_->target_mean[1].item<double>()) / impl_->target_std[1].item<double>();
  return (p.force_closure >= 0.5f ? 1.0 : 0.0) + 0.5 / (1.0 + std::exp(-vol_z));
}

ModelKind GraspModel::kind() const {
  return impl_->kind;
}
const std::string& GraspModel::origin() const {
  return impl_->origin;
}
int GraspModel::epochs_trained() const {
  return impl_->epochs_kept;
}
std::int64_t GraspModel::parameter_count() const {
  std::int64_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += p.numel();
  return n;
}

}  // namespace gk::host::learn
