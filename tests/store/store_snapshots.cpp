// Readers during writes: every read sees one committed state — the events form the prefix
// 1..n, runs.breaks agrees with it, and n never goes backwards.
#include <catch2/catch.hpp>

#include <atomic>
#include <thread>

#include "store/store_writer.hpp"
#include "store_fixture.hpp"

using namespace rockdem;
using namespace rockdem::store;
using namespace rockdem::store::test;

TEST_CASE("a reader during writes sees consistent snapshots", "[store][snapshots]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto run_id = begin_simulated_run(store);
    auto rid = std::to_string(run_id);
    constexpr int64_t kEvents = 60000;

    std::atomic<bool> done{false};
    std::atomic<int64_t> reads{0}, inconsistent{0}, backwards{0}, distinct_states{0};
    std::thread reader([&] {
        RawDb raw(path, true);
        auto ro = Store::open_readonly(path);
        int64_t last = -1;
        while (!done) {
            // One statement is one snapshot: count, bounds and the run's counter together.
            auto row = raw.ints("SELECT count(*), coalesce(min(seq), 1), coalesce(max(seq), 0), "
                                "(SELECT breaks FROM runs WHERE id = " + rid + ") FROM break_events WHERE run_id = " + rid);
            if (row[1] != 1 || row[2] != row[0] || row[3] != row[0]) ++inconsistent;
            if (row[0] < last) ++backwards;
            if (row[0] != last) ++distinct_states;
            last = row[0];
            // Through the API: a page read returns a contiguous run of seq.
            auto page = ro.load_events(run_id, std::max<int64_t>(0, last - 50), 100);
            for (std::size_t k = 1; k < page.size(); ++k)
                if (page[k].seq != page[k - 1].seq + 1) ++inconsistent;
            ++reads;
        }
    });
    {
        WriterOptions options;
        options.max_latency = std::chrono::milliseconds(1);
        options.batch_events = 500;
        StoreWriter writer(path, run_id, options);
        std::vector<BreakEvent> batch;
        for (int64_t k = 1; k <= kEvents;) {
            batch.clear();
            for (int c = 0; c < 20 && k <= kEvents; ++c) batch.push_back(synthetic_event(k++));
            writer.on_breaks(batch);
            if (k % 2000 < 20) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // let batches form
        }
        writer.close();
    }
    done = true;
    reader.join();
    CHECK(inconsistent == 0);
    CHECK(backwards == 0);
    CHECK(reads > 10);
    CHECK(distinct_states > 3);  // the reader really overlapped with several commits
    CHECK(store.count_events(run_id) == kEvents);
}
