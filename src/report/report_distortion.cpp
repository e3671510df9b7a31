#include "report/report_distortion.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "geometry/image_frame.h"
#include "io/errors.h"
#include "io/input_file.h"

namespace radmatch {

namespace {

// The image frame a report gives must be one radmatch makes for an image of its size
// (geometry/image_frame.h): the scale max(W, H)/2, the centre within the pixel area.
void check_frame(const ReportDistortion& d, const std::string& path, int image) {
  const std::string field = path + ": image " + std::to_string(image) + "'s ";
  const std::string size = std::to_string(d.width) + "x" + std::to_string(d.height);
  char text[160];
  const double scale = ImageFrame::default_scale(d.width, d.height);
  if (std::abs(d.scale - scale) > 1e-9 * scale) {
    std::snprintf(text, sizeof text, "\"scale\" %g cannot belong to its %s image (its scale is max(W, H)/2 = %g)",
                  d.scale, size.c_str(), scale);
    throw InputError(field + text);
  }
  if (!(d.center.x() >= -0.5 && d.center.y() >= -0.5 && d.center.x() <= d.width - 0.5 &&
        d.center.y() <= d.height - 0.5)) {
    std::snprintf(text, sizeof text, "\"center\" (%g, %g) lies outside its %s image", d.center.x(), d.center.y(),
                  size.c_str());
    throw InputError(field + text);
  }
}

}  // namespace

ReportDistortion read_report_distortion(const std::string& path, int image) {
  if (image != 1 && image != 2) throw InputError("the image must be 1 or 2");
  const std::unique_ptr<std::istream> stream = open_text_input(path);
  std::istream& in = *stream;
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not a JSON report: " + e.what());
  }
  const int k = image - 1;
  try {
    if (!j.is_object() || !j.contains("models") || !j.contains("images"))
      throw InputError(path + ": not a radmatch report (no \"models\" or \"images\")");
    if (j.value("report_version", 0) != 1)
      throw InputError(path + ": report_version " + j.value("report_version", nlohmann::json()).dump() +
                       " is not supported (expected 1)");
    const auto& models = j.at("models");
    std::string model;
    if (j.contains("selected_model") && j["selected_model"].is_string() && models.contains(j["selected_model"].get<std::string>()))
      model = j["selected_model"].get<std::string>();
    else if (models.contains("F"))
      model = "F";
    else if (models.contains("H"))
      model = "H";
    else
      throw InputError(path + ": the report has no model (no F or H), so no distortion to apply");
    const auto& images = j.at("images");
    if (!images.is_array() || static_cast<int>(images.size()) <= k)
      throw InputError(path + ": the report has no image " + std::to_string(image));
    ReportDistortion d;
    d.model = model;
    d.lambda = models.at(model).at("lambda").at(k).get<double>();
    const auto& im = images.at(k);
    d.width = im.at("width").get<int>();
    d.height = im.at("height").get<int>();
    d.center = Eigen::Vector2d(im.at("center").at(0).get<double>(), im.at("center").at(1).get<double>());
    d.scale = im.value("scale", ImageFrame::default_scale(d.width, d.height));
    if (!std::isfinite(d.lambda) || d.width <= 0 || d.height <= 0 || !d.center.allFinite() ||
        !(std::isfinite(d.scale) && d.scale > 0.0))
      throw InputError(path + ": invalid distortion for image " + std::to_string(image));
    check_frame(d, path, image);
    return d;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": incomplete report: " + e.what());
  }
}

}  // namespace radmatch
