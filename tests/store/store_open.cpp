// Opening, migrating and refusing: the store on real files, including the inputs that must
// fail with a clear message and leave everything as it was.
#include <catch2/catch.hpp>
#include <sys/wait.h>

#include <functional>

#include "store/migrations.hpp"
#include "store_fixture.hpp"

using namespace rockdem::store;
using namespace rockdem::store::test;

TEST_CASE("a new store is migrated from empty to the latest version", "[store][open]") {
    TempDir dir;
    auto path = dir / "new.sqlite";
    REQUIRE_FALSE(std::filesystem::exists(path));
    {
        auto store = Store::open(path);
        CHECK(store.schema_version() == Store::latest_schema_version());
        CHECK(Store::latest_schema_version() == static_cast<int>(migrations().size()));
        CHECK_FALSE(store.read_only());
    }
    RawDb raw(path);
    CHECK(raw.one("PRAGMA user_version") == Store::latest_schema_version());
    CHECK(raw.text("PRAGMA journal_mode") == "wal");  // persistent: verified from outside
    CHECK(raw.one("PRAGMA application_id") == 0x524F434B);
    for (const char* table : {"samples", "particles", "beams", "runs", "break_events", "curve_points", "bursts",
                              "burst_sets", "jobs"}) {
        INFO(table);
        CHECK(raw.one(std::string("SELECT count(*) FROM sqlite_schema WHERE type='table' AND name='") + table + "'") == 1);
        // Every table is STRICT: a text in an INTEGER column must be refused.
    }
    CHECK(raw.one("SELECT count(*) FROM pragma_table_list WHERE schema='main' AND name NOT LIKE 'sqlite_%' AND strict=0") == 0);
}

TEST_CASE("reopening a store is idempotent and keeps its rows", "[store][open]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    int64_t run_id = 0;
    {
        auto store = Store::open(path);
        run_id = begin_simulated_run(store);
    }
    auto schema_before = RawDb(path).text("SELECT group_concat(sql, ';') FROM sqlite_schema");
    for (int k = 0; k < 3; ++k) {
        auto store = Store::open(path);
        CHECK(store.schema_version() == Store::latest_schema_version());
        CHECK(store.count_runs() == 1);
        auto run = store.get_run(run_id);
        REQUIRE(run);
        CHECK(run->status == RunStatus::running);  // this process is alive: not interrupted
        CHECK(store.recovery().interrupted_runs.empty());
    }
    CHECK(RawDb(path).text("SELECT group_concat(sql, ';') FROM sqlite_schema") == schema_before);
}

TEST_CASE("STRICT tables refuse values of the wrong type", "[store][open]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    Store::open(path);
    RawDb raw(path);
    auto err = raw.exec("INSERT INTO jobs (state, config, progress_step) VALUES ('queued', '{}', 'many')");
    CHECK_THAT(err, Catch::Contains("cannot store TEXT value in INTEGER column"));
    CHECK(raw.one("SELECT count(*) FROM jobs") == 0);
}

TEST_CASE("a file that is not SQLite is refused and left unchanged", "[store][open][errors]") {
    TempDir dir;
    auto path = dir / "notes.sqlite";
    { std::ofstream(path) << "this is a text file, not a database\n" << std::string(4096, 'x'); }
    auto before = file_bytes(path);
    try {
        Store::open(path);
        FAIL("open succeeded on a text file");
    } catch (const StoreError& e) {
        CHECK_THAT(e.what(), Catch::Contains("not a rockdem store") && Catch::Contains("notes.sqlite"));
        CHECK(e.path() == path);
    }
    CHECK_THROWS_AS(Store::open_readonly(path), StoreError);
    CHECK(file_bytes(path) == before);
    CHECK_FALSE(std::filesystem::exists(dir / "notes.sqlite-wal"));
}

TEST_CASE("a SQLite database of another program is refused and left unchanged", "[store][open][errors]") {
    TempDir dir;
    auto path = dir / "other.db";
    {
        sqlite3* db = nullptr;
        sqlite3_open(path.c_str(), &db);
        sqlite3_exec(db, "CREATE TABLE contacts (name TEXT); INSERT INTO contacts VALUES ('ada');", nullptr, nullptr,
                     nullptr);
        sqlite3_close(db);
    }
    auto before = file_bytes(path);
    CHECK_THROWS_WITH(Store::open(path), Catch::Contains("not a rockdem store"));
    CHECK(file_bytes(path) == before);
    CHECK(RawDb(path).text("PRAGMA journal_mode") == "delete");  // WAL was not switched on
}

