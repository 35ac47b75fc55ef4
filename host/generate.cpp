// `kdswap generate` (see generate.h).
#include "host/generate.h"

#include <algorithm>
#include <cstdio>

#include "src/io/volume_io.h"
#include "src/io/volume_writer.h"
#include "src/log.h"

namespace kdswap::host {

namespace {

// A vector field, whole (its size is the generator's): .vti, .nrrd/.nhdr, .nii/.nii.gz (intent
// vector; every step of a time-varying field), or raw (x y z of a voxel together).
int writeVectors(VolumeSource& source, const GenerateOptions& o) {
    VolumeInfo info = source.info();
    info.type = parseScalarType(o.type, "--type");
    if (info.type != ScalarType::F32 && info.type != ScalarType::F64)
        throw Error(fmt("--type ", o.type, ": a vector field is stored as f32 or f64"));
    VolumeRegion all;
    all.box = info.indexBox();
    all.components = 3;
    for (int s = 0; s < info.steps; ++s) {
        const VolumeRegion step = source.readStep(info.indexBox(), s);
        all.values.insert(all.values.end(), step.values.begin(), step.values.end());
    }
    const auto endsWith = [&](const char* suffix) {
        const std::string x = suffix;
        return o.out.size() >= x.size() && o.out.compare(o.out.size() - x.size(), x.size(), x) == 0;
    };
    const bool nifti = endsWith(".nii") || endsWith(".nii.gz");
    if (info.steps > 1 && !nifti)
        throw Error(fmt("generate '", o.spec, "': ", info.steps,
                        " time steps: expected a .nii or .nii.gz output (a 4D vector field)"));
    if (nifti) {
        NiftiWriteOptions options;
        options.steps = info.steps;
        writeNifti(o.out, info, all, options);
    } else if (endsWith(".vti")) {
        writeVti(o.out, info, all, VtiWriteOptions{});
    } else if (endsWith(".nrrd") || endsWith(".nhdr")) {
        writeNrrd(o.out, info, all, false);
    } else {
        RawLayout layout;
        layout.dims = info.dims;
        layout.type = info.type;
        layout.spacing = info.spacing;
        layout.components = 3;
        writeRaw(o.out, layout, all);
    }
    std::printf("wrote %s: %dx%dx%d vectors of %s%s\n", o.out.c_str(), info.dims.x, info.dims.y,
                info.dims.z, scalarTypeName(info.type),
                info.steps > 1 ? fmt(", ", info.steps, " time steps").c_str() : "");
    return 0;
}

}  // namespace

int runGenerate(const GenerateOptions& o) {
    const std::unique_ptr<VolumeSource> source = openVolume(o.spec, nullptr);
    if (source->info().format != "generator")
        throw Error(
            fmt("generate '", o.spec,
                "': expected a generator (marschner-lobb:N, sphere:N, or a vector field: "
                "rotation:N, helix:N, abc:N, taylor-green:N, shear:N, wake:N, double-gyre:N)"));
    if (source->info().components == 3) return writeVectors(*source, o);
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
