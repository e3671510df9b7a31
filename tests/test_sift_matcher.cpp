// The SIFT matcher's putative matches: ratio test, and one match per feature of image 2.
#include <gtest/gtest.h>

#include <set>

#include <opencv2/core.hpp>

#include "features/sift_matcher.h"

using namespace radmatch;

// Image 1 holds many copies of one descriptor, image 2 one copy and a far decoy: every copy
// passes the ratio test onto the same feature of image 2 — a fan onto one point, which any F
// with its epipole there explains. Only the best of them is kept.
TEST(SiftMatcher, OneMatchPerFeatureOfImage2) {
  SiftFeatures a, b;
  cv::Mat base(1, 128, CV_32F);
  cv::randu(base, 0.0f, 1.0f);
  a.desc = cv::Mat(10, 128, CV_32F);
  for (int i = 0; i < 10; ++i) {
    cv::Mat row = base.clone();
    row.at<float>(0, i) += 0.01f * (i + 1);  // copy i is i-th closest
    row.copyTo(a.desc.row(i));
    a.kps.push_back(Keypoint{});
  }
  b.desc = cv::Mat(2, 128, CV_32F);
  base.copyTo(b.desc.row(0));
  cv::Mat far(1, 128, CV_32F);
  cv::randu(far, 5.0f, 6.0f);
  far.copyTo(b.desc.row(1));
  b.kps.resize(2);
  const auto m = match_sift_features(a, b, SiftOptions{});
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].i2, 0);
  EXPECT_EQ(m[0].i1, 0);  // the closest copy
  // Distinct features of image 2 keep their own matches.
  SiftFeatures c = b;
  c.desc = cv::Mat(3, 128, CV_32F);
  a.desc.row(3).copyTo(c.desc.row(0));
  a.desc.row(7).copyTo(c.desc.row(1));
  far.copyTo(c.desc.row(2));
  c.kps.resize(3);
  std::set<int> seen;
  for (const auto& p : match_sift_features(a, c, SiftOptions{})) EXPECT_TRUE(seen.insert(p.i2).second);
}
