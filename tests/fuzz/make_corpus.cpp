// Writes the fuzz targets' seed corpus (tests/fuzz/corpus/<target>/) from the project's own
// writers, presets and scenes: small valid inputs of every header variant the readers handle,
// so that mutation starts from inputs that get past the first checks.
//   fuzz_make_corpus SOURCE_DIR OUT_DIR
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "src/frame_message.h"
#include "src/io/volume_io.h"

namespace fs = std::filesystem;
using namespace kdswap;

namespace {

VolumeRegion ramp(glm::ivec3 dims) {
    VolumeRegion r;
    r.box = {glm::ivec3(0), dims};
    for (long long i = 0; i < r.box.voxelCount(); ++i) r.values.push_back(float(i % 7));
    return r;
}

VolumeInfo infoOf(glm::ivec3 dims, ScalarType type) {
    VolumeInfo info;
    info.dims = dims;
    info.type = type;
    info.spacing = {1.0, 1.5, 2.0};
    info.origin = {-3.0, 0.0, 4.0};
    return info;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void put(const fs::path& dir, const std::string& name, const std::string& bytes) {
    fs::create_directories(dir);
    std::ofstream(dir / name, std::ios::binary) << bytes;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: fuzz_make_corpus SOURCE_DIR OUT_DIR\n");
        return 2;
    }
    const fs::path source = argv[1], out = argv[2];
    const fs::path tmp = fs::temp_directory_path() / "kdswap-make-corpus";
    fs::create_directories(tmp);
    const glm::ivec3 dims(4, 3, 2);

    // NIfTI: versions, types, scaling, byte order, sform; the gz target compresses itself.
    int n = 0;
    for (int version : {1, 2})
        for (ScalarType type : {ScalarType::U8, ScalarType::I16, ScalarType::F32, ScalarType::F64})
            for (bool big : {false, true}) {
                NiftiWriteOptions o;
                o.version = version;
                o.bigEndian = big;
                o.sclSlope = type == ScalarType::I16 ? 0.5 : 0.0;
                o.useSform = n % 2 == 1;
                const fs::path p = tmp / "seed.nii";
                writeNifti(p.string(), infoOf(dims, type), ramp(dims), o);
                const std::string bytes = slurp(p);
                put(out / "nifti", "seed" + std::to_string(n) + ".nii", bytes);
                put(out / "nifti_gz", "seed" + std::to_string(n) + ".nii", bytes);
                ++n;
            }

    // NRRD, attached: raw and gzip, both byte orders, space directions or spacings.
    n = 0;
    for (bool gzip : {false, true})
        for (bool big : {false, true})
            for (bool directions : {true, false}) {
                NrrdWriteOptions o;
                o.gzip = gzip;
                o.bigEndian = big;
                o.spaceDirections = directions;
                const fs::path p = tmp / "seed.nrrd";
                writeNrrd(p.string(), infoOf(dims, big ? ScalarType::U16 : ScalarType::F32),
                          ramp(dims), o);
                put(out / "nrrd", "seed" + std::to_string(n++) + ".nrrd", slurp(p));
            }

    // Legacy VTK structured points: binary and ASCII, of each type family.
    n = 0;
    for (bool ascii : {false, true})
        for (ScalarType type :
             {ScalarType::U8, ScalarType::I16, ScalarType::F32, ScalarType::F64}) {
            const fs::path p = tmp / "seed.vtk";
            writeVtk(p.string(), infoOf(dims, type), ramp(dims), ascii);
            put(out / "vtk", "seed" + std::to_string(n++) + ".vtk", slurp(p));
        }

    // VTK XML image data: kdswap's writer (each compressor, blocks that cut rows) and the files
    // VTK itself wrote (tests/data/vti: base64, inline, ASCII, big-endian, UInt32 headers).
    n = 0;
    for (const char* compressor : {"", "zlib", "lz4"}) {
        VtiWriteOptions o;
        o.compressor = compressor;
        o.blockBytes = 16;
        const fs::path p = tmp / "seed.vti";
        writeVti(p.string(), infoOf(dims, ScalarType::I16), ramp(dims), o);
        put(out / "vti", "seed" + std::to_string(n++) + ".vti", slurp(p));
    }
    for (const auto& e : fs::directory_iterator(source / "tests/data/vti"))
        put(out / "vti", e.path().filename().string(), slurp(e.path()));

    // TIFF: kdswap's writer in strips and tiles, each compression, and the stacks Pillow and
    // VTK wrote (tests/data/tiff).
    n = 0;
    for (int compression : {1, 5, 8})
        for (int tile : {0, 16}) {
            TiffWriteOptions o;
            o.compression = compression;
            o.tileSize = tile;
            const fs::path p = tmp / "seed.tif";
            writeTiff(p.string(), infoOf(glm::ivec3(17, 3, 2), ScalarType::U16),
                      ramp(glm::ivec3(17, 3, 2)), o);
            put(out / "tiff", "seed" + std::to_string(n++) + ".tif", slurp(p));
        }
    for (const auto& e : fs::directory_iterator(source / "tests/data/tiff"))
        if (e.is_regular_file()) put(out / "tiff", e.path().filename().string(), slurp(e.path()));

    // HDF5: kdswap's writer (contiguous, chunks deflated and shuffled, big-endian with Fiji's
    // element_size_um, a 4D series) and the files h5py wrote (tests/data/hdf5).
    n = 0;
    for (int layout = 0; layout < 4; ++layout) {
        Hdf5WriteOptions o;
        if (layout == 1 || layout == 3) {
            o.chunk = glm::ivec3(3, 2, 2);
            o.deflate = 6;
            o.shuffle = true;
        }
        o.bigEndian = o.elementSizeUm = layout == 2;
        o.steps = layout == 3 ? 2 : 1;
        VolumeRegion data = ramp(dims);
        if (o.steps == 2)
            data.values.insert(data.values.end(), data.values.begin(), data.values.end());
        const fs::path p = tmp / "seed.h5";
        writeHdf5(p.string(), infoOf(dims, ScalarType::U16), data, o);
        put(out / "hdf5", "seed" + std::to_string(n++) + ".h5", slurp(p));
    }
    for (const auto& e : fs::directory_iterator(source / "tests/data/hdf5"))
        if (e.path().extension() == ".h5")
            put(out / "hdf5", e.path().filename().string(), slurp(e.path()));

    // Raw: the 16-byte layout prefix of fuzz_raw.cpp, then the voxels.
    for (int t = 0; t < 8; ++t) {
        std::string bytes(16, '\0');
        const std::int16_t d[3] = {4, 3, 2};
        std::memcpy(&bytes[0], d, sizeof d);
        bytes[6] = static_cast<char>(t);
        bytes[7] = static_cast<char>(t % 2);
        const float spacing = 1.0f;
        std::memcpy(&bytes[10], &spacing, sizeof spacing);
        static const int sizes[8] = {1, 1, 2, 2, 4, 4, 4, 8};
        bytes += std::string(24 * static_cast<std::size_t>(sizes[t]), '\x01');
        put(out / "raw", "seed" + std::to_string(t), bytes);
    }

    // Scenes, transfer functions: the shipped ones, and gradient-opacity points.
    for (const auto& e : fs::directory_iterator(source / "scenes"))
        put(out / "scene", e.path().filename().string(), slurp(e.path()));
    for (const auto& e : fs::directory_iterator(source / "presets"))
        put(out / "transfer_function", e.path().filename().string(), slurp(e.path()));
    put(out / "transfer_function", "points.json",
        R"({"Points": [0, 0, 0.5, 0, 0.4, 0.2, 0.5, 0.3, 1, 1, 0.5, 0]})");
    put(out / "transfer_function", "lab.json",
        R"([{"Name": "lab", "ColorSpace": "Lab", "RGBPoints": [0, 0, 0, 1, 1, 1, 0, 0],)"
        R"( "Points": [0, 0, 0.5, 0, 1, 1, 0.5, 0]}])");

    // Frame messages: a render frame with both tables, and a quit.
    FrameMessage m;
    m.transferTable.assign(TransferFunction::kTableSize, glm::vec4(0.5f));
    m.params.layers[0].style.gradientOpacity = true;
    m.gradientOpacity.max = 2.0;
    m.gradientOpacity.table.assign(GradientOpacity::kTableSize, 0.25f);
    const std::vector<char> render = encodeFrame(m);
    put(out / "frame_message", "render", std::string(render.begin(), render.end()));
    // A fused frame: a scalar volume, a label map and a weighted, temporal one.
    FrameMessage fused;
    fused.transferTable = m.transferTable;
    fused.params.fused = true;
    fused.params.volumeCount = 3;
    fused.params.layers[1].label = true;
    fused.params.layers[2].weightBy = 0;
    fused.params.layers[2].temporal = true;
    fused.layerTables = {m.transferTable, std::vector<glm::vec4>(9, glm::vec4(1.0f)),
                         m.transferTable};
    fused.weightTables = {{}, {}, std::vector<float>(kWeightTableSize, 1.0f)};
    fused.temporalTables = {{}, {}, std::vector<glm::vec2>(kWeightTableSize, glm::vec2(0.5f))};
    fused.params.layers[0].style.gradientOpacity = true;
    fused.gradientTables = {std::vector<float>(GradientOpacity::kTableSize, 1.0f), {}, {}};
    const std::vector<char> f = encodeFrame(fused);
    put(out / "frame_message", "fused", std::string(f.begin(), f.end()));
    FrameMessage quit;
    quit.params.command = FrameCommand::Quit;
    const std::vector<char> q = encodeFrame(quit);
    put(out / "frame_message", "quit", std::string(q.begin(), q.end()));
    fs::remove_all(tmp);
    return 0;
}
