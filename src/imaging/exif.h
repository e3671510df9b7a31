// The EXIF tags radmatch uses from a JPEG (Orientation, the 35 mm equivalent focal length, the
// camera's make, model and serial),
// and applying the orientation the way OpenCV's imread does.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <optional>
#include <string>

namespace radmatch {

// The EXIF Orientation tag (1–8) of a JPEG's APP1 segment; 1 when absent or unreadable.
// `data` is the start of the file (the APP1 segment is within its first 64 KiB).
int exif_orientation(const unsigned char* data, size_t size);

// The FocalLengthIn35mmFilm tag (0xA405 of the Exif sub-IFD) in millimetres, when present and
// non-zero (0 means unknown in EXIF 2.3).
std::optional<double> exif_focal_35mm(const unsigned char* data, size_t size);

// Which camera took a JPEG: EXIF Make (0x010F) and Model (0x0110) of IFD0, BodySerialNumber
// (0xA431) of the Exif sub-IFD, each trimmed of trailing NULs and spaces; none when all three are
// absent. Two photos with different serials, or a different make or model, come from two
// cameras (a stereo rig); with one serial, from one.
struct ExifCamera {
  std::string make, model, serial;
  std::string name() const;  // "MAKE MODEL #SERIAL", the parts present
};
std::optional<ExifCamera> exif_camera(const unsigned char* data, size_t size);
// Two cameras (true), one (false), or cannot tell (none: no serials and the same make and model).
std::optional<bool> exif_two_cameras(const ExifCamera& a, const ExifCamera& b);

// A focal length in pixels from a 35 mm equivalent one: the equivalent focal length is the
// one giving the same diagonal field of view on a 36 × 24 mm frame (CIPA DC-008 / EXIF 2.3),
// so f_px = f_35 · (image diagonal in pixels) / 43.27 mm. For a 3:2 image this is
// f_35 / 36 mm · width; other aspect ratios (4:3 phones) follow from the diagonal.
double focal_px_from_35mm(double focal_35mm, int width, int height);

// Turns pixels stored with `orientation` (1–8) upright: flips and transposes as in OpenCV's
// imread (ApplyExifOrientation), so that both decoders give the same image.
void apply_exif_orientation(int orientation, cv::Mat* image);

}  // namespace radmatch
