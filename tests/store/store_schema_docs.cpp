// schema/README.md is the users' reference: every column of every table must be documented
// in its table's section, and every example query must run on a real store.
#include <catch2/catch.hpp>

#include <regex>

#include "store/store_writer.hpp"
#include "store_fixture.hpp"

using namespace rockdem;
using namespace rockdem::store;
using namespace rockdem::store::test;

namespace {

std::string readme() { return file_bytes(std::filesystem::path(ROCKDEM_SOURCE_DIR) / "schema" / "README.md"); }

/// The text of the "### `table`" section, up to the next heading.
std::string section(const std::string& doc, const std::string& table) {
    auto head = doc.find("### `" + table + "`");
    if (head == std::string::npos) return {};
    auto end = doc.find("\n#", head + 1);
    return doc.substr(head, end == std::string::npos ? std::string::npos : end - head);
}

std::vector<std::string> sql_blocks(const std::string& doc) {
    std::vector<std::string> out;
    static const std::regex block("```sql\n([\\s\\S]*?)```");
    for (auto it = std::sregex_iterator(doc.begin(), doc.end(), block); it != std::sregex_iterator(); ++it)
        out.push_back((*it)[1]);
    return out;
}

}  // namespace

TEST_CASE("every table and column is documented in schema/README.md", "[store][docs]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    Store::open(path);
    RawDb raw(path);
    auto doc = readme();
    REQUIRE(doc.size() > 1000);
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
    sqlite3_stmt* tables = nullptr;
    sqlite3_prepare_v2(db, "SELECT name FROM sqlite_schema WHERE type = 'table' AND name NOT LIKE 'sqlite_%'", -1,
                       &tables, nullptr);
    int checked = 0;
    while (sqlite3_step(tables) == SQLITE_ROW) {
        std::string table = reinterpret_cast<const char*>(sqlite3_column_text(tables, 0));
        auto text = section(doc, table);
        INFO("table " << table);
        CHECK_FALSE(text.empty());
        sqlite3_stmt* cols = nullptr;
        sqlite3_prepare_v2(db, ("SELECT name FROM pragma_table_info('" + table + "')").c_str(), -1, &cols, nullptr);
        while (sqlite3_step(cols) == SQLITE_ROW) {
            std::string column = reinterpret_cast<const char*>(sqlite3_column_text(cols, 0));
            INFO("column " << column);
            CHECK(text.find("`" + column + "`") != std::string::npos);
            ++checked;
        }
        sqlite3_finalize(cols);
    }
    sqlite3_finalize(tables);
    sqlite3_close(db);
    CHECK(checked > 80);
}

TEST_CASE("every run status and job state is documented with its meaning", "[store][docs]") {
    const std::string runs = section(readme(), "runs");
    REQUIRE_FALSE(runs.empty());
    for (auto status : {RunStatus::queued, RunStatus::running, RunStatus::succeeded, RunStatus::failed,
                        RunStatus::cancelled, RunStatus::interrupted}) {
        INFO(name(status));
        CHECK(runs.find("| `" + std::string(name(status)) + "` |") != std::string::npos);  // a lifecycle row
    }
    const std::string jobs = section(readme(), "jobs");
    for (auto state : {JobState::queued, JobState::running, JobState::succeeded, JobState::failed, JobState::cancelled}) {
        INFO(name(state));
        CHECK(jobs.find("`" + std::string(name(state)) + "`") != std::string::npos);
    }
}

TEST_CASE("the README's example queries run on a real store", "[store][docs]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    int64_t run_id = 0;
    {
        auto store = Store::open(path);
        run_id = begin_simulated_run(store);
        StoreWriter writer(path, run_id);
        std::vector<BreakEvent> events;
        for (int k = 1; k <= 300; ++k) events.push_back(synthetic_event(k));
        writer.on_breaks(events);
        for (int k = 0; k < 5; ++k) {
            CurvePoint p;
            p.step = 20 * k;
            p.stress = k < 3 ? k : 5 - k;
            writer.on_curve(p);
        }
        writer.close();
        store.finish_run(run_id, RunFinish{});
        BurstRow b;
        b.size = 3;
        store.replace_bursts(run_id, 25, std::vector<BurstRow>{b});
    }
    REQUIRE(run_id == 1);  // the examples use run 1
    auto blocks = sql_blocks(readme());
    REQUIRE(blocks.size() >= 4);
    RawDb raw(path, true);
    for (const auto& sql : blocks) {
        INFO(sql);
        CHECK(raw.exec(sql).empty());
    }
    // The window-function burst rule agrees with the definition on this run: events come
    // 3 per step over steps 0..100, so every gap is 0 or 1 step: with tc = 25 all 300 events
    // form one burst; with tc = 1 each of the 101 steps is its own burst.
    auto bursts_at = [&](int tc) {
        return raw.one("WITH e AS (SELECT seq, t, t - lag(t) OVER (ORDER BY seq) AS gap FROM break_events "
                       "WHERE run_id = 1), b AS (SELECT *, sum(CASE WHEN gap IS NULL OR gap >= " + std::to_string(tc) +
                       " THEN 1 ELSE 0 END) OVER (ORDER BY seq) AS burst FROM e) SELECT count(DISTINCT burst) FROM b");
    };
    CHECK(bursts_at(25) == 1);
    CHECK(bursts_at(1) == 101);
}
