// Traced lines, whole, as the host assembles them from the ranks' pieces, and their file: VTK XML
// PolyData (.vtp, appended raw, UInt64 headers) that ParaView opens, with the points of each line
// in order from its seed, the point data Speed, ArcLength, IntegrationTime and the chosen scalar,
// and the cell data SeedId and Termination (LineEnd's code).
#pragma once

#include <string>
#include <vector>

#include "src/flow/streamline_tracer.h"

namespace kdswap {

struct Polyline {
    std::uint64_t key = 0;
    std::vector<LineVertex> vertices;
    LineEnd end = LineEnd::Running;
};

struct Polylines {
    std::vector<Polyline> lines;  // in key order
    std::string scalarName;       // the vertices' scalar ("" : none written)
    long long vertexCount() const;
};

// Joins pieces into lines: by key, each line's pieces in order. Checks that every line has its
// pieces 0…n−1 once each and ends in its last.
Polylines assembleLines(std::vector<LinePiece> pieces);

// Writes the .vtp under a temporary name and renames it into place: a failed write leaves
// nothing. Throws kdswap::Error naming the file.
void writePolyData(const std::string& path, const Polylines& lines);

}  // namespace kdswap
