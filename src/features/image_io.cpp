#include "features/image_io.h"

#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <vector>

#include "imaging/image_file.h"
#include "io/errors.h"

namespace radmatch {

LoadedImage image_from_mat(const cv::Mat& image, const std::string& name) {
  CV_Assert(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3));
  LoadedImage im;
  im.path = name;
  im.source_channels = image.channels();
  if (image.channels() == 1) {
    im.grey = image;
    cv::cvtColor(image, im.colour, cv::COLOR_GRAY2BGR);
  } else {
    im.colour = image;
    cv::cvtColor(image, im.grey, cv::COLOR_BGR2GRAY);
  }
  return im;
}

LoadedImage load_image(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a folder, not an image");
  const std::vector<unsigned char> bytes = imaging::read_file_bytes(path);

  LoadedImage im;
  im.path = path;
  im.exif_orientation = exif_orientation(bytes.data(), bytes.size());
  im.focal_35mm = exif_focal_35mm(bytes.data(), bytes.size());
  im.exif_camera = exif_camera(bytes.data(), bytes.size());
  // Empty, truncated (JPEG, PNG, BMP) and undecodable data throw there.
  const cv::Mat raw = imaging::decode_image(bytes, path, /*apply_exif_orientation=*/true);
  if (raw.cols < 1 || raw.rows < 1) throw InputError(path + ": empty image");
  im.source_channels = raw.channels();
  im.source_depth_bits = static_cast<int>(8 * raw.elemSize1());

  // To 8 bit: 8-bit data as it is; deeper data stretched over its own range (a 12-bit sensor
  // in a 16-bit file would otherwise come out nearly black).
  cv::Mat eight;
  if (raw.depth() == CV_8U) {
    eight = raw;
  } else {
    double lo = 0, hi = 0;
    cv::minMaxLoc(raw.reshape(1), &lo, &hi);
    const double scale = hi > lo ? 255.0 / (hi - lo) : 0.0;
    raw.convertTo(eight, CV_8U, scale, -lo * scale);
  }
  switch (eight.channels()) {
    case 1:
      im.grey = eight;
      cv::cvtColor(eight, im.colour, cv::COLOR_GRAY2BGR);
      break;
    case 2: {  // grey + alpha
      cv::extractChannel(eight, im.grey, 0);
      cv::cvtColor(im.grey, im.colour, cv::COLOR_GRAY2BGR);
      break;
    }
    case 3:
      im.colour = eight;
      cv::cvtColor(eight, im.grey, cv::COLOR_BGR2GRAY);
      break;
    case 4:
      cv::cvtColor(eight, im.colour, cv::COLOR_BGRA2BGR);
      cv::cvtColor(eight, im.grey, cv::COLOR_BGRA2GRAY);
      break;
    default:
      throw InputError(path + ": unsupported number of channels (" + std::to_string(eight.channels()) + ")");
  }
  return im;
}

}  // namespace radmatch
