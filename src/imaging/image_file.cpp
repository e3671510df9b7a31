#include "imaging/image_file.h"

#include "imaging/codecs.h"

#include <opencv2/imgcodecs.hpp>  // IMREAD_* and IMWRITE_* constants only

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "io/errors.h"
#include "io/input_file.h"
#include "io/paths.h"

namespace radmatch::imaging {

std::optional<ImageFormat> image_format_for(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".jpg" || ext == ".jpeg") return ImageFormat::Jpeg;
  if (ext == ".png") return ImageFormat::Png;
  if (ext == ".tif" || ext == ".tiff") return ImageFormat::Tiff;
  if (ext == ".bmp") return ImageFormat::Bmp;
  return std::nullopt;
}

std::vector<unsigned char> read_file_bytes(const std::string& path) {
  std::vector<unsigned char> bytes;
  read_file_bytes(path, bytes);
  return bytes;
}

void read_file_bytes(const std::string& path, std::vector<unsigned char>& bytes) {
  require_input_file(path, max_image_file_bytes());
  if (is_pipe(path)) {
    bytes = read_pipe(path, max_image_file_bytes());
    return;
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw InputError(path + ": cannot read: " + std::strerror(errno));
  // The size first, then one read into place; keep reading in case the file grew meanwhile.
  long size = 0;
  if (std::fseek(f.get(), 0, SEEK_END) == 0) size = std::ftell(f.get());
  std::rewind(f.get());
  bytes.resize(static_cast<size_t>(std::max(0L, size)) + 1);
  size_t have = 0;
  for (;;) {
    have += std::fread(bytes.data() + have, 1, bytes.size() - have, f.get());
    if (have < bytes.size()) break;
    bytes.resize(bytes.size() * 2);
  }
  if (std::ferror(f.get())) throw InputError(path + ": cannot read: " + std::strerror(errno));
  bytes.resize(have);
}

namespace {

uint32_t be32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

// JPEG: walk the marker segments from SOI to the first SOS (skipping APPn payloads such as an
// EXIF thumbnail, whose own EOI must not count), then look for EOI. Entropy-coded data never
// holds FF D9: an 0xFF there is followed by 00 (stuffing) or a restart marker.
bool jpeg_complete(std::span<const unsigned char> b) {
  size_t pos = 2;
  for (;;) {
    while (pos < b.size() && b[pos] == 0xFF) ++pos;  // fill bytes before a marker code
    if (pos >= b.size()) return false;
    const unsigned char marker = b[pos++];
    if (marker == 0xD9) return false;  // end of image before any scan
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // no length
    if (pos + 2 > b.size()) return false;
    const size_t length = (size_t{b[pos]} << 8) | b[pos + 1];
    if (length < 2 || pos + length > b.size()) return false;
    pos += length;
    if (marker == 0xDA) break;  // start of scan: entropy-coded data follows
  }
  for (;;) {
    const void* ff = std::memchr(b.data() + pos, 0xFF, b.size() - pos);
    if (!ff) return false;
    pos = static_cast<size_t>(static_cast<const unsigned char*>(ff) - b.data()) + 1;
    if (pos < b.size() && b[pos] == 0xD9) return true;
  }
}

// PNG: every chunk (length, type, data, CRC) inside the file, up to IEND.
bool png_complete(std::span<const unsigned char> b) {
  size_t pos = 8;
  while (pos + 12 <= b.size()) {
    const uint64_t length = be32(&b[pos]);
    if (std::memcmp(&b[pos + 4], "IEND", 4) == 0) return true;
    pos += 12 + length;
  }
  return false;
}

bool is_bmp(std::span<const unsigned char> b) { return b.size() >= 6 && b[0] == 'B' && b[1] == 'M'; }

}  // namespace

bool image_data_complete(std::span<const unsigned char> bytes) {
  if (is_jpeg_data(bytes)) return jpeg_complete(bytes);
  if (is_png_data(bytes)) return png_complete(bytes);
  if (is_bmp(bytes)) {
    const uint32_t declared = uint32_t{bytes[2]} | (uint32_t{bytes[3]} << 8) | (uint32_t{bytes[4]} << 16) |
                              (uint32_t{bytes[5]} << 24);
    return bytes.size() >= declared;
  }
  return true;
}

namespace {

void require_complete(std::span<const unsigned char> bytes, const std::string& path) {
  if (bytes.empty()) throw InputError(path + ": empty file");
  if (!image_data_complete(bytes)) {
    const char* what = is_jpeg_data(bytes) ? "truncated JPEG (no end-of-image marker)"
                       : is_png_data(bytes) ? "truncated PNG (no IEND chunk)"
                                       : "truncated image data (the file ends early)";
    throw InputError(path + ": " + what);
  }
}

cv::Mat decode_checked(std::span<const unsigned char> bytes, const std::string& path, bool apply_exif_orientation,
                       PixelStorage* storage) {
  require_complete(bytes, path);
  cv::Mat image;
  try {
    // Any flags but IMREAD_UNCHANGED make OpenCV apply the EXIF orientation.
    const int flags = apply_exif_orientation ? cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR : cv::IMREAD_UNCHANGED;
    image = storage ? decode_bytes(bytes, flags, *storage) : decode_bytes(bytes, flags);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot decode: " + e.err);
  } catch (const ImageLimitError& e) {
    throw InputError(path + ": " + e.what());
  }
  if (image.empty()) throw InputError(path + ": not an image OpenCV can read (corrupt or unsupported data)");
  return image;
}

}  // namespace

cv::Size stored_image_size(std::span<const unsigned char> bytes, const std::string& path) {
  require_complete(bytes, path);
  std::optional<cv::Size> size;
  try {
    size = declared_size(bytes);
  } catch (const ImageLimitError& e) {
    throw InputError(path + ": " + e.what());
  }
  return size ? *size : decode_checked(bytes, path, false, nullptr).size();
}

cv::Mat decode_image(std::span<const unsigned char> bytes, const std::string& path, bool apply_exif_orientation) {
  return decode_checked(bytes, path, apply_exif_orientation, nullptr);
}

cv::Mat decode_image(std::span<const unsigned char> bytes, const std::string& path, PixelStorage& storage) {
  return decode_checked(bytes, path, false, &storage);
}

std::vector<unsigned char> encode_image(const cv::Mat& image, ImageFormat format, const EncodeSettings& settings,
                                        const std::string& path) {
  std::vector<unsigned char> out;
  encode_image(image, format, settings, path, out);
  return out;
}

void encode_image(const cv::Mat& image, ImageFormat format, const EncodeSettings& settings, const std::string& path,
                  std::vector<unsigned char>& out) {
  std::string ext;
  std::vector<int> params;
  switch (format) {
    case ImageFormat::Jpeg:
      if (image.depth() != CV_8U) throw InputError(path + ": " + std::to_string(8 * image.elemSize1()) +
                                                   "-bit pixels cannot be stored as JPEG");
      ext = ".jpg";
      params = {cv::IMWRITE_JPEG_QUALITY, settings.jpeg_quality};
      break;
    case ImageFormat::Png:
      if (image.depth() != CV_8U && image.depth() != CV_16U)
        throw InputError(path + ": this pixel type cannot be stored as PNG");
      ext = ".png";
      params = {cv::IMWRITE_PNG_COMPRESSION, settings.png_compression};
      break;
    case ImageFormat::Tiff: ext = ".tif"; break;  // OpenCV's default: lossless LZW
    case ImageFormat::Bmp:
      if (image.depth() != CV_8U) throw InputError(path + ": this pixel type cannot be stored as BMP");
      ext = ".bmp";
      break;
  }
  out.clear();  // keeps the capacity: the encoder appends into it
  bool ok = false;
  try {
    ok = encode_bytes(ext, image, &out, params);
  } catch (const cv::Exception& e) {
    throw IoError(path + ": cannot encode: " + e.err);
  }
  if (!ok || out.empty()) throw IoError(path + ": cannot encode the image");
}

}  // namespace radmatch::imaging
