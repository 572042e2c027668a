// The beam stage alone, on a fixed state: the intact peer sample with every particle moved,
// turned and set moving by a small random amount (no beam breaks), the clamp layers in place,
// particles in the loading's storage order. Repeats the stage and prints the time per beam, for
// the batched kernel (double or single precision, --kernel) and the scalar reference; the loading
// step around it is bench_loading's.
// --broken X first removes a random share X of the beams the way breaks remove them (the last
// slot moves into the hole), so the slots are no longer in particle order, as late in a run.
//
//   bench_beam_stage [--particles 2000|5000|20000] [--reps R] [--peer-dir DIR] [--kernel batched|single|reference]
//                    [--file PARTICLES --beams-file BEAMS] [--broken X]
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "beam/beam_set.hpp"
#include "beam/beam_kernel_names.hpp"
#include "beam/beam_stage.hpp"
#include "dynamics/force_buffers.hpp"
#include "dynamics/particle_state.hpp"
#include "loading/clamp_layers.hpp"
#include "loading/spatial_order.hpp"
#include "peer_samples.hpp"
#include "rockdem/prepare.hpp"

using namespace rockdem;

int main(int argc, char** argv) try {
    std::string particles = "2000", peer_dir;
    std::string file, beams_file;
    int reps = 0;
    double broken = 0;
    std::string kernel = name_of(BeamKernelPath::batched);
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        if (k + 1 >= argc) throw std::invalid_argument("missing value for " + a);
        const std::string v = argv[++k];
        if (a == "--particles") particles = v;
        else if (a == "--reps") reps = std::stoi(v);
        else if (a == "--peer-dir") peer_dir = v;
        else if (a == "--reference") kernel = v == "1" ? name_of(BeamKernelPath::reference) : kernel;
        else if (a == "--kernel") kernel = v;
        else if (a == "--file") file = v;
        else if (a == "--beams-file") beams_file = v;
        else if (a == "--broken") broken = std::stod(v);
        else throw std::invalid_argument("unknown argument " + a);
    }
    if (file.empty() != beams_file.empty()) throw std::invalid_argument("--file and --beams-file go together");
    if (!(broken >= 0 && broken < 1)) throw std::invalid_argument("--broken must be in [0, 1)");
    if (file.empty()) std::tie(file, beams_file) = bench::peer_sample_files(particles, peer_dir);
    const Sample loaded = load_sample(file, beams_file, BeamParams{});
    const Sample sample = reordered(loaded, morton_order(loaded, 8.0));  // as LoadingSimulation stores it
    ParticleState p = make_particle_state(sample, 1.0);
    select_clamp_layers(p, 15.0);
    BeamSet beams(sample, p, BeamParams{});
    std::mt19937_64 rng(1);
    if (broken > 0) {
        // In steps of a few breaks each, as the loading removes them.
        std::uniform_real_distribution<double> u(0, 1);
        const auto target = static_cast<std::size_t>(broken * static_cast<double>(beams.size()));
        std::vector<int32_t> slots;
        for (std::size_t removed = 0; removed < target;) {
            slots.clear();
            for (int k = 0; k < 4 && removed < target; ++k, ++removed) {
                const auto s = static_cast<int32_t>(u(rng) * static_cast<double>(beams.size()));
                if (std::find(slots.begin(), slots.end(), s) == slots.end()) slots.push_back(s);
            }
            beams.remove(slots);
        }
    }
    std::normal_distribution<double> g;
    auto small = [&](double s) { return Vec3{g(rng), g(rng), g(rng)} * s; };
    for (std::size_t q = 0; q < p.size(); ++q) {
        p.x[q] += small(1e-4);
        p.q[q] = normalized(exp_map(small(1e-4)) * p.q[q]);
        p.v[q] = small(1e-5);
        p.w[q] = small(1e-5);
    }
    if (reps <= 0) reps = static_cast<int>(1.2e7 / static_cast<double>(beams.size())) + 1;
    ForceBuffers buffers(1, p.size());
    std::vector<BeamLaneOutput> out(1);
    BeamStageSettings settings;
    settings.beta = 0.1;
    if (auto path = enum_from_name<BeamKernelPath>(kernel)) settings.path = *path;
    else throw std::invalid_argument("--kernel must be batched, single or reference");
    int64_t breaks = 0, fallback = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    for (int r = 0; r < reps; ++r) {
        buffers.clear(p, 0);
        beam_forces(beams, p, buffers, settings, out);
        breaks += static_cast<int64_t>(out[0].breaks.size());
        fallback += out[0].fallback_beams;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // On a shared machine the wall time includes other processes' time slices.
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    std::printf("sample %s: %zu particles, %zu beams (%lld removed first); %s kernel (%s x%zu), %d repetitions\n", file.c_str(),
                p.size(), beams.size(), static_cast<long long>(beams.broken_count()), kernel.c_str(), beam_batch_arch(),
                settings.path == BeamKernelPath::single ? beam_single_width() : beam_batch_width(),
                reps);
    std::printf("%.2f ns per beam (%.2f ns CPU), %.1f us per stage; breaks %lld, beams sent to the scalar kernel %lld\n",
                seconds / reps / static_cast<double>(beams.size()) * 1e9,
                cpu / reps / static_cast<double>(beams.size()) * 1e9, seconds / reps * 1e6,
                static_cast<long long>(breaks), static_cast<long long>(fallback));
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_beam_stage: %s\n", e.what());
    return 1;
}
