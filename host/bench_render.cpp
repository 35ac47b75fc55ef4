// The render benchmark (see bench_render.h): the peak first, then every variant on the same
// frame, median of the timed renders after a warm-up (programs compiled, tables built), then one
// counting render for the samples.
#include "host/bench_render.h"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "host/frame_loop.h"
#include "host/setup.h"
#include "node/render_rank.h"
#include "node/texture_peak.h"
#include "session/mpi_runtime.h"
#include "src/clock.h"
#include "src/log.h"
#include "src/statistics.h"

namespace kdswap::host {
namespace {

struct Variant {
    std::string name;
    std::function<void(RenderOptions&)> apply;
};

std::vector<Variant> variantsFor(const std::string& which) {
    std::vector<Variant> out;
    const auto both = [&](const std::string& name, const std::function<void(RenderOptions&)>& f) {
        for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice})
            out.push_back({fmt(methodName(m), " ", name), [m, f](RenderOptions& o) {
                               o.method = m;
                               f(o);
                           }});
    };
    if (which == "default" || which == "all") both("as given", [](RenderOptions&) {});
    if (which == "styles" || which == "all") {
        both("post", [](RenderOptions& o) { o.classification = Classification::Post; });
        both("pre", [](RenderOptions& o) { o.classification = Classification::Pre; });
        both("phong", [](RenderOptions& o) { o.first().style.shading = Shading::Phong; });
        both("gooch", [](RenderOptions& o) { o.first().style.shading = Shading::Gooch; });
        both("silhouettes", [](RenderOptions& o) {
            o.first().style.shading = Shading::Phong;
            o.first().style.silhouettes.enabled = true;
        });
        both("gradient opacity", [](RenderOptions& o) {
            o.first().style.gradientOpacity = true;
            o.first().gradientOpacity = "ramp";
        });
        both("depth cue", [](RenderOptions& o) { o.first().style.depthCue.enabled = true; });
        both("mip", [](RenderOptions& o) { o.first().style.projection = Projection::Mip; });
        both("minip", [](RenderOptions& o) { o.first().style.projection = Projection::Minip; });
        both("average", [](RenderOptions& o) { o.first().style.projection = Projection::Average; });
    }
    if (which == "techniques" || which == "all") {
        // What each technique buys: the same frame with it switched off.
        for (Classification c : {Classification::Post, Classification::Pre}) {
            const std::string cls = classificationName(c);
            out.push_back({"raycast " + cls, [c](RenderOptions& o) {
                               o.method = RenderMethod::Raycast;
                               o.classification = c;
                           }});
            out.push_back({"raycast " + cls + " no early termination", [c](RenderOptions& o) {
                               o.method = RenderMethod::Raycast;
                               o.classification = c;
                               o.earlyTermination = 1.0f;
                           }});
            out.push_back({"raycast " + cls + " no empty-space skipping", [c](RenderOptions& o) {
                               o.method = RenderMethod::Raycast;
                               o.classification = c;
                               o.emptySpaceSkipping = false;
                           }});
            out.push_back({"raycast " + cls + " neither", [c](RenderOptions& o) {
                               o.method = RenderMethod::Raycast;
                               o.classification = c;
                               o.earlyTermination = 1.0f;
                               o.emptySpaceSkipping = false;
                           }});
        }
    }
    if (out.empty())
        throw Error(fmt("--variants '", which, "': expected default, styles, techniques or all"));
    return out;
}

int usableCores() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) != 0) return 1;
    return std::max(1, CPU_COUNT(&set));
}

