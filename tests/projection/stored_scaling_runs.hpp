#pragma once
// The finite-size-scaling catalogues (analysis/scaling_catalogues.hpp) as stored simulated runs.
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/scaling_catalogues.hpp"
#include "store/store.hpp"
#include "store/store_fixture.hpp"
#include "store/store_writer.hpp"

namespace rockdem::analysis::test {

/// A stored simulated run of N particles (configured as `configured_n`) whose pre-peak bursts
/// have `sizes` and are followed by `post` single-break bursts after the peak: each burst's
/// breaks in one step, bursts 100 steps apart (tc = 25). Returns the run id.
inline int64_t store_sized_run(const std::filesystem::path& db, int64_t particles, int64_t configured_n,
                               const std::vector<double>& sizes, int post, int seed) {
    auto st = store::Store::open(db);
    const std::string key = "scaling;seed=" + std::to_string(seed) + ";n=" + std::to_string(particles);
    const auto sample_id = st.save_sample(key, seed, R"({"particles":)" + std::to_string(configured_n) + "}",
                                          store::test::tiny_sample(static_cast<int>(particles)));
    store::NewRun run;
    run.sample_id = sample_id;
    run.config_json = R"({"seed":)" + std::to_string(seed) + R"(,"sample":{"particles":)" + std::to_string(configured_n) + "}}";
    run.tc = 25;
    run.threads = 1;
    run.dt = 0.1;
    const int64_t id = st.begin_run(run);
    int64_t step = 100;
    auto strain = [](int64_t s) { return 1e-7 * static_cast<double>(s); };
    {
        store::StoreWriter w(db, id);
        auto burst = [&](int64_t size) {
            std::vector<BreakEvent> events(static_cast<std::size_t>(size));
            for (int64_t k = 0; k < size; ++k) {
                auto& e = events[static_cast<std::size_t>(k)];
                e.step = step;
                e.beam_id = static_cast<int32_t>(k);
                e.midpoint = {1.0 * k, 2.0, 3.0};
                e.energy = 1.0;
                e.strain = strain(step);
            }
            w.on_breaks(events);
            step += 100;
        };
        for (double s : sizes) burst(static_cast<int64_t>(s));
        const int64_t peak = step - 50;
        for (int k = 0; k < post; ++k) burst(1);
        w.close();
        store::RunFinish f;
        f.steps = step;
        f.peak_step = peak;
        f.peak_strain = strain(peak);
        f.peak_stress = 0.01 + 1e-6 * static_cast<double>(particles);
        st.finish_run(id, f);
    }
    return id;
}

}  // namespace rockdem::analysis::test
