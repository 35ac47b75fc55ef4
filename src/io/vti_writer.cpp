// The VTK XML image data writer (.vti, see volume_writer.h): one piece, one point-data array
// (scalars, or vectors of 3 components), appended raw, uncompressed or in zlib or lz4 blocks (what
// openVti reads).
#include <lz4.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "src/io/volume_io.h"
#include "src/io/volume_io_detail.h"
#include "src/log.h"

namespace kdswap {

void writeVti(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
              const VtiWriteOptions& options) {
    using namespace detail;
    KDSWAP_CHECK(data.box == info.indexBox());
    KDSWAP_CHECK_EQ(data.components, info.components);
    KDSWAP_CHECK(options.compressor.empty() || options.compressor == "zlib" ||
                 options.compressor == "lz4");
    KDSWAP_CHECK_GE(options.blockBytes, 1);
    const std::vector<unsigned char> voxels = encodeValues(data.values, info.type, false);
    // Appended raw: UInt64 header words, then the bytes (uncompressed) or the blocks.
    std::vector<std::uint64_t> words;
    std::string blocks;
    if (options.compressor.empty()) {
        words.push_back(voxels.size());
        blocks.assign(voxels.begin(), voxels.end());
    } else {
        const std::size_t size = static_cast<std::size_t>(options.blockBytes);
        const std::size_t count = std::max<std::size_t>(1, (voxels.size() + size - 1) / size);
        words = {
            count, size,
            voxels.size() - (count - 1) * size == size ? 0 : voxels.size() - (count - 1) * size};
        for (std::size_t b = 0; b < count; ++b) {
            const std::size_t n = std::min(size, voxels.size() - b * size);
            std::string packed;
            if (options.compressor == "zlib") {
                uLongf bound = ::compressBound(static_cast<uLong>(n));
                packed.resize(bound);
                KDSWAP_CHECK(::compress(reinterpret_cast<Bytef*>(&packed[0]), &bound,
                                        voxels.data() + b * size, static_cast<uLong>(n)) == Z_OK);
                packed.resize(bound);
            } else {
                packed.resize(static_cast<std::size_t>(::LZ4_compressBound(static_cast<int>(n))));
                const int got = ::LZ4_compress_default(
                    reinterpret_cast<const char*>(voxels.data() + b * size), &packed[0],
                    static_cast<int>(n), static_cast<int>(packed.size()));
                KDSWAP_CHECK_LT(0, got);
                packed.resize(static_cast<std::size_t>(got));
            }
            words.push_back(packed.size());
            blocks += packed;
        }
    }
    static const std::map<ScalarType, const char*> names = {
        {ScalarType::I8, "Int8"},     {ScalarType::U8, "UInt8"},   {ScalarType::I16, "Int16"},
        {ScalarType::U16, "UInt16"},  {ScalarType::I32, "Int32"},  {ScalarType::U32, "UInt32"},
        {ScalarType::F32, "Float32"}, {ScalarType::F64, "Float64"}};
    std::ostringstream xml;
    xml << std::setprecision(17);
    const glm::dmat4 m = info.worldFromIndexMatrix();
    const glm::dvec3 s = info.spacing;
    xml << "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" "
           "byte_order=\"LittleEndian\" header_type=\"UInt64\"";
    if (options.compressor == "zlib") xml << " compressor=\"vtkZLibDataCompressor\"";
    if (options.compressor == "lz4") xml << " compressor=\"vtkLZ4DataCompressor\"";
    const glm::ivec3 d = info.dims;
    const std::string extent = fmt("0 ", d.x - 1, " 0 ", d.y - 1, " 0 ", d.z - 1);
    xml << ">\n  <ImageData WholeExtent=\"" << extent << "\" Origin=\"" << m[3].x << " " << m[3].y
        << " " << m[3].z << "\" Spacing=\"" << s.x << " " << s.y << " " << s.z << "\" Direction=\"";
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) xml << (r || c ? " " : "") << m[c][r] / s[c];
    const bool vectors = info.components == 3;
    xml << "\">\n    <Piece Extent=\"" << extent << "\">\n      <PointData "
        << (vectors ? "Vectors" : "Scalars") << "=\"v\">\n"
        << "        <DataArray type=\"" << names.at(info.type) << "\" Name=\"v\""
        << (vectors ? " NumberOfComponents=\"3\"" : "")
        << " format=\"appended\" offset=\"0\"/>\n      </PointData>\n"
        << "    </Piece>\n  </ImageData>\n  <AppendedData encoding=\"raw\">\n   _";
    std::ofstream out(path, std::ios::binary);
    out << xml.str();
    out.write(reinterpret_cast<const char*>(words.data()),
              static_cast<std::streamsize>(words.size() * sizeof(std::uint64_t)));
    out << blocks << "\n  </AppendedData>\n</VTKFile>\n";
    if (!out) throw Error(fmt(path, ": write failed"));
}

}  // namespace kdswap
