// The factories of the volume parameter table's rows by kind (src/volume_parameters.h), and
// the ranges their numbers take: shared by the files that write rows (volume_parameter_rows.cpp,
// src/flow/stroke_parameter_rows.cpp). Internal to the table.
#pragma once

#include <cmath>

#include "src/volume_parameters.h"

namespace kdswap::rows {

constexpr double kInf = INFINITY;
constexpr Range kAtLeastZero{0.0, kInf, true, false, "a number ≥ 0"};
constexpr Range kPositive{0.0, kInf, false, false, "a positive number"};
constexpr Range kUnitOpen{0.0, 1.0, false, true, "a number in (0, 1]"};
constexpr Range kUnit{0.0, 1.0, true, true, "a number in [0, 1]"};
constexpr Range kGradient{0.0, kInf, true, false, "a |gradient| ≥ 0 (0: the default)"};

// The rows' factories: a value of the style, checked by its kind.
inline VolumeParameter real(const char* flag, const char* key, const char* help,
                            float& (*field)(VolumeStyle&), Range range, const char* uniform) {
    VolumeParameter p{flag, key, help, ParameterKind::Real};
    p.real = field;
    p.range = range;
    p.uniform = uniform;
    return p;
}

inline VolumeParameter colour(const char* flag, const char* key, const char* help,
                              glm::vec3& (*field)(VolumeStyle&), const char* uniform) {
    VolumeParameter p{flag, key, help, ParameterKind::Colour};
    p.colour = field;
    p.uniform = uniform;
    return p;
}

inline VolumeParameter onOff(const char* flag, const char* key, const char* help,
                             bool& (*field)(VolumeStyle&), const char* viewer) {
    VolumeParameter p{flag, key, help, ParameterKind::Switch};
    p.on = field;
    p.viewer = viewer;
    p.takesValue = false;
    return p;
}

using FromText = void (*)(const std::vector<std::string>&, const std::string&, VolumeOptions&);
using FromJson = void (*)(const Json&, const std::string&, const std::string&, VolumeOptions&);
using ToJson = Json (*)(const VolumeOptions&);

inline VolumeParameter custom(const char* flag, const char* key, const char* help,
                              FromText fromText, FromJson fromJson, ToJson toJson) {
    VolumeParameter p{flag, key, help, ParameterKind::Custom};
    p.fromText = fromText;
    p.fromJson = fromJson;
    p.toJson = toJson;
    return p;
}

// A row fixed when a session starts (control `volume` refuses it): the render ranks derive
// data from it.
inline VolumeParameter fixedInSession(VolumeParameter p) {
    p.live = false;
    return p;
}
inline VolumeParameter flagOnly(VolumeParameter p) {
    p.takesValue = false;
    return p;
}

inline VolumeParameter shown(VolumeParameter p, const char* viewer) {
    p.viewer = viewer;
    return p;
}

inline VolumeParameter repeatable(VolumeParameter p) {
    p.repeatable = true;
    return p;
}

// The strokes' rows (src/flow/stroke_parameter_rows.cpp).
std::vector<VolumeParameter> strokeRows();

}  // namespace kdswap::rows
