// Image decoding and encoding without linking OpenCV's imgcodecs into the executable.
// imgcodecs drags in some 140 shared libraries (GDAL, poppler, GDCM, …) whose loading and
// static initialisation take ~90 ms at every process start — more than radmatch needs to match
// a small pair. So the formats photos come in are decoded here directly (JPEG through libjpeg,
// with the EXIF orientation applied as imread does; 8/16-bit grey or RGB PNG through libpng),
// and everything else — other formats and every encoding — goes through
// libradmatch_opencv_codecs.so, a small module over imgcodecs loaded on first use.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>  // the IMREAD_* / IMWRITE_* constants (no imgcodecs code is linked)

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "io/errors.h"

namespace radmatch::imaging {

// Limits checked before anything is allocated from what a file says about itself: the pixels
// an image may declare (its header's width × height; also OpenCV's own limit for the formats
// the module decodes) and the bytes an image file may have. Environment variables
// RADMATCH_MAX_PIXELS and RADMATCH_MAX_FILE_BYTES raise (or lower) them.
inline constexpr uint64_t kDefaultMaxImagePixels = 250'000'000;          // 250 MP
inline constexpr uint64_t kDefaultMaxImageFileBytes = uint64_t{2} << 30;  // 2 GiB
uint64_t max_image_pixels();
uint64_t max_image_file_bytes();

// An image the decoders refuse: over the pixel limit, or corrupt data that libjpeg or libpng
// would otherwise paper over (libjpeg's warnings count as corruption). what() has no path.
struct ImageLimitError : InputError {
  using InputError::InputError;
};

// The files' signatures: JPEG (FF D8 FF) and PNG (89 'PNG' 0D 0A 1A 0A).
bool is_jpeg_data(std::span<const unsigned char> bytes);
bool is_png_data(std::span<const unsigned char> bytes);

// The width and height a JPEG's frame header or a PNG's IHDR chunk declares, read without
// decoding the pixels (as stored: no EXIF orientation); none for other formats or a header
// that cannot be read. Throws ImageLimitError over the pixel limit.
std::optional<cv::Size> declared_size(std::span<const unsigned char> bytes);

// `flags` as for cv::imdecode; radmatch uses IMREAD_UNCHANGED and IMREAD_ANYDEPTH |
// IMREAD_ANYCOLOR (the latter applies the EXIF orientation). An empty Mat when the data is
// not an image; throws IoError when the codec module is needed and cannot be loaded.
cv::Mat decode_bytes(std::span<const unsigned char> bytes, int flags);

// Pixel memory kept from image to image by a batch worker: a new 20 MB image per file would
// be fresh pages for the kernel to fault in and zero (a sixth of the work of undistorting a
// photo), and with two workers one's unmapping interrupts the other. view() is a Mat of the
// asked size and type over the storage, which grows when it is too small; a view is valid
// until the next view() call.
class PixelStorage {
 public:
  cv::Mat view(int rows, int cols, int type);

 private:
  cv::Mat storage_;  // bytes, in rows of 1 MiB
};

// decode_bytes into `storage` where this file's own decoders handle the data (the module's
// decoders allocate their own).
cv::Mat decode_bytes(std::span<const unsigned char> bytes, int flags, PixelStorage& storage);

// cv::imencode through the codec module. Throws IoError when the module cannot be loaded.
bool encode_bytes(const std::string& ext, const cv::Mat& image, std::vector<unsigned char>* out,
                  const std::vector<int>& params = {});

// cv::haveImageWriter through the codec module: can a file of this name be written?
bool have_image_writer(const std::string& filename);

// OpenCV's videoio (FFmpeg backend) behind the same module: a cv::VideoCapture the module owns.
// open: a handle, or null when OpenCV cannot open the file. read: 1 with a frame in *out (grab
// only: 1 without decoding it into *out), 0 when no frame came. get: cv::CAP_PROP_* values.
struct VideoApi {
  using OpenFn = void* (*)(const char* path);
  using ReadFn = int (*)(void* handle, int grab_only, cv::Mat* out);
  using GetFn = double (*)(void* handle, int property);
  using CloseFn = void (*)(void* handle);
  OpenFn open = nullptr;
  ReadFn read = nullptr;
  GetFn get = nullptr;
  CloseFn close = nullptr;
};
// Throws IoError when the module cannot be loaded.
const VideoApi& video_api();

// Which decoder handled the last decode_bytes call on this thread (for tests): "jpeg",
// "png" or "module".
const char* last_decoder();

}  // namespace radmatch::imaging
