// One camera or two by the photos' EXIF (imaging/exif.h: Make, Model, BodySerialNumber): read
// from the JPEG, and `pair` treating two serials as a rig (each centre its own nuisance in λ's σ,
// the report's rig record with source "exif") and one serial as one camera, unless the user said
// --rig or --same-camera.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "imaging/exif.h"
#include "support/exif_jpeg.h"
#include "support/images.h"
#include "support/run.h"

namespace fs = std::filesystem;
using namespace radmatch;
using namespace radmatch::testing;

namespace {

ExifCamera camera_of(const std::vector<uchar>& jpeg) {
  const auto c = exif_camera(jpeg.data(), jpeg.size());
  return c.value_or(ExifCamera{"?", "?", "?"});
}

void write_bytes(const std::string& path, const std::vector<uchar>& bytes) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

}  // namespace

TEST(ExifCameras, MakeModelAndSerialAreRead) {
  const cv::Mat img(48, 64, CV_8UC3, cv::Scalar(90, 120, 150));
  const ExifCamera a = camera_of(jpeg_with_camera(img, "DJI", "FC3170", "1581F4XFA2"));  // "DJI" fits inline
  EXPECT_EQ(a.make, "DJI");
  EXPECT_EQ(a.model, "FC3170");
  EXPECT_EQ(a.serial, "1581F4XFA2");
  EXPECT_EQ(a.name(), "DJI FC3170 #1581F4XFA2");
  const ExifCamera b = camera_of(jpeg_with_camera(img, "Canon", "", ""));
  EXPECT_EQ(b.make, "Canon");
  EXPECT_TRUE(b.model.empty() && b.serial.empty());
  // No camera tags (only an orientation), or no EXIF at all: none.
  const std::vector<uchar> oriented = jpeg_with_orientation(img, 6);
  EXPECT_FALSE(exif_camera(oriented.data(), oriented.size()));
  std::vector<uchar> plain;
  cv::imencode(".jpg", img, plain);
  EXPECT_FALSE(exif_camera(plain.data(), plain.size()));
}

TEST(ExifCameras, TwoCamerasByTheirSerialOrModel) {
  const ExifCamera left{"Acme", "Stereo", "L-001"}, right{"Acme", "Stereo", "R-002"}, again{"Acme", "Stereo", "L-001"};
  const ExifCamera phone{"Apple", "iPhone 13", ""}, other_phone{"Google", "Pixel 7", ""}, same_phone{"Apple", "iPhone 13", ""};
  EXPECT_EQ(exif_two_cameras(left, right), std::optional<bool>(true));
  EXPECT_EQ(exif_two_cameras(left, again), std::optional<bool>(false));
  EXPECT_EQ(exif_two_cameras(phone, other_phone), std::optional<bool>(true));
  EXPECT_EQ(exif_two_cameras(phone, same_phone), std::nullopt);  // no serials: cannot tell
  EXPECT_EQ(exif_two_cameras(left, phone), std::optional<bool>(true));
}

TEST(ExifCameras, PairTreatsTwoSerialsAsARigUnlessTold) {
  const std::string dir = make_temp_dir();
  render_scene_pair(synth::SceneType::General, 5, dir + "/a.png", dir + "/b.png");
  const cv::Mat a = cv::imread(dir + "/a.png"), b = cv::imread(dir + "/b.png");
  write_bytes(dir + "/left.jpg", jpeg_with_camera(a, "Acme", "Stereo", "L-001"));
  write_bytes(dir + "/right.jpg", jpeg_with_camera(b, "Acme", "Stereo", "R-002"));
  write_bytes(dir + "/same.jpg", jpeg_with_camera(b, "Acme", "Stereo", "L-001"));
  const std::string base = "pair '" + dir + "/left.jpg' ";

  RunResult r = run_radmatch(base + "'" + dir + "/right.jpg' --seed 1 --json '" + dir + "/rig.json'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("two cameras by EXIF: Acme Stereo #L-001 and Acme Stereo #R-002"), std::string::npos) << r.out;
  auto j = nlohmann::json::parse(read_text(dir + "/rig.json"));
  EXPECT_EQ(j.at("rig").at("source"), "exif");
  EXPECT_EQ(j.at("cameras").at("count"), 2);

  r = run_radmatch(base + "'" + dir + "/same.jpg' --seed 1 --json '" + dir + "/one.json'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(read_text(dir + "/one.json"));
  EXPECT_FALSE(j.contains("rig"));
  EXPECT_EQ(j.at("cameras").at("count"), 1);

  // The user's word wins: --same-camera on two serials, no EXIF decision and no rig.
  r = run_radmatch(base + "'" + dir + "/right.jpg' --seed 1 --same-camera --json '" + dir + "/told.json'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(read_text(dir + "/told.json"));
  EXPECT_FALSE(j.contains("rig"));
  EXPECT_FALSE(j.contains("cameras"));
  r = run_radmatch(base + "'" + dir + "/same.jpg' --seed 1 --rig --json '" + dir + "/rig2.json'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(read_text(dir + "/rig2.json"));
  EXPECT_EQ(j.at("rig").at("source"), "option");
  fs::remove_all(dir);
}
