// Reading and writing the image files of a batch: whole files in memory, decoded as stored
// (bit depth and channels kept, no EXIF rotation), checked for truncation, and encoded back
// into the format of their name.
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "imaging/codecs.h"

namespace radmatch::imaging {

enum class ImageFormat { Jpeg, Png, Tiff, Bmp };

// By extension, case-insensitive: .jpg .jpeg .png .tif .tiff .bmp.
std::optional<ImageFormat> image_format_for(const std::filesystem::path& path);

struct EncodeSettings {
  int jpeg_quality = 95;   // 0–100
  int png_compression = 1;  // zlib level 0–9 (lossless at every level; 1 is fast)
};

// The whole file. Throws InputError("PATH: cannot read: REASON").
std::vector<unsigned char> read_file_bytes(const std::string& path);

// The overloads below write into buffers a batch keeps from image to image, so that a worker
// does not allocate (and fault in) a new source image, file and encoding for every image.
void read_file_bytes(const std::string& path, std::vector<unsigned char>& bytes);

// Whether JPEG data runs to its end-of-image marker and PNG data to its IEND chunk (decoders
// fill a truncated JPEG with grey silently). Other formats: true.
bool image_data_complete(std::span<const unsigned char> bytes);

// Decodes as stored (or, with `apply_exif_orientation`, turned upright by the EXIF Orientation
// tag, as `radmatch pair` wants). Throws InputError naming `path` for data that is not a
// complete image: "PATH: empty file", "PATH: truncated JPEG (...)", "PATH: not an image ...".
// This is the one decoder of the project (pair's features/image_io.h loads through it too).
cv::Mat decode_image(std::span<const unsigned char> bytes, const std::string& path,
                     bool apply_exif_orientation = false);
// As stored, into `storage` (codecs.h): the result is valid until storage's next use.
cv::Mat decode_image(std::span<const unsigned char> bytes, const std::string& path, PixelStorage& storage);

// The image's size as stored (no EXIF orientation), refused as decode_image refuses an empty,
// truncated or over-limit file; JPEG and PNG from their headers without decoding the pixels
// (a tenth of a millisecond against tens for a photo), other formats by decoding.
cv::Size stored_image_size(std::span<const unsigned char> bytes, const std::string& path);

// Encodes `image` in `format`. Throws InputError for pixel types the format cannot hold
// (e.g. 16-bit into JPEG) and IoError if the encoder fails.
std::vector<unsigned char> encode_image(const cv::Mat& image, ImageFormat format, const EncodeSettings& settings,
                                        const std::string& path);
void encode_image(const cv::Mat& image, ImageFormat format, const EncodeSettings& settings, const std::string& path,
                  std::vector<unsigned char>& out);

}  // namespace radmatch::imaging
