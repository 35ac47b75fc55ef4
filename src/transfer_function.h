// Transfer functions: a colour map and an opacity map over data values, as in ParaView's
// exported colour-map presets (RGBPoints [x,r,g,b,…], Points [x,opacity,midpoint,sharpness,…]).
// Evaluated into a table of `kTableSize` premultiplication-free RGBA entries over
// [rangeMin, rangeMax]; values outside the range clamp to the end entries (as ParaView does).
// The table also precomputes, for any value range, the largest opacity it can produce, so
// empty bricks are skipped before any GL work.
#pragma once

#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace kdswap {

struct ColorPoint {
    double x = 0.0;
    glm::dvec3 rgb{0.0};
};

struct OpacityPoint {
    double x = 0.0;
    double opacity = 0.0;
    double midpoint = 0.5;
    double sharpness = 0.0;
};

enum class ColorSpace { RGB, Lab, HSV, Diverging };

struct TransferFunctionSpec {
    std::string name;
    ColorSpace colorSpace = ColorSpace::RGB;
    std::vector<ColorPoint> colors;
    std::vector<OpacityPoint> opacities;  // empty: opacity ramps linearly 0→1 over the colours
};

// Parses a ParaView preset JSON file (a list of preset objects; the first is used) or a single
// preset object. Throws kdswap::Error naming the file and field for malformed JSON, missing
// RGBPoints, unsorted points, colours or opacities outside [0,1], midpoint outside [0,1] or
// sharpness outside [0,1].
TransferFunctionSpec readTransferFunction(const std::string& path);
TransferFunctionSpec parseTransferFunction(const std::string& jsonText, const std::string& what);

// A file holding {"Points": [x, opacity, midpoint, sharpness, ...]} (or a list whose first
// object does), validated as the preset's Points are. Throws kdswap::Error naming the file.
std::vector<OpacityPoint> readOpacityPoints(const std::string& path);
std::vector<OpacityPoint> parseOpacityPoints(const std::string& jsonText, const std::string& what);
// vtkPiecewiseFunction's value at x (midpoint and sharpness honoured, clamped at the ends).
double evaluateOpacity(const std::vector<OpacityPoint>& points, double x);

class TransferFunction {
  public:
    static constexpr int kTableSize = 1024;

    TransferFunction() = default;
    explicit TransferFunction(const TransferFunctionSpec& spec);
    // From a table (as broadcast): table.size() == kTableSize.
    TransferFunction(double rangeMin, double rangeMax, std::vector<glm::vec4> table);

    double rangeMin() const { return rangeMin_; }
    double rangeMax() const { return rangeMax_; }
    const std::vector<glm::vec4>& table() const { return table_; }

    // Straight (not premultiplied) RGBA at value v, linear interpolation between table
    // entries: exactly what the renderer's 1D texture lookup does.
    glm::vec4 lookup(double v) const;
    // The largest table opacity over values in [lo, hi] (including the linear interpolation
    // between entries, whose maximum is at an entry).
    float maxOpacity(double lo, double hi) const;

  private:
    void buildRangeMax();

    double rangeMin_ = 0.0;
    double rangeMax_ = 1.0;
    std::vector<glm::vec4> table_;
    std::vector<std::vector<float>> sparseMax_;  // sparseMax_[k][i] = max α over [i, i+2^k)
};

}  // namespace kdswap
