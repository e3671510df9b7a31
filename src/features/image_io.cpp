#include "features/image_io.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <vector>

#include "imaging/image_file.h"
#include "io/errors.h"

namespace radmatch {

namespace {

unsigned read16(const unsigned char* p, bool big_endian) {
  return big_endian ? (p[0] << 8) | p[1] : (p[1] << 8) | p[0];
}
unsigned long read32(const unsigned char* p, bool big_endian) {
  return big_endian ? (static_cast<unsigned long>(p[0]) << 24) | (p[1] << 16) | (p[2] << 8) | p[3]
                    : (static_cast<unsigned long>(p[3]) << 24) | (p[2] << 16) | (p[1] << 8) | p[0];
}

// Orientation from a TIFF structure (the body of an Exif APP1 segment).
int tiff_orientation(const unsigned char* t, size_t n) {
  if (n < 8) return 1;
  bool big;
  if (t[0] == 'I' && t[1] == 'I') big = false;
  else if (t[0] == 'M' && t[1] == 'M') big = true;
  else return 1;
  if (read16(t + 2, big) != 42) return 1;
  const unsigned long ifd = read32(t + 4, big);
  if (ifd + 2 > n) return 1;
  const unsigned count = read16(t + ifd, big);
  for (unsigned k = 0; k < count; ++k) {
    const unsigned long e = ifd + 2 + 12ul * k;
    if (e + 12 > n) return 1;
    if (read16(t + e, big) == 0x0112 && read16(t + e + 2, big) == 3) {  // Orientation, SHORT
      const unsigned v = read16(t + e + 8, big);
      return v >= 1 && v <= 8 ? static_cast<int>(v) : 1;
    }
  }
  return 1;
}

bool is_jpeg(const unsigned char* d, size_t n) { return n >= 3 && d[0] == 0xFF && d[1] == 0xD8 && d[2] == 0xFF; }

}  // namespace

int exif_orientation(const unsigned char* d, size_t n) {
  if (!is_jpeg(d, n)) return 1;
  size_t pos = 2;
  // Walk the marker segments before the image data (SOS, FF DA).
  while (pos + 4 <= n && d[pos] == 0xFF) {
    const unsigned marker = d[pos + 1];
    if (marker == 0xDA || marker == 0xD9) break;
    const size_t len = read16(d + pos + 2, true);
    if (len < 2 || pos + 2 + len > n) break;
    const unsigned char* body = d + pos + 4;
    if (marker == 0xE1 && len >= 8 && std::equal(body, body + 6, "Exif\0\0")) return tiff_orientation(body + 6, len - 8);
    pos += 2 + len;
  }
  return 1;
}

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
