#include "report/report_distortion.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

#include "geometry/image_frame.h"
#include "io/errors.h"
#include "io/paths.h"

namespace radmatch {

ReportDistortion read_report_distortion(const std::string& path, int image) {
  if (image != 1 && image != 2) throw InputError("the image must be 1 or 2");
  require_regular_file(path);
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the report");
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
    return d;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": incomplete report: " + e.what());
  }
}

}  // namespace radmatch
