// `rockdem export --run ID [--db PATH] --vtk DIR [--frames K]`: a stored run as ParaView files
// (docs/model.md §14), read through a read-only connection.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <unistd.h>

#include "cli_store.hpp"
#include "command.hpp"
#include "export/run_export.hpp"

namespace rockdem::cli {
namespace {

namespace fs = std::filesystem;

// --vtk DIR: created when missing; must end up a directory we can create files in.
fs::path writable_vtk_dir(const Args& args) {
    auto v = args.get("vtk");
    if (!v || v->empty()) throw UsageError("--vtk DIR is required (the folder the ParaView files go to)");
    const fs::path dir = *v;
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw UsageError("--vtk: '" + *v + "' is not a directory");
    fs::create_directories(dir, ec);
    if (ec) throw UsageError("--vtk: cannot create '" + *v + "': " + ec.message());
    const fs::path probe = dir / (".rockdem-export-probe-" + std::to_string(getpid()));
    {
        std::ofstream f(probe);
        if (!f) throw UsageError("--vtk: '" + *v + "' is not writable");
    }
    fs::remove(probe, ec);
    return dir;
}

int run_export(const Args& args) {
    const int64_t run_id = required_run_id(args);
    const int frames = static_cast<int>(args.get_int("frames", 50, 1, exporter::kMaxFrames));
    if (!args.has("vtk")) throw UsageError("--vtk DIR is required (the folder the ParaView files go to)");
    const std::string db = db_path(args);
    if (!fs::exists(db)) throw UsageError("--db: no store at '" + db + "'");
    auto store = store::Store::open_readonly(db);
    // Checked before DIR is created, so a mistyped id leaves nothing behind.
    if (!store.get_run(run_id)) throw UsageError("--run: no run with id " + std::to_string(run_id) + " in " + db);
    const fs::path dir = writable_vtk_dir(args);
    exporter::ExportSummary s;
    try {
        s = exporter::export_run_vtk(store, run_id, dir, {.frames = frames});
    } catch (const exporter::ExportInputError& e) {
        throw UsageError(std::string("--run ") + std::to_string(run_id) + ": " + e.what());
    }
    std::cout << s.files[0].string() << "\t" << s.particles << " particles" << (s.clamped_known ? "" : " (clamped layers not derivable)") << "\n"
              << s.files[1].string() << "\t" << s.beams << " beams, " << s.broken_beams << " broken\n"
              << (dir / "breaks_0000.vtu").string() << " .. " << s.files[s.files.size() - 2].string() << "\t" << frames
              << " frames up to strain " << s.strain_end << ", " << s.events << " break events\n"
              << s.files.back().string() << "\ttimestep = strain\n";
    return kOk;
}

ROCKDEM_COMMAND({"export",
                 "a stored run as ParaView files (sample, beams, break frames)",
                 "usage: rockdem export --run ID [--db PATH] --vtk DIR [--frames K]\n\n"
                 "Writes run ID as VTK XML files (ASCII) that ParaView opens directly, into DIR (created\n"
                 "if missing; files of the same names are replaced):\n"
                 "  sample.vtu        particles as points: radius, id, clamped (when derivable from the\n"
                 "                    run's loading.clamp_thickness), beams (at the start), broken (by the end)\n"
                 "  beams.vtu         beams as lines between particle centres: id, rest_length, radius,\n"
                 "                    broken_step and broken_strain (-1 when never broken)\n"
                 "  breaks_NNNN.vtu   frame k = the break events with strain <= eps_end*(k+1)/K, as points at\n"
                 "                    their midpoints: step, strain, energy, dominant (0 stretch, 1 bend,\n"
                 "                    2 not recorded), clamped (1/0, -1 not recorded), burst (index at the\n"
                 "                    run's tc, -1 none), seq, beam\n"
                 "  breaks.pvd        the frames with timestep = strain, for ParaView's time slider\n"
                 "eps_end is the largest strain of the run (curve or events). The store is opened read-only.\n"
                 "Prints one line per file written.",
                 {{"run", true, "run id (a simulated run with its sample)"},
                  {"db", true, "store file (default rockdem.sqlite)"},
                  {"vtk", true, "output directory (required)"},
                  {"frames", true, "K break frames at evenly spaced strains (default 50, 1..10000)"}},
                 0,
                 run_export});

}  // namespace
}  // namespace rockdem::cli
