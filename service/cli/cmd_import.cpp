// `rockdem import CATALOGUE.csv --tc T [--db PATH] [--time-unit U]`: stores an external event
// catalogue (a laboratory acoustic-emission catalogue, say) as a run of kind 'imported', then
// builds and caches its bursts for tc. The CSV has a header naming the columns t, x, y, z and
// energy (any order, nothing else); every following non-empty line is one event.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "projection/run_projection.hpp"
#include "cli_store.hpp"
#include "command.hpp"

namespace rockdem::cli {
namespace {

std::string trim(const std::string& s) {
    auto a = s.find_first_not_of(" \t\r");
    if (a == std::string::npos) return {};
    auto b = s.find_last_not_of(" \t\r");
    return s.substr(a, b - a + 1);
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (true) {
        auto comma = line.find(',', start);
        out.push_back(trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
        if (comma == std::string::npos) return out;
        start = comma + 1;
    }
}

/// The catalogue's rows; UsageError naming file, line and column for anything malformed.
std::vector<store::ImportedEvent> read_catalogue(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw UsageError("cannot open catalogue '" + path + "'");
    const char* names[] = {"t", "x", "y", "z", "energy"};
    std::string line;
    int64_t line_no = 0;
    std::vector<int> column_of(5, -1);  // field k of ImportedEvent ← CSV column
    std::size_t columns = 0;
    while (std::getline(in, line)) {
        ++line_no;
        if (trim(line).empty()) continue;
        auto header = split(line);
        columns = header.size();
        for (std::size_t c = 0; c < header.size(); ++c) {
            int field = -1;
            for (int k = 0; k < 5; ++k)
                if (header[c] == names[k]) field = k;
            if (field < 0)
                throw UsageError(path + ":" + std::to_string(line_no) + ": unknown column '" + header[c] +
                                 "' (expected t,x,y,z,energy)");
            if (column_of[field] >= 0)
                throw UsageError(path + ":" + std::to_string(line_no) + ": column '" + header[c] + "' appears twice");
            column_of[field] = static_cast<int>(c);
        }
        for (int k = 0; k < 5; ++k)
            if (column_of[k] < 0)
                throw UsageError(path + ":" + std::to_string(line_no) + ": missing column '" + names[k] +
                                 "' (expected t,x,y,z,energy)");
        break;
    }
    if (columns == 0) throw UsageError(path + ": empty catalogue (expected a header t,x,y,z,energy)");

    std::vector<store::ImportedEvent> rows;
    while (std::getline(in, line)) {
        ++line_no;
        if (trim(line).empty()) continue;
        auto cells = split(line);
        if (cells.size() != columns)
            throw UsageError(path + ":" + std::to_string(line_no) + ": " + std::to_string(cells.size()) +
                             " columns, the header has " + std::to_string(columns));
        double v[5];
        for (int k = 0; k < 5; ++k) {
            const std::string& text = cells[column_of[k]];
            errno = 0;
            char* end = nullptr;
            v[k] = std::strtod(text.c_str(), &end);
            if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v[k]))
                throw UsageError(path + ":" + std::to_string(line_no) + ": column '" + names[k] + "': '" + text +
                                 "' is not a finite number");
        }
        if (v[4] < 0)
            throw UsageError(path + ":" + std::to_string(line_no) + ": column 'energy': " + cells[column_of[4]] +
                             " is negative");
        rows.push_back({v[0], v[1], v[2], v[3], v[4]});
    }
    if (rows.empty()) throw UsageError(path + ": no events after the header");
    return rows;
}

int run_import(const Args& args) {
    if (args.positionals().size() != 1) throw UsageError("expected one CATALOGUE.csv");
    const std::string path = args.positionals()[0];
    const auto tc = optional_tc(args);
    if (!tc) throw UsageError("--tc T is required (the catalogue's correlation time, in its time unit)");
    auto rows = read_catalogue(path);

    auto store = store::Store::open(db_path(args));
    store::NewRun run;
    run.kind = store::RunKind::imported;
    run.tc = *tc;
    run.source = std::filesystem::path(path).filename().string();
    run.time_unit = args.get_or("time-unit", "catalogue");
    nlohmann::json config{{"source", run.source}, {"analysis", {{"tc", *tc}}}, {"time_unit", run.time_unit}};
    run.config_json = config.dump();
    const int64_t id = store.create_imported_run(run, rows);
    // Cache the bursts for the run's own tc, so the run's summary can count them at once.
    auto bursts = projection::run_bursts(store, id, *tc);
    std::cerr << "imported " << rows.size() << " events as run " << id << " (" << bursts.bursts.size()
              << " bursts for tc = " << *tc << ")\n";
    std::cout << id << "\n";
    return kOk;
}

ROCKDEM_COMMAND({"import",
                 "store an external event catalogue (CSV t,x,y,z,energy) as a run",
                 "usage: rockdem import CATALOGUE.csv --tc T [--db PATH] [--time-unit U]\n\n"
                 "Reads a CSV whose header names the columns t, x, y, z, energy (any order) and stores\n"
                 "its rows as a run of kind 'imported' with correlation time tc (in the catalogue's time\n"
                 "unit), sorted by t. Energies must be ≥ 0. Prints the new run id; its bursts for tc are\n"
                 "built and cached at once. Imported runs have no curve, so no pre/post split.",
                 {{"tc", true, "correlation time, in the catalogue's time unit (required)"},
                  {"db", true, "store file (default rockdem.sqlite; created when absent)"},
                  {"time-unit", true, "name of the catalogue's time unit, stored with the run (default 'catalogue')"}},
                 1,
                 run_import});

}  // namespace
}  // namespace rockdem::cli
