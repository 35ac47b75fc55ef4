// Transfer functions from ParaView colour-map presets: parsing and validation of the JSON, and
// evaluation into the table exactly as VTK evaluates them (vtkColorTransferFunction for the
// colours in RGB, Lab, HSV or Diverging space; vtkPiecewiseFunction, with its midpoint and
// sharpness, for the opacities), so a preset looks here as it does in ParaView.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "src/json_document.h"
#include "src/log.h"
#include "src/transfer_function.h"

namespace kdswap {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- colour spaces, as vtkMath defines them (sRGB primaries, D65 white) ----

glm::dvec3 rgbToHsv(const glm::dvec3& c) {
    const double cmax = std::max({c.r, c.g, c.b});
    const double cmin = std::min({c.r, c.g, c.b});
    const double v = cmax;
    const double s = v > 0.0 ? (cmax - cmin) / cmax : 0.0;
    double h = 0.0;
    if (s > 0.0) {
        if (c.r == cmax)
            h = (c.g - c.b) / (6.0 * (cmax - cmin));
        else if (c.g == cmax)
            h = 1.0 / 3.0 + (c.b - c.r) / (6.0 * (cmax - cmin));
        else
            h = 2.0 / 3.0 + (c.r - c.g) / (6.0 * (cmax - cmin));
        if (h < 0.0) h += 1.0;
    }
    return {h, s, v};
}

glm::dvec3 hsvToRgb(const glm::dvec3& hsv) {
    const double h = hsv.x, s = hsv.y, v = hsv.z;
    const double sixth = 1.0 / 6.0;
    glm::dvec3 c;
    if (h > sixth && h <= 2 * sixth)
        c = {(2 * sixth - h) / sixth, 1.0, 0.0};
    else if (h > 2 * sixth && h <= 3 * sixth)
        c = {0.0, 1.0, (h - 2 * sixth) / sixth};
    else if (h > 3 * sixth && h <= 4 * sixth)
        c = {0.0, (4 * sixth - h) / sixth, 1.0};
    else if (h > 4 * sixth && h <= 5 * sixth)
        c = {(h - 4 * sixth) / sixth, 0.0, 1.0};
    else if (h > 5 * sixth && h <= 1.0)
        c = {1.0, 0.0, (1.0 - h) / sixth};
    else
        c = {1.0, h / sixth, 0.0};
    return (s * c + (1.0 - s)) * v;
}

// D65 reference white as vtkMath uses it.
constexpr double kRefX = 0.9505, kRefY = 1.000, kRefZ = 1.089;

glm::dvec3 rgbToLab(const glm::dvec3& c) {
    // sRGB decode: c ≤ 0.04045 ? c/12.92 : ((c + 0.055)/1.055)^2.4, then linear RGB → XYZ.
    auto lin = [](double v) {
        return v > 0.04045 ? std::pow((v + 0.055) / 1.055, 2.4) : v / 12.92;
    };
    const double r = lin(c.r), g = lin(c.g), b = lin(c.b);
    const double x = r * 0.4124 + g * 0.3576 + b * 0.1805;
    const double y = r * 0.2126 + g * 0.7152 + b * 0.0722;
    const double z = r * 0.0193 + g * 0.1192 + b * 0.9505;
    // f(t) = t^(1/3) above 0.008856, else 7.787·t + 16/116; L = 116·f(Y) − 16.
    auto f = [](double t) { return t > 0.008856 ? std::cbrt(t) : 7.787 * t + 16.0 / 116.0; };
    const double fx = f(x / kRefX), fy = f(y / kRefY), fz = f(z / kRefZ);
    return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

glm::dvec3 labToRgb(const glm::dvec3& lab) {
    const double fy = (lab.x + 16.0) / 116.0;
    const double fx = lab.y / 500.0 + fy;
    const double fz = fy - lab.z / 200.0;
    auto finv = [](double t) {
        const double t3 = t * t * t;
        return t3 > 0.008856 ? t3 : (t - 16.0 / 116.0) / 7.787;
    };
    const double x = kRefX * finv(fx), y = kRefY * finv(fy), z = kRefZ * finv(fz);
    glm::dvec3 c{x * 3.2406 + y * -1.5372 + z * -0.4986, x * -0.9689 + y * 1.8758 + z * 0.0415,
                 x * 0.0557 + y * -0.2040 + z * 1.0570};
    auto enc = [](double v) {
        return v > 0.0031308 ? 1.055 * std::pow(v, 1.0 / 2.4) - 0.055 : 12.92 * v;
    };
    c = {enc(c.r), enc(c.g), enc(c.b)};
    // Out of gamut, as vtkMath::XYZToRGB: scale down by the largest component, clip below 0.
    const double m = std::max({c.r, c.g, c.b});
    if (m > 1.0) c /= m;
    return glm::max(c, glm::dvec3(0.0));
}

// Moreland's Msh: M = |Lab|, s = acos(L/M), h = atan2(b, a) (zero where undefined).
glm::dvec3 labToMsh(const glm::dvec3& lab) {
    const double m = std::sqrt(lab.x * lab.x + lab.y * lab.y + lab.z * lab.z);
    const double s = m > 0.001 ? std::acos(lab.x / m) : 0.0;
    const double h = s > 0.001 ? std::atan2(lab.z, lab.y) : 0.0;
    return {m, s, h};
}

glm::dvec3 mshToLab(const glm::dvec3& msh) {
    return {msh.x * std::cos(msh.y), msh.x * std::sin(msh.y) * std::cos(msh.z),
            msh.x * std::sin(msh.y) * std::sin(msh.z)};
}

double angleDiff(double a1, double a2) {
    double d = std::abs(a1 - a2);
    while (d >= 2.0 * kPi) d -= 2.0 * kPi;
    return d > kPi ? 2.0 * kPi - d : d;
}

// A hue for an unsaturated end so that the interpolation towards the saturated one (msh)
// changes perceptually at a near-constant rate.
double adjustHue(const glm::dvec3& msh, double unsatM) {
    if (msh.x >= unsatM - 0.1) return msh.z;
    const double spin =
        msh.y * std::sqrt(unsatM * unsatM - msh.x * msh.x) / (msh.x * std::sin(msh.y));
    return msh.z > -0.3 * kPi ? msh.z + spin : msh.z - spin;  // spin away from 0 except purples
}

glm::dvec3 interpolateDiverging(double s, const glm::dvec3& rgb1, const glm::dvec3& rgb2) {
    glm::dvec3 msh1 = labToMsh(rgbToLab(rgb1));
    glm::dvec3 msh2 = labToMsh(rgbToLab(rgb2));
    // Two distinct saturated ends: pass through white of M = max(M1, M2, 88) halfway.
    if (msh1.y > 0.05 && msh2.y > 0.05 && angleDiff(msh1.z, msh2.z) > 0.33 * kPi) {
        const double mid = std::max({msh1.x, msh2.x, 88.0});
        if (s < 0.5) {
            msh2 = {mid, 0.0, 0.0};
            s = 2.0 * s;
        } else {
            msh1 = {mid, 0.0, 0.0};
            s = 2.0 * s - 1.0;
        }
    }
    // An unsaturated end has no meaningful hue: borrow one from the saturated end.
    if (msh1.y < 0.05 && msh2.y > 0.05)
        msh1.z = adjustHue(msh2, msh1.x);
    else if (msh2.y < 0.05 && msh1.y > 0.05)
        msh2.z = adjustHue(msh1, msh2.x);
    return labToRgb(mshToLab((1.0 - s) * msh1 + s * msh2));
}

// Colour at fraction s ∈ [0, 1] of a segment. The ends return the node colours exactly (VTK
// returns them through a colour-space round trip, equal to within rounding).
glm::dvec3 interpolateColor(ColorSpace space, const glm::dvec3& c1, const glm::dvec3& c2,
                            double s) {
    if (s <= 0.0) return c1;
    if (s >= 1.0) return c2;
    switch (space) {
        case ColorSpace::RGB:
            return (1.0 - s) * c1 + s * c2;
        case ColorSpace::HSV: {
            // Hue on the shorter way round the circle (vtkColorTransferFunction's HSVWrap, on by
            // default): unwrap the larger hue by one turn when they are more than half apart.
            glm::dvec3 h1 = rgbToHsv(c1), h2 = rgbToHsv(c2);
            if (std::abs(h1.x - h2.x) > 0.5) (h1.x > h2.x ? h1.x : h2.x) -= 1.0;
            glm::dvec3 h = (1.0 - s) * h1 + s * h2;
            if (h.x < 0.0) h.x += 1.0;
            return hsvToRgb(h);
        }
        case ColorSpace::Lab:
            return labToRgb((1.0 - s) * rgbToLab(c1) + s * rgbToLab(c2));
        case ColorSpace::Diverging:
            return interpolateDiverging(s, c1, c2);
    }
    return c1;
}

// Index of the segment's right node for x strictly inside (front.x, back.x]: the first node
// with x_k ≥ x, as VTK's table loop finds it (so at duplicated x the first duplicate wins).
template <typename Point>
std::size_t rightNode(const std::vector<Point>& pts, double x) {
    const auto it = std::lower_bound(pts.begin(), pts.end(), x,
                                     [](const Point& p, double v) { return p.x < v; });
    return static_cast<std::size_t>(it - pts.begin());
}

// vtkColorTransferFunction with clamping: constant beyond the end nodes. ParaView's
// RGBPoints carry no midpoint or sharpness, so segments are linear in s.
glm::dvec3 evalColor(const std::vector<ColorPoint>& pts, ColorSpace space, double x) {
    if (x <= pts.front().x) return pts.front().rgb;
    if (x > pts.back().x) return pts.back().rgb;
    const std::size_t k = rightNode(pts, x);
    const ColorPoint& a = pts[k - 1];
    const ColorPoint& b = pts[k];
    const double s = b.x > a.x ? (x - a.x) / (b.x - a.x) : 1.0;
    return interpolateColor(space, a.rgb, b.rgb, s);
}

// vtkPiecewiseFunction with clamping. The segment's shape comes from its left node's midpoint
// m and sharpness σ:
//   s = (x − x1)/(x2 − x1);  s ← s < m ? 0.5·s/m : 0.5 + 0.5·(s − m)/(1 − m)
//   σ > 0.99: step at s = 0.5;  σ < 0.01: linear y1 + s·(y2 − y1);
//   else s ← 0.5·(2s)^(1+10σ) below 0.5, 1 − 0.5·(2(1 − s))^(1+10σ) above, then the Hermite
//   curve through (0, y1), (1, y2) with both end slopes (1 − σ)·(y2 − y1), clamped to the ys.
double evalOpacity(const std::vector<OpacityPoint>& pts, double x) {
    if (x <= pts.front().x) return pts.front().opacity;
    if (x > pts.back().x) return pts.back().opacity;
    const std::size_t k = rightNode(pts, x);
    const OpacityPoint& a = pts[k - 1];
    const OpacityPoint& b = pts[k];
    const double y1 = a.opacity, y2 = b.opacity;
    double s = b.x > a.x ? (x - a.x) / (b.x - a.x) : 1.0;
    const double m = a.midpoint, sharp = a.sharpness;
    if (s < m)
        s = 0.5 * s / m;
    else
        s = m < 1.0 ? 0.5 + 0.5 * (s - m) / (1.0 - m) : 1.0;  // m = 1 and s = 1: segment end
    if (sharp > 0.99) return s < 0.5 ? y1 : y2;
    if (sharp < 0.01) return (1.0 - s) * y1 + s * y2;
    const double e = 1.0 + 10.0 * sharp;
    if (s < 0.5)
        s = 0.5 * std::pow(2.0 * s, e);
    else if (s > 0.5)
        s = 1.0 - 0.5 * std::pow(2.0 * (1.0 - s), e);
    const double ss = s * s, sss = ss * s;
    const double h1 = 2 * sss - 3 * ss + 1, h2 = -2 * sss + 3 * ss;
    const double h3 = sss - 2 * ss + s, h4 = sss - ss;
    const double t = (1.0 - sharp) * (y2 - y1);
    const double y = h1 * y1 + h2 * y2 + h3 * t + h4 * t;
    return std::clamp(y, std::min(y1, y2), std::max(y1, y2));
}

// ---- JSON validation ----

std::string typeName(const nlohmann::json& j) { return j.type_name(); }

std::vector<double> numberArray(const nlohmann::json& preset, const char* key,
                                const std::string& what) {
    const nlohmann::json& arr = preset.at(key);
    if (!arr.is_array())
        throw Error(fmt(what, ": ", key, ": expected an array of numbers, got ", typeName(arr)));
    std::vector<double> out;
    out.reserve(arr.size());
    for (std::size_t i = 0; i < arr.size(); ++i) {
        if (!arr[i].is_number())
            throw Error(
                fmt(what, ": ", key, "[", i, "]: expected a number, got ", typeName(arr[i])));
        out.push_back(arr[i].get<double>());
    }
    return out;
}

void checkUnit(const std::string& what, const char* key, std::size_t point, const char* field,
               double v) {
    if (!(v >= 0.0 && v <= 1.0))
        throw Error(
            fmt(what, ": ", key, " point ", point, ": ", field, " = ", v, " outside [0, 1]"));
}

template <typename Point>
void checkSorted(const std::string& what, const char* key, const std::vector<Point>& pts) {
    for (std::size_t i = 1; i < pts.size(); ++i)
        if (pts[i].x < pts[i - 1].x)
            throw Error(fmt(what, ": ", key, " point ", i, ": x = ", pts[i].x,
                            " is below the previous point's x = ", pts[i - 1].x,
                            "; expected non-decreasing x"));
}

ColorSpace parseColorSpace(const nlohmann::json& j, const std::string& what) {
    if (!j.is_string())
        throw Error(fmt(what, ": ColorSpace: expected a string, got ", typeName(j)));
    std::string s = j.get<std::string>();
    std::string lower = s;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (lower == "rgb") return ColorSpace::RGB;
    if (lower == "lab") return ColorSpace::Lab;
    if (lower == "hsv") return ColorSpace::HSV;
    if (lower == "diverging") return ColorSpace::Diverging;
    throw Error(
        fmt(what, ": ColorSpace: unknown \"", s, "\"; expected RGB, Lab, HSV or Diverging"));
}

// "Points": [x, opacity, midpoint, sharpness, ...], validated.
std::vector<OpacityPoint> opacityPoints(const nlohmann::json& preset, const std::string& what) {
    const std::vector<double> pts = numberArray(preset, "Points", what);
    if (pts.size() % 4 != 0 || pts.empty())
        throw Error(fmt(what,
                        ": Points: expected [x, opacity, midpoint, sharpness, ...] "
                        "with a multiple of 4 numbers (at least one point), got ",
                        pts.size(), " numbers"));
    std::vector<OpacityPoint> out;
    for (std::size_t i = 0; i < pts.size() / 4; ++i) {
        OpacityPoint p{pts[4 * i], pts[4 * i + 1], pts[4 * i + 2], pts[4 * i + 3]};
        checkUnit(what, "Points", i, "opacity", p.opacity);
        checkUnit(what, "Points", i, "midpoint", p.midpoint);
        checkUnit(what, "Points", i, "sharpness", p.sharpness);
        out.push_back(p);
    }
    checkSorted(what, "Points", out);
    return out;
}

std::string readText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(fmt(path, ": cannot read: ", std::strerror(errno)));
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw Error(fmt(path, ": cannot read: ", std::strerror(errno)));
    return text.str();
}

}  // namespace

