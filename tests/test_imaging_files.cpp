// The file side of batches: truncation checks, encoding, the atomic no-replace writer, and the
// planner's mirroring and refusals.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "data-synth/chart.h"
#include "imaging/batch.h"
#include "imaging/image_file.h"
#include "imaging/output_file.h"
#include "io/errors.h"
#include "support/run.h"

namespace fs = std::filesystem;
using namespace radmatch;
using namespace radmatch::imaging;

namespace {

std::vector<unsigned char> encoded(const cv::Mat& im, const std::string& ext, std::vector<int> params = {}) {
  std::vector<unsigned char> out;
  EXPECT_TRUE(cv::imencode(ext, im, out, params));
  return out;
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = radmatch::testing::make_temp_dir(); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

}  // namespace

TEST(ImageFile, FormatsByExtension) {
  EXPECT_EQ(image_format_for("a/b.JPG"), ImageFormat::Jpeg);
  EXPECT_EQ(image_format_for("x.jpeg"), ImageFormat::Jpeg);
  EXPECT_EQ(image_format_for("x.Png"), ImageFormat::Png);
  EXPECT_EQ(image_format_for("x.tiff"), ImageFormat::Tiff);
  EXPECT_EQ(image_format_for("x.bmp"), ImageFormat::Bmp);
  EXPECT_FALSE(image_format_for("x.txt").has_value());
  EXPECT_FALSE(image_format_for("jpg").has_value());
}

// A JPEG cut anywhere is reported (decoders would fill it with grey), also when an EXIF-like
// APP1 segment carries an embedded thumbnail with its own end-of-image marker.
TEST(ImageFile, TruncatedJpegIsDetected) {
  const cv::Mat im = synth::render_texture(200, 150, CV_8UC3, 1);
  std::vector<unsigned char> jpeg = encoded(im, ".jpg", {cv::IMWRITE_JPEG_QUALITY, 90});
  const std::vector<unsigned char> thumb = encoded(synth::render_texture(32, 24, CV_8UC3, 2), ".jpg");
  // Insert APP1 {"Exif\0\0" + thumbnail} after SOI.
  std::vector<unsigned char> app1 = {0xFF, 0xE1, 0, 0, 'E', 'x', 'i', 'f', 0, 0};
  app1.insert(app1.end(), thumb.begin(), thumb.end());
  const size_t len = app1.size() - 2;
  app1[2] = static_cast<unsigned char>(len >> 8);
  app1[3] = static_cast<unsigned char>(len & 0xFF);
  jpeg.insert(jpeg.begin() + 2, app1.begin(), app1.end());
  ASSERT_FALSE(cv::imdecode(jpeg, cv::IMREAD_UNCHANGED).empty());
  EXPECT_TRUE(image_data_complete(jpeg));
  EXPECT_NO_THROW(decode_image(jpeg, "x.jpg"));
  for (double cut : {0.01, 0.2, 0.5, 0.9, 0.999}) {
    const std::vector<unsigned char> part(jpeg.begin(), jpeg.begin() + static_cast<long>(cut * jpeg.size()));
    EXPECT_FALSE(image_data_complete(part)) << cut;
    EXPECT_THROW(decode_image(part, "x.jpg"), InputError) << cut;
  }
  std::vector<unsigned char> trailing = jpeg;  // bytes after EOI (some cameras append data)
  trailing.insert(trailing.end(), 100, 0x00);
  EXPECT_TRUE(image_data_complete(trailing));
}

TEST(ImageFile, TruncatedOrGarbagePngIsReported) {
  const std::vector<unsigned char> png = encoded(synth::render_texture(120, 90, CV_8UC3, 3), ".png");
  EXPECT_TRUE(image_data_complete(png));
  const std::vector<unsigned char> part(png.begin(), png.begin() + static_cast<long>(png.size() * 2 / 3));
  EXPECT_FALSE(image_data_complete(part));
  EXPECT_THROW(decode_image(part, "x.png"), InputError);
  const std::vector<unsigned char> garbage(5000, 0x5A);
  EXPECT_THROW(decode_image(garbage, "x.png"), InputError);
  EXPECT_THROW(decode_image({}, "x.png"), InputError);
}

// The size from the headers alone is the decoded image's, for JPEG (also behind an APP1
// segment, grey, progressive), PNG (8 and 16 bit) and, by decoding, TIFF; what decode_image
// refuses (truncated, empty, garbage) stored_image_size refuses too.
TEST(ImageFile, StoredSizeFromTheHeadersIsTheDecodedSize) {
  struct Case {
    int w, h, type;
    std::string ext;
    std::vector<int> params;
  };
  for (const Case& c : {Case{201, 150, CV_8UC3, ".jpg", {}}, Case{64, 333, CV_8UC1, ".jpg", {}},
                        Case{120, 91, CV_8UC3, ".jpg", {cv::IMWRITE_JPEG_PROGRESSIVE, 1}},
                        Case{77, 50, CV_8UC3, ".png", {}}, Case{50, 77, CV_16UC1, ".png", {}},
                        Case{31, 17, CV_8UC3, ".tiff", {}}}) {
    const std::vector<unsigned char> bytes = encoded(synth::render_texture(c.w, c.h, c.type, 5), c.ext, c.params);
    EXPECT_EQ(stored_image_size(bytes, "x" + c.ext), decode_image(bytes, "x" + c.ext).size()) << c.ext;
    EXPECT_EQ(stored_image_size(bytes, "x" + c.ext), cv::Size(c.w, c.h)) << c.ext;
    const std::vector<unsigned char> part(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() / 2));
    if (c.ext != ".tiff") {
      EXPECT_THROW(stored_image_size(part, "x" + c.ext), InputError) << c.ext;
    }
  }
  EXPECT_THROW(stored_image_size({}, "x.png"), InputError);
  EXPECT_THROW(stored_image_size(std::vector<unsigned char>(5000, 0x5A), "x.png"), InputError);
}

