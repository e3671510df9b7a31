// The EXIF Orientation tag of a JPEG, and applying it the way OpenCV's imread does.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>

namespace radmatch {

// The EXIF Orientation tag (1–8) of a JPEG's APP1 segment; 1 when absent or unreadable.
// `data` is the start of the file (the APP1 segment is within its first 64 KiB).
int exif_orientation(const unsigned char* data, size_t size);

// Turns pixels stored with `orientation` (1–8) upright: flips and transposes as in OpenCV's
// imread (ApplyExifOrientation), so that both decoders give the same image.
void apply_exif_orientation(int orientation, cv::Mat* image);

}  // namespace radmatch