TransferFunctionSpec parseTransferFunction(const std::string& jsonText, const std::string& what) {
    const nlohmann::json doc = parseJsonDocument(jsonText, what);
    const nlohmann::json* preset = &doc;
    if (doc.is_array()) {
        if (doc.empty()) throw Error(fmt(what, ": expected a non-empty list of preset objects"));
        preset = &doc[0];
        if (!preset->is_object())
            throw Error(fmt(what, ": [0]: expected a preset object, got ", typeName(*preset)));
    } else if (!doc.is_object()) {
        throw Error(fmt(what, ": expected a preset object or a list of preset objects, got ",
                        typeName(doc)));
    }

    TransferFunctionSpec spec;
    if (preset->contains("Name")) {
        if (!(*preset)["Name"].is_string())
            throw Error(fmt(what, ": Name: expected a string, got ", typeName((*preset)["Name"])));
        spec.name = (*preset)["Name"].get<std::string>();
    }
    if (preset->contains("ColorSpace"))
        spec.colorSpace = parseColorSpace((*preset)["ColorSpace"], what);
    // "NanColor" and ParaView's other keys (Creator, Source, …) are accepted and ignored.

    if (!preset->contains("RGBPoints"))
        throw Error(fmt(what, ": RGBPoints: missing; expected [x, r, g, b, ...]"));
    const std::vector<double> rgb = numberArray(*preset, "RGBPoints", what);
    if (rgb.size() % 4 != 0 || rgb.empty())
        throw Error(fmt(what,
                        ": RGBPoints: expected [x, r, g, b, ...] with a multiple of 4 "
                        "numbers (at least one point), got ",
                        rgb.size(), " numbers"));
    for (std::size_t i = 0; i < rgb.size() / 4; ++i) {
        ColorPoint p;
        p.x = rgb[4 * i];
        p.rgb = {rgb[4 * i + 1], rgb[4 * i + 2], rgb[4 * i + 3]};
        checkUnit(what, "RGBPoints", i, "r", p.rgb.r);
        checkUnit(what, "RGBPoints", i, "g", p.rgb.g);
        checkUnit(what, "RGBPoints", i, "b", p.rgb.b);
        spec.colors.push_back(p);
    }
    checkSorted(what, "RGBPoints", spec.colors);

    if (preset->contains("Points")) spec.opacities = opacityPoints(*preset, what);
    return spec;
}

