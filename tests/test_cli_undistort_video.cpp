// `radmatch undistort VIDEO`: a video in, its frames out as images (the selected frames, named
// by their frame numbers, warped exactly as image inputs are), λ given or calibrated over the
// clip, and the refused mixtures.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "data-synth/sequence.h"
#include "support/images.h"
#include "support/run.h"

namespace fs = std::filesystem;
using namespace radmatch;
using namespace radmatch::testing;

namespace {

// The frames as OpenCV's videoio decodes them (the pixels radmatch sees).
std::vector<cv::Mat> decoded_frames(const std::string& video) {
  cv::VideoCapture cap(video, cv::CAP_ANY);
  std::vector<cv::Mat> frames;
  cv::Mat f;
  while (cap.read(f)) frames.push_back(f.clone());
  return frames;
}

TEST(CliUndistortVideo, WarpsTheSelectedFramesAsImagesNamedByFrameNumber) {
  const std::string dir = make_temp_dir();
  cv::theRNG().state = 7;
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 7; ++k) frames.push_back(write_noise_image("", "", 1.5));
  const std::string video = dir + "/clip.avi";
  write_mjpeg_video(video, frames, 10);
  const std::vector<cv::Mat> decoded = decoded_frames(video);
  ASSERT_EQ(decoded.size(), frames.size());

  const std::string out = dir + "/out";
  const auto r = run_radmatch("undistort " + shell_quote(video) + " --lambda -0.2 --every 2 --frames 1:5 --out " +
                              shell_quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(files_under(out), (std::vector<std::string>{"clip_000001.png", "clip_000003.png", "clip_000005.png",
                                                        "radmatch-undistort.json"}));
  for (int k : {1, 3, 5}) {
    char name[32];
    std::snprintf(name, sizeof name, "/clip_%06d.png", k);
    const cv::Mat got = cv::imread(out + name, cv::IMREAD_UNCHANGED);
    const cv::Mat want = expected_warp(decoded[k], -0.2, imaging::WarpDirection::Undistort);
    ASSERT_EQ(got.size(), want.size());
    EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0.0) << "frame " << k;
  }
  const auto j = nlohmann::json::parse(read_text(out + "/radmatch-undistort.json"));
  EXPECT_EQ(j["done"], 3);
  EXPECT_EQ(j["video"]["frames_read"], 3);
  EXPECT_EQ(j["video"]["every"], 2);
  EXPECT_EQ(j["video"]["to"], 5);

  // Again without --overwrite: kept, not rewritten.
  const auto again = run_radmatch("undistort " + shell_quote(video) + " --lambda -0.2 --every 2 --frames 1:5 --out " +
                                  shell_quote(out));
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("3 skipped"), std::string::npos) << again.out;
}

TEST(CliUndistortVideo, RefusesAVideoWithOtherInputsAndFrameOptionsWithoutAVideo) {
  const std::string dir = make_temp_dir();
  const std::string video = dir + "/clip.avi";
  write_mjpeg_video(video, {write_noise_image("", "", 1.5), write_noise_image("", "", 1.5)}, 10);
  const std::string image = dir + "/a.png";
  write_image(image, write_noise_image("", "", 1.5));
  const std::string out = shell_quote(dir + "/out");
  auto r = run_radmatch("undistort " + shell_quote(video) + " " + shell_quote(image) + " --lambda -0.2 --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("clip.avi"), std::string::npos) << r.err;
  r = run_radmatch("undistort " + shell_quote(image) + " --lambda -0.2 --every 2 --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--every"), std::string::npos) << r.err;
  r = run_radmatch("undistort " + shell_quote(dir + "/missing.mp4") + " --lambda -0.2 --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.mp4"), std::string::npos) << r.err;
  r = run_radmatch("undistort " + shell_quote(video) + " --lambda -0.2 --frames 5:2 --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--frames"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/out/clip_000000.png"));
}

// --estimate on a video: calibrate over the clip (a turning camera, Motion-JPEG compressed), then
// every frame undistorted with that λ.
TEST(CliUndistortVideo, EstimatesLambdaByCalibratingTheClip) {
  synth::SequenceParams p;
  p.motion = synth::SequenceMotion::Turn;
  p.frames = 8;
  p.turn_deg = 1.5;
  const std::string dir = make_temp_dir();
  const std::string video = dir + "/turn.avi";
  write_mjpeg_video(video, synth::render_sequence(p).frames, 6);  // 6 fps: calibrate keeps every frame
  const std::string out = dir + "/out";
  const auto r = run_radmatch("undistort " + shell_quote(video) + " --estimate --out " + shell_quote(out) +
                              " --export-opencv " + shell_quote(dir + "/cam.yml"));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto j = nlohmann::json::parse(read_text(out + "/radmatch-undistort.json"));
  const auto& cal = j["distortion"]["calibrated"];
  EXPECT_EQ(cal["views"], p.frames);
  EXPECT_NEAR(cal["lambda"].get<double>(), p.lambda, std::max(0.01, 3 * cal["lambda_sigma"].get<double>()));
  EXPECT_EQ(j["done"], p.frames);
  cv::FileStorage fs(dir + "/cam.yml", cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<int>(fs["image_width"]), p.width);
  EXPECT_NEAR(static_cast<double>(fs["division_lambda"]), cal["lambda"].get<double>(), 1e-9);
}

}  // namespace