TEST(ImageFile, LosslessFormatsKeepDepthAndPixels) {
  for (int type : {CV_8UC1, CV_8UC3, CV_16UC1, CV_16UC3})
    for (ImageFormat f : {ImageFormat::Png, ImageFormat::Tiff}) {
      const cv::Mat im = synth::render_texture(64, 48, type, 7);
      const auto bytes = encode_image(im, f, {}, "x");
      const cv::Mat back = decode_image(bytes, "x");
      ASSERT_EQ(back.type(), type);
      EXPECT_EQ(cv::norm(im, back, cv::NORM_INF), 0.0);
    }
  EXPECT_THROW(encode_image(cv::Mat(8, 8, CV_16UC1, cv::Scalar(1)), ImageFormat::Jpeg, {}, "x.jpg"), InputError);
}

TEST(ImageFile, JpegQualityIsApplied) {
  const cv::Mat im = synth::render_texture(256, 192, CV_8UC3, 4, 0.03);
  EncodeSettings low, high;
  low.jpeg_quality = 50;
  high.jpeg_quality = 98;
  const auto a = encode_image(im, ImageFormat::Jpeg, low, "x.jpg"), b = encode_image(im, ImageFormat::Jpeg, high, "x.jpg");
  EXPECT_LT(a.size() * 2, b.size());
  EXPECT_LT(cv::norm(im, decode_image(b, "x"), cv::NORM_L1), cv::norm(im, decode_image(a, "x"), cv::NORM_L1));
}

TEST_F(TempDir, WriterKeepsExistingFilesUnlessOverwriting) {
  const std::string out = path("o.png");
  const std::vector<unsigned char> first = {1, 2, 3}, second = {4, 5};
  EXPECT_EQ(write_output_atomically(out, first, {}), WriteOutcome::Written);
  EXPECT_EQ(write_output_atomically(out, second, {}), WriteOutcome::Exists);
  EXPECT_EQ(radmatch::testing::read_text(out), std::string("\x01\x02\x03"));
  WriteOptions o;
  o.overwrite = true;
  o.sync = true;
  EXPECT_EQ(write_output_atomically(out, second, o), WriteOutcome::Written);
  EXPECT_EQ(radmatch::testing::read_text(out), std::string("\x04\x05"));
  // Nothing else in the folder: no temporary files left.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.path().filename() != "o.png" ? 1 : 0;
  EXPECT_EQ(files, 0);
  EXPECT_THROW(write_output_atomically(path("missing/o.png"), first, {}), IoError);
}

TEST_F(TempDir, RegistryUnlinksRegisteredTemporaryFiles) {
  TempFileRegistry reg;
  const std::string a = path("a"), b = path("b");
  std::ofstream(a) << "x";
  std::ofstream(b) << "y";
  const int sa = reg.add(a);
  const int sb = reg.add(b);
  ASSERT_GE(sa, 0);
  ASSERT_GE(sb, 0);
  reg.remove(sb);
  reg.unlink_all();
  EXPECT_FALSE(fs::exists(a));
  EXPECT_TRUE(fs::exists(b));
}

