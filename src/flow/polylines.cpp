// Assembling and writing lines (see polylines.h).
#include "src/flow/polylines.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "src/log.h"

namespace kdswap {

long long Polylines::vertexCount() const {
    long long n = 0;
    for (const Polyline& l : lines) n += static_cast<long long>(l.vertices.size());
    return n;
}

Polylines assembleLines(std::vector<LinePiece> pieces) {
    std::sort(pieces.begin(), pieces.end(), [](const LinePiece& a, const LinePiece& b) {
        return a.key != b.key ? a.key < b.key : a.piece < b.piece;
    });
    Polylines out;
    for (std::size_t i = 0; i < pieces.size(); ++i) {
        LinePiece& p = pieces[i];
        if (out.lines.empty() || out.lines.back().key != p.key || i == 0) {
            KDSWAP_CHECK_EQ(p.piece, 0);
            out.lines.push_back({p.key, {}, LineEnd::Running});
        } else {
            KDSWAP_CHECK_EQ(p.piece, pieces[i - 1].piece + 1);
            KDSWAP_CHECK(out.lines.back().end == LineEnd::Running);
        }
        Polyline& line = out.lines.back();
        line.vertices.insert(line.vertices.end(), p.vertices.begin(), p.vertices.end());
        line.end = p.end;
    }
    for (const Polyline& l : out.lines) KDSWAP_CHECK(l.end != LineEnd::Running);
    return out;
}

namespace {

// The appended block of one array: its UInt64 byte count, then its bytes.
template <class T>
void appendArray(std::string& blocks, const std::vector<T>& values) {
    const std::uint64_t bytes = values.size() * sizeof(T);
    blocks.append(reinterpret_cast<const char*>(&bytes), sizeof bytes);
    blocks.append(reinterpret_cast<const char*>(values.data()), bytes);
}

}  // namespace

void writePolyData(const std::string& path, const Polylines& lines) {
    std::vector<double> points, length, time;
    std::vector<float> speed, scalar;
    std::vector<std::int64_t> connectivity, offsets, seedId;
    std::vector<std::int32_t> termination;
    std::int64_t n = 0;
    for (std::size_t l = 0; l < lines.lines.size(); ++l) {
        const Polyline& line = lines.lines[l];
        for (const LineVertex& v : line.vertices) {
            points.insert(points.end(), {v.x.x, v.x.y, v.x.z});
            length.push_back(v.length);
            time.push_back(v.t);
            speed.push_back(v.speed);
            scalar.push_back(v.scalar);
            connectivity.push_back(n++);
        }
        offsets.push_back(n);
        seedId.push_back(static_cast<std::int64_t>(l));
        termination.push_back(static_cast<std::int32_t>(line.end));
    }
    std::ostringstream xml;
    std::string blocks;
    long long offset = 0;
    const auto array = [&](const char* type, const char* name, int components, auto& values) {
        xml << "        <DataArray type=\"" << type << "\" Name=\"" << name << "\"";
        if (components > 1) xml << " NumberOfComponents=\"" << components << "\"";
        xml << " format=\"appended\" offset=\"" << offset << "\"/>\n";
        const std::size_t before = blocks.size();
        appendArray(blocks, values);
        offset += static_cast<long long>(blocks.size() - before);
    };
    xml << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
           "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PolyData>\n"
        << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"0\" NumberOfLines=\""
        << lines.lines.size() << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
        << "      <PointData Scalars=\"Speed\">\n";
    array("Float32", "Speed", 1, speed);
    array("Float64", "ArcLength", 1, length);
    array("Float64", "IntegrationTime", 1, time);
    if (!lines.scalarName.empty()) array("Float32", lines.scalarName.c_str(), 1, scalar);
    xml << "      </PointData>\n      <CellData>\n";
    array("Int64", "SeedId", 1, seedId);
    array("Int32", "Termination", 1, termination);
    xml << "      </CellData>\n      <Points>\n";
    array("Float64", "Points", 3, points);
    xml << "      </Points>\n      <Lines>\n";
    array("Int64", "connectivity", 1, connectivity);
    array("Int64", "offsets", 1, offsets);
    xml << "      </Lines>\n    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _";
    const std::string temporary = path + ".part";
    {
        std::ofstream out(temporary, std::ios::binary);
        out << xml.str() << blocks << "\n  </AppendedData>\n</VTKFile>\n";
        out.close();
        if (!out) {
            std::remove(temporary.c_str());
            throw Error(fmt(path, ": write failed"));
        }
    }
    if (std::rename(temporary.c_str(), path.c_str()) != 0) {
        std::remove(temporary.c_str());
        throw Error(fmt(path, ": cannot move the written file into place"));
    }
}

}  // namespace kdswap
