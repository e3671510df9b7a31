// Test images: JPEGs carrying EXIF tags (Orientation, FocalLengthIn35mmFilm, Make, Model,
// BodySerialNumber).
#pragma once

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace radmatch::testing {

// `img` as a JPEG with an Exif APP1 segment holding `tiff` (a TIFF header and its IFDs), right
// after the start-of-image marker.
inline std::vector<uchar> jpeg_with_tiff(const cv::Mat& img, const std::vector<uchar>& tiff) {
  std::vector<uchar> jpg;
  cv::imencode(".jpg", img, jpg);
  std::vector<uchar> app1 = {0xFF, 0xE1, 0, 0, 'E', 'x', 'i', 'f', 0, 0};
  app1.insert(app1.end(), tiff.begin(), tiff.end());
  const size_t len = app1.size() - 2;
  app1[2] = static_cast<uchar>(len >> 8);
  app1[3] = static_cast<uchar>(len & 0xFF);
  jpg.insert(jpg.begin() + 2, app1.begin(), app1.end());
  return jpg;
}

// A JPEG with an Exif APP1 segment: IFD0 holds the Orientation tag (when orientation > 0) and,
// when focal_35mm > 0, the pointer to an Exif sub-IFD with FocalLengthIn35mmFilm (SHORT).
// Byte order big-endian ("MM") or little-endian ("II").
inline std::vector<uchar> jpeg_with_exif(const cv::Mat& img, int orientation, int focal_35mm = 0, bool big_endian = true) {
  std::vector<uchar> tiff;
  auto put16 = [&](unsigned v) {
    const std::array<uchar, 2> b{static_cast<uchar>(v >> 8), static_cast<uchar>(v & 0xFF)};
    if (big_endian) tiff.insert(tiff.end(), b.begin(), b.end());
    else tiff.insert(tiff.end(), b.rbegin(), b.rend());
  };
  auto put32 = [&](uint32_t v) {
    if (big_endian) {
      put16(v >> 16);
      put16(v & 0xFFFF);
    } else {
      put16(v & 0xFFFF);
      put16(v >> 16);
    }
  };
  // An IFD entry whose value fits its 4-byte field: SHORT (3) left-justified, or LONG (4).
  auto entry = [&](unsigned tag, unsigned type, uint32_t value) {
    put16(tag);
    put16(type);
    put32(1);
    if (type == 3) {
      put16(value);
      put16(0);
    } else {
      put32(value);
    }
  };
  tiff.push_back(big_endian ? 'M' : 'I');
  tiff.push_back(big_endian ? 'M' : 'I');
  put16(42);
  put32(8);  // IFD0 at 8
  const unsigned n0 = (orientation > 0 ? 1 : 0) + (focal_35mm > 0 ? 1 : 0);
  put16(n0);
  const uint32_t sub_ifd = 8 + 2 + 12 * n0 + 4;
  if (orientation > 0) entry(0x0112, 3, static_cast<uint32_t>(orientation));
  if (focal_35mm > 0) entry(0x8769, 4, sub_ifd);
  put32(0);  // no next IFD
  if (focal_35mm > 0) {
    put16(1);
    entry(0xA405, 3, static_cast<uint32_t>(focal_35mm));
    put32(0);
  }
  return jpeg_with_tiff(img, tiff);
}

// A JPEG whose Exif APP1 segment names its camera: Make and Model (ASCII, IFD0) and
// BodySerialNumber (ASCII, the Exif sub-IFD), each written when not empty (big-endian).
inline std::vector<uchar> jpeg_with_camera(const cv::Mat& img, const std::string& make, const std::string& model,
                                           const std::string& serial) {
  std::vector<uchar> tiff = {'M', 'M', 0, 42, 0, 0, 0, 8};
  auto put16 = [&](unsigned v) {
    tiff.push_back(static_cast<uchar>(v >> 8));
    tiff.push_back(static_cast<uchar>(v & 0xFF));
  };
  auto put32 = [&](uint32_t v) {
    put16(v >> 16);
    put16(v & 0xFFFF);
  };
  const unsigned n0 = (make.empty() ? 0 : 1) + (model.empty() ? 0 : 1) + (serial.empty() ? 0 : 1);
  const uint32_t sub_at = 8 + 2 + 12 * n0 + 4, data_at = sub_at + (serial.empty() ? 0 : 18);
  std::vector<uchar> data;  // the strings longer than 4 bytes, after the IFDs
  // An ASCII entry: inline when it fits 4 bytes with its NUL, else at the data area's offset.
  auto ascii = [&](unsigned tag, const std::string& v) {
    put16(tag);
    put16(2);
    put32(static_cast<uint32_t>(v.size() + 1));
    if (v.size() + 1 <= 4) {
      std::array<uchar, 4> b{};
      std::copy(v.begin(), v.end(), b.begin());
      tiff.insert(tiff.end(), b.begin(), b.end());
    } else {
      put32(data_at + static_cast<uint32_t>(data.size()));
      data.insert(data.end(), v.begin(), v.end());
      data.push_back(0);
    }
  };
  put16(n0);
  if (!make.empty()) ascii(0x010F, make);
  if (!model.empty()) ascii(0x0110, model);
  if (!serial.empty()) {
    put16(0x8769);
    put16(4);
    put32(1);
    put32(sub_at);
  }
  put32(0);
  if (!serial.empty()) {
    put16(1);
    ascii(0xA431, serial);
    put32(0);
  }
  tiff.insert(tiff.end(), data.begin(), data.end());
  return jpeg_with_tiff(img, tiff);
}

// A JPEG with an Exif APP1 segment carrying the Orientation tag.
inline std::vector<uchar> jpeg_with_orientation(const cv::Mat& img, int orientation) {
  return jpeg_with_exif(img, orientation);
}

}  // namespace radmatch::testing
