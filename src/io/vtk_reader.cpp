// Legacy VTK files (.vtk), the "structured points" image data of VTK and ParaView: a strict
// parser of the header (version line, title, ASCII or BINARY, DATASET STRUCTURED_POINTS with
// DIMENSIONS, SPACING or ASPECT_RATIO and ORIGIN, then POINT_DATA and one SCALARS array of one
// component, or one VECTORS array: a vector field), and the matching writer. BINARY data
// (big-endian, as VTK writes it) is read by byte ranges like NRRD; ASCII data is parsed forward
// to the end of the requested region, keeping only its voxels. Anything else (other datasets,
// field data first, cell data, scalars of several components) is one kdswap::Error line.
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "src/io/volume_io_detail.h"
#include "src/log.h"

namespace kdswap::detail {
namespace {

// VTK's legacy type names (vtkDataReader::ReadArray), and the sized ones of file version 5.
bool vtkType(const std::string& name, ScalarType* type) {
    static const std::map<std::string, ScalarType> names = {
        {"unsigned_char", ScalarType::U8},  {"char", ScalarType::I8},
        {"signed_char", ScalarType::I8},    {"unsigned_short", ScalarType::U16},
        {"short", ScalarType::I16},         {"unsigned_int", ScalarType::U32},
        {"int", ScalarType::I32},           {"float", ScalarType::F32},
        {"double", ScalarType::F64},        {"vtktypeuint8", ScalarType::U8},
        {"vtktypeint8", ScalarType::I8},    {"vtktypeuint16", ScalarType::U16},
        {"vtktypeint16", ScalarType::I16},  {"vtktypeuint32", ScalarType::U32},
        {"vtktypeint32", ScalarType::I32},  {"vtktypefloat32", ScalarType::F32},
        {"vtktypefloat64", ScalarType::F64}};
    return typeOfName(names, name, type);
}

const char* vtkTypeName(ScalarType type) {
    switch (type) {
        case ScalarType::U8:
            return "unsigned_char";
        case ScalarType::I8:
            return "char";
        case ScalarType::U16:
            return "unsigned_short";
        case ScalarType::I16:
            return "short";
        case ScalarType::U32:
            return "unsigned_int";
        case ScalarType::I32:
            return "int";
        case ScalarType::F32:
            return "float";
        case ScalarType::F64:
            return "double";
    }
    return "";
}

std::string upper(std::string s) {
    for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

// Three numbers after a keyword: "DIMENSIONS 64 64 32".
glm::dvec3 triple(const std::vector<std::string>& w, const std::string& where) {
    glm::dvec3 v(0.0);
    if (w.size() != 4) throw Error(fmt(where, ": expected ", w[0], " and three numbers"));
    for (int i = 0; i < 3; ++i)
        if (!parseDouble(w[static_cast<std::size_t>(i) + 1], &v[i]) || !std::isfinite(v[i]))
            throw Error(
                fmt(where, ": '", w[static_cast<std::size_t>(i) + 1], "' is not a finite number"));
    return v;
}

// ASCII voxel data: whitespace-separated numbers from `offset`, read forward to the end of the
// requested box; only the box's values are kept.
class AsciiSource final : public VolumeSource {
  public:
    AsciiSource(VolumeInfo info, std::string path, long long offset)
        : info_(std::move(info)), path_(std::move(path)), offset_(offset) {}
    const VolumeInfo& info() const override { return info_; }

    VolumeRegion read(const Box3i& box) override {
        checkRegion(info_, box);
        const glm::ivec3 d = info_.dims;
        const auto indexOf = [&](int x, int y, int z) {
            return (static_cast<long long>(z) * d.y + y) * d.x + x;
        };
        const long long last = indexOf(box.hi.x - 1, box.hi.y - 1, box.hi.z - 1);
        const int c = info_.components;
        VolumeRegion region;
        region.box = box;
        region.components = c;
        region.values.resize(static_cast<std::size_t>(box.voxelCount() * c));
        std::ifstream in(path_, std::ios::binary);
        in.seekg(offset_);
        if (!in) throw Error(fmt(path_, ": cannot read"));
        std::string token;
        float* out = region.values.data();
        for (long long k = 0; k < (last + 1) * c; ++k) {
            if (!(in >> token))
                throw Error(fmt(path_, ": truncated: expected ", info_.voxelCount() * c,
                                " ASCII values, found ", k));
            const long long i = k / c;  // the voxel
            const long long x = i % d.x, y = (i / d.x) % d.y,
                            z = i / (static_cast<long long>(d.x) * d.y);
            if (x < box.lo.x || x >= box.hi.x || y < box.lo.y || y >= box.hi.y || z < box.lo.z)
                continue;
            double v = 0.0;
            if (!parseDouble(token, &v))
                throw Error(fmt(path_, ": value ", k, " '", token, "' is not a number"));
            *out++ =
                std::isfinite(v) ? static_cast<float>(v) : std::numeric_limits<float>::quiet_NaN();
        }
        return region;
    }

  private:
    VolumeInfo info_;
    std::string path_;
    long long offset_ = 0;
};

}  // namespace

std::unique_ptr<VolumeSource> openVtk(const std::string& path) {
    fileSize(path);  // missing or unreadable: one line
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(fmt(path, ": cannot read"));
    long long offset = 0;
    int lineNumber = 0;
    // The next line (without its end), its number and the offset after it; false at the end.
    const auto next = [&](std::string* line) {
        if (!std::getline(in, *line)) return false;
        ++lineNumber;
        offset += static_cast<long long>(line->size()) + 1;
        if (!line->empty() && line->back() == '\r') line->pop_back();
        if (line->size() > 4096 || offset > (1 << 20))
            throw Error(fmt(path, ": line ", lineNumber, ": longer than a legacy VTK header has"));
        return true;
    };
    // The next line that is not blank, split into words.
    const auto keywordLine = [&](const char* expected) {
        std::string line;
        while (next(&line))
            if (!headerWords(line).empty()) return headerWords(line);
        throw Error(fmt(path, ": truncated: expected ", expected, " after line ", lineNumber));
    };

    std::string line;
    if (!next(&line) || line.compare(0, 22, "# vtk DataFile Version") != 0)
        throw Error(fmt(path,
                        ": bad legacy VTK magic: expected '# vtk DataFile Version' on the "
                        "first line"));
    if (!next(&line)) throw Error(fmt(path, ": truncated: expected the title line"));
    std::vector<std::string> w = keywordLine("ASCII or BINARY");
    const std::string encoding = upper(w[0]);
    if (w.size() != 1 || (encoding != "ASCII" && encoding != "BINARY"))
        throw Error(fmt(path, ": line ", lineNumber, ": expected ASCII or BINARY"));
    w = keywordLine("DATASET");
    if (upper(w[0]) != "DATASET" || w.size() != 2)
        throw Error(fmt(path, ": line ", lineNumber, ": expected DATASET STRUCTURED_POINTS"));
    if (upper(w[1]) != "STRUCTURED_POINTS")
        throw Error(fmt(path, ": line ", lineNumber, ": DATASET ", w[1],
                        ": expected STRUCTURED_POINTS (image data; convert other datasets to "
                        "image data first)"));

    VolumeInfo info;
    info.path = path;
    info.format = "vtk";
    bool haveDims = false;
    glm::dvec3 dims(0.0);
    for (;;) {
        w = keywordLine("POINT_DATA");
        const std::string key = upper(w[0]);
        const std::string where = fmt(path, ": line ", lineNumber, ": ", w[0]);
        if (key == "DIMENSIONS") {
            dims = triple(w, where);
            for (int a = 0; a < 3; ++a)
                if (dims[a] != std::floor(dims[a]) || std::abs(dims[a]) > 1e12)
                    throw Error(fmt(where, ": expected three integers"));
            checkDims(path, "DIMENSIONS", static_cast<long long>(dims.x),
                      static_cast<long long>(dims.y), static_cast<long long>(dims.z));
            haveDims = true;
        } else if (key == "SPACING" || key == "ASPECT_RATIO") {
            info.spacing = triple(w, where);
            if (!glm::all(glm::greaterThan(info.spacing, glm::dvec3(0.0))))
                throw Error(fmt(where, ": expected positive values"));
        } else if (key == "ORIGIN") {
            info.origin = triple(w, where);
        } else if (key == "POINT_DATA") {
            break;
        } else if (key == "CELL_DATA" || key == "FIELD") {
            throw Error(fmt(where, ": expected POINT_DATA (kdswap renders point scalars)"));
        } else {
            throw Error(fmt(where,
                            ": unknown keyword; expected DIMENSIONS, SPACING, ORIGIN or "
                            "POINT_DATA"));
        }
    }
    if (!haveDims) throw Error(fmt(path, ": no DIMENSIONS before POINT_DATA"));
    info.dims = glm::ivec3(dims);
    double points = 0.0;
    if (w.size() != 2 || !parseDouble(w[1], &points) ||
        points != static_cast<double>(info.voxelCount()))
        throw Error(fmt(path, ": line ", lineNumber, ": POINT_DATA ", w.size() > 1 ? w[1] : "",
                        ": expected the ", info.voxelCount(), " points of DIMENSIONS"));
    w = keywordLine("SCALARS");
    if (upper(w[0]) == "VECTORS") {
        // A vector field: VECTORS name type, a point's x y z together, no lookup table.
        if (w.size() != 3)
            throw Error(fmt(path, ": line ", lineNumber, ": expected VECTORS name type"));
        if (!vtkType(w[2], &info.type))
            throw Error(fmt(path, ": line ", lineNumber, ": VECTORS type '", w[2],
                            "': expected float or double (or an integer type)"));
        info.components = 3;
        if (encoding == "ASCII") return std::make_unique<AsciiSource>(info, path, offset);
        StoredLayout layout;
        layout.dataPath = path;
        layout.offset = offset;
        layout.bigEndian = true;
        return makeStoredSource(info, layout);
    }
    if (upper(w[0]) != "SCALARS")
        throw Error(fmt(path, ": line ", lineNumber, ": ", w[0],
                        ": expected SCALARS or VECTORS (one array first in the point data)"));
    if (w.size() < 3 || w.size() > 4)
        throw Error(fmt(path, ": line ", lineNumber, ": expected SCALARS name type [1]"));
    if (!vtkType(w[2], &info.type))
        throw Error(fmt(path, ": line ", lineNumber, ": SCALARS type '", w[2],
                        "': expected unsigned_char, char, unsigned_short, short, unsigned_int, "
                        "int, float or double"));
    if (w.size() == 4 && w[3] != "1")
        throw Error(
            fmt(path, ": line ", lineNumber, ": SCALARS with ", w[3], " components: expected 1"));
    // LOOKUP_TABLE name, which the data follows (VTK writes it; a file may omit it, then the
    // data starts on this line's successor).
    long long dataStart = offset;
    const std::streampos mark = in.tellg();
    const int markLine = lineNumber;
    {
        std::string table;
        if (next(&table) && !headerWords(table).empty() &&
            upper(headerWords(table)[0]) == "LOOKUP_TABLE") {
            if (headerWords(table).size() != 2)
                throw Error(fmt(path, ": line ", lineNumber, ": expected LOOKUP_TABLE name"));
            dataStart = offset;
        } else {
            in.clear();
            in.seekg(mark);
            lineNumber = markLine;
        }
    }
    if (encoding == "ASCII") return std::make_unique<AsciiSource>(info, path, dataStart);
    StoredLayout layout;
    layout.dataPath = path;
    layout.offset = dataStart;
    layout.bigEndian = true;  // VTK's legacy binary is big-endian on every machine
    return makeStoredSource(info, layout);
}

}  // namespace kdswap::detail

namespace kdswap {

void writeVtk(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
              bool ascii) {
    using namespace detail;
    KDSWAP_CHECK(data.box == info.indexBox());
    KDSWAP_CHECK_EQ(data.components, info.components);
    KDSWAP_CHECK(info.axisAligned());
    std::ostringstream h;
    h << std::setprecision(17);
    h << "# vtk DataFile Version 3.0\nwritten by kdswap\n" << (ascii ? "ASCII" : "BINARY") << "\n";
    h << "DATASET STRUCTURED_POINTS\n";
    h << "DIMENSIONS " << info.dims.x << " " << info.dims.y << " " << info.dims.z << "\n";
    h << "SPACING " << info.spacing.x << " " << info.spacing.y << " " << info.spacing.z << "\n";
    h << "ORIGIN " << info.origin.x << " " << info.origin.y << " " << info.origin.z << "\n";
    h << "POINT_DATA " << info.voxelCount() << "\n";
    if (info.components == 3)
        h << "VECTORS vectors " << vtkTypeName(info.type) << "\n";
    else
        h << "SCALARS scalars " << vtkTypeName(info.type) << " 1\nLOOKUP_TABLE default\n";
    std::ofstream out(path, std::ios::binary);
    out << h.str();
    if (ascii) {
        out << std::setprecision(9);
        for (std::size_t i = 0; i < data.values.size(); ++i)
            out << data.values[i] << ((i + 1) % 9 == 0 ? "\n" : " ");
        out << "\n";
    } else {
        const std::vector<unsigned char> voxels = encodeValues(data.values, info.type, true);
        out.write(reinterpret_cast<const char*>(voxels.data()),
                  static_cast<std::streamsize>(voxels.size()));
        out << "\n";
    }
    if (!out) throw Error(fmt(path, ": write failed"));
}

}  // namespace kdswap
