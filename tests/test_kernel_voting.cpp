// Kernel voting for λ (robust/kernel_voting.h): the peak of the vote density, and λ from the
// roots of many samples of real correspondences.
#include <gtest/gtest.h>

#include <random>

#include "robust/kernel_voting.h"
#include "support/stability.h"

using namespace radmatch;

TEST(KernelVoting, PeakOfOneDimensionalVotesIgnoresScatter) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> scatter(-2.0, 1.0);
  std::normal_distribution<double> good(-0.3, 0.002);
  std::vector<double> votes;
  for (int i = 0; i < 3000; ++i) votes.push_back(scatter(rng));
  for (int i = 0; i < 300; ++i) votes.push_back(good(rng));
  const auto peak = kernel_peak_1d(votes, 0.01, -2.0, 1.0);
  ASSERT_TRUE(peak.has_value());
  EXPECT_NEAR(peak->lambda.x(), -0.3, 0.002);
  EXPECT_GE(peak->votes, 300);
  EXPECT_FALSE(kernel_peak_1d(std::vector<double>{5.0}, 0.01, -2.0, 1.0).has_value());
}

TEST(KernelVoting, PeakOfTwoDimensionalVotes) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> scatter(-2.0, 1.0);
  std::normal_distribution<double> n(0.0, 0.003);
  std::vector<Eigen::Vector2d> votes;
  for (int i = 0; i < 2000; ++i) votes.emplace_back(scatter(rng), scatter(rng));
  for (int i = 0; i < 200; ++i) votes.emplace_back(-0.1 + n(rng), -0.2 + n(rng));
  const auto peak = kernel_peak_2d(votes, 0.01, -2.0, 1.0);
  ASSERT_TRUE(peak.has_value());
  EXPECT_NEAR(peak->lambda.x(), -0.1, 0.003);
  EXPECT_NEAR(peak->lambda.y(), -0.2, 0.003);
}

TEST(KernelVoting, VotesLambdaFromHomographySamples) {
  // A plane seen with shared λ = −0.3 and σ = 0.3 px, 10 % outliers: the h5l roots pile up.
  const auto inst = radmatch::testing::make_instance(synth::SceneType::Plane, radmatch::testing::Truth::H, 300, -0.3, -0.3, 7, 0.3);
  TwoViewData d;
  d.x1 = inst.x1;
  d.x2 = inst.x2;
  for (int i = 0; i < 30; ++i) std::swap(d.x2[i], d.x2[299 - i]);  // 60 mismatches
  d.s1 = d.s2 = 500.0;
  KernelVotingOptions opt;
  opt.samples = 2000;
  const auto peak = kernel_vote_lambda(d, *find_solver("h5l"), opt);
  ASSERT_TRUE(peak.has_value());
  EXPECT_NEAR(peak->lambda.x(), -0.3, 0.01);
}
