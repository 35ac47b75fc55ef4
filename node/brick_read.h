// Reading the render ranks' regions of a volume. Files read by byte ranges (raw, uncompressed
// NIfTI and NRRD, legacy VTK, VTK XML whose compressed blocks are decoded apart) are read by
// every rank on its own, its region alone. A gzip file is a stream that must be decoded from
// its start (VolumeSource::sequential): on each node the lowest render rank decodes it
// once, in slabs of z, and sends every rank of the node the voxels of its region (shared
// memory), so that a node decodes the file once instead of once per rank, and no rank holds
// more than its own region and a slab.
#pragma once

#include "compositor/communicator.h"
#include "src/volume_series.h"

namespace kdswap::node {

// Decoded floats in one slab (about; at least one slice of the node's regions).
constexpr long long kSlabBytes = 8LL << 20;

// The bytes reading `series` holds beside the regions: the stream decoder, and on the decoding
// rank a slab and its copies for the node's ranks (0 for files read by byte ranges).
long long readBufferBytes(const VolumeSeries& series);

// Collective over `comm`: every rank calls it with the same series and step and its own `box`
// (empty when it needs nothing: it gets an empty region). A decoding failure (truncated, corrupt)
// throws the same kdswap::Error on every rank of the decoder's node; no rank is left waiting.
VolumeRegion readRegion(const comp::Communicator& comm, VolumeSeries& series, const Box3i& box,
                        int step);

}  // namespace kdswap::node
