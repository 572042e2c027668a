// Copying a run from another rockdem store into this one (`rockdem ensemble collect`): the
// sample, the run row, its break events and curve points under new ids, verified by counts and
// a content hash, recorded in collected_runs so that collecting again copies nothing.
//
// Columns are copied by name, the intersection of both stores' tables (both are migrated to
// this build's version, so that is every column), which keeps the copy right when a later
// migration adds one. The hash covers every copied column of the run, its events and curve but the ids that change,
// and the sample by its key and its particles and beams.
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <set>

#include "store/store_impl.hpp"

namespace rockdem::store {

namespace {

std::vector<std::string> table_columns(Db& db, const std::string& table) {
    Stmt s(db, ("SELECT name FROM pragma_table_info('" + table + "') ORDER BY cid").c_str());
    std::vector<std::string> out;
    while (s.step()) out.push_back(s.text(0));
    return out;
}

/// The columns of `table` both stores have, without `drop`.
std::vector<std::string> shared_columns(Db& a, Db& b, const std::string& table, const std::set<std::string>& drop) {
    auto theirs = table_columns(b, table);
    std::set<std::string> in_b(theirs.begin(), theirs.end());
    std::vector<std::string> out;
    for (const auto& c : table_columns(a, table))
        if (in_b.count(c) && !drop.count(c)) out.push_back(c);
    return out;
}

std::string joined(const std::vector<std::string>& cols, const std::string& prefix = "") {
    std::string out;
    for (std::size_t k = 0; k < cols.size(); ++k) out += (k ? ", " : "") + prefix + cols[k];
    return out;
}

/// FNV-1a, 64 bit, over typed values: the same rows in the same order give the same hash in
/// any store, whatever the ids.
struct ContentHash {
    uint64_t h = 1469598103934665603ull;
    void bytes(const void* p, std::size_t n) {
        const auto* c = static_cast<const unsigned char*>(p);
        for (std::size_t k = 0; k < n; ++k) h = (h ^ c[k]) * 1099511628211ull;
    }
    void value(sqlite3_stmt* s, int c) {
        const int type = sqlite3_column_type(s, c);
        const unsigned char tag = static_cast<unsigned char>(type);
        bytes(&tag, 1);
        if (type == SQLITE_INTEGER) {
            int64_t v = sqlite3_column_int64(s, c);
            bytes(&v, sizeof v);
        } else if (type == SQLITE_FLOAT) {
            double v = sqlite3_column_double(s, c);
            bytes(&v, sizeof v);
        } else if (type == SQLITE_TEXT || type == SQLITE_BLOB) {
            const void* p = type == SQLITE_TEXT ? static_cast<const void*>(sqlite3_column_text(s, c)) : sqlite3_column_blob(s, c);
            const int64_t n = sqlite3_column_bytes(s, c);
            bytes(&n, sizeof n);
            bytes(p, static_cast<std::size_t>(n));
        }
    }
    void label(const std::string& text) { bytes(text.data(), text.size() + 1); }
    std::string hex() const {
        char buf[17];
        std::snprintf(buf, sizeof buf, "%016" PRIx64, h);
        return buf;
    }
};

/// Rows of `table` WHERE `key` = id, ordered by `order`, hashed over `cols`; returns the row count.
int64_t hash_rows(Db& db, ContentHash& hash, const std::string& table, const std::vector<std::string>& cols,
                  const std::string& key, int64_t id, const std::string& order) {
    hash.label(table);
    Stmt s(db, ("SELECT " + joined(cols) + " FROM " + table + " WHERE " + key + " = ?1 ORDER BY " + order).c_str());
    s.bind(1, id);
    int64_t rows = 0;
    while (s.step()) {
        for (int c = 0; c < static_cast<int>(cols.size()); ++c) hash.value(s.raw(), c);
        ++rows;
    }
    return rows;
}

/// Copies the rows of `table` WHERE `key` = from_id in `src` to `dst` with `key` = to_id.
int64_t copy_rows(Db& src, Db& dst, const std::string& table, const std::vector<std::string>& cols,
                  const std::string& key, int64_t from_id, int64_t to_id) {
    Stmt read(src, ("SELECT " + joined(cols) + " FROM " + table + " WHERE " + key + " = ?1").c_str());
    read.bind(1, from_id);
    std::string marks;
    for (std::size_t k = 0; k < cols.size(); ++k) marks += ", ?" + std::to_string(k + 2);
    Stmt write(dst, ("INSERT INTO " + table + " (" + key + ", " + joined(cols) + ") VALUES (?1" + marks + ")").c_str());
    int64_t rows = 0;
    while (read.step()) {
        write.bind(1, to_id);
        for (int c = 0; c < static_cast<int>(cols.size()); ++c)
            sqlite3_bind_value(write.raw(), c + 2, sqlite3_column_value(read.raw(), c));
        write.run();
        ++rows;
    }
    return rows;
}

/// Ids that differ between stores, kept out of the copy and the hash.
const std::set<std::string> kRunIds = {"id", "sample_id"};
const std::set<std::string> kChildIds = {"run_id"};
const std::set<std::string> kSampleIds = {"id"};
const std::set<std::string> kSampleChildIds = {"sample_id"};

struct RunParts {
    std::vector<std::string> run, events, curve, sample, particles, beams;
};

RunParts parts_of(Db& a, Db& b) {
    RunParts p;
    p.run = shared_columns(a, b, "runs", kRunIds);
    p.events = shared_columns(a, b, "break_events", kChildIds);
    p.curve = shared_columns(a, b, "curve_points", kChildIds);
    p.sample = shared_columns(a, b, "samples", kSampleIds);
    p.particles = shared_columns(a, b, "particles", kSampleChildIds);
    p.beams = shared_columns(a, b, "beams", kSampleChildIds);
    return p;
}

std::string sample_hash(Db& db, const RunParts& p, int64_t sample_id) {
    ContentHash h;
    hash_rows(db, h, "particles", p.particles, "sample_id", sample_id, "id");
    hash_rows(db, h, "beams", p.beams, "sample_id", sample_id, "id");
    return h.hex();
}

struct RunHash {
    std::string hex;
    int64_t events = 0, curve_points = 0;
};

RunHash run_hash(Db& db, const RunParts& p, int64_t run_id) {
    ContentHash h;
    RunHash out;
    hash_rows(db, h, "runs", p.run, "id", run_id, "id");
    out.events = hash_rows(db, h, "break_events", p.events, "run_id", run_id, "seq");
    out.curve_points = hash_rows(db, h, "curve_points", p.curve, "run_id", run_id, "step");
    Stmt s(db, "SELECT sample_id FROM runs WHERE id = ?1");
    s.bind(1, run_id);
    if (s.step() && !s.is_null(0)) {
        const int64_t sample_id = s.int64(0);
        // The sample by its key and content; its row's timings and dates are the preparing store's.
        hash_rows(db, h, "samples", {"key", "seed", "particles", "beams"}, "id", sample_id, "id");
        h.label(sample_hash(db, p, sample_id));
    }
    out.hex = h.hex();
    return out;
}

/// A read transaction on the source, so every part is read from one committed state.
class ReadTx {
public:
    explicit ReadTx(Db& db) : db_(db) { db_.exec("BEGIN", "starting a read of the source store"); }
    ~ReadTx() { sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr); }
    ReadTx(const ReadTx&) = delete;
    ReadTx& operator=(const ReadTx&) = delete;

private:
    Db& db_;
};

}  // namespace

