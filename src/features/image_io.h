// Reading the photos that `radmatch pair` works on: any format OpenCV decodes, colour or
// grey, 8 or 16 bit, EXIF orientation applied. Bad input throws InputError naming the file.
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>

#include "imaging/exif.h"  // exif_orientation

namespace radmatch {

struct LoadedImage {
  std::string path;
  cv::Mat colour;  // 8-bit BGR, for drawing and undistorted output
  cv::Mat grey;    // 8-bit single channel, what detection and matching see
  int source_depth_bits = 8;    // 8 or 16 (other depths are converted)
  int source_channels = 3;
  int exif_orientation = 1;     // 1–8 (1: none or no EXIF); already applied to the pixels
  std::optional<double> focal_35mm;  // EXIF FocalLengthIn35mmFilm in mm, when the file has it
  std::optional<ExifCamera> exif_camera;  // EXIF make, model, serial, when the file has any
};

// Throws InputError: missing file, not an image, truncated data, an empty image (the
// decoding and its checks are imaging::decode_image, shared with `radmatch undistort`).
LoadedImage load_image(const std::string& path);

// An image already in memory (8-bit grey or BGR), e.g. a rendered one; `name` stands for its path.
LoadedImage image_from_mat(const cv::Mat& image, const std::string& name);

}  // namespace radmatch
