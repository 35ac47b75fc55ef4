// `kdswap generate` (see generate.h).
#include "host/generate.h"

#include <algorithm>
#include <cstdio>

#include "src/io/volume_io.h"
#include "src/io/volume_writer.h"
#include "src/log.h"

namespace kdswap::host {

int runGenerate(const GenerateOptions& o) {
    const std::unique_ptr<VolumeSource> source = openVolume(o.spec, nullptr);
    if (source->info().format != "generator")
        throw Error(
            fmt("generate '", o.spec, "': expected a generator (marschner-lobb:N, sphere:N)"));
    VolumeInfo info = source->info();
    info.type = parseScalarType(o.type, "--type");
    VolumeWriter writer(o.out, info);
    // Slabs of about 64 MiB of floats: what the process holds, however large the volume.
    const long long slice = static_cast<long long>(info.dims.x) * info.dims.y;
    const int depth =
        static_cast<int>(std::clamp<long long>((64LL << 20) / (4 * slice), 1, info.dims.z));
    for (int z = 0; z < info.dims.z; z += depth) {
        const int z1 = std::min(z + depth, info.dims.z);
        writer.append(source->read({{0, 0, z}, {info.dims.x, info.dims.y, z1}}));
    }
    writer.finish();
    const glm::dvec3 s = info.spacing;
    std::printf("wrote %s: %dx%dx%d %s, %lld bytes of voxels", o.out.c_str(), info.dims.x,
                info.dims.y, info.dims.z, scalarTypeName(info.type), writer.voxelBytes());
    if (info.format == "generator" && o.out.find(".nii") == std::string::npos &&
        !parseHdf5Name(o.out, nullptr))
        std::printf(
            " (read it with --raw-dims %d,%d,%d --raw-type %s --raw-spacing %.9g,%.9g,%.9g)",
            info.dims.x, info.dims.y, info.dims.z, scalarTypeName(info.type), s.x, s.y, s.z);
    std::printf("\n");
    return 0;
}

}  // namespace kdswap::host
