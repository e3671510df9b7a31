// The two model kinds radmatch estimates and the three ways it models the lens distortion.
#pragma once

#include <optional>
#include <string_view>

namespace radmatch {

enum class ModelKind { F, H };
enum class DistortionMode { None, Shared, Separate };

const char* model_kind_name(ModelKind kind);  // "F", "H"
const char* distortion_mode_name(DistortionMode mode);  // "none", "shared", "separate"
std::optional<DistortionMode> parse_distortion_mode(std::string_view name);

}  // namespace radmatch
