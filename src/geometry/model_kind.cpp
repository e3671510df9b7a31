#include "geometry/model_kind.h"

namespace radmatch {

const char* model_kind_name(ModelKind kind) { return kind == ModelKind::F ? "F" : "H"; }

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

}  // namespace radmatch
