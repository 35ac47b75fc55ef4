// NRRD volumes: a strict parser of our own for attached (.nrrd) and detached (.nhdr with
// "data file:") headers, following teem's field names and type spellings, for 3D raw or gzip
// data, or 4D with a first axis of 3 (a vector field: sizes 3 X Y Z, kinds 3-vector); and the
// matching writer. Anything the renderer cannot honour (other dimensions,
// encodings, multi-file data, unknown fields) is one kdswap::Error line.
#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "src/io/volume_io_detail.h"
#include "src/log.h"

namespace kdswap::detail {
namespace {

std::string trim(const std::string& s) {
    const std::size_t a = s.find_first_not_of(" \t\r");
    if (a == std::string::npos) return "";
    const std::size_t b = s.find_last_not_of(" \t\r");
    return s.substr(a, b - a + 1);
}

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// teem's spellings of the types we support (nrrd/enumsNrrd.c, _nrrdTypeStrEqv).
bool nrrdType(const std::string& name, ScalarType* type) {
    static const std::map<std::string, ScalarType> names = {{"signed char", ScalarType::I8},
                                                            {"int8", ScalarType::I8},
                                                            {"int8_t", ScalarType::I8},
                                                            {"uchar", ScalarType::U8},
                                                            {"unsigned char", ScalarType::U8},
                                                            {"uint8", ScalarType::U8},
                                                            {"uint8_t", ScalarType::U8},
                                                            {"short", ScalarType::I16},
                                                            {"short int", ScalarType::I16},
                                                            {"signed short", ScalarType::I16},
                                                            {"signed short int", ScalarType::I16},
                                                            {"int16", ScalarType::I16},
                                                            {"int16_t", ScalarType::I16},
                                                            {"ushort", ScalarType::U16},
                                                            {"unsigned short", ScalarType::U16},
                                                            {"unsigned short int", ScalarType::U16},
                                                            {"uint16", ScalarType::U16},
                                                            {"uint16_t", ScalarType::U16},
                                                            {"int", ScalarType::I32},
                                                            {"signed int", ScalarType::I32},
                                                            {"int32", ScalarType::I32},
                                                            {"int32_t", ScalarType::I32},
                                                            {"uint", ScalarType::U32},
                                                            {"unsigned int", ScalarType::U32},
                                                            {"uint32", ScalarType::U32},
                                                            {"uint32_t", ScalarType::U32},
                                                            {"float", ScalarType::F32},
                                                            {"double", ScalarType::F64}};
    return typeOfName(names, name, type);
}

const char* canonicalNrrdType(ScalarType type) {
    switch (type) {
        case ScalarType::U8:
            return "uint8";
        case ScalarType::I8:
            return "int8";
        case ScalarType::U16:
            return "uint16";
        case ScalarType::I16:
            return "int16";
        case ScalarType::U32:
            return "uint32";
        case ScalarType::I32:
            return "int32";
        case ScalarType::F32:
            return "float";
        case ScalarType::F64:
            return "double";
    }
    return "";
}

// "(a,b,c)" -> a b c; returns false for anything else.
bool parseVector(const std::string& text, glm::dvec3* v) {
    const std::string t = trim(text);
    if (t.size() < 2 || t.front() != '(' || t.back() != ')') return false;
    std::string inner = t.substr(1, t.size() - 2);
    std::vector<std::string> parts;
    std::stringstream ss(inner);
    for (std::string part; std::getline(ss, part, ',');) parts.push_back(trim(part));
    if (parts.size() != 3) return false;
    for (int i = 0; i < 3; ++i)
        if (!parseDouble(parts[static_cast<std::size_t>(i)], &(*v)[i])) return false;
    return true;
}

// Splits "(1,0,0) (0,1,0) none" into its vector tokens.
std::vector<std::string> vectorTokens(const std::string& s) {
    std::vector<std::string> out;
    std::size_t i = 0;
    while (i < s.size()) {
        if (std::isspace(static_cast<unsigned char>(s[i]))) {
            ++i;
            continue;
        }
        std::size_t j = i;
        if (s[i] == '(') {
            j = s.find(')', i);
            j = j == std::string::npos ? s.size() : j + 1;
        } else {
            while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
        }
        out.push_back(s.substr(i, j - i));
        i = j;
    }
    return out;
}

std::string directoryOf(const std::string& path) {
    const std::size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

// Byte offset just past `lines` newlines counted from `offset` in `path`.
long long skipLines(const std::string& path, long long offset, long long lines) {
    if (lines == 0) return offset;
    std::ifstream in(path, std::ios::binary);
    in.seekg(offset);
    long long at = offset;
    for (long long n = 0; n < lines;) {
        const int c = in.get();
        if (c == EOF)
            throw Error(fmt(path, ": truncated: line skip ", lines, " runs past the end of file"));
        ++at;
        if (c == '\n') ++n;
    }
    return at;
}

// The header's lines up to the first empty one (or the end of a detached header), numbered.
struct NrrdHeader {
    std::vector<std::pair<int, std::string>> lines;
    long long dataStart = 0;  // the bytes of the header, its blank line included
    bool sawBlank = false;
};

NrrdHeader readNrrdHeader(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(fmt(path, ": cannot read"));
    NrrdHeader h;
    std::string line;
    int lineNumber = 0;
    while (std::getline(in, line)) {
        ++lineNumber;
        h.dataStart += static_cast<long long>(line.size()) + 1;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) {
            h.sawBlank = true;
            break;
        }
        h.lines.emplace_back(lineNumber, line);
        if (h.dataStart > (1 << 24))
            throw Error(fmt(path,
                            ": NRRD header longer than 16 MiB: expected a blank line "
                            "ending it"));
    }
    const auto& lines = h.lines;
    if (lines.empty() || lines[0].second.size() != 8 || lines[0].second.compare(0, 7, "NRRD000") ||
        lines[0].second[7] < '1' || lines[0].second[7] > '5')
        throw Error(fmt(path, ": bad NRRD magic: expected NRRD0001..NRRD0005 on the first line"));
    return h;
}

// The header's fields, as they are read.
struct NrrdFields {
    VolumeInfo info;
    long long dimension = -1;
    std::vector<long long> sizes;
    bool haveType = false, haveEndian = false, bigEndian = false, haveEncoding = false;
    bool gzip = false, haveSpacings = false, haveDirections = false;
    bool spacingsSkipAxis = false;  // spacings or directions began with nan / none
    glm::dvec3 directions[3];
    glm::dvec3 spaceFlip{1.0};
    long long byteSkip = 0, lineSkip = 0;
    std::string dataFile;

