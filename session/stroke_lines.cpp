// Tracing a vector volume's strokes on the render ranks (see stroke_lines.h).
#include "session/stroke_lines.h"

#include <algorithm>
#include <cstring>
#include <map>

#include "session/frame_protocol.h"
#include "session/parallel_streamlines.h"
#include "src/log.h"
#include "src/wire.h"

namespace kdswap::session {
namespace {

std::vector<char> encode(const std::vector<Stroke>& strokes) {
    std::vector<char> out;
    const std::uint64_t count = strokes.size();
    appendPlain(out, &count, 1);
    for (const Stroke& s : strokes) {
        const std::uint64_t n = s.points.size();
        appendPlain(out, &n, 1);
        appendPlain(out, s.points.data(), n);
        appendPlain(out, s.speeds.data(), n);
    }
    return out;
}

std::vector<Stroke> decode(const std::vector<char>& bytes) {
    std::size_t at = 0;
    std::uint64_t count = 0;
    takePlain(bytes, &at, &count, 1);
    std::vector<Stroke> strokes(count);
    for (Stroke& s : strokes) {
        std::uint64_t n = 0;
        takePlain(bytes, &at, &n, 1);
        s.points.resize(n);
        s.speeds.resize(n);
        takePlain(bytes, &at, s.points.data(), n);
        takePlain(bytes, &at, s.speeds.data(), n);
    }
    return strokes;
}

}  // namespace

std::vector<Stroke> traceStrokes(const comp::Communicator& comm, const VolumeSpec& volume, int step,
                                 const Strokes& style) {
    StreamlineJob job;
    job.volume = volume.steps.empty() ? volume.path : volume.steps[static_cast<std::size_t>(step)];
    if (volume.hasRaw) job.raw = volume.raw;
    job.timeStep = volume.steps.empty() ? step : 0;
    job.seeds.kind = SeedSpec::Kind::Density;
    job.seeds.density = style.count;
    job.seeds.field = static_cast<DerivedField>(style.seedField);
    job.trace.integrator = Integrator::Rk4;
    job.trace.maxSteps = 100000;
    double length = style.length;
    if (!(length > 0.0)) {
        // 16 voxels of the field's grid.
        const VolumeInfo info = openVolume(job.volume, job.raw ? &*job.raw : nullptr)->info();
        length = 16.0 * std::min({info.spacing.x, info.spacing.y, info.spacing.z});
    }
    job.trace.maxLength = 0.5 * length;
    // Against the flow, then along it: the same seeds (density seeding is deterministic).
    Polylines back, ahead;
    StreamlineStats stats;
    job.trace.backward = true;
    if (!traceStreamlines(comm, 0, job, &back, &stats))
        throw Error(fmt(job.volume, ": the strokes could not be traced"));
    job.trace.backward = false;
    if (!traceStreamlines(comm, 0, job, &ahead, &stats))
        throw Error(fmt(job.volume, ": the strokes could not be traced"));
    std::vector<char> bytes;
    if (comm.rank() == 0) {
        std::vector<Stroke> strokes;
        KDSWAP_CHECK_EQ(back.lines.size(), ahead.lines.size());
        for (std::size_t i = 0; i < back.lines.size(); ++i) {
            const Polyline& b = back.lines[i];
            const Polyline& a = ahead.lines[i];
            KDSWAP_CHECK_EQ(b.key, a.key);
            Stroke s;
            // Tail to head: the backward line reversed (its first vertex is the seed), then the
            // forward one from the seed.
            for (std::size_t k = b.vertices.size(); k-- > 1;) {
                s.points.push_back(b.vertices[k].x);
                s.speeds.push_back(b.vertices[k].speed);
            }
            for (const LineVertex& v : a.vertices) {
                s.points.push_back(v.x);
                s.speeds.push_back(v.speed);
            }
            if (s.points.size() > 1) strokes.push_back(std::move(s));
        }
        bytes = encode(strokes);
    }
    broadcastBytes(comm, bytes, 0);
    return decode(bytes);
}

}  // namespace kdswap::session
