#pragma once
// Shared pieces of the store tests: a temporary directory on a real file system, a raw sqlite3
// connection (what a user with the `sqlite3` shell sees), and deterministic synthetic events
// whose every field is a known function of their sequence number.
#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "rockdem/events.hpp"
#include "rockdem/sample.hpp"
#include "store/store.hpp"

namespace rockdem::store::test {

class TempDir {
public:
    TempDir() {
        std::string tmpl = (std::filesystem::temp_directory_path() / "rockdem-store-XXXXXX").string();
        if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
        path_ = tmpl;
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::permissions(path_, std::filesystem::perms::owner_all, ec);
        std::filesystem::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

private:
    std::filesystem::path path_;
};

/// A plain connection, as `sqlite3 FILE` would open it.
class RawDb {
public:
    explicit RawDb(const std::filesystem::path& path, bool read_only = false) {
        int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
        if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK)
            throw std::runtime_error("raw open failed: " + std::string(sqlite3_errmsg(db_)));
        sqlite3_busy_timeout(db_, 5000);
    }
    ~RawDb() { sqlite3_close(db_); }
    RawDb(const RawDb&) = delete;
    RawDb& operator=(const RawDb&) = delete;

    /// Executes `sql`; returns SQLite's error message, empty on success.
    std::string exec(const std::string& sql) {
        char* err = nullptr;
        int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
        std::string msg = rc == SQLITE_OK ? "" : (err ? err : sqlite3_errstr(rc));
        sqlite3_free(err);
        return msg;
    }
    /// The first row of `sql` as integers (NULL as -1).
    std::vector<int64_t> ints(const std::string& sql) {
        sqlite3_stmt* s = nullptr;
        if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) != SQLITE_OK)
            throw std::runtime_error("prepare failed: " + std::string(sqlite3_errmsg(db_)) + " in " + sql);
        std::vector<int64_t> out;
        int rc = sqlite3_step(s);
        if (rc == SQLITE_ROW)
            for (int c = 0; c < sqlite3_column_count(s); ++c)
                out.push_back(sqlite3_column_type(s, c) == SQLITE_NULL ? -1 : sqlite3_column_int64(s, c));
        std::string msg = sqlite3_errmsg(db_);
        sqlite3_finalize(s);
        if (rc != SQLITE_ROW && rc != SQLITE_DONE) throw std::runtime_error("step failed: " + msg + " in " + sql);
        return out;
    }
    int64_t one(const std::string& sql) { return ints(sql).at(0); }
    std::string text(const std::string& sql) {
        sqlite3_stmt* s = nullptr;
        if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) != SQLITE_OK)
            throw std::runtime_error("prepare failed: " + std::string(sqlite3_errmsg(db_)));
        std::string out;
        if (sqlite3_step(s) == SQLITE_ROW && sqlite3_column_text(s, 0))
            out = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
        sqlite3_finalize(s);
        return out;
    }

private:
    sqlite3* db_ = nullptr;
};

inline std::string file_bytes(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Event number k (1-based) of a synthetic run: every field derives from k, so a stored event
/// can be checked against what was sent without keeping a copy. Step = k / 3 (several breaks
/// share a step, as in a burst).
inline BreakEvent synthetic_event(int64_t k) {
    BreakEvent e;
    e.step = k / 3;
    e.beam_id = static_cast<int32_t>(k % 100000);
    e.i = static_cast<int32_t>(k % 7919);
    e.j = e.i + 1 + static_cast<int32_t>(k % 13);
    e.midpoint = {0.5 * static_cast<double>(k), -1.0 * static_cast<double>(k), 0.25 + static_cast<double>(k)};
    // Dyadic values: products and sums are exact, so the result does not depend on whether
    // the compiler contracted them into FMAs at this inlining site (-march=native does).
    e.energy_axial = 0x1p-20 * static_cast<double>(k);
    e.energy_bend = 0x1p-19 * static_cast<double>(k);
    e.energy_torsion = 0x1p-18;
    e.energy = e.energy_axial + e.energy_bend + e.energy_torsion;
    e.axial_strain = (k % 2 ? 1.0 : -1.0) * 1e-3;
    e.theta_i = 0.01;
    e.theta_j = 0.02;
    e.psi = 0.003;
    e.stretch_term = 0.5;
    e.bend_term = 0.75;
    e.mode = k % 2 ? BreakMode::stretch : BreakMode::bend;
    e.clamped = k % 5 == 0;
    e.strain = 0x1p-22 * static_cast<double>(e.step);
    return e;
}

/// A small valid sample: `n` particles on a line, bonds between neighbours.
inline Sample tiny_sample(int n) {
    Sample s;
    for (int k = 0; k < n; ++k) {
        s.position.push_back({1.0 + k * 2.0, 0.5 * k, 3.0 - 0.1 * k});
        s.radius.push_back(1.0 + 0.01 * k);
    }
    for (int k = 0; k + 1 < n; ++k) s.bonds.push_back({k, k + 1, 2.0 + 1e-3 * k, 0.9});
    s.diameter = 12.5;
    s.height = 28.75;
    auto& f = s.figures;
    f.particles = n;
    f.beams = n - 1;
    f.porosity = 0.3125;
    f.mean_contacts = 2.0 * (n - 1) / n;
    f.contact_histogram = {0, 2, n - 2};
    f.radius_bin_edges = {1.0, 2.0, 4.0};
    f.radius_density = {0.75, 0.25};
    f.radius_target = {0.7, 0.3};
    f.final_height = 27.5;
    f.deposition_steps = 1234;
    f.wall_seconds = 0.5;
    f.method = "geometric";
    return s;
}

/// A store with one sample and one 'running' simulated run; returns the run id.
inline int64_t begin_simulated_run(Store& store, const std::string& key = "seed=1;sample={}") {
    auto sample_id = store.save_sample(key, 1, R"({"particles":5})", tiny_sample(5));
    NewRun run;
    run.sample_id = sample_id;
    run.config_json = R"({"seed":1})";
    run.tc = 25;
    run.threads = 1;
    run.dt = 0.1;
    return store.begin_run(run);
}

}  // namespace rockdem::store::test
