// Seed sets (see seeds.h).
#include "src/flow/seeds.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "src/log.h"
#include "src/parse.h"

namespace kdswap {
namespace {

// splitmix64 (Steele, Lea and Flood 2014): a well-mixed 64-bit hash of a counter.
std::uint64_t mix(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

// A uniform number in [0, 1) from (random, voxel, which).
double unit(std::uint64_t random, std::uint64_t voxel, std::uint64_t which) {
    const std::uint64_t h = mix(mix(mix(random) ^ voxel) ^ which);
    return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);  // 53 bits
}

int positiveCount(double v, const std::string& what) {
    if (v != std::floor(v) || v < 1 || v > 1e7)
        throw Error(fmt(what, ": ", v, ": expected a whole number from 1 to 10^7"));
    return static_cast<int>(v);
}

}  // namespace

SeedSpec parseSeeds(const std::string& text) {
    SeedSpec s;
    s.text = text;
    const std::size_t colon = text.find(':');
    const std::string kind = text.substr(0, colon);
    const std::string rest = colon == std::string::npos ? "" : text.substr(colon + 1);
    const std::string what = fmt("--seeds '", text, "'");
    if (kind == "line") {
        const auto v = parseNumbers(rest, what, 7, "line:x0,y0,z0,x1,y1,z1,n");
        s.kind = SeedSpec::Kind::Line;
        s.a = {v[0], v[1], v[2]};
        s.b = {v[3], v[4], v[5]};
        s.counts.x = positiveCount(v[6], what + " n");
    } else if (kind == "grid") {
        const auto v = parseNumbers(rest, what, 3, "grid:nx,ny,nz");
        s.kind = SeedSpec::Kind::Grid;
        for (int a = 0; a < 3; ++a)
            s.counts[a] = positiveCount(v[static_cast<std::size_t>(a)], what);
    } else if (kind == "plane") {
        const std::size_t eq = rest.find('=');
        const std::string axis = rest.substr(0, eq);
        if (eq == std::string::npos || (axis != "x" && axis != "y" && axis != "z"))
            throw Error(fmt(what, ": expected plane:AXIS=V,NU,NV with AXIS x, y or z"));
        const auto v = parseNumbers(rest.substr(eq + 1), what, 3, "plane:AXIS=V,NU,NV");
        s.kind = SeedSpec::Kind::Plane;
        s.axis = axis[0] - 'x';
        s.a[s.axis] = v[0];
        s.counts.x = positiveCount(v[1], what);
        s.counts.y = positiveCount(v[2], what);
    } else if (kind == "point") {
        s.kind = SeedSpec::Kind::Point;
        s.a = parseVec3(rest, what);
    } else if (kind == "points") {
        if (rest.empty()) throw Error(fmt(what, ": expected points:FILE"));
        s.kind = SeedSpec::Kind::Points;
        s.file = rest;
    } else if (kind == "density") {
        const std::size_t second = rest.find(':');
        const std::string n = rest.substr(0, second);
        s.kind = SeedSpec::Kind::Density;
        if (!parseLong(n, &s.density) || s.density < 1 || s.density > 100000000)
            throw Error(fmt(what, ": expected density:N[:FIELD] with N from 1 to 10^8"));
        if (second != std::string::npos && !parseDerivedField(rest.substr(second + 1), &s.field))
            throw Error(fmt(what, ": field '", rest.substr(second + 1), "': expected one of ",
                            derivedFieldNames()));
    } else {
        throw Error(fmt(what,
                        ": expected line:..., grid:..., plane:..., point:..., points:FILE "
                        "or density:N[:FIELD] (docs/flow.md)"));
    }
    return s;
}

std::vector<glm::dvec3> explicitSeeds(const SeedSpec& s, const Box3d& domain) {
    std::vector<glm::dvec3> out;
    const glm::dvec3 e = domain.extent();
    switch (s.kind) {
        case SeedSpec::Kind::Line:
            for (int i = 0; i < s.counts.x; ++i) {
                const double f = s.counts.x == 1 ? 0.0 : double(i) / (s.counts.x - 1);
                out.push_back(s.a + (s.b - s.a) * f);
            }
            break;
        case SeedSpec::Kind::Grid:
            for (int k = 0; k < s.counts.z; ++k)
                for (int j = 0; j < s.counts.y; ++j)
                    for (int i = 0; i < s.counts.x; ++i)
                        out.push_back(domain.lo +
                                      e * ((glm::dvec3(i, j, k) + 0.5) / glm::dvec3(s.counts)));
            break;
        case SeedSpec::Kind::Plane: {
            const int u = (s.axis + 1) % 3, v = (s.axis + 2) % 3;
            for (int j = 0; j < s.counts.y; ++j)
                for (int i = 0; i < s.counts.x; ++i) {
                    glm::dvec3 p(0.0);
                    p[s.axis] = s.a[s.axis];
                    p[u] = domain.lo[u] + e[u] * (i + 0.5) / s.counts.x;
                    p[v] = domain.lo[v] + e[v] * (j + 0.5) / s.counts.y;
                    out.push_back(p);
                }
            break;
        }
        case SeedSpec::Kind::Point:
            out.push_back(s.a);
            break;
        case SeedSpec::Kind::Points: {
            std::ifstream in(s.file);
            if (!in) throw Error(fmt(s.file, ": cannot read the seed points"));
            std::string line;
            for (int number = 1; std::getline(in, line); ++number) {
                line = line.substr(0, line.find('#'));
                std::istringstream words(line);
                std::vector<double> v;
                for (std::string w; words >> w;) {
                    double d = 0.0;
                    if (!parseDouble(w, &d) || !std::isfinite(d))
                        throw Error(fmt(s.file, ": line ", number, ": '", w,
                                        "' is not a number: expected x y z"));
                    v.push_back(d);
                }
                if (v.empty()) continue;
                if (v.size() != 3)
                    throw Error(
                        fmt(s.file, ": line ", number, ": ", v.size(), " numbers: expected x y z"));
                out.emplace_back(v[0], v[1], v[2]);
            }
            if (out.empty()) throw Error(fmt(s.file, ": no seed points: expected lines of x y z"));
            break;
        }
        case SeedSpec::Kind::Density:
            KDSWAP_CHECK(false);
            break;
    }
    return out;
}

long long quantizedWeight(double magnitude, double largest) {
    if (!(largest > 0.0) || !std::isfinite(magnitude)) return 0;
    return std::llround(std::fabs(magnitude) / largest * kWeightScale);
}

std::vector<Seed> densitySeeds(long long n, const std::vector<double>& weights, const Box3i& owned,
                               glm::ivec3 dims, double largest, long long total,
                               std::uint64_t random) {
    std::vector<Seed> out;
    KDSWAP_CHECK_EQ(static_cast<long long>(weights.size()), owned.voxelCount());
    if (total <= 0) return out;
    std::size_t i = 0;
    for (int z = owned.lo.z; z < owned.hi.z; ++z)
        for (int y = owned.lo.y; y < owned.hi.y; ++y)
            for (int x = owned.lo.x; x < owned.hi.x; ++x, ++i) {
                const long long q = quantizedWeight(weights[i], largest);
                if (q == 0) continue;
                const std::uint64_t voxel =
                    (static_cast<std::uint64_t>(z) * dims.y + y) * dims.x + x;
                const double share =
                    static_cast<double>(n) * static_cast<double>(q) / static_cast<double>(total);
                const int count =
                    std::min(64, static_cast<int>(std::floor(share + unit(random, voxel, 0))));
                for (int k = 0; k < count; ++k) {
                    // Uniform in the voxel's cell, [v − ½, v + ½) clamped to the grid.
                    glm::dvec3 p;
                    for (int a = 0; a < 3; ++a) {
                        const double v = glm::ivec3(x, y, z)[a];
                        const double lo = std::max(v - 0.5, 0.0);
                        const double hi = std::min(v + 0.5, dims[a] - 1.0);
                        p[a] = lo + (hi - lo) * unit(random, voxel, 1 + 3 * k + a);
                    }
                    out.push_back({voxel * 64 + static_cast<std::uint64_t>(k), p});
                }
            }
    return out;
}

}  // namespace kdswap
