// The host's setup (see setup.h): command line, scene, header checks, the setup message.
#include "host/setup.h"

#include <cstdio>

#include "src/log.h"
#include "src/memory_limit.h"
#include "src/volume_io.h"
#include "src/wire.h"

namespace kdswap::host {
namespace {

enum SetupTag : std::uint32_t {
    kTagStatus = 1,
    kTagExit,
    kTagVolume,
    kTagHasRaw,
    kTagRaw,
    kTagRes,
    kTagDump,
    kTagShared,
    kTagMaxMemory
};

std::vector<char> chars(const std::string& s) { return {s.begin(), s.end()}; }
std::string text(const std::vector<char>& v) { return {v.begin(), v.end()}; }

int runInfo(const InfoOptions& o) {
    auto source = openVolume(o.volume, o.raw ? &*o.raw : nullptr);
    const VolumeInfo& info = source->info();
    // The whole volume as floats, and a compressed file's decoded bytes beside it.
    checkMemory(info.voxelCount() * 4 + source->wholeDecodeBytes(), defaultMemoryLimit(1),
                info.path, "the whole volume (kdswap info reads every voxel)");
    const VolumeRegion all = source->read(info.indexBox());
    const ValueRange range = valueRange(all);
    std::printf("path:    %s\nformat:  %s\ndims:    %d %d %d\ntype:    %s\n", info.path.c_str(),
                info.format.c_str(), info.dims.x, info.dims.y, info.dims.z,
                scalarTypeName(info.type));
    std::printf("spacing: %g %g %g\norigin:  %g %g %g\nrange:   %g %g\n", info.spacing.x,
                info.spacing.y, info.spacing.z, info.origin.x, info.origin.y, info.origin.z,
                range.min, range.max);
    if (range.nonFinite) std::printf("non-finite voxels: %lld\n", range.nonFinite);
    return 0;
}

}  // namespace

std::vector<char> encodeSetup(const Setup& s) {
    ByteWriter w;
    w.put(kTagStatus, s.status);
    w.put(kTagExit, s.exitCode);
    w.putVector(kTagVolume, chars(s.brick.volume));
    w.put(kTagHasRaw, static_cast<int>(s.brick.hasRaw));
    w.put(kTagRaw, s.brick.raw);
    w.put(kTagRes, s.brick.brickRes);
    w.putVector(kTagDump, chars(s.brick.dumpDir));
    w.put(kTagShared, static_cast<int>(s.sharedFrames));
    w.put(kTagMaxMemory, s.brick.maxMemory);
    return w.bytes();
}

Setup decodeSetup(const std::vector<char>& bytes) {
    ByteReader r(bytes);
    Setup s;
    s.status = r.get<int>(kTagStatus);
    s.exitCode = r.get<int>(kTagExit);
    s.brick.volume = text(r.getVector<char>(kTagVolume));
    s.brick.hasRaw = r.get<int>(kTagHasRaw) != 0;
    s.brick.raw = r.get<RawLayout>(kTagRaw);
    s.brick.brickRes = r.get<BrickResolution>(kTagRes);
    s.brick.dumpDir = text(r.getVector<char>(kTagDump));
    s.sharedFrames = r.get<int>(kTagShared) != 0;
    s.brick.maxMemory = r.get<long long>(kTagMaxMemory);
    return s;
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
    if (command.kind == CommandKind::Info) {
        setup.status = kSetupExit;
        setup.exitCode = runInfo(command.info);
        return setup;
    }
    state.options = command.render;
    const RenderOptions& o = state.options;
    validateOptions(o);
    // The header tells the dims, spacing and whether the file holds what it claims; the
    // voxels are read by the render ranks.
    state.volume = openVolume(o.volume, o.raw ? &*o.raw : nullptr)->info();
    if (!o.transferFunction.empty()) {
        state.tfSpec = readTransferFunction(o.transferFunction);
        state.tfGiven = true;
    } else if (!o.transferFunctionJson.empty()) {
        state.tfSpec = parseTransferFunction(o.transferFunctionJson, o.transferFunctionWhat);
        state.tfGiven = true;
    }
    setup.status = kSetupRender;
    setup.exitCode = 0;
    setup.brick.volume = o.volume;
    setup.brick.hasRaw = o.raw.has_value();
    if (o.raw) setup.brick.raw = *o.raw;
    setup.brick.brickRes = o.brickRes;
    setup.brick.dumpDir = o.dumpImages;
    setup.brick.maxMemory = o.maxMemory;
    setup.sharedFrames = o.sharedFrames;
    return setup;
}

}  // namespace kdswap::host