    // One "key: value" line (`field` names it in messages); false when the key is not one of
    // these.
    bool readSample(const std::string& key, const std::string& value, const std::string& field);
    bool readSpace(const std::string& key, const std::string& value, const std::string& field);
    bool readData(const std::string& key, const std::string& value, const std::string& field);
    // The fields agree and place the volume: dims, the world transform. Throws kdswap::Error.
    void place(const std::string& path);
};

bool NrrdFields::readSample(const std::string& key, const std::string& value,
                            const std::string& field) {
    if (key == "dimension") {
        if (!parseLong(value, &dimension))
            throw Error(fmt(field, ": expected an integer, got '", value, "'"));
        if (dimension != 3 && dimension != 4)
            throw Error(fmt(field, " ", dimension,
                            ": expected 3 (a volume) or 4 (a vector field, sizes 3 X Y Z)"));
    } else if (key == "type") {
        if (!nrrdType(lower(value), &info.type))
            throw Error(fmt(field, ": '", value,
                            "': expected one of the teem spellings of "
                            "int8 uint8 int16 uint16 int32 uint32 float "
                            "double"));
        haveType = true;
    } else if (key == "sizes") {
        sizes.clear();
        for (const std::string& w : headerWords(value)) {
            long long v;
            if (!parseLong(w, &v)) throw Error(fmt(field, ": '", w, "' is not an integer"));
            sizes.push_back(v);
        }
    } else if (key == "endian") {
        const std::string v = lower(value);
        if (v != "little" && v != "big")
            throw Error(fmt(field, ": '", value, "': expected little or big"));
        haveEndian = true;
        bigEndian = v == "big";
    } else if (key == "encoding") {
        const std::string v = lower(value);
        if (v == "raw") {
            gzip = false;
        } else if (v == "gzip" || v == "gz") {
            gzip = true;
        } else {
            throw Error(fmt(field, ": '", value, "' is not supported: expected raw or gzip"));
        }
        haveEncoding = true;
    } else {
        return false;
    }
    return true;
}

bool NrrdFields::readSpace(const std::string& key, const std::string& value,
                           const std::string& field) {
    if (key == "spacings") {
        std::vector<std::string> w = headerWords(value);
        // A vector field's first axis (its components) has no spacing.
        if (w.size() == 4 && lower(w[0]) == "nan") {
            w.erase(w.begin());
            spacingsSkipAxis = true;
        }
        if (w.size() != 3) throw Error(fmt(field, ": expected 3 values, got ", w.size()));
        for (int a = 0; a < 3; ++a) {
            double v;
            if (lower(w[static_cast<std::size_t>(a)]) == "nan") {
                v = 1.0;  // unknown spacing
            } else if (!parseDouble(w[static_cast<std::size_t>(a)], &v) || v == 0.0 ||
                       !std::isfinite(v)) {
                throw Error(fmt(field, ": '", w[static_cast<std::size_t>(a)],
                                "': expected a non-zero number"));
            }
            info.spacing[a] = std::fabs(v);
        }
        haveSpacings = true;
    } else if (key == "space directions") {
        std::vector<std::string> t = vectorTokens(value);
        if (t.size() == 4 && lower(t[0]) == "none") {  // a vector field's component axis
            t.erase(t.begin());
            spacingsSkipAxis = true;
        }
        if (t.size() != 3) throw Error(fmt(field, ": expected 3 vectors, got ", t.size()));
        for (int a = 0; a < 3; ++a) {
            glm::dvec3 d;
            if (!parseVector(t[static_cast<std::size_t>(a)], &d))
                throw Error(fmt(field, ": '", t[static_cast<std::size_t>(a)],
                                "': expected a vector (x,y,z)"));
            const double len = glm::length(d);
            if (!(len > 0.0) || !std::isfinite(len))
                throw Error(fmt(field, ": axis ", a, ": expected a non-zero direction"));
            directions[a] = d;
        }
        haveDirections = true;
    } else if (key == "space") {
        // World axes as NIfTI's (RAS: x to the right, y anterior, z superior); LPS and LAS
        // spaces flip x and y, or x, into it.
        const std::string v = lower(value);
        if (v == "right-anterior-superior" || v == "ras" || v == "3d-right-handed" ||
            v == "scanner-xyz") {
            spaceFlip = glm::dvec3(1.0);
        } else if (v == "left-posterior-superior" || v == "lps") {
            spaceFlip = glm::dvec3(-1.0, -1.0, 1.0);
        } else if (v == "left-anterior-superior" || v == "las") {
            spaceFlip = glm::dvec3(-1.0, 1.0, 1.0);
        } else {
            throw Error(fmt(field, ": '", value,
                            "': expected right-anterior-superior, left-posterior-superior, "
                            "left-anterior-superior, 3D-right-handed or scanner-xyz"));
        }
    } else if (key == "space origin") {
        if (!parseVector(value, &info.origin))
            throw Error(fmt(field, ": '", value, "': expected (x,y,z)"));
    } else if (key == "space dimension") {
        long long v;
        if (!parseLong(value, &v) || v != 3) throw Error(fmt(field, ": '", value, "': expected 3"));
    } else {
        return false;
    }
    return true;
}

bool NrrdFields::readData(const std::string& key, const std::string& value,
                          const std::string& field) {
    if (key == "byte skip" || key == "byteskip") {
        if (!parseLong(value, &byteSkip) || byteSkip < -1)
            throw Error(fmt(field, ": '", value, "': expected an integer >= -1"));
    } else if (key == "line skip" || key == "lineskip") {
        if (!parseLong(value, &lineSkip) || lineSkip < 0)
            throw Error(fmt(field, ": '", value, "': expected an integer >= 0"));
    } else if (key == "data file" || key == "datafile") {
        if (value.empty() || value.find(' ') != std::string::npos ||
            value.find('%') != std::string::npos || value == "LIST")
            throw Error(fmt(field, ": '", value,
                            "': expected one file name (multi-file data is not supported)"));
        dataFile = value;
    } else {
        return false;
    }
    return true;
}

void NrrdFields::place(const std::string& path) {
    if (dimension < 0) throw Error(fmt(path, ": missing NRRD field 'dimension'"));
    if (!haveType) throw Error(fmt(path, ": missing NRRD field 'type'"));
    if (!haveEncoding) throw Error(fmt(path, ": missing NRRD field 'encoding'"));
    if (sizes.empty()) throw Error(fmt(path, ": missing NRRD field 'sizes'"));
    if (static_cast<long long>(sizes.size()) != dimension)
        throw Error(fmt(path, ": field 'sizes' has ", sizes.size(),
                        " values, disagreeing with dimension ", dimension));
    if (haveSpacings && haveDirections)
        throw Error(
            fmt(path, ": fields 'spacings' and 'space directions' both given: expected one"));
    if (!haveEndian && scalarTypeSize(info.type) > 1)
        throw Error(fmt(path, ": missing NRRD field 'endian': needed for type ",
                        scalarTypeName(info.type)));
    if (dimension == 4) {
        // A vector field: the components are the first (fastest) axis.
        if (sizes[0] != 3)
            throw Error(fmt(path, ": field 'sizes': a 4D NRRD's first axis has ", sizes[0],
                            " values: expected 3 (a vector field's components)"));
        sizes.erase(sizes.begin());
        info.components = 3;
    }
    if ((haveSpacings || haveDirections) && spacingsSkipAxis != (dimension == 4))
        throw Error(fmt(path, ": field '", haveSpacings ? "spacings" : "space directions",
                        "': expected ", dimension, " entries, the first ",
                        haveSpacings ? "nan" : "none", " for a vector field's components"));
    checkDims(path, "sizes", sizes[0], sizes[1], sizes[2]);
    info.dims = glm::ivec3(static_cast<int>(sizes[0]), static_cast<int>(sizes[1]),
                           static_cast<int>(sizes[2]));
    if (!std::isfinite(info.origin.x + info.origin.y + info.origin.z))
        throw Error(fmt(path, ": field 'space origin': expected finite values"));
    if (haveDirections || spaceFlip != glm::dvec3(1.0)) {
        glm::dmat4 worldFromIndex(1.0);
        for (int a = 0; a < 3; ++a) {
            glm::dvec3 axis(0.0);
            axis[a] = info.spacing[a];
            worldFromIndex[a] =
                glm::dvec4(spaceFlip * (haveDirections ? directions[a] : axis), 0.0);
        }
        worldFromIndex[3] = glm::dvec4(spaceFlip * info.origin, 1.0);
        setWorldFromIndex(info, worldFromIndex, fmt(path, ": field 'space directions'"));
    }
}

// Where the data lie: after the header, or in the detached data file, past the skipped lines
// and bytes.
StoredLayout nrrdLayout(const std::string& path, const NrrdHeader& header, const NrrdFields& f) {
    const VolumeInfo& info = f.info;
    const bool gzip = f.gzip;
    const long long byteSkip = f.byteSkip;
    StoredLayout layout;
    layout.bigEndian = f.bigEndian;
    layout.gzip = gzip;
    if (f.dataFile.empty()) {
        if (!header.sawBlank)
            throw Error(fmt(path,
                            ": NRRD header has no blank line before the data (and no "
                            "'data file' field)"));
        layout.dataPath = path;
        layout.offset = header.dataStart;
    } else {
        layout.dataPath = f.dataFile[0] == '/' ? f.dataFile : directoryOf(path) + f.dataFile;
        layout.offset = 0;
        try {
            fileSize(layout.dataPath);
        } catch (const Error& e) {
            throw Error(fmt(path, ": field 'data file': ", e.what()));
        }
    }
    layout.offset = skipLines(layout.dataPath, layout.offset, f.lineSkip);
    const long long dataBytes = info.voxelCount() * info.voxelBytes();
    if (byteSkip == -1) {
        if (gzip) throw Error(fmt(path, ": field 'byte skip' -1 is only valid with raw encoding"));
        const long long fileBytes = fileSize(layout.dataPath);
        if (fileBytes - layout.offset < dataBytes)
            throw Error(fmt(layout.dataPath, ": truncated: file has ", fileBytes,
                            " bytes, expected at least ", layout.offset + dataBytes));
        layout.offset = fileBytes - dataBytes;  // "byte skip: -1": the data end the file
    } else if (gzip) {
        layout.skipAfterDecode = byteSkip;  // teem skips inside the decompressed stream
    } else {
        layout.offset += byteSkip;
    }
    return layout;
}

}  // namespace

std::unique_ptr<VolumeSource> openNrrd(const std::string& path) {
    fileSize(path);  // missing or unreadable: one line
    const NrrdHeader header = readNrrdHeader(path);
    NrrdFields f;
    f.info.path = path;
    f.info.format = "nrrd";
    static const char* ignored[] = {"content",     "thicknesses", "axis mins",
                                    "axismins",    "axis maxs",   "axismaxs",
                                    "centers",     "centerings",  "labels",
                                    "units",       "kinds",       "min",
                                    "max",         "old min",     "oldmin",
                                    "old max",     "oldmax",      "sample units",
                                    "sampleunits", "space units", "measurement frame",
                                    "number",      "block size",  "blocksize"};
    for (std::size_t i = 1; i < header.lines.size(); ++i) {
        const std::string& text = header.lines[i].second;
        const std::string where = fmt(path, ": line ", header.lines[i].first);
        if (text[0] == '#') continue;
        const std::size_t colon = text.find(':');
        if (colon == std::string::npos)
            throw Error(fmt(where, ": expected 'field: value', got '", text, "'"));
        if (colon + 1 < text.size() && text[colon + 1] == '=') continue;  // key:=value pair
        const std::string key = lower(trim(text.substr(0, colon)));
        const std::string value = trim(text.substr(colon + 1));
        const std::string field = fmt(where, ": field '", key, "'");
        if (f.readSample(key, value, field) || f.readSpace(key, value, field) ||
            f.readData(key, value, field))
            continue;
        bool known = false;
        for (const char* k : ignored) known = known || key == k;
        if (!known) throw Error(fmt(field, ": unknown NRRD field"));
    }
    f.place(path);
    return makeStoredSource(f.info, nrrdLayout(path, header, f));
}

}  // namespace kdswap::detail

