// The on-disk feature cache: what is stored is read back bit for bit; a changed image, other
// options, a damaged or a foreign file are misses, never wrong features.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "features/feature_cache.h"
#include "io/errors.h"
#include "support/run.h"

namespace radmatch {
namespace {

namespace fs = std::filesystem;

std::vector<Keypoint> some_keypoints(int n) {
  std::vector<Keypoint> k(n);
  for (int i = 0; i < n; ++i) {
    k[i].px = {0.125 + i * 1.5, 1e-7 * i + 3.0};
    k[i].response = 1.0f / (i + 1);
  }
  return k;
}

class FeatureCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::make_temp_dir();
    image_ = dir_ + "/a.png";
    std::ofstream(image_) << "stand-in image bytes";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_, image_;
};

TEST_F(FeatureCacheTest, HarrisRoundTripAndMisses) {
  const FeatureDiskCache cache(dir_ + "/cache");
  HarrisOptions o;
  EXPECT_FALSE(cache.load_harris(image_, o));
  const auto k = some_keypoints(257);
  cache.store_harris(image_, o, k);
  const auto back = cache.load_harris(image_, o);
  ASSERT_TRUE(back);
  ASSERT_EQ(back->size(), k.size());
  for (size_t i = 0; i < k.size(); ++i) {
    EXPECT_EQ((*back)[i].px, k[i].px);
    EXPECT_EQ((*back)[i].response, k[i].response);
  }
  // The same file by another spelling of its path: a hit.
  EXPECT_TRUE(cache.load_harris(dir_ + "/./a.png", o));
  // Other detector options: a miss.
  HarrisOptions other = o;
  other.max_points = o.max_points + 1;
  EXPECT_FALSE(cache.load_harris(image_, other));
  // A missing image: a miss, and storing for it does nothing.
  EXPECT_FALSE(cache.load_harris(dir_ + "/missing.png", o));
  cache.store_harris(dir_ + "/missing.png", o, k);
  // The image rewritten (new size and time): a miss.
  std::ofstream(image_) << "other image bytes, longer than before";
  fs::last_write_time(image_, fs::last_write_time(image_) + std::chrono::seconds(5));
  EXPECT_FALSE(cache.load_harris(image_, o));
}

TEST_F(FeatureCacheTest, SiftRoundTripAndDamagedFilesAreMisses) {
  const std::string cdir = dir_ + "/cache";
  const FeatureDiskCache cache(cdir);
  SiftOptions o;
  SiftFeatures f;
  f.kps = some_keypoints(40);
  f.desc.create(40, 128, CV_32F);
  cv::randu(f.desc, 0.0f, 255.0f);
  cache.store_sift(image_, o, f);
  auto back = cache.load_sift(image_, o);
  ASSERT_TRUE(back);
  ASSERT_EQ(back->kps.size(), 40u);
  EXPECT_EQ(cv::norm(back->desc, f.desc, cv::NORM_INF), 0.0);
  // The matching options (ratio, mutual) do not change the features: still a hit.
  SiftOptions matching = o;
  matching.ratio = 0.6;
  matching.mutual = true;
  EXPECT_TRUE(cache.load_sift(image_, matching));
  SiftOptions fewer = o;
  fewer.max_features = 100;
  EXPECT_FALSE(cache.load_sift(image_, fewer));

  // Truncate every cache file by one byte, then garble one: misses, not errors.
  for (const auto& e : fs::directory_iterator(cdir)) fs::resize_file(e.path(), fs::file_size(e.path()) - 1);
  EXPECT_FALSE(cache.load_sift(image_, o));
  for (const auto& e : fs::directory_iterator(cdir)) std::ofstream(e.path(), std::ios::binary) << "RMFCACH1garbage";
  EXPECT_FALSE(cache.load_sift(image_, o));
  // Stored again: a hit again (the damaged file is replaced).
  cache.store_sift(image_, o, f);
  EXPECT_TRUE(cache.load_sift(image_, o));

  // No features at all is a valid entry too.
  cache.store_sift(image_, fewer, SiftFeatures{});
  back = cache.load_sift(image_, fewer);
  ASSERT_TRUE(back);
  EXPECT_TRUE(back->kps.empty());
  EXPECT_TRUE(back->desc.empty());
}

TEST_F(FeatureCacheTest, UncreatableFolderIsAnIoError) {
  EXPECT_THROW(FeatureDiskCache(image_ + "/sub"), radmatch::IoError);
}

}  // namespace
}  // namespace radmatch
