// A camera's principal point (and the image size it belongs to) read from a calibration file, so
// that a user with a calibration can give it as the distortion centre (`--center1 FILE`):
//   - an OpenCV FileStorage file (YAML, XML or JSON) with `camera_matrix` (what
//     cv::calibrateCamera users save, and what `radmatch undistort --export-opencv` writes), with
//     `image_width`/`image_height` when present;
//   - a Kalibr/EuRoC sensor YAML: `intrinsics: [fu, fv, cu, cv]` and `resolution: [w, h]`;
//   - a COLMAP cameras.txt with one camera (any model: its principal point is after one focal
//     length for SIMPLE_* and RADIAL*, after two for the others), its (0.5, 0.5) pixel-centre
//     convention moved to OpenCV's (0, 0).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

namespace radmatch::imaging {

struct CameraCalibration {
  Eigen::Vector2d principal_point = Eigen::Vector2d::Zero();  // pixels, OpenCV's convention
  std::optional<std::array<int, 2>> size;                     // width, height, when the file says
  std::string format;                                         // "opencv", "kalibr" or "colmap"
};

// Throws InputError naming the file: missing, unreadable, or with no principal point it knows.
CameraCalibration read_camera_calibration(const std::string& path);

// Why an image of width × height cannot take its distortion centre from a calibration of `size`
// images, if it cannot ("752x480, but the calibration is of 640x480 images"); none when the
// sizes agree or the calibration names none.
std::optional<std::string> calibration_size_mismatch(const std::optional<std::array<int, 2>>& size, int width,
                                                     int height);

}  // namespace radmatch::imaging
