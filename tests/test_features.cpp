// The image front end of `radmatch pair`: image reading, Harris corners, correlation
// matching, the motion-consensus filter, the simple undistortion.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "data-synth/render.h"
#include "data-synth/synth.h"
#include "features/coarse_motion.h"
#include "features/image_io.h"
#include "features/keypoints.h"
#include "features/motion_consensus.h"
#include "features/ncc_matcher.h"
#include "imaging/image_file.h"
#include "io/errors.h"
#include "support/exif_jpeg.h"
#include "support/run.h"

using namespace radmatch;

namespace {

// A textured grey image: a rendered plane scene (corners at several scales).
cv::Mat textured(int w, int h, uint64_t seed = 3) {
  synth::SceneParams p;
  p.scene = synth::SceneType::Rotation;
  p.width1 = p.width2 = w;
  p.height1 = p.height2 = h;
  p.n = 0;
  p.seed = seed;
  synth::RenderOptions ro;
  ro.supersample = 2;
  const auto r = synth::render_scene(synth::generate(p).truth, ro);
  cv::Mat g;
  cv::cvtColor(r.image1, g, cv::COLOR_BGR2GRAY);
  return g;
}

void write_bytes(const std::string& path, const std::vector<uchar>& b) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

}  // namespace

TEST(ImageIo, ExifOrientationIsReadAndApplied) {
  const std::string dir = radmatch::testing::make_temp_dir();
  cv::Mat img(60, 100, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::rectangle(img, cv::Rect(0, 0, 20, 10), cv::Scalar(255, 255, 255), cv::FILLED);  // mark the top-left
  const auto bytes = radmatch::testing::jpeg_with_orientation(img, 6);
  EXPECT_EQ(exif_orientation(bytes.data(), bytes.size()), 6);
  write_bytes(dir + "/r.jpg", bytes);
  const LoadedImage im = load_image(dir + "/r.jpg");
  EXPECT_EQ(im.exif_orientation, 6);
  // Orientation 6: rotate 90° clockwise to display, so the 100×60 picture stands 60×100 and
  // the marked corner moves to the top right.
  EXPECT_EQ(im.grey.cols, 60);
  EXPECT_EQ(im.grey.rows, 100);
  EXPECT_GT(im.grey.at<uchar>(5, 55), 200);
  EXPECT_LT(im.grey.at<uchar>(5, 5), 100);
  std::vector<uchar> plain;
  cv::imencode(".jpg", img, plain);
  EXPECT_EQ(exif_orientation(plain.data(), plain.size()), 1);
  std::filesystem::remove_all(dir);
}

TEST(ImageIo, ExifFocalLength35mmIsRead) {
  const cv::Mat img(60, 90, CV_8UC3, cv::Scalar(10, 20, 30));
  for (bool big : {true, false}) {
    const auto with = radmatch::testing::jpeg_with_exif(img, 3, 28, big);
    EXPECT_EQ(exif_focal_35mm(with.data(), with.size()), 28.0) << big;
    EXPECT_EQ(exif_orientation(with.data(), with.size()), 3) << big;  // both tags in one segment
    const auto unknown = radmatch::testing::jpeg_with_exif(img, 1, 0, big);  // no sub-IFD
    EXPECT_FALSE(exif_focal_35mm(unknown.data(), unknown.size()));
  }
  std::vector<uchar> plain;
  cv::imencode(".jpg", img, plain);
  EXPECT_FALSE(exif_focal_35mm(plain.data(), plain.size()));
  // A sub-IFD pointer past the segment's end is no focal length, and no crash.
  auto bad = radmatch::testing::jpeg_with_exif(img, 0, 28);
  const size_t tiff = 2 + 10;  // after SOI, the APP1 marker, its length and "Exif\0\0"
  bad[tiff + 8 + 2 + 8 + 3] = 0xF0;  // IFD0's entry 0 (the pointer): its LONG value's low byte
  EXPECT_FALSE(exif_focal_35mm(bad.data(), bad.size()));
  const std::string dir = radmatch::testing::make_temp_dir();
  const auto with = radmatch::testing::jpeg_with_exif(img, 0, 50);
  write_bytes(dir + "/f.jpg", with);
  EXPECT_EQ(load_image(dir + "/f.jpg").focal_35mm, 50.0);
  std::filesystem::remove_all(dir);
}

TEST(ImageIo, FocalFrom35mmEquivalentKeepsTheDiagonalFieldOfView) {
  // A 3:2 frame is the 36 × 24 mm frame scaled: f_px / width = f_35 / 36 mm.
  EXPECT_NEAR(focal_px_from_35mm(36.0, 6000, 4000), 6000.0, 1e-9);
  EXPECT_NEAR(focal_px_from_35mm(24.0, 3000, 2000), 2000.0, 1e-9);
  // 4:3 (a phone): the diagonal decides, 26 mm on 4032 × 3024 is about 3026 px.
  const double f = focal_px_from_35mm(26.0, 4032, 3024);
  EXPECT_NEAR(f, 26.0 * 5040.0 / std::hypot(36.0, 24.0), 1e-9);
  EXPECT_NEAR(focal_px_from_35mm(26.0, 3024, 4032), f, 1e-9);  // portrait, the same lens
}

TEST(ImageIo, TruncatedJpegAndSixteenBit) {
  const std::string dir = radmatch::testing::make_temp_dir();
  const cv::Mat g = textured(160, 120);
  std::vector<uchar> jpg;
  cv::imencode(".jpg", g, jpg);
  EXPECT_TRUE(imaging::image_data_complete(std::span<const uchar>(jpg.data(), jpg.size())));
  EXPECT_FALSE(imaging::image_data_complete(std::span<const uchar>(jpg.data(), jpg.size() / 2)));
  EXPECT_FALSE(imaging::image_data_complete(std::span<const uchar>(jpg.data(), jpg.size() - 2)));  // just the end marker missing
  std::vector<uchar> trailer = jpg;
  trailer.insert(trailer.end(), 10000, 0x55);  // data after the end marker is allowed
  EXPECT_TRUE(imaging::image_data_complete(std::span<const uchar>(trailer.data(), trailer.size())));
  const auto with_exif = radmatch::testing::jpeg_with_orientation(cv::Mat(g), 3);
  EXPECT_TRUE(imaging::image_data_complete(std::span<const uchar>(with_exif.data(), with_exif.size())));
  EXPECT_FALSE(imaging::image_data_complete(std::span<const uchar>(with_exif.data(), with_exif.size() - 100)));
  write_bytes(dir + "/cut.jpg", std::vector<uchar>(jpg.begin(), jpg.begin() + jpg.size() / 2));
  EXPECT_THROW(load_image(dir + "/cut.jpg"), InputError);
  EXPECT_THROW(load_image(dir + "/missing.png"), InputError);
  // The pair loader shares undistort's checks: a PNG cut short is refused too (OpenCV would
  // decode part of it).
  std::vector<uchar> png;
  cv::imencode(".png", g, png);
  write_bytes(dir + "/cut.png", std::vector<uchar>(png.begin(), png.begin() + png.size() - 30));
  try {
    load_image(dir + "/cut.png");
    ADD_FAILURE() << "a truncated PNG was loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.png: truncated PNG"), std::string::npos) << e.what();
  }
  // 16 bit with a 12-bit range: stretched to the full 8-bit range, not left nearly black.
  cv::Mat g16;
  g.convertTo(g16, CV_16U, 4095.0 / 255.0);
  cv::imwrite(dir + "/deep.png", g16);
  const LoadedImage im = load_image(dir + "/deep.png");
  EXPECT_EQ(im.source_depth_bits, 16);
  double lo = 0, hi = 0;
  cv::minMaxLoc(im.grey, &lo, &hi);
  EXPECT_GT(hi, 240);
  std::filesystem::remove_all(dir);
}

