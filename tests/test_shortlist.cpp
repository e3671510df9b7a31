// Shortlisting (src/pipeline/shortlist.h, src/features/global_descriptor.h): the top-K union's
// symmetry and order, the vocabulary's and VLAD's determinism, and on a small rendered
// collection with known overlaps (data-synth/collection.h) that the views which share most are
// kept and views of another room are not preferred.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>

#include <nlohmann/json.hpp>

#include "data-synth/collection.h"
#include "features/global_descriptor.h"
#include "pipeline/shortlist.h"
#include "support/run.h"

namespace synth = radmatch::synth;
using radmatch::Shortlist;

namespace {

// n × 128 SIFT-like descriptors (integers 0..255, as OpenCV's), from a seed.
cv::Mat random_descriptors(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  cv::Mat d(n, radmatch::kSiftDims, CV_32F);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < radmatch::kSiftDims; ++c) d.at<float>(r, c) = static_cast<float>(rng() % 256);
  return d;
}

bool same_bits(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

TEST(Shortlist, TopKUnionIsSymmetricOnceEachAndSorted) {
  // 5 images; image 4 has no descriptor.
  const double s[5][5] = {{1, 0.9, 0.1, 0.2, 0},
                          {0.9, 1, 0.3, 0.8, 0},
                          {0.1, 0.3, 1, 0.3, 0},
                          {0.2, 0.8, 0.3, 1, 0},
                          {0, 0, 0, 0, 1}};
  std::vector<double> m;
  for (auto& row : s) m.insert(m.end(), row, row + 5);
  const std::vector<bool> valid = {true, true, true, true, false};
  // K = 1: 0→1, 1→0, 2→1 or 3 (a tie at 0.3: the lower index, 1), 3→1.
  EXPECT_EQ(radmatch::top_k_union(m, valid, 1), (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}, {1, 3}}));
  // K = 2: 0→{1,3}, 1→{0,3}, 2→{1,3}, 3→{1,2}.
  EXPECT_EQ(radmatch::top_k_union(m, valid, 2),
            (std::vector<std::pair<int, int>>{{0, 1}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}));
  // K at least the valid images: every pair of them, none with the left-out image.
  EXPECT_EQ(radmatch::top_k_union(m, valid, 9).size(), 6u);
}

TEST(Shortlist, VocabularyAndVladAreDeterministicAndSimilarityMeansSameContent) {
  const cv::Mat a = radmatch::root_sift(random_descriptors(3000, 1));
  radmatch::VocabularyOptions o;
  o.words = 16;
  o.threads = 1;
  const auto v1 = radmatch::train_vocabulary(a, o);
  o.threads = 3;
  const auto v3 = radmatch::train_vocabulary(a, o);
  ASSERT_EQ(v1.size(), 16);
  EXPECT_TRUE(same_bits(v1.words, v3.words));  // the same words whatever the threads
  o.seed = 2;
  EXPECT_FALSE(same_bits(v1.words, radmatch::train_vocabulary(a, o).words));  // the seed matters
  // RootSIFT rows are unit vectors.
  EXPECT_NEAR(radmatch::dot(a.ptr<float>(7), a.ptr<float>(7), 128), 1.0f, 1e-5f);

  const cv::Mat img1 = a.rowRange(0, 500), img2 = a.rowRange(500, 1000);
  const std::vector<float> d1 = radmatch::vlad(img1, v1), d1b = radmatch::vlad(img1, v1), d2 = radmatch::vlad(img2, v1);
  ASSERT_EQ(d1.size(), 16u * 128u);
  EXPECT_EQ(d1, d1b);
  EXPECT_NEAR(radmatch::dot(d1.data(), d1.data(), 2048), 1.0f, 1e-5f);
  // Most of image 1's descriptors again (a view that overlaps) against other content.
  cv::Mat overlapping;
  cv::vconcat(img1.rowRange(0, 400), a.rowRange(1000, 1100), overlapping);
  const std::vector<float> d3 = radmatch::vlad(overlapping, v1);
  const float related = radmatch::dot(d1.data(), d3.data(), 2048), unrelated = radmatch::dot(d1.data(), d2.data(), 2048);
  EXPECT_GT(related, 0.7f);
  EXPECT_GT(related, unrelated + 0.3f) << related << " vs " << unrelated;
  // No descriptors: all zero.
  const std::vector<float> none = radmatch::vlad(cv::Mat(0, 128, CV_32F), v1);
  EXPECT_TRUE(std::all_of(none.begin(), none.end(), [](float x) { return x == 0.0f; }));
}

