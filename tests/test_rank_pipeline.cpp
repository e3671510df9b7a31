// The ranking in-process (src/pipeline/rank_pipeline.h) on small rendered pairs: the tiers'
// order, a failing pair's row, determinism across jobs, the stop callback.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>

#include "data-synth/render.h"
#include "data-synth/synth.h"
#include "pipeline/rank_pipeline.h"
#include "report/report.h"
#include "support/images.h"
#include "support/rendered_scenes.h"
#include "support/run.h"

namespace synth = radmatch::synth;
using radmatch::RankInput;
using radmatch::RankOptions;
using radmatch::RankResult;

namespace {

// A general 3D scene (g1, g2) and a plane (p1, p2), 400x300, λ1 −0.2, λ2 −0.4, as in
// test_cli_rank.cpp.
class RankPipeline : public radmatch::testing::RenderedScenes {
 public:
  // What `radmatch rank` sets up by default (seed 1).
  static RankOptions options() {
    RankOptions o;
    o.pair.estimate.model = radmatch::ModelRequest::FH;
    o.pair.estimate.distortion = radmatch::DistortionMode::Separate;
    o.pair.estimate.threshold.f_px = 10.0;
    o.pair.estimate.threshold.h_px = 3.0;
    o.pair.estimate.ransac.seed = 1;
    o.pair.estimate.min_correspondences = o.min_inliers;
    o.pair.estimate.ransac.f_min_inliers_of_interest = o.min_inliers;
    return o;
  }
  static RankInput input() {
    return RankInput::listed_pairs(
        {{path("p1.png"), path("p2.png")}, {path("g1.png"), path("missing.png")}, {path("g1.png"), path("g2.png")}});
  }
};

TEST_F(RankPipeline, ListedPairsShareTheirImages) {
  const RankInput in = input();
  ASSERT_EQ(in.images.size(), 5u);  // p1, p2, g1, missing, g2 (g1 once)
  EXPECT_EQ(in.pairs[1].first, in.pairs[2].first);
  const RankInput all = RankInput::all_pairs({"a", "b", "c", "d"}, 2);
  EXPECT_EQ(all.pairs, (std::vector<std::pair<int, int>>{{0, 1}, {0, 2}, {1, 2}, {1, 3}, {2, 3}}));
}

TEST_F(RankPipeline, TiersThenScoreThenFailures) {
  std::vector<std::string> failures;
  RankOptions o = options();
  o.keep_outcomes = true;
  o.on_failure = [&](const std::string& e) { failures.push_back(e); };
  const RankResult r = rank_pairs(input(), o);
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_TRUE(r.any_scored());
  EXPECT_FALSE(r.interrupted);
  // The general scene is the better seed, then the plane, then the failure.
  EXPECT_EQ(r.rows[0].image2, path("g2.png"));
  EXPECT_EQ(r.rows[1].image2, path("p2.png"));
  EXPECT_EQ(r.rows[0].tier, 0);
  EXPECT_EQ(r.rows[1].tier, 0);
  EXPECT_LT(r.rows[0].score, r.rows[1].score);
  EXPECT_NEAR(r.rows[1].score, static_cast<double>(r.rows[1].h_inliers) / r.rows[1].f_inliers, 1e-9);
  ASSERT_TRUE(r.rows[0].outcome.has_value());
  EXPECT_EQ(radmatch::rank_row_json(r.rows[0]).at("command"), "rank");
  // The λ's are the λ estimate's (pair's thresholds) reported model's when determined, else its
  // other model's, or "cannot tell"; with their model, threshold and σ.
  for (int k = 0; k < 2; ++k) {
    const auto lens = radmatch::rank_lambda_estimate(*r.rows[k].outcome, o.pair.estimate);
    ASSERT_TRUE(lens.has_value());
    EXPECT_EQ(lens->models.at(radmatch::ModelKind::F).threshold_px, radmatch::EstimateOptions{}.threshold.f_px);
    std::vector<radmatch::ModelKind> order{radmatch::ModelKind::F, radmatch::ModelKind::H};
    if (lens->reported_kind() == radmatch::ModelKind::H) std::swap(order[0], order[1]);
    const radmatch::ModelEstimate* by = nullptr;
    for (radmatch::ModelKind kind : order) {
      const radmatch::ModelEstimate* m = lens->model(kind);
      if (!by && m && m->lambda_certainty.determined) by = m;
    }
    if (by) {
      EXPECT_EQ(r.rows[k].lambda1, by->lambda1);
      EXPECT_EQ(r.rows[k].lambda2, by->lambda2);
      EXPECT_EQ(r.rows[k].lambda_threshold_px, by->threshold_px);
      EXPECT_EQ(r.rows[k].lambda_sigma1, by->lambda_certainty.sigma->x());
      EXPECT_FALSE(r.rows[k].lambda_model.empty());
      EXPECT_TRUE(r.rows[k].lambda_reason.empty());
    } else {
      EXPECT_TRUE(std::isnan(r.rows[k].lambda1) && std::isnan(r.rows[k].lambda2));
      EXPECT_FALSE(r.rows[k].lambda_reason.empty());
    }
    // The rank block carries where they come from, and reads back.
    const auto j = radmatch::rank_row_json(r.rows[k]);
    const radmatch::RankRow back = radmatch::rank_row_from_json(j, "test");
    EXPECT_EQ(back.lambda_model, r.rows[k].lambda_model);
    EXPECT_EQ(back.lambda_reason, r.rows[k].lambda_reason);
  }
  // Rendered scenes at λ −0.2, −0.4: the general scene's λ's are measured when determined;
  // two lenses' separate λ's carry each image's own distortion centre in their σ (issue 37), and
  // may then be refused by it, never reported wrong.
  if (!std::isnan(r.rows[0].lambda1)) {
    EXPECT_NEAR(r.rows[0].lambda1, -0.2, 0.02);
    EXPECT_NEAR(r.rows[0].lambda2, -0.4, 0.02);
  } else {
    EXPECT_NE(r.rows[0].lambda_reason.find("sigma"), std::string::npos) << r.rows[0].lambda_reason;
  }
  // The failing pair: nan scores, its error, {command, images, error} as its report.
  const auto& bad = r.rows[2];
  EXPECT_EQ(bad.tier, 2);
  EXPECT_FALSE(bad.scored);
  EXPECT_TRUE(std::isnan(bad.score));
  EXPECT_NE(bad.error.find("missing.png"), std::string::npos) << bad.error;
  const auto bad_report = radmatch::rank_row_json(bad);
  EXPECT_EQ(bad_report.at("error"), bad.error);
  EXPECT_EQ(bad_report.at("images")[1], path("missing.png"));
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_EQ(failures[0], bad.error);
  EXPECT_EQ(r.timing.pairs, 3);
  EXPECT_EQ(r.timing.images, 5);

  // A pair below min_inliers ranks after those above it, whatever its score.
  o.min_inliers = std::max(r.rows[0].f_inliers, r.rows[1].f_inliers);
  const bool plane_has_more = r.rows[1].f_inliers > r.rows[0].f_inliers;
  if (r.rows[0].f_inliers != r.rows[1].f_inliers) {
    const RankResult t = rank_pairs(input(), o);
    EXPECT_EQ(t.rows[0].tier, 0);
    EXPECT_EQ(t.rows[1].tier, 1);
    EXPECT_EQ(t.rows[0].image2, path(plane_has_more ? "p2.png" : "g2.png"));
  }
}

// A real photo pair with distortion added (λ1 −0.1, λ2 −0.3; the shared real set): the seed
// score's F at 10 px cannot tell λ (its halves disagree), the λ estimate at pair's thresholds
// measures both within 0.05. Skipped where the shared data is not present.
TEST(RankRealPair, LambdaColumnsComeFromTheEstimateAtPairsThresholds) {
  const std::filesystem::path dir =
      std::filesystem::path(RADMATCH_SHARED_DIR) / "data" / "real" / "distorted" / "F-castle_separate";
  if (!std::filesystem::exists(dir / "A.jpg")) GTEST_SKIP() << dir << " is not present";
  RankOptions o = RankPipeline::options();
  o.jobs = 1;
  const RankInput in = RankInput::listed_pairs({{(dir / "A.jpg").string(), (dir / "B.jpg").string()}});
  const RankResult with = rank_pairs(in, o);
  ASSERT_EQ(with.rows.size(), 1u);
  ASSERT_TRUE(with.rows[0].scored);
  // Determined: F's at pair's threshold, both λ's within 0.05; or refused by a σ that holds each
  // image's own distortion centre (issue 37), never reported wrong.
  if (!std::isnan(with.rows[0].lambda1)) {
    EXPECT_EQ(with.rows[0].lambda_model, "F");
    EXPECT_EQ(with.rows[0].lambda_threshold_px, 2.0);
    EXPECT_NEAR(with.rows[0].lambda1, -0.1, 0.05);
    EXPECT_NEAR(with.rows[0].lambda2, -0.3, 0.05);
  } else {
    EXPECT_NE(with.rows[0].lambda_reason.find("sigma"), std::string::npos) << with.rows[0].lambda_reason;
  }
  o.lambda_estimate = false;
  const RankResult without = rank_pairs(in, o);
  EXPECT_EQ(without.rows[0].score, with.rows[0].score);  // the seed score is the same
  EXPECT_TRUE(std::isnan(without.rows[0].lambda1)) << without.rows[0].lambda1;
  EXPECT_NE(without.rows[0].lambda_reason.find("halves"), std::string::npos) << without.rows[0].lambda_reason;
}

TEST_F(RankPipeline, DeterministicWhateverTheJobsAndTheCache) {
  RankOptions o = options();
  o.jobs = 1;
  const RankResult one = rank_pairs(input(), o);
  o.jobs = 3;
  const RankResult three = rank_pairs(input(), o);
  o.feature_cache = false;
  const RankResult uncached = rank_pairs(input(), o);
  for (const RankResult* other : {&three, &uncached}) {
    ASSERT_EQ(other->rows.size(), one.rows.size());
    for (size_t k = 0; k < one.rows.size(); ++k) {
      const auto &a = one.rows[k], &b = other->rows[k];
      EXPECT_EQ(a.image1, b.image1);
      EXPECT_EQ(a.image2, b.image2);
      EXPECT_EQ(a.f_inliers, b.f_inliers);
      EXPECT_EQ(a.h_inliers, b.h_inliers);
      EXPECT_EQ(std::isnan(a.score), std::isnan(b.score));
      if (a.scored) {
        EXPECT_EQ(a.score, b.score);
        // Equal, or both "cannot tell".
        EXPECT_TRUE(a.lambda1 == b.lambda1 || (std::isnan(a.lambda1) && std::isnan(b.lambda1)));
        EXPECT_TRUE(a.lambda2 == b.lambda2 || (std::isnan(a.lambda2) && std::isnan(b.lambda2)));
      }
    }
  }
}

TEST_F(RankPipeline, StopStartsNoPair) {
  RankOptions o = options();
  o.should_stop = [] { return true; };
  const RankResult r = rank_pairs(input(), o);
  EXPECT_TRUE(r.interrupted);
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_FALSE(r.any_scored());
  for (const auto& row : r.rows) EXPECT_EQ(row.tier, 2);
}

}  // namespace
