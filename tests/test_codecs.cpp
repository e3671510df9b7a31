// radmatch's own JPEG and PNG decoders give exactly the pixels OpenCV's imdecode gives (the
// same libjpeg/libpng with the same settings, the same EXIF rotation), and whatever they do
// not handle goes through the codec module with imdecode's own result.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>
#include <string>

#include "imaging/codecs.h"
#include "support/exif_jpeg.h"

namespace radmatch::imaging {
namespace {

constexpr int kOriented = cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR;

cv::Mat pattern(int rows, int cols, int type) {
  cv::Mat m(rows, cols, type);
  cv::randu(m, 0, CV_MAT_DEPTH(type) == CV_16U ? 65535 : 255);
  cv::GaussianBlur(m, m, cv::Size(5, 5), 1.5);  // photo-like, so JPEG has real work to do
  // Asymmetric content so that every flip and transpose is told apart.
  cv::rectangle(m, cv::Rect(2, 3, cols / 3, rows / 5), cv::Scalar::all(CV_MAT_DEPTH(type) == CV_16U ? 60000 : 250), -1);
  return m;
}

void expect_same_as_opencv(const std::vector<uchar>& bytes, int flags, const char* decoder, const std::string& what) {
  const cv::Mat ref = cv::imdecode(bytes, flags);
  ASSERT_FALSE(ref.empty()) << what;
  const cv::Mat ours = decode_bytes(bytes, flags);
  EXPECT_STREQ(last_decoder(), decoder) << what;
  ASSERT_EQ(ours.type(), ref.type()) << what;
  ASSERT_EQ(ours.size(), ref.size()) << what;
  EXPECT_EQ(cv::norm(ours, ref, cv::NORM_INF), 0.0) << what;
}

std::vector<uchar> encoded(const std::string& ext, const cv::Mat& m, const std::vector<int>& params = {}) {
  std::vector<uchar> out;
  EXPECT_TRUE(cv::imencode(ext, m, out, params));
  return out;
}

TEST(Codecs, JpegColourAndGreyMatchImdecode) {
  for (int flags : {kOriented, int(cv::IMREAD_UNCHANGED)}) {
    expect_same_as_opencv(encoded(".jpg", pattern(61, 83, CV_8UC3)), flags, "jpeg", "colour");
    expect_same_as_opencv(encoded(".jpg", pattern(61, 83, CV_8UC1)), flags, "jpeg", "grey");
    // 4:2:0 chroma with odd sizes and a progressive file.
    expect_same_as_opencv(encoded(".jpg", pattern(47, 95, CV_8UC3), {cv::IMWRITE_JPEG_PROGRESSIVE, 1}), flags, "jpeg",
                          "progressive");
  }
}

TEST(Codecs, JpegExifOrientationAsImread) {
  const cv::Mat img = pattern(40, 64, CV_8UC3);
  for (int o = 1; o <= 8; ++o) {
    const std::vector<uchar> bytes = testing::jpeg_with_orientation(img, o);
    expect_same_as_opencv(bytes, kOriented, "jpeg", "orientation " + std::to_string(o));
    expect_same_as_opencv(bytes, cv::IMREAD_UNCHANGED, "jpeg", "unchanged, orientation " + std::to_string(o));
    if (o >= 5) {
      EXPECT_EQ(decode_bytes(bytes, kOriented).rows, 64) << o;  // transposed
    }
  }
}

TEST(Codecs, PngGreyAndColourAnyDepthMatchImdecode) {
  for (int flags : {kOriented, int(cv::IMREAD_UNCHANGED)}) {
    for (int type : {CV_8UC1, CV_8UC3, CV_16UC1, CV_16UC3})
      expect_same_as_opencv(encoded(".png", pattern(37, 53, type)), flags, "png", "type " + std::to_string(type));
  }
}

// A batch worker decodes image after image into one PixelStorage: each result is the pixels
// imdecode gives, and an image no larger than the largest before it lands in the same memory.
TEST(Codecs, DecodingIntoKeptStorageGivesTheSamePixelsWithoutNewMemory) {
  PixelStorage storage;
  const std::vector<uchar> big = encoded(".jpg", pattern(120, 160, CV_8UC3));
  const std::vector<uchar> small = encoded(".png", pattern(50, 70, CV_8UC1));
  const std::vector<uchar> wide16 = encoded(".png", pattern(40, 200, CV_16UC3));
  const cv::Mat first = decode_bytes(big, cv::IMREAD_UNCHANGED, storage);
  const uchar* memory = first.data;
  EXPECT_EQ(cv::norm(first, cv::imdecode(big, cv::IMREAD_UNCHANGED), cv::NORM_INF), 0.0);
  for (const auto* bytes : {&small, &wide16, &big}) {
    const cv::Mat m = decode_bytes(*bytes, cv::IMREAD_UNCHANGED, storage);
    const cv::Mat ref = cv::imdecode(*bytes, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(m.type(), ref.type());
    ASSERT_EQ(m.size(), ref.size());
    EXPECT_EQ(cv::norm(m, ref, cv::NORM_INF), 0.0);
    EXPECT_EQ(m.data, memory) << m.cols << "x" << m.rows << " took new memory";
  }
  // A larger image grows the storage, and the view still has the image's own size.
  const std::vector<uchar> larger = encoded(".jpg", pattern(300, 400, CV_8UC3));
  const cv::Mat grown = decode_bytes(larger, cv::IMREAD_UNCHANGED, storage);
  EXPECT_EQ(grown.size(), cv::Size(400, 300));
  EXPECT_EQ(cv::norm(grown, cv::imdecode(larger, cv::IMREAD_UNCHANGED), cv::NORM_INF), 0.0);
}

TEST(Codecs, OtherFormatsGoThroughTheModule) {
  // PNG with alpha: imdecode's channel rules (alpha dropped for ANYCOLOR, kept unchanged).
  const std::vector<uchar> rgba = encoded(".png", pattern(20, 30, CV_8UC4));
  expect_same_as_opencv(rgba, kOriented, "module", "rgba");
  expect_same_as_opencv(rgba, cv::IMREAD_UNCHANGED, "module", "rgba unchanged");
  EXPECT_EQ(decode_bytes(rgba, kOriented).channels(), 3);
  EXPECT_EQ(decode_bytes(rgba, cv::IMREAD_UNCHANGED).channels(), 4);
  expect_same_as_opencv(encoded(".bmp", pattern(20, 30, CV_8UC3)), kOriented, "module", "bmp");
  expect_same_as_opencv(encoded(".tif", pattern(20, 30, CV_16UC1)), kOriented, "module", "tiff");
}

TEST(Codecs, CorruptDataIsNotAnImage) {
  std::vector<uchar> jpg = encoded(".jpg", pattern(32, 32, CV_8UC3));
  std::memset(jpg.data() + 20, 0, 60);  // garble the tables
  const cv::Mat ref = cv::imdecode(jpg, kOriented);
  const cv::Mat ours = decode_bytes(jpg, kOriented);
  EXPECT_EQ(ours.empty(), ref.empty());
  const std::vector<uchar> junk(100, 0x42);
  EXPECT_TRUE(decode_bytes(junk, kOriented).empty());
}

TEST(Codecs, EncodingRoundTripsThroughTheModule) {
  const cv::Mat img = pattern(24, 36, CV_16UC3);
  std::vector<uchar> png;
  ASSERT_TRUE(encode_bytes(".png", img, &png));
  EXPECT_EQ(cv::norm(decode_bytes(png, cv::IMREAD_UNCHANGED), img, cv::NORM_INF), 0.0);
  EXPECT_TRUE(have_image_writer("x.png"));
  EXPECT_FALSE(have_image_writer("x.notaformat"));
}

}  // namespace
}  // namespace radmatch::imaging