TEST_CASE("a store of a newer schema version is refused and left unchanged", "[store][open][errors]") {
    TempDir dir;
    auto path = dir / "future.sqlite";
    {
        auto store = Store::open(path);
        begin_simulated_run(store);
    }
    int future = Store::latest_schema_version() + 7;
    REQUIRE(RawDb(path).exec("PRAGMA user_version = " + std::to_string(future)).empty());
    auto before = file_bytes(path);
    try {
        Store::open(path);
        FAIL("open succeeded on a newer store");
    } catch (const StoreError& e) {
        CHECK_THAT(e.what(), Catch::Contains("schema version " + std::to_string(future)) &&
                                 Catch::Contains("newer"));
    }
    CHECK_THROWS_WITH(Store::open_readonly(path), Catch::Contains("newer"));
    CHECK(file_bytes(path) == before);
    CHECK(RawDb(path).one("PRAGMA user_version") == future);
}

namespace {
/// Runs `body` in a child process as user nobody (root ignores directory permissions) and
/// returns its exit status: the test's checks run in the child and report through it.
int as_unprivileged(const std::function<int()>& body) {
    pid_t pid = fork();
    if (pid == 0) {
        if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(90);
        int rc = 91;
        try {
            rc = body();
        } catch (...) {
            rc = 92;
        }
        _exit(rc);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 99;
}
}  // namespace

TEST_CASE("a store in an unwritable directory gives a clear error and creates nothing", "[store][open][errors]") {
    TempDir dir;
    auto locked = dir / "locked";
    std::filesystem::create_directory(locked);
    auto path = locked / "s.sqlite";
    std::filesystem::permissions(dir.path(), std::filesystem::perms::all);  // nobody may enter /tmp/x
    std::filesystem::permissions(locked, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec |
                                             std::filesystem::perms::group_read | std::filesystem::perms::group_exec |
                                             std::filesystem::perms::others_read |
                                             std::filesystem::perms::others_exec);
    int rc = as_unprivileged([&] {
        try {
            Store::open(path);
            return 1;  // must not succeed
        } catch (const StoreError& e) {
            std::string what = e.what();
            if (what.find("not writable") == std::string::npos) return 2;
            if (what.find(locked.string()) == std::string::npos) return 3;
            return 0;
        }
    });
    CHECK(rc == 0);
    CHECK(std::filesystem::is_empty(locked));
    std::filesystem::permissions(dir.path(), std::filesystem::perms::owner_all);
}

TEST_CASE("a missing directory and a missing read-only store are errors, not new files", "[store][open][errors]") {
    TempDir dir;
    CHECK_THROWS_WITH(Store::open(dir / "no/such/dir/s.sqlite"), Catch::Contains("does not exist"));
    CHECK_THROWS_WITH(Store::open_readonly(dir / "absent.sqlite"), Catch::Contains("no store"));
    CHECK(std::filesystem::is_empty(dir.path()));
}

TEST_CASE("a read-only store answers queries and refuses writes", "[store][open]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    int64_t run_id = 0;
    {
        auto store = Store::open(path);
        run_id = begin_simulated_run(store);
    }
    auto before = file_bytes(path);
    auto ro = Store::open_readonly(path);
    CHECK(ro.read_only());
    CHECK(ro.get_run(run_id));
    CHECK_THROWS_WITH(ro.enqueue_job("{}", 25), Catch::Contains("read-only"));
    CHECK_THROWS_WITH(ro.begin_run(NewRun{}), Catch::Contains("read-only"));
    CHECK(ro.count_jobs() == 0);
    CHECK(file_bytes(path) == before);
}

TEST_CASE("processes opening a new store at once migrate it exactly once", "[store][open]") {
    TempDir dir;
    auto path = dir / "race.sqlite";
    std::vector<pid_t> children;
    for (int k = 0; k < 4; ++k) {
        pid_t pid = fork();
        if (pid == 0) {
            try {
                auto store = Store::open(path);
                store.enqueue_job("{}", 25);
                _exit(store.schema_version() == Store::latest_schema_version() ? 0 : 1);
            } catch (const std::exception& e) {
                std::fprintf(stderr, "child: %s\n", e.what());
                _exit(2);
            }
        }
        children.push_back(pid);
    }
    for (auto pid : children) {
        int status = 0;
        waitpid(pid, &status, 0);
        CHECK((WIFEXITED(status) && WEXITSTATUS(status) == 0));
    }
    RawDb raw(path);
    CHECK(raw.one("PRAGMA user_version") == Store::latest_schema_version());
    CHECK(raw.one("SELECT count(*) FROM jobs") == 4);
    CHECK(raw.text("PRAGMA integrity_check") == "ok");
}
