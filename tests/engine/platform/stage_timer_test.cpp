// The profile's scoped timer: a scope's wall time lands in its stage, a timer inside another is
// left out of the outer stage, and the serial figure holds both, so every second counts once.
#include <catch2/catch.hpp>

#include <chrono>
#include <thread>

#include "platform/stage_timer.hpp"

using namespace rockdem;
using namespace std::chrono_literals;

TEST_CASE("a timer inside another counts in its own stage only, and the serial part holds both", "[platform][profile]") {
    double events = 0, sink = 0, serial = 0;
    const auto t0 = std::chrono::steady_clock::now();
    {
        StageTimer outer(events, &serial);
        std::this_thread::sleep_for(20ms);
        {
            StageTimer inner(sink, outer);
            std::this_thread::sleep_for(30ms);
        }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK(sink >= 0.030);
    CHECK(events >= 0.020);
    CHECK(events < 0.020 + (wall - 0.050) + 1e-9);  // the inner 30 ms are not in it
    CHECK(serial == Approx(events + sink).epsilon(1e-12));
    CHECK(serial <= wall);
    // A second scope adds to the figures, it does not replace them.
    const double before = sink;
    { StageTimer again(sink); }
    CHECK(sink >= before);
    CHECK(serial == Approx(events + before).epsilon(1e-12));
}