namespace kdswap {

void writeNrrd(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
               bool gzip) {
    NrrdWriteOptions options;
    options.gzip = gzip;
    writeNrrd(path, info, data, options);
}

void writeNrrd(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
               const NrrdWriteOptions& options) {
    using namespace detail;
    KDSWAP_CHECK(data.box == info.indexBox());
    KDSWAP_CHECK_EQ(data.components, info.components);
    const bool detached = endsWith(path, ".nhdr");
    std::string dataPath = path, dataName;
    if (detached) {
        dataPath = path.substr(0, path.size() - 5) + (options.gzip ? ".raw.gz" : ".raw");
        const std::size_t slash = dataPath.find_last_of('/');
        dataName = slash == std::string::npos ? dataPath : dataPath.substr(slash + 1);
    }
    std::ostringstream h;
    h << std::setprecision(17);
    h << "NRRD0004\n# written by kdswap\n";
    h << "type: " << (options.typeName.empty() ? canonicalNrrdType(info.type) : options.typeName)
      << "\n";
    const bool vectors = info.components == 3;
    h << "dimension: " << (vectors ? 4 : 3) << "\n";
    const glm::dvec3 s = info.spacing, o = info.origin;
    if (options.spaceDirections) {
        h << "space: right-anterior-superior\n";
        h << "space directions:" << (vectors ? " none" : "");
        for (int a = 0; a < 3; ++a) {
            const glm::dvec3 d = info.direction[a] * s[a];
            h << " (" << d.x << "," << d.y << "," << d.z << ")";
        }
        h << "\n";
        h << "space origin: (" << o.x << "," << o.y << "," << o.z << ")\n";
    } else {
        h << "spacings: " << (vectors ? "nan " : "") << s.x << " " << s.y << " " << s.z << "\n";
    }
    if (vectors) h << "kinds: 3-vector domain domain domain\n";
    h << "sizes: " << (vectors ? "3 " : "") << info.dims.x << " " << info.dims.y << " "
      << info.dims.z << "\n";
    h << "endian: " << (options.bigEndian ? "big" : "little") << "\n";
    h << "encoding: " << (options.gzip ? "gzip" : "raw") << "\n";
    if (detached) h << "data file: " << dataName << "\n";
    h << "\n";
    const std::vector<unsigned char> voxels =
        encodeValues(data.values, info.type, options.bigEndian);
    const std::string header = h.str();

    if (detached) {
        std::ofstream out(path, std::ios::binary);
        out << header;
        if (!out) throw Error(fmt(path, ": write failed"));
    }
    {
        std::ofstream out(dataPath, std::ios::binary | std::ios::trunc);
        if (!detached) out << header;
        if (!options.gzip)
            out.write(reinterpret_cast<const char*>(voxels.data()),
                      static_cast<std::streamsize>(voxels.size()));
        if (!out) throw Error(fmt(dataPath, ": write failed"));
        if (!options.gzip) return;
    }
    // gzip: one gzip member appended after the (attached) header.
    const int fd = ::open(dataPath.c_str(), O_WRONLY | O_APPEND);
    if (fd < 0) throw Error(fmt(dataPath, ": cannot write"));
    gzFile gz = ::gzdopen(fd, "ab6");
    if (!gz) {
        ::close(fd);
        throw Error(fmt(dataPath, ": cannot write"));
    }
    const bool ok =
        voxels.empty() || ::gzwrite(gz, voxels.data(), static_cast<unsigned>(voxels.size())) ==
                              static_cast<int>(voxels.size());
    if (::gzclose(gz) != Z_OK || !ok) throw Error(fmt(dataPath, ": write failed"));  // closes fd
}

}  // namespace kdswap