TransferFunctionSpec readTransferFunction(const std::string& path) {
    return parseTransferFunction(readText(path), path);
}

std::vector<OpacityPoint> readOpacityPoints(const std::string& path) {
    return parseOpacityPoints(readText(path), path);
}

std::vector<OpacityPoint> parseOpacityPoints(const std::string& jsonText, const std::string& path) {
    const nlohmann::json doc = parseJsonDocument(jsonText, path);
    const nlohmann::json* object = &doc;
    if (doc.is_array()) {
        if (doc.empty() || !doc[0].is_object())
            throw Error(fmt(path, ": expected an object with \"Points\" or a list of them"));
        object = &doc[0];
    }
    if (!object->is_object())
        throw Error(fmt(path, ": expected an object with \"Points\", got ", typeName(*object)));
    if (!object->contains("Points"))
        throw Error(
            fmt(path, ": Points: missing; expected [g, opacity, midpoint, sharpness, ...]"));
    return opacityPoints(*object, path);
}

double evaluateOpacity(const std::vector<OpacityPoint>& points, double x) {
    KDSWAP_CHECK(!points.empty());
    return evalOpacity(points, x);
}

TransferFunction::TransferFunction(const TransferFunctionSpec& spec) {
    KDSWAP_CHECK(!spec.colors.empty());
    for (std::size_t i = 1; i < spec.colors.size(); ++i)
        KDSWAP_CHECK_LE(spec.colors[i - 1].x, spec.colors[i].x);
    for (std::size_t i = 1; i < spec.opacities.size(); ++i)
        KDSWAP_CHECK_LE(spec.opacities[i - 1].x, spec.opacities[i].x);

    // The table spans both maps; a single value is widened so the range is not empty.
    double lo = spec.colors.front().x, hi = spec.colors.back().x;
    if (!spec.opacities.empty()) {
        lo = std::min(lo, spec.opacities.front().x);
        hi = std::max(hi, spec.opacities.back().x);
    }
    if (!(lo < hi)) hi = lo + 1e-6 * std::max(1.0, std::abs(lo));
    rangeMin_ = lo;
    rangeMax_ = hi;

    // Without Points, opacity ramps linearly from 0 at the low end to 1 at the high end.
    std::vector<OpacityPoint> opacities = spec.opacities;
    if (opacities.empty()) opacities = {{lo, 0.0, 0.5, 0.0}, {hi, 1.0, 0.5, 0.0}};

    // Entry i at x = lo + i·(hi − lo)/(N − 1), the last exactly at hi.
    table_.resize(kTableSize);
    for (int i = 0; i < kTableSize; ++i) {
        const double x = i == kTableSize - 1 ? hi : lo + (double(i) * (hi - lo)) / (kTableSize - 1);
        const glm::dvec3 c = evalColor(spec.colors, spec.colorSpace, x);
        table_[i] = glm::vec4(glm::vec3(c), static_cast<float>(evalOpacity(opacities, x)));
    }
    buildRangeMax();
}

}  // namespace kdswap
