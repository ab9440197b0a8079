// `sinterdem run case.toml`: builds the case, runs it for its duration, and
// writes into the output folder: case.resolved.toml (the case as run, which
// reproduces it), stats.csv (bed statistics over time), particles_*.vtp and
// particles.pvd (ParaView), and a summary on stdout.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "analysis/bed_statistics.hpp"
#include "app/commands.hpp"
#include "app/progress.hpp"
#include "case/case.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/vtk_writer.hpp"

namespace sinterdem {
namespace {

namespace fs = std::filesystem;

void prepare_folder(const std::string& folder, bool force) {
    std::error_code ec;
    if (fs::exists(folder, ec) && !fs::is_empty(folder, ec) && !force)
        throw InputError(
            folder +
            ": the output folder is not empty; use --force to overwrite it, or --out elsewhere");
    fs::create_directories(folder, ec);
    if (ec) throw InputError(folder + ": cannot create the output folder (" + ec.message() + ")");
    const std::string probe = folder + "/.write_test";
    std::ofstream test(probe);
    if (!test) throw InputError(folder + ": the output folder is not writable");
    test.close();
    fs::remove(probe, ec);
}

std::string stats_header() {
    return "time_s,particles,inserted,kinetic_energy_J,max_speed_m_s,bed_height_m,coordination,"
           "wall_contacts,wall_clock_s\n";
}

std::string stats_row(const World& w, std::size_t inserted, double wall_clock) {
    const BedStatistics s = bed_statistics(w);
    char line[256];
    std::snprintf(line, sizeof line, "%.6g,%zu,%zu,%.6g,%.6g,%.6g,%.4f,%zu,%.3f\n", w.time,
                  s.particles, inserted, s.kinetic_energy, s.max_speed, s.bed_height,
                  s.coordination, s.wall_contacts, wall_clock);
    return line;
}

}  // namespace

int run_command(const RunOptions& o) {
    Case c = load_case(o.case_file, o.overrides);
    if (!o.out.empty()) c.output.folder = o.out;
    auto sim = build_simulation(c);
    World& w = sim->world;
    prepare_folder(c.output.folder, o.force);
    const std::string& dir = c.output.folder;
    write_file_atomically(dir + "/case.resolved.toml",
                          "# " + c.file + " as run (with every --set applied)\n" + c.resolved);

    const double duration = c.run.duration;
    const auto total_steps = static_cast<std::uint64_t>(std::llround(duration / w.dt));
    const double stats_every = c.output.stats_every > 0 ? c.output.stats_every : duration / 100;
    const auto stats_steps = std::max<std::uint64_t>(1, std::llround(stats_every / w.dt));
    const auto vtk_steps = c.output.vtk_every > 0
                               ? std::max<std::uint64_t>(1, std::llround(c.output.vtk_every / w.dt))
                               : total_steps;
    std::printf("sinterdem run %s\n  dt = %.4g s (%s), %llu steps, %d thread(s), skin %.3g m\n",
                c.file.c_str(), w.dt, c.run.dt ? "given" : "auto",
                static_cast<unsigned long long>(total_steps), w.threads, w.skin);
    for (const auto& line : sim->mesh_reports) std::printf("  %s\n", line.c_str());

    VtkSeries vtk(dir, "particles");
    std::string stats = stats_header();
    auto inserted = [&] {
        std::size_t n = 0;
        for (const auto& ins : sim->insertions) n += ins->inserted();
        return n;
    };
    Progress progress(duration, o.quiet);
    const auto t0 = std::chrono::steady_clock::now();
    auto clock = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    std::uint64_t particle_steps = 0;
    for (std::uint64_t s = 1; s <= total_steps; ++s) {
        w.step();
        particle_steps += w.particles.size();
        if (s % stats_steps == 0 || s == total_steps) {
            stats += stats_row(w, inserted(), clock());
            write_file_atomically(dir + "/stats.csv", stats);
        }
        if (s % vtk_steps == 0 || s == total_steps) vtk.write(w.particles, w.time);
        progress.update(w.time, w.particles.size(), s);
    }
    progress.done();
    const double seconds = clock();
    const BedStatistics end = bed_statistics(w);
    std::printf("  simulated %.4g s in %.2f s wall clock: %.3g particle-steps/s\n", w.time, seconds,
                static_cast<double>(particle_steps) / seconds);
    std::printf(
        "  %zu particles inserted, bed height %.4f m, coordination %.2f, kinetic energy %.3g J\n",
        inserted(), end.bed_height, end.coordination, end.kinetic_energy);
    std::printf("  %llu neighbour rebuilds (one per %.0f steps)\n",
                static_cast<unsigned long long>(w.rebuilds()),
                static_cast<double>(total_steps) /
                    static_cast<double>(std::max<std::uint64_t>(1, w.rebuilds())));
    std::printf("  stages (s):");
    for (int k = 0; k < stage_count; ++k)
        std::printf(" %s %.2f", stage_name(static_cast<Stage>(k)),
                    w.stage_seconds()[static_cast<std::size_t>(k)]);
    std::printf(
        "\n  wrote %s/{case.resolved.toml, stats.csv, particles.pvd, %zu particles_*.vtp}\n",
        dir.c_str(), vtk.frames());
    return 0;
}

}  // namespace sinterdem
