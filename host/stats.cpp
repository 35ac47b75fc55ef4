// Per-phase timing summaries and the --stats JSON file.
#include "host/stats.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <utility>

#include "src/log.h"
#include "src/statistics.h"

namespace kdswap::host {

FrameStats summarise(int frame, double totalSeconds, const std::vector<PhaseTimes>& perRank) {
    FrameStats s;
    s.frame = frame;
    s.totalSeconds = totalSeconds;
    for (int p = 0; p < kPhaseCount; ++p) {
        std::vector<double> v;
        for (const PhaseTimes& t : perRank)
            if (!std::isnan(t[p])) v.push_back(t[p]);
        PhaseSummary& ps = s.phases[p];
        ps.ranks = static_cast<int>(v.size());
        if (v.empty()) continue;
        ps.min = *std::min_element(v.begin(), v.end());
        ps.max = *std::max_element(v.begin(), v.end());
        ps.median = median(v);
    }
    return s;
}

FrameStats summarise(int frame, double totalSeconds, const std::vector<RankFrameTimes>& perRank) {
    std::vector<PhaseTimes> phases;
    std::vector<double> cpu, peak;
    int inPlace = 0, byMessage = 0;
    for (const RankFrameTimes& r : perRank) {
        phases.push_back(r.phases);
        cpu.push_back(r.cpuSeconds);
        peak.push_back(r.peakMemoryBytes);
        inPlace += static_cast<int>(r.roundsInPlace);
        byMessage += static_cast<int>(r.roundsByMessage);
    }
    FrameStats s = summarise(frame, totalSeconds, phases);
    s.roundsInPlace = inPlace;
    s.roundsByMessage = byMessage;
    s.peakMemoryBytes = peak;
    if (cpu.empty()) return s;
    s.cpu.min = *std::min_element(cpu.begin(), cpu.end());
    s.cpu.max = *std::max_element(cpu.begin(), cpu.end());
    s.cpu.median = median(cpu);
    for (double c : cpu) s.cpu.sum += c;
    return s;
}

std::string formatFrameLine(const FrameStats& s) {
    std::string line = fmt("frame ", s.frame, "  total ");
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.4f s", s.totalSeconds);
    line += buf;
    for (int p = 0; p < kPhaseCount; ++p) {
        const PhaseSummary& ps = s.phases[p];
        std::snprintf(buf, sizeof buf, "  %s %.4f/%.4f/%.4f", phaseName(p), ps.min, ps.median,
                      ps.max);
        line += buf;
    }
    return line + "  (min/median/max s over ranks)";
}

void FrameHistory::add(FrameStats stats) {
    ++count_;
    kept_.push_back(std::move(stats));
    if (!keepAll_ && kept_.size() > kSummaryFrames) kept_.pop_front();
}

std::string formatRunSummary(const FrameHistory& history) {
    const std::deque<FrameStats>& frames = history.kept();
    std::vector<double> total;
    std::array<std::vector<double>, kPhaseCount> phase;
    for (const FrameStats& f : frames) {
        total.push_back(f.totalSeconds);
        for (int p = 0; p < kPhaseCount; ++p) phase[p].push_back(f.phases[p].median);
    }
    char buf[96];
    std::snprintf(buf, sizeof buf, "%lld frames, median total %.4f s", history.count(),
                  median(total));
    std::string line = buf;
    for (int p = 0; p < kPhaseCount; ++p) {
        std::snprintf(buf, sizeof buf, "  %s %.4f", phaseName(p), median(phase[p]));
        line += buf;
    }
    if (static_cast<long long>(frames.size()) < history.count())
        line +=
            fmt("  (medians over the last ", frames.size(), " frames of the per-rank medians, s)");
    else
        line += "  (medians over frames of the per-rank medians, s)";
    if (!frames.empty() && !frames.back().peakMemoryBytes.empty()) {
        const FrameStats& last = frames.back();
        const auto [lo, hi] =
            std::minmax_element(last.peakMemoryBytes.begin(), last.peakMemoryBytes.end());
        std::snprintf(buf, sizeof buf, "; composite rounds a frame: %d in place, %d by messages",
                      last.roundsInPlace, last.roundsByMessage);
        line += buf;
        std::snprintf(buf, sizeof buf, "; peak memory a rank %.0f-%.0f MiB", *lo / 1048576.0,
                      *hi / 1048576.0);
        line += buf;
    }
    return line;
}

void writeStatsJson(const std::string& path, const FrameHistory& history,
                    const std::string& metadataJson) {
    const std::deque<FrameStats>& frames = history.kept();
    KDSWAP_CHECK(static_cast<long long>(frames.size()) == history.count());
    nlohmann::json root = nlohmann::json::parse(metadataJson.empty() ? "{}" : metadataJson);
    nlohmann::json list = nlohmann::json::array();
    for (const FrameStats& f : frames) {
        nlohmann::json phases;
        for (int p = 0; p < kPhaseCount; ++p) {
            const PhaseSummary& ps = f.phases[p];
            phases[phaseName(p)] = {
                {"min", ps.min}, {"median", ps.median}, {"max", ps.max}, {"ranks", ps.ranks}};
        }
        const nlohmann::json cpu = {
            {"min", f.cpu.min}, {"median", f.cpu.median}, {"max", f.cpu.max}, {"sum", f.cpu.sum}};
        nlohmann::json entry = {
            {"frame", f.frame}, {"total_s", f.totalSeconds}, {"phases", phases}, {"cpu_s", cpu}};
        entry["rounds"] = {{"in_place", f.roundsInPlace}, {"messages", f.roundsByMessage}};
        if (!f.peakMemoryBytes.empty()) {
            std::vector<double> mib;
            for (double b : f.peakMemoryBytes) mib.push_back(b / 1048576.0);
            entry["peak_memory_mib"] = {{"min", *std::min_element(mib.begin(), mib.end())},
                                        {"median", median(mib)},
                                        {"max", *std::max_element(mib.begin(), mib.end())}};
        }
        list.push_back(entry);
    }
    root["frames"] = list;
    // VmHWM only grows: the last frame's is each rank's peak over the run.
    if (!frames.empty() && !frames.back().peakMemoryBytes.empty()) {
        nlohmann::json byRank = nlohmann::json::array();
        for (double b : frames.back().peakMemoryBytes) byRank.push_back(b / 1048576.0);
        root["peak_memory_mib_by_rank"] = byRank;
    }
    const std::string tmp = fmt(path, ".tmp.", getpid());
    {
        std::ofstream out(tmp);
        out << root.dump(2) << "\n";
        if (!out) {
            std::remove(tmp.c_str());
            throw Error(fmt("--stats ", path, ": cannot write"));
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw Error(fmt("--stats ", path, ": cannot write"));
    }
}

}  // namespace kdswap::host
