#include "imaging/camera_calibration.h"

#include <opencv2/core.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "io/errors.h"

namespace radmatch::imaging {

namespace {

bool finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

// A COLMAP cameras.txt: "CAMERA_ID MODEL WIDTH HEIGHT PARAMS...", '#' comments.
std::optional<CameraCalibration> read_colmap(const std::string& path, std::istream& in) {
  std::string line;
  std::vector<CameraCalibration> cameras;
  while (std::getline(in, line)) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream s(line);
    long id = 0;
    std::string model;
    int w = 0, h = 0;
    if (!(s >> id >> model >> w >> h)) return std::nullopt;
    std::vector<double> params;
    for (double v; s >> v;) params.push_back(v);
    // One focal length first (SIMPLE_PINHOLE, SIMPLE_RADIAL, RADIAL, SIMPLE_RADIAL_FISHEYE,
    // RADIAL_FISHEYE), or two (PINHOLE, OPENCV, OPENCV_FISHEYE, FULL_OPENCV, FOV,
    // THIN_PRISM_FISHEYE).
    const bool one_focal = model.rfind("SIMPLE_", 0) == 0 || model.rfind("RADIAL", 0) == 0;
    const size_t at = one_focal ? 1 : 2;
    if (params.size() < at + 2 || w <= 0 || h <= 0)
      throw InputError(path + ": COLMAP camera " + std::to_string(id) + " (" + model + ") has no principal point");
    CameraCalibration c;
    c.principal_point = Eigen::Vector2d(params[at] - 0.5, params[at + 1] - 0.5);  // COLMAP: (0.5, 0.5) is the first pixel's centre
    c.size = std::array<int, 2>{w, h};
    c.format = "colmap";
    cameras.push_back(c);
  }
  if (cameras.empty()) return std::nullopt;
  if (cameras.size() > 1)
    throw InputError(path + ": " + std::to_string(cameras.size()) +
                     " cameras in the COLMAP file; give a file with the one camera of this image");
  return cameras.front();
}

std::optional<CameraCalibration> read_opencv(const std::string& path) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) return std::nullopt;
  } catch (const cv::Exception&) {
    return std::nullopt;  // not a FileStorage file
  }
  CameraCalibration c;
  try {
    if (!fs["camera_matrix"].empty()) {
      cv::Mat K;
      fs["camera_matrix"] >> K;
      if (K.rows != 3 || K.cols != 3) throw InputError(path + ": camera_matrix is not 3x3");
      K.convertTo(K, CV_64F);
      c.principal_point = Eigen::Vector2d(K.at<double>(0, 2), K.at<double>(1, 2));
      c.format = "opencv";
      if (!fs["image_width"].empty() && !fs["image_height"].empty())
        c.size = std::array<int, 2>{static_cast<int>(fs["image_width"]), static_cast<int>(fs["image_height"])};
    } else if (!fs["intrinsics"].empty()) {
      std::vector<double> in;
      fs["intrinsics"] >> in;
      if (in.size() != 4) throw InputError(path + ": intrinsics is not [fu, fv, cu, cv]");
      c.principal_point = Eigen::Vector2d(in[2], in[3]);
      c.format = "kalibr";
      std::vector<int> res;
      if (!fs["resolution"].empty()) fs["resolution"] >> res;
      if (res.size() == 2) c.size = std::array<int, 2>{res[0], res[1]};
    } else {
      return std::nullopt;
    }
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot read its calibration (" + e.msg + ")");
  }
  return c;
}

}  // namespace

CameraCalibration read_camera_calibration(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the calibration file");
  std::optional<CameraCalibration> c;
  // COLMAP's text format first (FileStorage would take it for a malformed YAML).
  const std::string name = path.size() >= 4 ? path.substr(path.size() - 4) : path;
  if (name == ".txt") c = read_colmap(path, in);
  if (!c) c = read_opencv(path);
  if (!c)
    throw InputError(path + ": no principal point found (an OpenCV file with camera_matrix, a Kalibr/EuRoC YAML "
                            "with intrinsics, or a COLMAP cameras.txt)");
  if (!finite(c->principal_point)) throw InputError(path + ": the principal point is not finite");
  if (c->size && ((*c->size)[0] <= 0 || (*c->size)[1] <= 0)) throw InputError(path + ": the image size is not positive");
  return *c;
}

std::optional<std::string> calibration_size_mismatch(const std::optional<std::array<int, 2>>& size, int width,
                                                     int height) {
  if (!size || ((*size)[0] == width && (*size)[1] == height)) return std::nullopt;
  return std::to_string(width) + "x" + std::to_string(height) + ", but the calibration is of " +
         std::to_string((*size)[0]) + "x" + std::to_string((*size)[1]) + " images";
}

}  // namespace radmatch::imaging