// Two rooms of 10 views each, 320x240, rendered once for the suite.
class RenderedCollection : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(radmatch::testing::make_temp_dir());
    synth::CollectionParams p;
    p.views = 20;
    p.scenes = 2;
    p.seed = 5;
    synth::RenderOptions ro;
    ro.supersample = 1;
    const synth::Collection c = synth::make_collection(p);
    synth::write_collection(*dir_, c, ro);
    std::ifstream f(*dir_ + "/truth.json");
    truth_ = new nlohmann::json(nlohmann::json::parse(f));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete truth_;
  }
  static std::vector<std::string> images() {
    std::vector<std::string> out;
    for (const auto& v : truth_->at("views")) out.push_back(*dir_ + "/" + v.at("image").get<std::string>());
    return out;
  }
  static Shortlist shortlist(int k, int jobs) {
    radmatch::PairOptions po;
    radmatch::FeatureStore store(images(), po, "");
    radmatch::ShortlistOptions so;
    so.k = k;
    so.jobs = jobs;
    return radmatch::make_shortlist(images(), store, so);
  }
  static std::string* dir_;
  static nlohmann::json* truth_;
};
std::string* RenderedCollection::dir_ = nullptr;
nlohmann::json* RenderedCollection::truth_ = nullptr;

TEST_F(RenderedCollection, TruthHasOverlapsWithinScenesOnly) {
  const auto& views = truth_->at("views");
  ASSERT_EQ(views.size(), 20u);
  std::map<std::string, int> scene;
  for (const auto& v : views) scene[v.at("image")] = v.at("scene");
  int high = 0;
  for (const auto& p : truth_->at("pairs")) {
    EXPECT_EQ(scene[p.at("images")[0]], scene[p.at("images")[1]]);
    const double o = p.at("overlap");
    EXPECT_DOUBLE_EQ(o, std::min(p.at("shared")[0].get<double>(), p.at("shared")[1].get<double>()));
    EXPECT_GE(o, 0.0);
    EXPECT_LE(o, 1.0);
    high += o >= 0.3;
  }
  EXPECT_GE(high, 10);  // neighbours along each loop share much of their view
}

TEST_F(RenderedCollection, ShortlistIsDeterministicSymmetricAndKeepsTheViewsThatShareMost) {
  const Shortlist a = shortlist(3, 1), b = shortlist(3, 2);
  EXPECT_EQ(a.pairs, b.pairs);
  EXPECT_EQ(a.similarity, b.similarity);  // bit for bit
  EXPECT_EQ(a.matrix, b.matrix);
  ASSERT_TRUE(a.left_out.empty());
  const int n = 20;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) EXPECT_EQ(a.matrix[i * n + j], a.matrix[j * n + i]);
  // Pairs once, i < j, sorted; every image in at least K = 3 of them.
  std::vector<int> degree(n, 0);
  for (size_t k = 0; k < a.pairs.size(); ++k) {
    EXPECT_LT(a.pairs[k].first, a.pairs[k].second);
    if (k) {
      EXPECT_LT(a.pairs[k - 1], a.pairs[k]);
    }
    ++degree[a.pairs[k].first];
    ++degree[a.pairs[k].second];
  }
  for (int d : degree) EXPECT_GE(d, 3);

  // Each view's partner of the largest overlap (≥ 30 %) is kept, and every view's most similar
  // view is one of its own room.
  const std::vector<std::string> im = images();
  std::map<std::string, int> index;
  for (int i = 0; i < n; ++i) index[im[i].substr(im[i].rfind('/') + 1)] = i;
  std::vector<double> best(n, 0.0);
  std::vector<int> partner(n, -1);
  for (const auto& p : truth_->at("pairs")) {
    const int i = index.at(p.at("images")[0]), j = index.at(p.at("images")[1]);
    const double o = p.at("overlap");
    for (auto [x, y] : {std::pair{i, j}, std::pair{j, i}})
      if (o > best[x]) best[x] = o, partner[x] = y;
  }
  const std::set<std::pair<int, int>> kept(a.pairs.begin(), a.pairs.end());
  int checked = 0;
  for (int i = 0; i < n; ++i) {
    if (best[i] < 0.3) continue;
    ++checked;
    EXPECT_TRUE(kept.count({std::min(i, partner[i]), std::max(i, partner[i])}))
        << im[i] << " and " << im[partner[i]] << " share " << best[i];
  }
  EXPECT_GE(checked, 15);
  for (int i = 0; i < n; ++i) {
    int top = -1;
    for (int j = 0; j < n; ++j)
      if (j != i && (top < 0 || a.matrix[i * n + j] > a.matrix[i * n + top])) top = j;
    EXPECT_EQ(i / 10, top / 10) << im[i] << "'s most similar view is " << im[top] << ", of the other room";
  }
}

}  // namespace