std::string Store::run_content_hash(int64_t run_id) const {
    std::lock_guard lock(impl_->mutex);
    Db& db = *impl_->db;
    auto p = parts_of(db, db);
    return run_hash(db, p, run_id).hex;
}

CollectedRun Store::collect_run(const std::filesystem::path& source_path, int64_t source_run_id,
                                std::optional<std::pair<int64_t, int64_t>> member) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("collect_run");
    const std::string source = std::filesystem::weakly_canonical(source_path).string();
    if (std::filesystem::weakly_canonical(impl_->path) == source)
        throw StoreError(impl_->path, "collect: the source is this store itself");
    Store src = Store::open_readonly(source_path);
    Db& sdb = *src.impl_->db;
    Db& db = *impl_->db;
    const RunParts parts = parts_of(db, sdb);
    ReadTx read(sdb);
    Tx tx(db);

    CollectedRun out;
    out.source_run_id = source_run_id;
    {
        Stmt s(sdb, "SELECT status, kind FROM runs WHERE id = ?1");
        s.bind(1, source_run_id);
        if (!s.step())
            throw StoreError(source_path, "collect: no run " + std::to_string(source_run_id) + " in this store");
        if (s.text(0) != name(RunStatus::succeeded))
            throw StoreError(source_path, "collect: run " + std::to_string(source_run_id) + " is '" + s.text(0) +
                                              "', only succeeded runs are collected");
    }
    const RunHash from = run_hash(sdb, parts, source_run_id);
    out.events = from.events;
    out.curve_points = from.curve_points;
    out.content_hash = from.hex;

    auto set_member = [&](int64_t run_id) {
        if (!member) return;
        Stmt u(db, "UPDATE ensemble_members SET run_id = ?3 WHERE ensemble_id = ?1 AND idx = ?2");
        u.bind(1, member->first).bind(2, member->second).bind(3, run_id).run();
        if (sqlite3_changes(db.handle()) == 0)
            throw StoreError(impl_->path, "collect: no member " + std::to_string(member->second) + " in ensemble " +
                                              std::to_string(member->first));
    };

    {
        Stmt s(db, "SELECT run_id, sample_id, content_hash FROM collected_runs WHERE source = ?1 AND source_run_id = ?2");
        s.bind(1, source).bind(2, source_run_id);
        if (s.step()) {
            out.already = true;
            out.run_id = s.int64(0);
            out.sample_id = s.opt_int64(1);
            const std::string recorded = s.text(2);
            const RunHash here = run_hash(db, parts, out.run_id);
            if (recorded != from.hex)
                throw StoreError(impl_->path, "collect: run " + std::to_string(source_run_id) + " of " + source +
                                                  " changed since it was collected as run " + std::to_string(out.run_id) +
                                                  " (its content hash is now " + from.hex + ", " +
                                                  std::to_string(from.events) + " events; recorded at the collect " +
                                                  recorded + "); nothing was changed");
            if (here.hex != recorded || here.events != from.events || here.curve_points != from.curve_points)
                throw StoreError(impl_->path, "collect: the copy of run " + std::to_string(source_run_id) + " of " + source +
                                                  " (run " + std::to_string(out.run_id) +
                                                  " of this store) no longer matches its source (" +
                                                  std::to_string(here.events) + " events, " +
                                                  std::to_string(here.curve_points) + " curve points, hash " + here.hex +
                                                  "; the source: " + std::to_string(from.events) + ", " +
                                                  std::to_string(from.curve_points) + ", " + from.hex +
                                                  "); nothing was changed");
            set_member(out.run_id);
            tx.commit();
            return out;
        }
    }

    // The sample: reused when this store holds the same key with the same content.
    std::optional<int64_t> source_sample;
    {
        Stmt s(sdb, "SELECT sample_id FROM runs WHERE id = ?1");
        s.bind(1, source_run_id);
        s.step();
        source_sample = s.opt_int64(0);
    }
    if (source_sample) {
        Stmt k(sdb, "SELECT key FROM samples WHERE id = ?1");
        k.bind(1, *source_sample);
        if (!k.step()) throw StoreError(source_path, "collect: the run's sample is missing");
        const std::string key = k.text(0);
        Stmt mine(db, "SELECT id FROM samples WHERE key = ?1");
        mine.bind(1, key);
        if (mine.step()) {
            const int64_t existing = mine.int64(0);
            if (sample_hash(db, parts, existing) != sample_hash(sdb, parts, *source_sample))
                throw StoreError(impl_->path, "collect: sample " + std::to_string(existing) +
                                                  " has the key of the source's sample but other particles or beams");
            out.sample_id = existing;
            out.sample_reused = true;
        } else {
            Stmt read(sdb, ("SELECT " + joined(parts.sample) + " FROM samples WHERE id = ?1").c_str());
            read.bind(1, *source_sample);
            read.step();
            std::string marks;
            for (std::size_t c = 0; c < parts.sample.size(); ++c) marks += (c ? ", ?" : "?") + std::to_string(c + 1);
            Stmt write(db, ("INSERT INTO samples (" + joined(parts.sample) + ") VALUES (" + marks + ")").c_str());
            for (int c = 0; c < static_cast<int>(parts.sample.size()); ++c)
                sqlite3_bind_value(write.raw(), c + 1, sqlite3_column_value(read.raw(), c));
            write.run();
            out.sample_id = sqlite3_last_insert_rowid(db.handle());
            copy_rows(sdb, db, "particles", parts.particles, "sample_id", *source_sample, *out.sample_id);
            copy_rows(sdb, db, "beams", parts.beams, "sample_id", *source_sample, *out.sample_id);
        }
    }

    {
        Stmt read(sdb, ("SELECT " + joined(parts.run) + " FROM runs WHERE id = ?1").c_str());
        read.bind(1, source_run_id);
        read.step();
        std::string marks;
        for (std::size_t c = 0; c < parts.run.size(); ++c) marks += ", ?" + std::to_string(c + 2);
        Stmt write(db, ("INSERT INTO runs (sample_id, " + joined(parts.run) + ") VALUES (?1" + marks + ")").c_str());
        write.bind(1, out.sample_id);
        for (int c = 0; c < static_cast<int>(parts.run.size()); ++c)
            sqlite3_bind_value(write.raw(), c + 2, sqlite3_column_value(read.raw(), c));
        write.run();
        out.run_id = sqlite3_last_insert_rowid(db.handle());
    }
    const int64_t events = copy_rows(sdb, db, "break_events", parts.events, "run_id", source_run_id, out.run_id);
    const int64_t curve = copy_rows(sdb, db, "curve_points", parts.curve, "run_id", source_run_id, out.run_id);

    const RunHash copied = run_hash(db, parts, out.run_id);
    if (events != from.events || curve != from.curve_points || copied.events != from.events ||
        copied.curve_points != from.curve_points || copied.hex != from.hex)
        throw StoreError(impl_->path, "collect: the copy of run " + std::to_string(source_run_id) + " of " + source +
                                          " does not match its source (" + std::to_string(copied.events) + " of " +
                                          std::to_string(from.events) + " events, hash " + copied.hex + " vs " +
                                          from.hex + "); nothing was kept");
    Stmt rec(db,
             "INSERT INTO collected_runs (source, source_run_id, run_id, sample_id, events, curve_points, content_hash) "
             "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
    rec.bind(1, source).bind(2, source_run_id).bind(3, out.run_id).bind(4, out.sample_id).bind(5, events)
        .bind(6, curve).bind(7, from.hex).run();
    set_member(out.run_id);
    tx.commit();
    return out;
}

}  // namespace rockdem::store
