// `rockdem collect SOURCE.sqlite --run ID[,ID...] [--db PATH]`: copies finished runs (events,
// curve, sample, run row) from another store into this one, so that runs made apart — on
// several machines, or by separate processes — can be pooled or scaled together.
#include <filesystem>
#include <iostream>

#include "cli_store.hpp"
#include "command.hpp"
#include "store/store.hpp"

namespace rockdem::cli {
namespace {

int run_collect(const Args& args) {
    if (args.positionals().size() != 1) throw UsageError("expects one SOURCE.sqlite (see rockdem collect --help)");
    const std::filesystem::path source = args.positionals()[0];
    if (!std::filesystem::is_regular_file(source)) throw UsageError("no store at '" + source.string() + "'");
    const auto ids = required_run_ids(args);
    const std::filesystem::path db = db_path(args);
    if (std::filesystem::weakly_canonical(source) == std::filesystem::weakly_canonical(db))
        throw UsageError("SOURCE and --db are the same store '" + db.string() + "'");
    // Every run is checked before anything is copied, so a wrong id changes nothing.
    try {
        const auto src = store::Store::open_readonly(source);
        for (const int64_t id : ids) {
            const auto run = src.get_run(id);
            if (!run) throw UsageError("--run: no run " + std::to_string(id) + " in " + source.string());
            if (run->status != store::RunStatus::succeeded)
                throw UsageError("--run: run " + std::to_string(id) + " of " + source.string() + " is '" +
                                 store::name(run->status) + "'; only succeeded runs are collected");
        }
    } catch (const store::StoreError& e) {
        throw UsageError(std::string("SOURCE: ") + e.what());
    }
    auto store = store::Store::open(db);
    for (const int64_t id : ids) {
        const auto c = store.collect_run(source, id);
        std::cout << c.run_id << "\n";
        std::cerr << "run " << id << " of " << source.string() << " -> run " << c.run_id
                  << (c.already ? " (collected before; content checked)" : "") << ": " << c.events << " events, "
                  << c.curve_points << " curve points, sample "
                  << (c.sample_id ? std::to_string(*c.sample_id) : std::string("none"))
                  << (c.sample_reused ? " (already here)" : "") << "\n";
    }
    return kOk;
}

ROCKDEM_COMMAND({"collect",
                 "copy finished runs from another store into this one",
                 "usage: rockdem collect SOURCE.sqlite --run ID[,ID...] [--db PATH]\n\n"
                 "Copies each succeeded run ID of SOURCE.sqlite — its row, break events, curve and\n"
                 "sample — into the store --db (created if missing), and prints the runs'\n"
                 "new ids, one per line, in the order given. The copy is read back and must hash to\n"
                 "the source's content, else nothing is kept; a run collected before is only checked\n"
                 "again. Use it to pool or scale runs made in separate stores\n"
                 "(rockdem stats --run ... --scaling).",
                 {{"run", true, "run id, or a comma-separated list of run ids, in SOURCE"},
                  {"db", true, "the store to copy into (default rockdem.sqlite)"}},
                 1,
                 run_collect});

}  // namespace
}  // namespace rockdem::cli
