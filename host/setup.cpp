// The host's setup (see setup.h): command line, scene, header checks, the setup message.
#include "host/setup.h"

#include <cstdio>

#include "host/command_line.h"
#include "src/flow/derived_fields.h"
#include "src/frame_message.h"
#include "src/io/volume_io.h"
#include "src/log.h"
#include "src/memory_limit.h"
#include "src/scene_grid.h"
#include "src/volume_series.h"
#include "src/wire.h"

namespace kdswap::host {
namespace {

enum SetupTag : std::uint32_t { kTagStatus = 1, kTagExit, kTagBrick, kTagShared, kTagHalf };

int runInfo(const InfoOptions& o) {
    // A vector field's range is its speed's.
    const VolumeInfo stored = openVolume(o.volume, o.raw ? &*o.raw : nullptr)->info();
    auto source = openScalarVolume(o.volume, o.raw ? &*o.raw : nullptr, "");
    const VolumeInfo& info = source->info();
    // The whole volume as floats, and a compressed file's decoder and slice beside it.
    checkMemory(info.voxelCount() * 4 * stored.components + source->bufferBytes(),
                defaultMemoryLimit(1), info.path,
                "the whole volume (kdswap info reads every voxel)");
    const VolumeRegion all = source->read(info.indexBox());
    const ValueRange range = valueRange(all);
    std::printf("path:    %s\nformat:  %s\ndims:    %d %d %d\ntype:    %s\n", info.path.c_str(),
                info.format.c_str(), info.dims.x, info.dims.y, info.dims.z,
                scalarTypeName(info.type));
    std::printf("spacing: %g %g %g\norigin:  %g %g %g\n", info.spacing.x, info.spacing.y,
                info.spacing.z, info.origin.x, info.origin.y, info.origin.z);
    if (!info.axisAligned()) {
        // The world direction of each index axis (columns of the rotation).
        const glm::dmat3& d = info.direction;
        std::printf("axes:    i (%g %g %g)  j (%g %g %g)  k (%g %g %g)\n", d[0].x, d[0].y, d[0].z,
                    d[1].x, d[1].y, d[1].z, d[2].x, d[2].y, d[2].z);
    }
    if (stored.components == 3)
        std::printf(
            "vectors: 3 components (the range is of the speed; render --derive for "
            "others)\n");
    if (info.steps > 1) std::printf("steps:   %d (the range is of step 0)\n", info.steps);
    std::printf("range:   %g %g\n", range.min, range.max);
    if (range.nonFinite) std::printf("non-finite voxels: %lld\n", range.nonFinite);
    return 0;
}

}  // namespace

std::vector<char> encodeSetup(const Setup& s) {
    ByteWriter w;
    w.put(kTagStatus, s.status);
    w.put(kTagExit, s.exitCode);
    w.putVector(kTagBrick, session::encodeBrickSetup(s.brick));
    w.put(kTagShared, static_cast<int>(s.sharedFrames));
    w.put(kTagHalf, static_cast<int>(s.halfMessages));
    return w.bytes();
}

Setup decodeSetup(const std::vector<char>& bytes) {
    ByteReader r(bytes);
    Setup s;
    s.status = r.get<int>(kTagStatus);
    s.exitCode = r.get<int>(kTagExit);
    s.brick = session::decodeBrickSetup(r.getVector<char>(kTagBrick));
    s.sharedFrames = r.get<int>(kTagShared) != 0;
    s.halfMessages = r.get<int>(kTagHalf) != 0;
    return s;
}

void loadVolumeTables(const VolumeOptions& v, HostVolume& hv) {
    hv.tfGiven = false;
    if (!v.transferFunction.empty()) {
        hv.tfSpec = readTransferFunction(v.transferFunction);
        hv.tfGiven = true;
    } else if (!v.transferFunctionJson.empty()) {
        hv.tfSpec = parseTransferFunction(v.transferFunctionJson, v.transferFunctionWhat);
        hv.tfGiven = true;
    }
    hv.labels = v.label && !v.labelTable.empty() ? readLabelTable(v.labelTable, kMaxLabels - 1)
                                                 : LabelTable{};
    hv.weight =
        !v.weightFile.empty() ? readOpacityPoints(v.weightFile) : std::vector<OpacityPoint>{};
    hv.temporalOpacity = !v.temporalOpacity.empty() ? readOpacityPoints(v.temporalOpacity)
                                                    : std::vector<OpacityPoint>{};
}

Setup hostSetup(int argc, char** argv, HostState& state) {
    Setup setup;
    const Command command = parseCommandLine(argc, argv);
    if (command.kind == CommandKind::Exit) {
        std::printf("%s\n", command.exitMessage.c_str());
        setup.status = kSetupExit;
        setup.exitCode = command.exitCode;
        return setup;
    }
    if (command.kind == CommandKind::Compare) {
        setup.status = kSetupExit;
        setup.exitCode = runCompare(command.compare);
        return setup;
    }
    if (command.kind == CommandKind::Generate) {
        setup.status = kSetupExit;
        setup.exitCode = runGenerate(command.generate);
        return setup;
    }
    if (command.kind == CommandKind::Info) {
        setup.status = kSetupExit;
        setup.exitCode = runInfo(command.info);
        return setup;
    }
    return hostSetup(command.render, state);
}

Setup hostSetup(const RenderOptions& options, HostState& state) {
    Setup setup;
    state = HostState{};
    state.options = options;
    const RenderOptions& o = state.options;
    validateOptions(o);
    // The headers tell the dims, the placement and whether each file holds what it claims;
    // the voxels are read by the render ranks. The host works in the scene grid they share.
    std::vector<VolumeInfo> placed;
    std::vector<int> stepCounts;
    for (int i = 0; i < o.volumeCount(); ++i) {
        const VolumeOptions& v = o.volumes[i];
        session::VolumeSpec spec;
        spec.path = v.volume;
        spec.hasRaw = v.raw.has_value();
        if (v.raw) spec.raw = *v.raw;
        spec.hasTransform = v.transform.has_value();
        if (v.transform) spec.transform = *v.transform;
        spec.label = v.label;
        spec.steps = !v.series.empty()           ? v.series
                     : isSeriesPattern(v.volume) ? expandSeriesPattern(v.volume)
                                                 : std::vector<std::string>{};
        spec.step = v.time;
        spec.temporal = v.temporal;
        spec.derive = v.derive;
        placed.emplace_back();
        const std::unique_ptr<VolumeSeries> series = session::openPlaced(spec, placed.back());
        series->checkEveryStep();
        const int steps = series->steps();
        const std::string which = fmt("volume ", i + 1, " (", v.volume, ")");
        if (v.time >= steps)
            throw Error(fmt(which, ": --time ", v.time, ": the volume has ", steps, " time step",
                            steps > 1 ? "s" : "", ", expected 0 to ", steps - 1));
        if (v.temporal && steps < 2)
            throw Error(fmt(which,
                            ": temporal enhancement (--temporal) needs a time series "
                            "(a pattern such as t%03d.nii.gz, a scene 'series', or a 4D "
                            "NIfTI file)"));
        if (v.temporal && v.label)
            throw Error(fmt(which,
                            ": temporal enhancement of a label map: expected a scalar "
                            "series"));
        if (v.style.strokes.count > 0 &&
            openVolume(spec.steps.empty() ? v.volume : spec.steps.front(),
                       v.raw ? &*v.raw : nullptr)
                    ->info()
                    .components != 3)
            throw Error(fmt(which,
                            ": --strokes: the volume holds scalars; strokes are the "
                            "streamlines of a vector field (docs/flow.md#strokes)"));
        stepCounts.push_back(steps);
        setup.brick.volumes.push_back(spec);
    }
    // Volumes that share no space cannot be fused (a wrong transform or a mixed-up file).
    const Box3d first = placed[0].worldBox();
    for (std::size_t i = 1; i < placed.size(); ++i) {
        const Box3d b = placed[i].worldBox();
        if (!overlaps(first, b))
            throw Error(fmt("volume ", i + 1, " (", placed[i].path, "): its world box [", b.lo.x,
                            ",", b.lo.y, ",", b.lo.z, "]-[", b.hi.x, ",", b.hi.y, ",", b.hi.z,
                            "] does not overlap volume 1's [", first.lo.x, ",", first.lo.y, ",",
                            first.lo.z, "]-[", first.hi.x, ",", first.hi.y, ",", first.hi.z,
                            "]: expected co-registered volumes (check the ",
                            "sform/qform or the scene's transform)"));
    }
    state.volume = sceneGrid(placed);
    for (int i = 0; i < o.volumeCount(); ++i) {
        const VolumeOptions& v = o.volumes[i];
        HostVolume hv;
        hv.placed = placed[static_cast<std::size_t>(i)];
        hv.steps = stepCounts[static_cast<std::size_t>(i)];
        loadVolumeTables(v, hv);
        state.volumes.push_back(std::move(hv));
    }
    setup.status = kSetupRender;
    setup.exitCode = 0;
    setup.brick.brickRes = o.brickRes;
    setup.brick.dumpDir = o.dumpImages;
    setup.brick.maxMemory = o.maxMemory;
    setup.brick.previewBricks = o.previewBricks && o.interactive();
    setup.sharedFrames = o.sharedFrames;
    setup.halfMessages = o.halfMessages;
    return setup;
}

}  // namespace kdswap::host