int bench(int argc, char** argv, const comp::Communicator& self) {
    // Our own flags first; the rest is a `kdswap render` command line.
    int timed = 5, bricks = 1;
    std::string which = "default", json;
    std::vector<std::string> args = {"kdswap", "render"};
    for (int i = 3; i < argc; ++i) {
        const std::string a = argv[i];
        const bool hasValue = i + 1 < argc;
        if (a == "--timed" && hasValue) {
            timed = std::atoi(argv[++i]);
            if (timed < 1 || timed > 1000)
                throw Error(fmt("--timed ", argv[i], ": expected 1 to 1000 renders"));
        } else if (a == "--variants" && hasValue) {
            which = argv[++i];
        } else if (a == "--bricks" && hasValue) {
            bricks = std::atoi(argv[++i]);
            if (bricks < 1 || bricks > 64)
                throw Error(fmt("--bricks ", argv[i], ": expected 1 to 64 bricks"));
        } else if (a == "--json" && hasValue) {
            json = argv[++i];
        } else {
            args.push_back(a);
        }
    }
    const std::vector<Variant> variants = variantsFor(which);
    std::vector<char*> renderArgv;
    renderArgv.reserve(args.size());
    for (std::string& a : args) renderArgv.push_back(a.data());
    HostState host;
    const Setup setup = hostSetup(static_cast<int>(renderArgv.size()), renderArgv.data(), host);
    if (setup.status != kSetupRender) return setup.exitCode;

    node::setRenderThreads(usableCores());
    const node::TexturePeak peak = node::measureTexturePeak();
    // The bricks of a k-d decomposition into `bricks`, rendered one after another here: what
    // the decomposition costs, apart from processes sharing cores.
    std::vector<std::unique_ptr<node::RenderRank>> ranks;
    std::vector<VolumeData> data(setup.brick.volumes.size());
    for (VolumeData& d : data) d.min = HUGE_VAL, d.max = -HUGE_VAL;
    for (int b = 0; b < bricks; ++b) {
        ranks.push_back(std::make_unique<node::RenderRank>(self, setup.brick, bricks, b));
        for (std::size_t i = 0; i < data.size(); ++i) {
            data[i].min = std::min(data[i].min, double(ranks.back()->minValue(int(i))));
            data[i].max = std::max(data[i].max, double(ranks.back()->maxValue(int(i))));
            const auto& present = ranks.back()->labelsPresent(int(i));
            data[i].labels.resize(present.size());
            for (std::size_t k = 0; k < present.size(); ++k) data[i].labels[k] |= present[k];
        }
    }
    const Scene scene = resolveScene(host, data);
    std::printf("kdswap bench render: %s, %dx%d, %d brick(s) in one process, LP_NUM_THREADS=%s\n",
                host.options.first().volume.c_str(), host.options.width, host.options.height,
                bricks, std::getenv("LP_NUM_THREADS") ? std::getenv("LP_NUM_THREADS") : "default");
    std::printf(
        "texture peak: %.0f M trilinear samples/s (%.0f M/s with a 1D TF lookup and over)\n",
        peak.samplesPerSecond / 1e6, peak.withTransferPerSecond / 1e6);
    std::printf("%-44s %10s %10s %12s %10s %8s\n", "variant", "median s", "best s", "samples",
                "M/s", "of peak");
    nlohmann::json results = nlohmann::json::array();
    for (const Variant& v : variants) {
        HostState variant = host;
        v.apply(variant.options);
        validateOptions(variant.options);
        const Scene vs =
            variant.options.first().style.gradientOpacity ? resolveScene(variant, data) : scene;
        const FrameMessage message = frameMessage(variant, vs, 0);
        comp::Frame frame;
        frame.width = message.params.width, frame.height = message.params.height;
        const std::size_t pixels = static_cast<std::size_t>(frame.width) * frame.height;
        frame.color.assign(pixels * 16, 0);
        frame.depth.assign(message.params.withDepth ? pixels : 0, kNoDepth);
        for (auto& r : ranks) r->renderOnly(message, frame, false);  // warm-up: programs, tables
        std::vector<double> seconds;
        for (int i = 0; i < timed; ++i) {
            const auto t = Clock::now();
            for (auto& r : ranks) r->renderOnly(message, frame, false);
            seconds.push_back(secondsSince(t));
        }
        node::RenderCounters counted;
        for (auto& r : ranks) counted.samples += r->renderOnly(message, frame, true).samples;
        const double s = median(seconds);
        const double rate = counted.samples / s;
        const double best = *std::min_element(seconds.begin(), seconds.end());
        std::printf("%-44s %10.4f %10.4f %12lld %10.1f %7.1f%%\n", v.name.c_str(), s, best,
                    counted.samples, rate / 1e6, 100.0 * rate / peak.samplesPerSecond);
        results.push_back({{"variant", v.name},
                           {"render_s", s},
                           {"best_render_s", best},
                           {"renders", seconds},
                           {"samples", counted.samples},
                           {"samples_per_s", rate},
                           {"fraction_of_peak", rate / peak.samplesPerSecond}});
    }
    if (!json.empty()) {
        const nlohmann::json root = {{"volume", host.options.first().volume},
                                     {"size", {host.options.width, host.options.height}},
                                     {"peak_samples_per_s", peak.samplesPerSecond},
                                     {"peak_with_transfer_per_s", peak.withTransferPerSecond},
                                     {"variants", results}};
        const std::string tmp = json + ".tmp";
        std::ofstream(tmp) << root.dump(2) << "\n";
        if (std::rename(tmp.c_str(), json.c_str()) != 0)
            throw Error(fmt("--json ", json, ": cannot write"));
    }
    return 0;
}

}  // namespace

int runBenchRender(int argc, char** argv) {
    session::MpiRuntime mpi(argc, argv);
    int code = 1;
    if (mpi.world().size() != 1) {
        logError(
            "bench render: runs in one process (it measures one rank's renderer); "
            "expected mpirun -np 1 or no mpirun");
    } else {
        try {
            code = bench(argc, argv, mpi.self());
        } catch (const Error& e) {
            logError(e.what());
        }
    }
    return code;
}

}  // namespace kdswap::host
