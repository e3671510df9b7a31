// Test images: a JPEG carrying an EXIF Orientation tag.
#pragma once

#include <opencv2/imgcodecs.hpp>

#include <iterator>
#include <vector>

namespace radmatch::testing {

// A JPEG with an Exif APP1 segment carrying the Orientation tag.
inline std::vector<uchar> jpeg_with_orientation(const cv::Mat& img, int orientation) {
  std::vector<uchar> jpg;
  cv::imencode(".jpg", img, jpg);
  const uchar tiff[] = {'M', 'M', 0, 42, 0, 0, 0, 8,                            // header, IFD at 8
                        0, 1,                                                   // one entry
                        0x01, 0x12, 0, 3, 0, 0, 0, 1, 0, static_cast<uchar>(orientation), 0, 0,
                        0, 0, 0, 0};                                            // no next IFD
  std::vector<uchar> app1 = {0xFF, 0xE1, 0, 0, 'E', 'x', 'i', 'f', 0, 0};
  app1.insert(app1.end(), std::begin(tiff), std::end(tiff));
  const size_t len = app1.size() - 2;
  app1[2] = static_cast<uchar>(len >> 8);
  app1[3] = static_cast<uchar>(len & 0xFF);
  jpg.insert(jpg.begin() + 2, app1.begin(), app1.end());
  return jpg;
}

}  // namespace radmatch::testing