// The abort (a second Ctrl-C) leaves no temporary file: a creation under way is waited for
// and then unlinked, and none starts after it. Writers racing the abort from other threads end
// with no temporary file in the folder, whichever side of the abort they fall on.
TEST_F(TempDir, AbortWaitsForCreationsAndRefusesNewOnes) {
  TempFileRegistry reg;
  ASSERT_TRUE(reg.begin_create());
  const std::string a = path(std::string(".a") + kTempMarker + "1");
  const int slot = reg.add(a);
  std::thread aborter([&] { reg.abort_and_unlink_all(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::ofstream(a) << "x";  // created while the abort waits
  reg.end_create();
  aborter.join();
  EXPECT_FALSE(fs::exists(a));
  reg.remove(slot);
  EXPECT_FALSE(reg.begin_create());
  // Writers against an abort: every written file is a finished output, no temporary remains.
  TempFileRegistry race;
  std::vector<std::thread> writers;
  const std::vector<unsigned char> bytes(1000, 7);
  for (int t = 0; t < 4; ++t)
    writers.emplace_back([&, t] {
      WriteOptions o;
      o.temps = &race;
      for (int k = 0; k < 50; ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "w%d_%d.bin", t, k);
        try {
          write_output_atomically(path(name), bytes, o);
        } catch (const IoError&) {
        }
      }
    });
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  race.abort_and_unlink_all();
  for (auto& w : writers) w.join();
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(kTempMarker), std::string::npos) << e.path();
}

TEST_F(TempDir, PlanMirrorsTheTreeAndSkipsHiddenAndNonImages) {
  fs::create_directories(path("in/sub/deeper"));
  fs::create_directories(path("in/.hidden"));
  for (const char* f : {"in/a.jpg", "in/sub/b.png", "in/sub/deeper/c.tif", "in/.hidden/d.jpg", "in/.e.jpg", "in/notes.txt", "top.png"})
    std::ofstream(path(f)) << "x";
  PlanOptions o;
  o.out_dir = path("out");
  BatchPlan flat = plan_batch({path("in")}, o);
  ASSERT_EQ(flat.todo.size(), 1u);
  EXPECT_EQ(flat.todo[0].output, path("out/a.jpg"));
  EXPECT_EQ(flat.ignored, 1);
  o.recursive = true;
  BatchPlan deep = plan_batch({path("in"), path("top.png"), path("nothing.jpg"), path("in/notes.txt")}, o);
  std::vector<std::string> outs;
  for (const auto& item : deep.todo) outs.push_back(item.output);
  EXPECT_EQ(outs, (std::vector<std::string>{path("out/a.jpg"), path("out/sub/b.png"), path("out/sub/deeper/c.tif"),
                                            path("out/top.png")}));
  ASSERT_EQ(deep.failed.size(), 2u);  // the missing file and the non-image named explicitly
  EXPECT_NE(deep.failed[0].message.find("nothing.jpg"), std::string::npos);
  // Existing outputs are kept without overwrite.
  fs::create_directories(path("out"));
  std::ofstream(path("out/a.jpg")) << "old";
  BatchPlan again = plan_batch({path("in")}, o);
  EXPECT_EQ(again.existing.size(), 1u);
  EXPECT_EQ(again.todo.size(), 2u);
  o.overwrite = true;
  EXPECT_EQ(plan_batch({path("in")}, o).todo.size(), 3u);
}

TEST_F(TempDir, PlanRefusesToWriteOverAnInputOrTwiceToOneOutput) {
  fs::create_directories(path("in/sub"));
  std::ofstream(path("in/a.jpg")) << "x";
  std::ofstream(path("in/sub/a.jpg")) << "y";
  PlanOptions o;
  o.out_dir = path("in");
  o.overwrite = true;
  EXPECT_THROW(plan_batch({path("in")}, o), InputError);
  o.out_dir = path("in/sub/..");  // another spelling of the same folder
  EXPECT_THROW(plan_batch({path("in/a.jpg")}, o), InputError);
  fs::create_directories(path("linked"));
  fs::create_hard_link(path("in/a.jpg"), path("linked/a.jpg"));  // a hard link is the same file too
  o.out_dir = path("linked");
  EXPECT_THROW(plan_batch({path("in/a.jpg")}, o), InputError);
  // Two inputs with one output name.
  o.out_dir = path("out");
  EXPECT_THROW(plan_batch({path("in/a.jpg"), path("in/sub/a.jpg")}, o), InputError);
}

TEST_F(TempDir, RecursivePlanSkipsTheOutputFolderInsideTheInput) {
  fs::create_directories(path("in/undistorted"));
  std::ofstream(path("in/a.jpg")) << "x";
  std::ofstream(path("in/undistorted/a.jpg")) << "old output";
  PlanOptions o;
  o.out_dir = path("in/undistorted");
  o.recursive = true;
  const BatchPlan p = plan_batch({path("in")}, o);
  EXPECT_EQ(p.todo.size() + p.existing.size(), 1u);
}
