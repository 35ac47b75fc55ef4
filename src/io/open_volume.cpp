// Which reader opens a volume: by the spec's form (a generator, an HDF5 name) and the file's
// extension (see volume_io.h). The readers themselves (src/io/*_reader.cpp) use the stored
// source of stored_source.cpp, not this.
#include "src/io/volume_io.h"
#include "src/io/volume_io_detail.h"
#include "src/log.h"

namespace kdswap {

std::unique_ptr<VolumeSource> openVolume(const std::string& spec, const RawLayout* raw) {
    using namespace detail;
    if (auto generator = openGenerator(spec)) return generator;
    if (endsWith(spec, ".nii") || endsWith(spec, ".nii.gz")) return openNifti(spec);
    if (endsWith(spec, ".nrrd") || endsWith(spec, ".nhdr")) return openNrrd(spec);
    if (endsWith(spec, ".vtk")) return openVtk(spec);
    if (endsWith(spec, ".vti")) return openVti(spec);
    if (parseHdf5Name(spec, nullptr)) return openHdf5(spec);
    if (isTiffPath(spec)) return openTiff(spec);
    if (!raw)
        throw Error(
            fmt(spec,
                ": unknown volume format: expected .nii, .nii.gz, .nrrd, .nhdr, .vtk, .vti, .tif, "
                "a folder of .tif, .h5[:/dataset], "
                "a generator (marschner-lobb[:N], sphere[:N]) or a raw layout"));
    return openRaw(spec, *raw);
}

}  // namespace kdswap
