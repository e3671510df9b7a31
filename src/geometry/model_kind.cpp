#include "geometry/model_kind.h"

namespace radmatch {

const char* model_kind_name(ModelKind kind) { return kind == ModelKind::F ? "F" : "H"; }

std::optional<ModelKind> parse_model_kind(std::string_view name) {
  if (name == "F") return ModelKind::F;
  if (name == "H") return ModelKind::H;
  return std::nullopt;
}

const char* distortion_mode_name(DistortionMode mode) {
  switch (mode) {
    case DistortionMode::None: return "none";
    case DistortionMode::Shared: return "shared";
    case DistortionMode::Separate: return "separate";
  }
  return "?";
}

std::optional<DistortionMode> parse_distortion_mode(std::string_view name) {
  if (name == "none") return DistortionMode::None;
  if (name == "shared") return DistortionMode::Shared;
  if (name == "separate") return DistortionMode::Separate;
  return std::nullopt;
}

int lambda_count(DistortionMode mode) {
  return mode == DistortionMode::None ? 0 : mode == DistortionMode::Shared ? 1 : 2;
}

}  // namespace radmatch
