#pragma once
// Learned grasp rankers (libtorch), trained on grasp-trial examples and saved as TorchScript archives that
// python3-torch opens with torch.jit.load (layout in docs/learning.md).
//
// Kinds:
//   a4-mlp       the source's 228-30-3 network: the grid and the face sizes, 30 sigmoid hidden units,
//                outputs eps_l1, vol_l1 (standardised regression) and force closure (logit). Ranking: the
//                hypotheses with predicted force closure >= 0.5 first, each group by predicted vol.
//   success-mlp  every feature (grasp_features.hpp) -> 64 -> 32 ReLU -> P(success after the shake test).
//   cnn          the grid as a 1x15x15 depth image through three 3x3 convolutions, joined with the other
//                features, -> 64 -> P(success).
// Training is seeded and single-threaded, so the same examples, options and seed give the same model on
// this machine. Not real-time code: training and loading allocate; predict() allocates per call.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/learn/grasp_examples.hpp"

namespace gk::host::learn {

enum class ModelKind { kA4Mlp, kSuccessMlp, kCnn };
const char* to_string(ModelKind kind);                           // "a4-mlp", "success-mlp", "cnn"
bool parse_model_kind(const std::string& name, ModelKind* out);  // false for an unknown name

// A model file that cannot be read, is not a gripkit grasp model, or has another input layout; what() is
// one line naming the file.
struct ModelError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct TrainOptions {
  int epochs = 200;
  int batch_size = 64;
  double learning_rate = 1e-3;  // Adam
  double weight_decay = 1e-4;
  // Share of the training objects held out to measure the validation loss; the weights of the epoch with
  // the lowest validation loss are kept (all epochs' weights when it is 0).
  double validation_fraction = 0.2;
  bool flip_augment = true;  // success kinds: also train on the grid mirrored along u, v and both
  std::uint64_t seed = 1;
};

struct EpochReport {
  int epoch = 0;  // 1-based
  double train_loss = 0.0;
  double validation_loss = 0.0;  // NaN without validation objects
};

struct Prediction {
  float eps_l1 = 0.0f;         // a4-mlp (NaN for the success kinds)
  float vol_l1 = 0.0f;         // a4-mlp
  float force_closure = 0.0f;  // a4-mlp: probability
  float success = 0.0f;        // success kinds: probability (NaN for a4-mlp)
};

class GraspModel {
 public:
  // Trains a model of `kind` on `examples`; `origin` (the dataset) is recorded in the model. Calls
  // `on_epoch` after every epoch. Throws std::invalid_argument when there are no examples.
  static GraspModel train(ModelKind kind, const std::vector<const GraspExample*>& examples,
                          const TrainOptions& options, const std::string& origin,
                          const std::function<void(const EpochReport&)>& on_epoch = {});
  // Throws ModelError.
  static GraspModel load(const std::filesystem::path& path);
  // Writes atomically (path.tmp, renamed). Throws ModelError.
  void save(const std::filesystem::path& path) const;

  std::vector<Prediction> predict(const std::vector<FeatureRow>& rows) const;
  // The ranking score of a prediction, higher = better: success kinds the probability; a4-mlp
  // (force closure >= 0.5) + 0.5 * sigmoid(standardised vol), so force closure decides first.
  double score(const Prediction& p) const;

  ModelKind kind() const;
  const std::string& origin() const;  // the dataset it was trained on
  int epochs_trained() const;         // the kept epoch
  std::int64_t parameter_count() const;

 private:
  struct Impl;
  explicit GraspModel(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
};

}  // namespace gk::host::learn
