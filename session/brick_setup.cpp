// The brick setup's bytes (see brick_setup.h).
#include "session/brick_setup.h"

#include "src/log.h"
#include "src/render_style.h"
#include "src/volume.h"
#include "src/wire.h"

namespace kdswap::session {
namespace {

enum BrickTag : std::uint32_t {
    kTagVolumeCount = 1,
    kTagVolume,
    kTagHasRaw,
    kTagRaw,
    kTagHasTransform,
    kTagTransform,
    kTagLabel,
    kTagStepCount,
    kTagStepPath,
    kTagStep,
    kTagTemporal,
    kTagDerive,
    kTagRes,
    kTagDump,
    kTagMaxMemory,
    kTagPreview
};

std::vector<char> chars(const std::string& s) { return {s.begin(), s.end()}; }
std::string text(const std::vector<char>& v) { return {v.begin(), v.end()}; }

}  // namespace

std::unique_ptr<VolumeSeries> openPlaced(const VolumeSpec& spec, VolumeInfo& placed) {
    auto series = std::make_unique<VolumeSeries>(
        spec.steps.empty() ? std::vector<std::string>{spec.path} : spec.steps,
        spec.hasRaw ? &spec.raw : nullptr, spec.derive);
    placed = series->info();
    if (spec.hasTransform) applyTransform(placed, spec.transform, placed.path + ": transform");
    return series;
}

std::vector<char> encodeBrickSetup(const BrickSetup& s) {
    ByteWriter w;
    w.put(kTagVolumeCount, static_cast<int>(s.volumes.size()));
    for (const VolumeSpec& v : s.volumes) {
        w.putVector(kTagVolume, chars(v.path));
        w.put(kTagHasRaw, static_cast<int>(v.hasRaw));
        w.put(kTagRaw, v.raw);
        w.put(kTagHasTransform, static_cast<int>(v.hasTransform));
        w.put(kTagTransform, v.transform);
        w.put(kTagLabel, static_cast<int>(v.label));
        w.put(kTagStepCount, static_cast<int>(v.steps.size()));
        for (const std::string& step : v.steps) w.putVector(kTagStepPath, chars(step));
        w.put(kTagStep, v.step);
        w.put(kTagTemporal, static_cast<int>(v.temporal));
        w.putVector(kTagDerive, chars(v.derive));
    }
    w.put(kTagRes, s.brickRes);
    w.putVector(kTagDump, chars(s.dumpDir));
    w.put(kTagMaxMemory, s.maxMemory);
    w.put(kTagPreview, static_cast<int>(s.previewBricks));
    return w.bytes();
}

BrickSetup decodeBrickSetup(const std::vector<char>& bytes) {
    ByteReader r(bytes);
    BrickSetup s;
    const int volumes = r.get<int>(kTagVolumeCount);
    if (volumes < 0 || volumes > kMaxVolumes)
        throw Error(fmt("wire: setup names ", volumes, " volumes, expected 0 to ", kMaxVolumes));
    for (int i = 0; i < volumes; ++i) {
        VolumeSpec v;
        v.path = text(r.getVector<char>(kTagVolume));
        v.hasRaw = r.get<int>(kTagHasRaw) != 0;
        v.raw = r.get<RawLayout>(kTagRaw);
        v.hasTransform = r.get<int>(kTagHasTransform) != 0;
        v.transform = r.get<glm::dmat4>(kTagTransform);
        v.label = r.get<int>(kTagLabel) != 0;
        const int steps = r.get<int>(kTagStepCount);
        if (steps < 0 || steps > 100000)
            throw Error(fmt("wire: setup names ", steps, " series steps, expected 0 to 100000"));
        for (int k = 0; k < steps; ++k) v.steps.push_back(text(r.getVector<char>(kTagStepPath)));
        v.step = r.get<int>(kTagStep);
        v.temporal = r.get<int>(kTagTemporal) != 0;
        v.derive = text(r.getVector<char>(kTagDerive));
        s.volumes.push_back(v);
    }
    s.brickRes = r.get<BrickResolution>(kTagRes);
    s.dumpDir = text(r.getVector<char>(kTagDump));
    s.maxMemory = r.get<long long>(kTagMaxMemory);
    s.previewBricks = r.get<int>(kTagPreview) != 0;
    return s;
}

}  // namespace kdswap::session