TEST(Harris, SpreadCappedAndNoneOnUniform) {
  const cv::Mat g = textured(400, 300);
  HarrisOptions o;
  o.max_points = 300;
  const auto k = detect_harris(g, o);
  ASSERT_GT(k.size(), 200u);
  EXPECT_LE(k.size(), 300u);
  int quadrant[4] = {0, 0, 0, 0};
  for (const auto& p : k) quadrant[(p.px.x() > 200) + 2 * (p.px.y() > 150)]++;
  for (int q : quadrant) EXPECT_GT(q, static_cast<int>(k.size()) / 8);  // spread, not clustered
  EXPECT_TRUE(detect_harris(cv::Mat(300, 400, CV_8UC1, cv::Scalar(128)), o).empty());
}

TEST(Ncc, FindsAShiftToSubPixelAccuracyInsideTheWindowOnly) {
  const cv::Mat g1 = textured(400, 300);
  const double sx = 7.3, sy = -4.6;
  cv::Mat g2;
  const cv::Mat T = (cv::Mat_<double>(2, 3) << 1, 0, sx, 0, 1, sy);
  cv::warpAffine(g1, g2, T, g1.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  const auto k1 = detect_harris(g1), k2 = detect_harris(g2);
  NccOptions o;
  const auto m = match_ncc(g1, k1, g2, k2, o);
  ASSERT_GT(m.size(), 100u);
  int good = 0;
  double err = 0;
  for (const auto& q : m) {
    const Eigen::Vector2d d = k2[q.i2].px + Eigen::Vector2d(q.dx2, q.dy2) - k1[q.i1].px - Eigen::Vector2d(sx, sy);
    if (d.norm() < 1.0) {
      ++good;
      err += d.norm();
    }
  }
  EXPECT_GT(good, 0.9 * m.size());
  // Sub-pixel: the Lucas–Kanade alignment gives 0.06 px here, a parabola through the
  // scores at ±1 px (pulled towards whole pixels) 0.14 px.
  EXPECT_LT(err / good, 0.1);
  // A window narrower than twice the shift cannot see the right partner.
  o.window_width = o.window_height = 10;
  int good_small = 0;
  for (const auto& q : match_ncc(g1, k1, g2, k2, o))
    good_small += (k2[q.i2].px - k1[q.i1].px - Eigen::Vector2d(sx, sy)).norm() < 1.5;
  EXPECT_EQ(good_small, 0);
}

// Two crops of one larger textured image, 150 px apart across and 40 px down, rotated by 6°:
// beyond the default ±50 px window. The coarse level finds the motion, and the full-resolution
// windows centred where it predicts find the matches the plain search cannot.
TEST(CoarseToFine, FindsMotionsBeyondTheWindow) {
  const cv::Mat big = textured(720, 480, 5);
  const double sx = 150.0, sy = 40.0, angle = 6.0;
  const cv::Mat g1 = big(cv::Rect(0, 0, 480, 360)).clone();
  // Image-2 pixel y maps to big's pixel R(y − c) + c + (sx, sy): image-1 point x appears at
  // y = Rᵀ(x − s − c) + c.
  const cv::Point2f c(239.5f, 179.5f);
  cv::Mat A = cv::getRotationMatrix2D(c, -angle, 1.0);  // maps image-2 pixels to big's, before the shift
  A.at<double>(0, 2) += sx;
  A.at<double>(1, 2) += sy;
  cv::Mat g2;
  cv::warpAffine(big, g2, A, cv::Size(480, 360), cv::INTER_CUBIC | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
  cv::Mat Ainv;
  cv::invertAffineTransform(A, Ainv);
  auto truth = [&](const Eigen::Vector2d& x) {  // image 1 (= big) → image 2
    return Eigen::Vector2d(Ainv.at<double>(0, 0) * x.x() + Ainv.at<double>(0, 1) * x.y() + Ainv.at<double>(0, 2),
                           Ainv.at<double>(1, 0) * x.x() + Ainv.at<double>(1, 1) * x.y() + Ainv.at<double>(1, 2));
  };
  const CoarseMotion m = estimate_coarse_motion(prepare_coarse(g1), prepare_coarse(g2));
  ASSERT_TRUE(m.found) << m.matches << " coarse matches, " << m.anchors << " anchors";
  // getRotationMatrix2D's −6° maps image 2 into big: image 1's content turns 6° counter-
  // clockwise on screen into image 2, which is −6° from x towards y.
  EXPECT_NEAR(m.rotation_deg, -angle, 1.5);
  EXPECT_NEAR(m.scale, 1.0, 0.03);
  const Eigen::Vector2d centre(239.5, 179.5);
  EXPECT_LT((centre + Eigen::Vector2d(m.shift_x, m.shift_y) - truth(centre)).norm(), 8.0);
  const auto k1 = detect_harris(g1), k2 = detect_harris(g2);
  auto correct = [&](const NccOptions& o) {
    int good = 0;
    for (const auto& q : match_ncc(g1, k1, g2, k2, o))
      good += (k2[q.i2].px + Eigen::Vector2d(q.dx2, q.dy2) - truth(k1[q.i1].px)).norm() < 1.5;
    return good;
  };
  NccOptions plain, guided;
  guided.motion = m.field;
  EXPECT_LT(correct(plain), 5);
  EXPECT_GT(correct(guided), 100);
}

// Image 2 is image 1 turned by 14° and scaled by 0.85 about its centre, then shifted: beyond
// what unwarped 11×11 patches compare well. The coarse similarity's patch warp turns and scales
// image 2's patches to match, and the sub-pixel alignment follows the warped grid.
// The matches within 1.5 px of the true position in image 2 (sub-pixel corrections applied),
// and their mean error.
template <class Truth>
int count_correct(const std::vector<PutativeMatch>& matches, const std::vector<Keypoint>& k1,
                  const std::vector<Keypoint>& k2, const Truth& truth, double* mean_err) {
  int good = 0;
  double err = 0.0;
  for (const auto& q : matches) {
    const double e = (k2[q.i2].px + Eigen::Vector2d(q.dx2, q.dy2) - truth(k1[q.i1].px)).norm();
    if (e < 1.5) {
      ++good;
      err += e;
    }
  }
  *mean_err = good ? err / good : 0.0;
  return good;
}

TEST(CoarseToFine, TurnedAndScaledPatchesFollowARotationAndScaleChange) {
  const cv::Mat g1 = textured(480, 360, 7);
  const double angle = 14.0, scale = 0.85;
  cv::Mat A = cv::getRotationMatrix2D(cv::Point2f(239.5f, 179.5f), angle, scale);  // image 1 → image 2
  A.at<double>(0, 2) += 12.0;
  A.at<double>(1, 2) -= 7.0;
  cv::Mat g2;
  cv::warpAffine(g1, g2, A, g1.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  auto truth = [&](const Eigen::Vector2d& x) {
    return Eigen::Vector2d(A.at<double>(0, 0) * x.x() + A.at<double>(0, 1) * x.y() + A.at<double>(0, 2),
                           A.at<double>(1, 0) * x.x() + A.at<double>(1, 1) * x.y() + A.at<double>(1, 2));
  };
  const CoarseMotion m = estimate_coarse_motion(prepare_coarse(g1), prepare_coarse(g2));
  ASSERT_TRUE(m.found) << m.matches << " coarse matches, " << m.anchors << " anchors";
  EXPECT_NEAR(m.rotation_deg, -angle, 1.5);  // getRotationMatrix2D's positive angle is counter-clockwise on screen
  EXPECT_NEAR(m.scale, scale, 0.03);
  const Eigen::Matrix2d W = m.patch_warp();
  ASSERT_FALSE(W.isIdentity(0.0));
  const auto k1 = detect_harris(g1), k2 = detect_harris(g2);
  NccOptions o;
  o.motion = m.field;
  const NccPatches p1 = prepare_ncc(g1, k1, o.patch_radius), p2 = prepare_ncc(g2, k2, o.patch_radius);
  auto correct = [&](const NccPatches& q2, double* mean_err) {
    return count_correct(match_ncc_prepared(p1, k1, q2, k2, o), k1, k2, truth, mean_err);
  };
  double err_plain = 0.0, err_warped = 0.0;
  const int plain = correct(p2, &err_plain), warped = correct(warp_ncc_patches(p2, k2, W), &err_warped);
  // More matches (389 against 318 here), and above all sub-pixel ones: the alignment of an
  // unwarped patch against a turned and scaled neighbourhood has no exact solution (0.58 px
  // mean error here), on the warped grid it has (0.05 px).
  EXPECT_GT(warped, plain + plain / 10);
  EXPECT_LT(err_warped, 0.1);
  EXPECT_GT(err_plain, 3.0 * err_warped);
}

// Guided matching under a homography that turns, scales and foreshortens (a viewpoint change):
// image 1's windows resampled each by the inverse of the homography's local affine map
// (warp_ncc_templates) compare with image 2's unwarped windows, and align to sub-pixel.
TEST(GuidedNcc, TemplatesWarpedByTheLocalAffineMapFollowAViewpointChange) {
  const cv::Mat g1 = textured(480, 360, 11);
  // A viewpoint change (turned, scaled by about 0.85, foreshortened), then a zoom out to about
  // half with the same kind of change, where the templates stretch image 1's grid by two and
  // are sampled from it blurred against aliasing.
  Eigen::Matrix3d views[2];
  views[0] << 0.80, 0.22, 30.0, -0.12, 0.86, 40.0, 3e-4, 2e-4, 1.0;
  views[1] << 0.45, 0.12, 100.0, -0.07, 0.48, 80.0, 2e-4, 1e-4, 1.0;
  for (const Eigen::Matrix3d& H : views) {
    cv::Mat Hcv(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = H(r, c);
    cv::Mat g2;
    cv::warpPerspective(g1, g2, Hcv, g1.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
    const std::function<Eigen::Vector2d(const Eigen::Vector2d&)> truth = [&](const Eigen::Vector2d& x) {
      const Eigen::Vector3d y = H * Eigen::Vector3d(x.x(), x.y(), 1.0);
      return Eigen::Vector2d(y.x() / y.z(), y.y() / y.z());
    };
    const auto k1 = detect_harris(g1), k2 = detect_harris(g2);
    NccOptions o;
    const NccPatches p1 = prepare_ncc(g1, k1, o.patch_radius), p2 = prepare_ncc(g2, k2, o.patch_radius);
    std::vector<Eigen::Matrix2d> warps;
    for (const Keypoint& k : k1) {
      Eigen::Matrix2d A;
      for (int axis = 0; axis < 2; ++axis)
        A.col(axis) = 0.5 * (truth(k.px + Eigen::Vector2d::Unit(axis)) - truth(k.px - Eigen::Vector2d::Unit(axis)));
      warps.push_back(A.inverse());
    }
    auto admissible = [&](const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
      return (x2 - truth(x1)).norm() < 2.0;
    };
    auto correct = [&](const NccPatches& t1, double* mean_err) {
      return count_correct(match_ncc_guided(t1, k1, p2, k2, o, truth, admissible), k1, k2, truth, mean_err);
    };
    double err_plain = 0.0, err_warped = 0.0;
    const int plain = correct(p1, &err_plain), warped = correct(warp_ncc_templates(p1, k1, warps), &err_warped);
    // Here 205 matches at 0.63 px mean error unwarped, 248 at 0.07 px warped; at half size 22
    // at 0.85 px against 75 at 0.12 px (65 without the anti-aliasing blur).
    EXPECT_GT(warped, plain + plain / 10);
    EXPECT_LT(err_warped, 0.2);
    EXPECT_GT(err_plain, 3.0 * err_warped);
  }
}

TEST(MotionConsensus, KeepsCoherentMotionDropsRandomMatches) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 400.0);
  std::vector<Keypoint> k1, k2;
  std::vector<PutativeMatch> m;
  for (int i = 0; i < 600; ++i) {
    const Eigen::Vector2d p(u(rng), 0.75 * u(rng));
    const bool inlier = i % 3 != 0;
    k1.push_back({p, 1.0f});
    k2.push_back({inlier ? Eigen::Vector2d(p + Eigen::Vector2d(12, 3) + 0.002 * p) : Eigen::Vector2d(u(rng), 0.75 * u(rng)), 1.0f});
    m.push_back({i, i, 0.9f});
  }
  const auto kept = filter_by_motion_consensus(m, k1, k2, 400, 300);
  int in = 0;
  for (const auto& q : kept) in += q.i1 % 3 != 0;
  EXPECT_GE(in, 380);                                   // of 400
  EXPECT_LE(static_cast<int>(kept.size()) - in, 10);    // of 200 random ones
}
