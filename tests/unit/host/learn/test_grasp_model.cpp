// The grasp models learn a known rule from synthetic examples, generalise it to unseen objects, train
// reproducibly from a seed, survive a save and load, and refuse model files they cannot use.
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "host/learn/grasp_model.hpp"
#include "host/learn/ranking_metrics.hpp"

namespace gk::host::learn {
namespace {

// Smooth random depth images: a tilt (ax, ay) and a bump of height h at the centre, with noise. Success when
// the centre stands out (h < -0.1) and the jaws close along u; eps grows with h, vol with the face's u
// side; force closure when the image tilts up along u (ax > 0).
std::vector<GraspExample> synthetic(int objects, int per_object, std::uint64_t seed,
                                    const std::string& prefix) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.03f);
  std::vector<GraspExample> out;
  for (int o = 0; o < objects; ++o) {
    for (int i = 0; i < per_object; ++i) {
      GraspExample e;
      const float ax = 0.3f * (u01(rng) - 0.5f), ay = 0.3f * (u01(rng) - 0.5f), h = 0.6f * (u01(rng) - 0.5f);
      for (int row = 0; row < kGridSide; ++row) {
        for (int col = 0; col < kGridSide; ++col) {
          const float x = static_cast<float>(col - 7) / 7.0f, y = static_cast<float>(row - 7) / 7.0f;
          e.features[static_cast<std::size_t>(row * kGridSide + col)] =
              0.5f + ax * x + ay * y + h * std::exp(-(x * x + y * y) * 4.0f) + noise(rng);
        }
      }
      e.features[225] = 0.02f + 0.08f * u01(rng);
      e.features[226] = 0.02f + 0.08f * u01(rng);
      e.features[227] = 0.05f;
      e.features[228] = u01(rng) < 0.5f ? 1.0f : 0.0f;
      e.features[229] = -1.0f;
      e.features[230] = 0.06f;
      e.features[231] = e.features[228] > 0.5f ? e.features[225] : e.features[226];
      e.success = h < -0.1f && e.features[228] > 0.5f;
      e.eps_l1 = 0.2f * (h + 0.3f);
      e.vol_l1 = 0.01f * e.features[225];
      e.force_closure = ax > 0.0f;
      e.object_id = prefix + std::to_string(o);
      e.seed = 1;
      e.planner_rank = i;
      out.push_back(e);
    }
  }
  return out;
}

std::vector<const GraspExample*> pointers(const std::vector<GraspExample>& v) {
  std::vector<const GraspExample*> p;
  for (const auto& e : v) p.push_back(&e);
  return p;
}

std::vector<FeatureRow> rows(const std::vector<GraspExample>& v) {
  std::vector<FeatureRow> r;
  for (const auto& e : v) r.push_back(e.features);
  return r;
}

TrainOptions quick(ModelKind k) {
  TrainOptions o;
  o.epochs = k == ModelKind::kCnn ? 25 : 60;
  o.seed = 5;
  return o;
}

class GraspModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("gk_learn_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(GraspModelTest, SuccessModelsLearnTheRuleOnUnseenObjects) {
  const auto train = synthetic(10, 80, 1, "train-");
  const auto test = synthetic(4, 80, 2, "test-");
  for (ModelKind k : {ModelKind::kSuccessMlp, ModelKind::kCnn}) {
    int epochs = 0;
    const GraspModel m =
        GraspModel::train(k, pointers(train), quick(k), "synthetic", [&](const EpochReport& r) {
          EXPECT_EQ(r.epoch, ++epochs);
          EXPECT_TRUE(std::isfinite(r.train_loss));
          EXPECT_TRUE(std::isfinite(r.validation_loss));
        });
    EXPECT_EQ(epochs, quick(k).epochs);
    std::vector<double> s;
    std::vector<bool> labels;
    const auto p = m.predict(rows(test));
    for (std::size_t i = 0; i < test.size(); ++i) {
      s.push_back(m.score(p[i]));
      labels.push_back(test[i].success);
    }
    EXPECT_GT(score_curves(s, labels).roc_auc, 0.9) << to_string(k);
  }
}

