// Opening and reading a volume the way a render rank does, for the reader fuzz targets: the
// header, then the voxels (all of them for a small volume, else the first slice) and their
// range. The readers check a header's claims against the file before allocating, so no input
// of a few KiB may allocate much; a volume claimed beyond 2^22 voxels reads one slice.
#pragma once

#include <string>

#include "src/io/volume_io.h"
#include "src/log.h"

namespace kdswap::fuzz {

inline void openAndRead(const std::string& path, const RawLayout* raw) {
    try {
        auto source = openVolume(path, raw);
        const VolumeInfo& info = source->info();
        Box3i box = info.indexBox();
        if (info.voxelCount() > (1 << 22)) box.hi.z = box.lo.z + 1;
        if (box.voxelCount() > (1 << 22)) return;
        const VolumeRegion region = source->read(box);
        (void)valueRange(region);
    } catch (const Error&) {
    }
}

}  // namespace kdswap::fuzz
