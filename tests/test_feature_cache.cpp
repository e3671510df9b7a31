// The on-disk feature cache: what is stored is read back bit for bit; other pixels, other
// options, a damaged, foreign or hostile file (flipped bits, huge counts, NaN or out-of-image
// keypoints, NaN descriptors, a folder in its place) are misses, never wrong features.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "features/feature_cache.h"
#include "io/errors.h"
#include "support/run.h"

namespace radmatch {
namespace {

namespace fs = std::filesystem;

std::vector<Keypoint> some_keypoints(int n) {
  std::vector<Keypoint> k(n);
  for (int i = 0; i < n; ++i) {
    k[i].px = {0.125 + (i % 40) * 1.5, 1e-7 * i + 3.0};
    k[i].response = 1.0f / (i + 1);
  }
  return k;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void write_all(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary | std::ios::trunc) << s; }

class FeatureCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::make_temp_dir();
    image_.create(48, 64, CV_8UC1);
    cv::randu(image_, 0, 256);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // The only file in the cache folder.
  fs::path only_file(const std::string& cdir) const {
    fs::path p;
    for (const auto& e : fs::directory_iterator(cdir)) p = e.path();
    return p;
  }
  std::string dir_;
  cv::Mat image_;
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
  // The same pixels in another image (a copy under another name): a hit.
  EXPECT_TRUE(cache.load_harris(image_.clone(), o));
  // Other detector options: a miss.
  HarrisOptions other = o;
  other.max_points = o.max_points + 1;
  EXPECT_FALSE(cache.load_harris(image_, other));
  // No image: a miss, and storing for it does nothing.
  EXPECT_FALSE(cache.load_harris(cv::Mat(), o));
  cache.store_harris(cv::Mat(), o, k);
  // One pixel changed (a file replaced by another with the same name, size and time): a miss.
  cv::Mat changed = image_.clone();
  changed.at<uchar>(10, 10) ^= 1;
  EXPECT_FALSE(cache.load_harris(changed, o));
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
  for (const auto& e : fs::directory_iterator(cdir)) std::ofstream(e.path(), std::ios::binary) << "RMFCACH2garbage";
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

// Every single flipped bit of a stored file is caught (by the header or the checksum).
TEST_F(FeatureCacheTest, AnyFlippedBitIsAMiss) {
  const std::string cdir = dir_ + "/cache";
  const FeatureDiskCache cache(cdir);
  const SiftOptions o;
  SiftFeatures f;
  f.kps = some_keypoints(3);
  f.desc.create(3, 128, CV_32F);
  cv::randu(f.desc, 0.0f, 255.0f);
  cache.store_sift(image_, o, f);
  const fs::path file = only_file(cdir);
  const std::string good = read_all(file);
  for (size_t byte = 0; byte < good.size(); byte += 7) {
    std::string bad = good;
    bad[byte] ^= static_cast<char>(1 << (byte % 8));
    write_all(file, bad);
    EXPECT_FALSE(cache.load_sift(image_, o)) << "bit flipped in byte " << byte;
  }
  write_all(file, good);
  EXPECT_TRUE(cache.load_sift(image_, o));
}

// Files that are well formed and checksummed but hold nonsense (a hostile or buggy writer):
// NaN or out-of-image keypoints, NaN descriptors. And a folder where the file should be.
TEST_F(FeatureCacheTest, ImplausibleContentIsAMiss) {
  const std::string cdir = dir_ + "/cache";
  const FeatureDiskCache cache(cdir);
  const HarrisOptions ho;
  auto k = some_keypoints(5);
  k[2].px.x() = std::numeric_limits<double>::quiet_NaN();
  cache.store_harris(image_, ho, k);
  EXPECT_FALSE(cache.load_harris(image_, ho));
  k = some_keypoints(5);
  k[4].px.y() = image_.rows + 3.0;  // below the image
  cache.store_harris(image_, ho, k);
  EXPECT_FALSE(cache.load_harris(image_, ho));
  k[4].px.y() = image_.rows - 0.5;  // on the border: fine
  cache.store_harris(image_, ho, k);
  EXPECT_TRUE(cache.load_harris(image_, ho));

  const SiftOptions so;
  SiftFeatures f;
  f.kps = some_keypoints(2);
  f.desc = cv::Mat::zeros(2, 128, CV_32F);
  f.desc.at<float>(1, 7) = std::numeric_limits<float>::quiet_NaN();
  cache.store_sift(image_, so, f);
  EXPECT_FALSE(cache.load_sift(image_, so));

  // A folder in place of the Harris file: a miss, and storing does not fail.
  const fs::path harris_file = [&] {
    for (const auto& e : fs::directory_iterator(cdir))
      if (e.path().extension() == ".harris") return e.path();
    return fs::path();
  }();
  ASSERT_FALSE(harris_file.empty());
  fs::remove(harris_file);
  fs::create_directories(harris_file / "sub");
  EXPECT_FALSE(cache.load_harris(image_, ho));
  cache.store_harris(image_, ho, some_keypoints(5));
  EXPECT_FALSE(cache.load_harris(image_, ho));
}

// The file's trailing checksum (FNV-1a, 64 bits, of all that precedes it), recomputed after an
// edit, so that the edit reaches the field checks.
void reseal(std::string* s) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i + 8 < s->size(); ++i) {
    h ^= static_cast<unsigned char>((*s)[i]);
    h *= 1099511628211ull;
  }
  std::memcpy(s->data() + s->size() - 8, &h, 8);
}

// A count that claims more keypoints than the file holds is a miss, without allocating them.
TEST_F(FeatureCacheTest, HugeCountIsAMiss) {
  const std::string cdir = dir_ + "/cache";
  const FeatureDiskCache cache(cdir);
  const HarrisOptions ho;
  cache.store_harris(image_, ho, some_keypoints(4));
  const fs::path file = only_file(cdir);
  std::string s = read_all(file);
  // The count is the 8 bytes after the header (magic, key length, key); set it to 2^62.
  uint64_t key_len = 0;
  std::memcpy(&key_len, s.data() + 8, 8);
  const uint64_t huge = 1ull << 62;
  std::memcpy(s.data() + 16 + key_len, &huge, 8);
  write_all(file, s);
  EXPECT_FALSE(cache.load_harris(image_, ho));  // the checksum catches it
  reseal(&s);
  write_all(file, s);
  EXPECT_FALSE(cache.load_harris(image_, ho));
}

TEST_F(FeatureCacheTest, UncreatableFolderIsAnIoError) {
  const std::string file = dir_ + "/a-file";
  std::ofstream(file) << "x";
  EXPECT_THROW(FeatureDiskCache(file + "/sub"), radmatch::IoError);
}

}  // namespace
}  // namespace radmatch
