// Seeds: the explicit sets where they were asked for; density seeds that do not depend on how the
// grid is split among ranks, and whose number per slab follows the seeding field's integral
// there (the feature-enhancement paper's rule); and lines assembled from pieces and written as
// VTK PolyData.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "src/flow/polylines.h"
#include "src/flow/seeds.h"
#include "src/io/volume_io.h"
#include "src/kd_tree.h"
#include "src/log.h"
#include "tests/src/volume_test_files.h"

namespace kdswap {
namespace {

TEST(FlowSeeds, ExplicitSetsLieWhereTheyWereAskedFor) {
    const Box3d domain{glm::dvec3(-1.0), glm::dvec3(1.0)};
    const auto line = explicitSeeds(parseSeeds("line:0,0,0,1,0.5,0,3"), domain);
    ASSERT_EQ(line.size(), 3u);
    EXPECT_EQ(line[1], glm::dvec3(0.5, 0.25, 0.0));
    EXPECT_EQ(line[2], glm::dvec3(1.0, 0.5, 0.0));
    const auto grid = explicitSeeds(parseSeeds("grid:2,3,4"), domain);
    ASSERT_EQ(grid.size(), 24u);
    EXPECT_LT(glm::length(grid[0] - glm::dvec3(-0.5, -2.0 / 3.0, -0.75)), 1e-15);
    const auto plane = explicitSeeds(parseSeeds("plane:y=0.25,4,2"), domain);
    ASSERT_EQ(plane.size(), 8u);
    for (const glm::dvec3& p : plane) EXPECT_EQ(p.y, 0.25);
    EXPECT_EQ(plane[0], glm::dvec3(-0.5, 0.25, -0.75));  // u = z, v = x after y
    const std::string file = test::tmpPath("seeds_" + std::to_string(::getpid()) + ".txt");
    test::spit(file, "# seeds\n0.1 0.2 0.3\n\n-0.5 0 1e-1  # last\n");
    const auto points = explicitSeeds(parseSeeds("points:" + file), domain);
    ASSERT_EQ(points.size(), 2u);
    EXPECT_EQ(points[1], glm::dvec3(-0.5, 0.0, 0.1));
    EXPECT_EQ(parseSeeds("density:500:vorticity-magnitude").field,
              DerivedField::VorticityMagnitude);
}

TEST(FlowSeeds, BadSpecsAreOneLine) {
    for (const auto& [spec, needle] :
         {std::pair<std::string, std::string>{"line:0,0,0,1,1", "line:x0,y0,z0,x1,y1,z1,n"},
          {"grid:2,0,2", "expected a whole number"},
          {"plane:w=0,2,2", "AXIS x, y or z"},
          {"density:0", "N from 1 to 10^8"},
          {"density:10:curl", "expected one of speed"},
          {"random:5", "expected line:"}}) {
        try {
            parseSeeds(spec);
            ADD_FAILURE() << spec;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("--seeds '" + spec + "'"), std::string::npos);
        }
    }
}

// |field| over `box` of a generator, and the seeds of each leaf of a `ranks`-leaf tree.
std::vector<Seed> seedsOverRanks(const std::string& spec, long long n, int ranks) {
    auto source = openScalarVolume(spec, nullptr, "speed");
    const VolumeInfo& info = source->info();
    const KdTree tree(info.dims, ranks);
    std::vector<std::vector<double>> weights;
    double largest = 0.0;
    for (int leaf = 0; leaf < ranks; ++leaf) {
        const VolumeRegion r = source->read(tree.leafBox(leaf));
        weights.emplace_back(r.values.begin(), r.values.end());
        for (double w : weights.back()) largest = std::max(largest, w);
    }
    long long total = 0;
    for (const auto& w : weights)
        for (double v : w) total += quantizedWeight(v, largest);
    std::vector<Seed> all;
    for (int leaf = 0; leaf < ranks; ++leaf) {
        const auto s = densitySeeds(n, weights[static_cast<std::size_t>(leaf)], tree.leafBox(leaf),
                                    info.dims, largest, total, 7);
        all.insert(all.end(), s.begin(), s.end());
    }
    std::sort(all.begin(), all.end(), [](const Seed& a, const Seed& b) { return a.key < b.key; });
    return all;
}

TEST(FlowSeeds, DensitySeedsDoNotDependOnTheRankCount) {
    const std::vector<Seed> one = seedsOverRanks("abc:24", 3000, 1);
    EXPECT_NEAR(static_cast<double>(one.size()), 3000.0, 3.0 * std::sqrt(3000.0));
    for (int ranks : {2, 3, 8}) {
        const std::vector<Seed> many = seedsOverRanks("abc:24", 3000, ranks);
        ASSERT_EQ(many.size(), one.size()) << ranks;
        for (std::size_t i = 0; i < one.size(); ++i) {
            ASSERT_EQ(many[i].key, one[i].key);
            ASSERT_EQ(many[i].index, one[i].index);
        }
    }
}

TEST(FlowSeeds, DensityFollowsTheSpeedSlabBySlab) {
    // shear: |v| = (x + 1)/2 grows linearly along x. 2·10⁴ seeds in 16 slabs: each slab's count
    // against its integrated speed, r ≥ 0.99 (counts uniform in x would give r near 0).
    const std::vector<Seed> seeds = seedsOverRanks("shear:64", 20000, 3);
    constexpr int kSlabs = 16;
    std::vector<double> count(kSlabs, 0.0), speed(kSlabs, 0.0);
    for (const Seed& s : seeds)
        count[std::min(kSlabs - 1, static_cast<int>(s.index.x / 63.0 * kSlabs))] += 1.0;
    for (int x = 0; x < 64; ++x) {
        // The voxel's cell, clamped to the grid, split among the slabs it spans.
        const double lo = std::max(x - 0.5, 0.0), hi = std::min(x + 0.5, 63.0);
        const double v = 0.5 * (-1.0 + 2.0 * x / 63.0 + 1.0);
        for (int k = 0; k < kSlabs; ++k) {
            const double a = std::max(lo, k * 63.0 / kSlabs),
                         b = std::min(hi, (k + 1) * 63.0 / kSlabs);
            if (b > a) speed[static_cast<std::size_t>(k)] += v * (b - a);
        }
    }
    double mc = 0, ms = 0;
    for (int k = 0; k < kSlabs; ++k) mc += count[k] / kSlabs, ms += speed[k] / kSlabs;
    double cs = 0, cc = 0, ss = 0;
    for (int k = 0; k < kSlabs; ++k) {
        cs += (count[k] - mc) * (speed[k] - ms);
        cc += (count[k] - mc) * (count[k] - mc);
        ss += (speed[k] - ms) * (speed[k] - ms);
    }
    const double r = cs / std::sqrt(cc * ss);
    std::printf("density seeds: %zu, slab correlation with the integrated speed r = %.4f\n",
                seeds.size(), r);
    EXPECT_GE(r, 0.99);
    EXPECT_GT(count[kSlabs - 1], 5.0 * count[1]) << "the fast side gets most";
}

TEST(FlowPolylines, PiecesJoinInOrderAndTheFileHoldsThem) {
    // Three lines in pieces, out of order.
    std::vector<LinePiece> pieces;
    const auto piece = [&](std::uint64_t key, int index, int first, int n, LineEnd end) {
        LinePiece p;
        p.key = key;
        p.piece = index;
        p.end = end;
        for (int i = 0; i < n; ++i) {
            LineVertex v;
            v.x = glm::dvec3(key, first + i, 0.0);
            p.vertices.push_back(v);
        }
        pieces.push_back(p);
    };
    piece(7, 1, 3, 2, LineEnd::MaxSteps);
    piece(2, 0, 0, 4, LineEnd::DomainEdge);
    piece(7, 0, 0, 3, LineEnd::Running);
    piece(9, 0, 0, 1, LineEnd::LowSpeed);
    Polylines lines = assembleLines(pieces);
    ASSERT_EQ(lines.lines.size(), 3u);
    EXPECT_EQ(lines.lines[1].key, 7u);
    ASSERT_EQ(lines.lines[1].vertices.size(), 5u);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(lines.lines[1].vertices[i].x.y, i);
    EXPECT_EQ(lines.lines[1].end, LineEnd::MaxSteps);
    lines.scalarName = "q-criterion";
    const std::string path = test::tmpPath("lines_" + std::to_string(::getpid()) + ".vtp");
    writePolyData(path, lines);
    const std::string text = test::slurp(path);
    EXPECT_NE(text.find("NumberOfPoints=\"10\""), std::string::npos);
    EXPECT_NE(text.find("NumberOfLines=\"3\""), std::string::npos);
    EXPECT_NE(text.find("Name=\"q-criterion\""), std::string::npos);
    // The offsets array: its UInt64 byte count, then 4, 9, 10.
    const std::size_t at = text.find("Name=\"offsets\" format=\"appended\" offset=\"");
    ASSERT_NE(at, std::string::npos);
    const long long offset = std::stoll(text.substr(at + 41));
    const std::size_t data = text.find('_', text.find("<AppendedData")) + 1;
    std::uint64_t bytes = 0;
    std::int64_t offsets[3];
    std::memcpy(&bytes, text.data() + data + offset, 8);
    std::memcpy(offsets, text.data() + data + offset + 8, 24);
    EXPECT_EQ(bytes, 24u);
    EXPECT_EQ(offsets[0], 4);
    EXPECT_EQ(offsets[1], 9);
    EXPECT_EQ(offsets[2], 10);
    EXPECT_TRUE(test::slurp(path + ".part").empty()) << "no temporary left";
}

}  // namespace
}  // namespace kdswap
