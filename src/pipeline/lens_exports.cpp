#include "pipeline/lens_exports.h"

#include "imaging/image_file.h"
#include "io/atomic_file.h"
#include "io/errors.h"
#include "io/paths.h"

namespace radmatch {
namespace {

DivisionCamera export_camera(const LensExportRequest& r, const DistortionSource& d, const imaging::BatchPlan& plan) {
  int w = 0, h = 0;
  if (r.size) {
    w = (*r.size)[0];
    h = (*r.size)[1];
  } else if (d.report) {
    w = d.report->width;
    h = d.report->height;
  } else {
    std::string first;
    if (!plan.todo.empty()) first = plan.todo.front().input;
    else if (!plan.existing.empty()) first = plan.existing.front().input;
    if (first.empty()) throw OptionError("size", "the exports need an image size (no input image to take it from)");
    const cv::Mat im = imaging::decode_image(imaging::read_file_bytes(first), first);
    w = im.cols;
    h = im.rows;
  }
  return d.camera_for(w, h);
}

}  // namespace

std::vector<LensExportWritten> write_camera_exports(const LensExportRequest& r, const DivisionCamera& cam,
                                                    std::optional<double> focal_px, const InputFiles& inputs) {
  std::vector<LensExportWritten> written;
  for (const std::string* path : {&r.opencv_path, &r.colmap_path})
    if (!path->empty() && inputs.overwritten_by(*path)) throw InputError(*path + ": the export would replace an input");
  const std::optional<double> focal = r.focal_px ? r.focal_px : focal_px;
  auto export_one = [&](const std::string& format, const std::string& path, int coefficients, auto&& text_of) {
    LensExportWritten w{format, path, cam, focal.value_or(cam.scale), !focal, {}};
    w.fit = imaging::fit_brown_conrady(cam, w.focal_px, coefficients);
    write_file_atomically(path, text_of(w));
    written.push_back(std::move(w));
  };
  if (!r.opencv_path.empty())
    export_one("OpenCV " + r.opencv_model, r.opencv_path, r.opencv_model == "rational" ? 6 : 3,
               [](const LensExportWritten& w) { return imaging::opencv_yaml(w.camera, w.fit, w.focal_nominal); });
  if (!r.colmap_path.empty())
    export_one("COLMAP " + r.colmap_model, r.colmap_path, r.colmap_model == "FULL_OPENCV" ? 6 : 2,
               [&](const LensExportWritten& w) {
      return imaging::colmap_cameras_txt(w.camera, w.fit, w.focal_nominal, r.colmap_model);
    });
  return written;
}

std::vector<LensExportWritten> write_lens_exports(const LensExportRequest& r, const DistortionSource& d,
                                                  const imaging::BatchPlan& plan) {
  if (!r.any()) return {};
  InputFiles inputs;
  if (!d.report_path.empty()) inputs.add(d.report_path);
  for (const auto* items : {&plan.todo, &plan.existing})
    for (const auto& item : *items) inputs.add(item.input);
  // calibrate's focal length when it estimated λ (undistort --estimate) and determined it, else nominal.
  const std::optional<double> focal =
      d.calibrated && d.calibrated->focal_determined ? std::optional<double>(d.calibrated->focal_px) : std::nullopt;
  return write_camera_exports(r, export_camera(r, d, plan), focal, inputs);
}

}  // namespace radmatch
