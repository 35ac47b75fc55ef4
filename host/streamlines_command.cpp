// `kdswap streamlines` (see streamlines_command.h): the command line, the run, the file.
#include "host/streamlines_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "compositor/agreement.h"
#include "host/volume_flags.h"
#include "session/mpi_runtime.h"
#include "session/parallel_streamlines.h"
#include "src/log.h"

namespace kdswap::host {
namespace {

constexpr int kHost = 0;

struct StreamlineCommand {
    session::StreamlineJob job;
    std::string out, stats;
    bool quiet = false;
    bool exit = false;  // --help: printed, nothing to run
};

StreamlineCommand parse(int argc, char** argv) {
    StreamlineCommand c;
    session::StreamlineJob& j = c.job;
    CLI::App app{"Trace streamlines (or pathlines) of a vector field across the ranks",
                 "kdswap streamlines"};
    std::string seeds, integrator = "rk4", direction = "forward", scalar;
    app.add_option("--volume", j.volume,
                   "Vector field: .vti, .nrrd, .nii (intent vector), raw with --raw-components 3, "
                   "or rotation:N, helix:N, abc:N, taylor-green:N, shear:N, wake:N, double-gyre:N")
        ->required();
    const RawFlags raw(&app);
    app.add_option("--seeds", seeds,
                   "line:x0,y0,z0,x1,y1,z1,n | grid:nx,ny,nz | plane:z=V,nu,nv | point:x,y,z | "
                   "points:FILE | density:N[:FIELD] (docs/flow.md)")
        ->required();
    app.add_option("--integrator", integrator, "rk4 (a fixed step) or rk45 (Dormand-Prince)");
    app.add_option("--step-time", j.trace.step,
                   "Step (rk4) or first step (rk45) in time units (default: half a cell at the "
                   "field's largest speed)");
    app.add_option("--tolerance", j.trace.tolerance,
                   "rk45: local error a step may make, in world units (1e-6)");
    app.add_option("--min-step-time", j.trace.minStep, "rk45: smallest step (step x 1e-6)");
    app.add_option("--max-step-time", j.trace.maxStep,
                   "rk45: largest step (default: one cell at the largest speed)");
    app.add_option("--max-steps", j.trace.maxSteps, "Steps a line at most (1000)");
    app.add_option("--max-length", j.trace.maxLength, "Arc length a line at most (unbounded)");
    app.add_option("--min-speed", j.trace.minSpeed, "A line ends below this speed (1e-9)");
    app.add_option("--direction", direction, "forward or backward");
    app.add_option("--scalar", scalar,
                   "A derived field sampled at every vertex (e.g. vorticity-magnitude)");
    app.add_flag("--pathlines", j.pathlines,
                 "Pathlines: the field varies in time between the steps of its series");
    app.add_option("--step-duration", j.stepDuration,
                   "Pathlines: time between the series' steps (1)");
    app.add_option("--start-time", j.startTime, "Pathlines: the seeds' time (0)");
    app.add_option("--time", j.timeStep, "Streamlines of a series: the step traced (0)");
    app.add_option("--seed-random", j.random, "Density seeds: the hash's seed, so runs repeat (1)");
    app.add_option("--out", c.out, "The lines: VTK XML PolyData (.vtp)")->required();
    app.add_option("--stats", c.stats, "Also write the counts and times as JSON");
    app.add_flag("--quiet", c.quiet, "Print nothing but errors");
    try {
        app.parse(argc - 1, argv + 1);
    } catch (const CLI::CallForHelp&) {
        std::printf("%s", app.help().c_str());
        c.exit = true;
        return c;
    } catch (const CLI::ParseError& e) {
        throw Error(fmt("streamlines: ", e.what(), " (see kdswap streamlines --help)"));
    }
    RawLayout layout;
    if (raw.apply(&app, layout)) j.raw = layout;
    j.seeds = parseSeeds(seeds);
    if (integrator != "rk4" && integrator != "rk45")
        throw Error(fmt("--integrator '", integrator, "': expected rk4 or rk45"));
    j.trace.integrator = integrator == "rk4" ? Integrator::Rk4 : Integrator::Rk45;
    if (direction != "forward" && direction != "backward")
        throw Error(fmt("--direction '", direction, "': expected forward or backward"));
    j.trace.backward = direction == "backward";
    if (!(j.trace.step >= 0.0)) throw Error(fmt("--step-time ", j.trace.step, ": expected > 0"));
    if (!(j.trace.tolerance > 0.0))
        throw Error(fmt("--tolerance ", j.trace.tolerance, ": expected > 0"));
    if (j.trace.maxSteps < 1) throw Error(fmt("--max-steps ", j.trace.maxSteps, ": expected ≥ 1"));
    if (!(j.trace.maxLength > 0.0))
        throw Error(fmt("--max-length ", j.trace.maxLength, ": expected > 0"));
    if (!(j.stepDuration > 0.0))
        throw Error(fmt("--step-duration ", j.stepDuration, ": expected > 0"));
    if (!scalar.empty()) {
        DerivedField f;
        if (!parseDerivedField(scalar, &f))
            throw Error(fmt("--scalar '", scalar, "': expected one of ", derivedFieldNames()));
        j.scalar = f;
    }
    if (c.out.size() < 4 || c.out.compare(c.out.size() - 4, 4, ".vtp") != 0)
        throw Error(fmt("--out '", c.out, "': expected a .vtp file (VTK XML PolyData)"));
    return c;
}

void report(const StreamlineCommand& c, const Polylines& lines, const session::StreamlineStats& s) {
    const double perCore = s.traceSeconds > 0.0 ? s.steps / (s.traceSeconds * s.ranks) : 0.0;
    if (!c.quiet) {
        std::printf("wrote %s: %zu lines, %lld vertices\n", c.out.c_str(), lines.lines.size(),
                    lines.vertexCount());
        std::printf(
            "integration: %lld steps in %.3f s over %d rank%s (%.3g steps/s a rank), %lld "
            "hand-offs (%.2f a line), %d rounds, idle %.0f %%, ghosts %d voxels, read %.3f s\n",
            s.steps, s.traceSeconds, s.ranks, s.ranks > 1 ? "s" : "", perCore, s.handoffs,
            lines.lines.empty() ? 0.0 : double(s.handoffs) / lines.lines.size(), s.rounds,
            100.0 * s.idleShare(), s.ghost, s.readSeconds);
    }
    if (s.dropped > 0)
        logWarning(fmt(s.dropped, " seed", s.dropped > 1 ? "s" : "",
                       " outside the field's grid gave no line"));
    if (s.notSampled > 0)
        logWarning(fmt(s.notSampled, " line", s.notSampled > 1 ? "s" : "",
                       " stopped where a step reached past a brick's ghosts (", s.ghost,
                       " voxels): give a smaller --max-step-time"));
    if (c.stats.empty()) return;
    nlohmann::json j = {
        {"lines", lines.lines.size()},
        {"vertices", lines.vertexCount()},
        {"seeds", s.seeds},
        {"dropped_seeds", s.dropped},
        {"steps", s.steps},
        {"handoffs", s.handoffs},
        {"handoffs_per_line", lines.lines.empty() ? 0.0 : double(s.handoffs) / lines.lines.size()},
        {"rounds", s.rounds},
        {"ranks", s.ranks},
        {"ghost_voxels", s.ghost},
        {"read_s", s.readSeconds},
        {"trace_s", s.traceSeconds},
        {"integrate_s_all_ranks", s.integrateSeconds},
        {"idle_share", s.idleShare()},
        {"steps_per_s_per_rank", perCore}};
    std::ofstream out(c.stats);
    out << j.dump(2) << "\n";
    if (!out) throw Error(fmt(c.stats, ": write failed"));
}

}  // namespace

int runStreamlines(int argc, char** argv) {
    session::MpiRuntime mpi(argc, argv);
    const comp::Communicator& world = mpi.world();
    setLogRank(world.rank(), world.rank() == kHost);
    // Every rank parses the same words; the host alone says what was wrong.
    StreamlineCommand command;
    std::string failure;
    try {
        command = parse(argc, argv);
    } catch (const Error& e) {
        failure = e.what();
    }
    if (!comp::agreeOnSuccess(world, kHost, failure)) return 1;
    if (command.exit) return 0;
    Polylines lines;
    session::StreamlineStats stats;
    if (!session::traceStreamlines(world, kHost, command.job, &lines, &stats)) return 1;
    failure.clear();
    if (world.rank() == kHost) {
        try {
            writePolyData(command.out, lines);
            report(command, lines, stats);
        } catch (const Error& e) {
            failure = e.what();
        }
    }
    return comp::agreeOnSuccess(world, kHost, failure) ? 0 : 1;
}

}  // namespace kdswap::host
