// Derived scalars of vector fields against their analytic values: solid-body rotation (a linear
// field, which central differences differentiate exactly: ω = (0, 0, 2), Q = 1, λ2 = −1), the
// helix (helicity v·ω = 0.4), ABC flow (a Beltrami field: ω = πv, so |ω| = π|v| and the helicity
// π|v|², to the differences' O(Δx²)), Taylor–Green (divergence-free); and a brick's derived
// voxels equal the whole grid's, for the ranks' renders to agree.
#include "src/flow/derived_fields.h"

#include <gtest/gtest.h>

#include <cmath>

#include "src/flow/vector_fields.h"
#include "src/io/volume_io.h"
#include "src/log.h"

namespace kdswap {
namespace {

constexpr double kPi = 3.14159265358979323846;

VolumeRegion whole(const std::string& spec, const std::string& derive) {
    auto source = openScalarVolume(spec, nullptr, derive);
    return source->read(source->info().indexBox());
}

// The largest |value − expected(world)| over the voxels `margin` or more from the grid's faces.
double worst(const std::string& spec, const std::string& derive, int margin,
             double (*expected)(glm::dvec3)) {
    auto source = openScalarVolume(spec, nullptr, derive);
    const VolumeInfo& info = source->info();
    const VolumeRegion r = source->read(info.indexBox());
    double largest = 0.0;
    for (int z = margin; z < info.dims.z - margin; ++z)
        for (int y = margin; y < info.dims.y - margin; ++y)
            for (int x = margin; x < info.dims.x - margin; ++x) {
                const glm::ivec3 p(x, y, z);
                const double e = expected(info.worldFromIndex(glm::dvec3(p)));
                largest = std::max(largest, std::fabs(r.at(p) - e));
            }
    return largest;
}

TEST(DerivedFields, RotationsGradientIsExact) {
    // Everywhere, the faces included: one-sided differences are exact for a linear field too.
    EXPECT_LT(worst("rotation:17", "vorticity-z", 0, [](glm::dvec3) { return 2.0; }), 1e-5);
    EXPECT_LT(worst("rotation:17", "vorticity-x", 0, [](glm::dvec3) { return 0.0; }), 1e-5);
    EXPECT_LT(worst("rotation:17", "vorticity-magnitude", 0, [](glm::dvec3) { return 2.0; }), 1e-5);
    EXPECT_LT(worst("rotation:17", "q-criterion", 0, [](glm::dvec3) { return 1.0; }), 1e-5);
    EXPECT_LT(worst("rotation:17", "lambda2", 0, [](glm::dvec3) { return -1.0; }), 1e-5);
    EXPECT_LT(worst("rotation:17", "divergence", 0, [](glm::dvec3) { return 0.0; }), 1e-5);
    EXPECT_LT(worst("rotation:17", "helicity", 0, [](glm::dvec3) { return 0.0; }), 1e-5);
    EXPECT_LT(worst("helix:17", "helicity", 0, [](glm::dvec3) { return 0.4; }), 1e-5);
    EXPECT_LT(worst("rotation:17", "speed", 0, [](glm::dvec3 p) { return std::hypot(p.x, p.y); }),
              1e-6);
}

TEST(DerivedFields, AbcIsBeltramiToSecondOrder) {
    // Central differences of sin(πx) err by (πΔx)²/6 relatively: 1.6e-3 at 64³, where |ω| is
    // up to π·3.15; 0.05 catches a missing π, a wrong sign or a one-sided stencil inside.
    const auto curl = [](glm::dvec3 p) { return kPi * glm::length(abcField(p)); };
    const auto helicity = [](glm::dvec3 p) { return kPi * glm::dot(abcField(p), abcField(p)); };
    EXPECT_LT(worst("abc:64", "vorticity-magnitude", 1, curl), 0.05);
    EXPECT_LT(worst("abc:64", "helicity", 1, helicity), 0.1);
    EXPECT_LT(worst("taylor-green:64", "divergence", 1, [](glm::dvec3) { return 0.0; }), 0.02);
    EXPECT_GT(worst("taylor-green:64", "q-criterion", 1, [](glm::dvec3) { return 0.0; }), 1.0)
        << "Q is not zero for Taylor–Green: the comparison above can fail";
}

TEST(DerivedFields, ABricksVoxelsEqualTheWholeGrids) {
    for (const char* derive : {"q-criterion", "lambda2", "vorticity-magnitude", "helicity"}) {
        const VolumeRegion all = whole("abc:20", derive);
        auto source = openScalarVolume("abc:20", nullptr, derive);
        for (const Box3i& box : {Box3i{{0, 0, 0}, {7, 20, 20}}, Box3i{{7, 3, 5}, {20, 11, 13}}}) {
            const VolumeRegion part = source->read(box);
            for (int z = box.lo.z; z < box.hi.z; ++z)
                for (int y = box.lo.y; y < box.hi.y; ++y)
                    for (int x = box.lo.x; x < box.hi.x; ++x)
                        ASSERT_EQ(part.at({x, y, z}), all.at({x, y, z})) << derive;
        }
    }
}

TEST(DerivedFields, AVectorFieldIsItsSpeedUnlessOneIsNamed) {
    auto source = openScalarVolume("rotation:9", nullptr, "");
    EXPECT_EQ(source->info().components, 1);
    EXPECT_NEAR(source->read(source->info().indexBox()).at({8, 4, 4}), 1.0, 1e-6);
    EXPECT_EQ(openVolume("rotation:9", nullptr)->info().components, 3);
}

TEST(DerivedFields, BadNamesAndScalarVolumesAreOneLine) {
    try {
        openScalarVolume("rotation:9", nullptr, "curliness");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("expected one of speed, vorticity-x"),
                  std::string::npos)
            << e.what();
    }
    try {
        openScalarVolume("sphere:9", nullptr, "speed");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("holds scalars"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace kdswap