TEST_F(GraspModelTest, TheSourceNetworkLearnsQualityAndRanksForceClosureFirst) {
  const auto train = synthetic(10, 80, 1, "train-");
  const auto test = synthetic(4, 80, 2, "test-");
  const GraspModel m =
      GraspModel::train(ModelKind::kA4Mlp, pointers(train), quick(ModelKind::kA4Mlp), "synthetic");
  EXPECT_EQ(m.parameter_count(), 228 * 30 + 30 + 30 * 3 + 3);  // 228-30-3
  std::vector<double> fc;
  std::vector<bool> fc_labels;
  double err = 0.0;
  const auto p = m.predict(rows(test));
  for (std::size_t i = 0; i < test.size(); ++i) {
    fc.push_back(p[i].force_closure);
    fc_labels.push_back(test[i].force_closure);
    err += std::abs(p[i].eps_l1 - test[i].eps_l1) / static_cast<double>(test.size());
    EXPECT_TRUE(std::isnan(p[i].success));
    // The selection rule: predicted force closure >= 0.5 outranks any hypothesis without it.
    EXPECT_EQ(m.score(p[i]) >= 1.0, p[i].force_closure >= 0.5f);
  }
  EXPECT_GT(score_curves(fc, fc_labels).roc_auc, 0.9);
  EXPECT_LT(err, 0.012);  // eps spans 0 to 0.12
}

TEST_F(GraspModelTest, TrainingIsReproducibleAndSurvivesSaveAndLoad) {
  const auto train = synthetic(6, 40, 3, "o");
  TrainOptions o = quick(ModelKind::kSuccessMlp);
  o.epochs = 10;
  const GraspModel a = GraspModel::train(ModelKind::kSuccessMlp, pointers(train), o, "synthetic set");
  const GraspModel b = GraspModel::train(ModelKind::kSuccessMlp, pointers(train), o, "synthetic set");
  o.seed = 6;
  const GraspModel c = GraspModel::train(ModelKind::kSuccessMlp, pointers(train), o, "synthetic set");
  const auto pa = a.predict(rows(train)), pb = b.predict(rows(train)), pc = c.predict(rows(train));
  bool differs = false;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].success, pb[i].success);
    differs = differs || pa[i].success != pc[i].success;
  }
  EXPECT_TRUE(differs) << "another seed gave the same model";
  const auto path = dir_ / "m.pt";
  a.save(path);
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  const GraspModel back = GraspModel::load(path);
  EXPECT_EQ(back.kind(), ModelKind::kSuccessMlp);
  EXPECT_EQ(back.origin(), "synthetic set");
  EXPECT_EQ(back.epochs_trained(), a.epochs_trained());
  const auto pl = back.predict(rows(train));
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_EQ(pa[i].success, pl[i].success);
}

std::string load_error(const std::filesystem::path& p) {
  try {
    (void)GraspModel::load(p);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

TEST_F(GraspModelTest, RefusesFilesItCannotUse) {
  EXPECT_EQ(load_error(dir_ / "none.pt"), (dir_ / "none.pt").string() + ": no such model file");
  std::ofstream(dir_ / "junk.pt") << "not a model";
  EXPECT_NE(load_error(dir_ / "junk.pt").find("not a readable gripkit grasp model"), std::string::npos);

  // A file in the model format whose inputs are laid out differently.
  torch::serialize::OutputArchive ar;
  ar.write("format", c10::IValue(std::string("gripkit grasp model")));
  ar.write("format_version", c10::IValue(std::int64_t{1}));
  ar.write("kind", c10::IValue(std::string("success-mlp")));
  ar.write("feature_layout", c10::IValue(std::string("grid10x10[100]")));
  ar.save_to((dir_ / "other.pt").string());
  EXPECT_EQ(load_error(dir_ / "other.pt"),
            (dir_ / "other.pt").string() + ": input layout 'grid10x10[100]' differs from this gripkit's '" +
                kFeatureLayout + "'");
  torch::serialize::OutputArchive foreign;
  foreign.write("weights", torch::zeros({3}));
  foreign.save_to((dir_ / "foreign.pt").string());
  EXPECT_EQ(load_error(dir_ / "foreign.pt"),
            (dir_ / "foreign.pt").string() + ": not a gripkit grasp model (no format)");
}

}  // namespace
}  // namespace gk::host::learn
