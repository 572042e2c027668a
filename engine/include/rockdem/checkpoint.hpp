#pragma once
// Checkpoints of a loading run (docs/model.md §6.6): the complete state after a step, written
// atomically (temporary file in the same directory, fsync, rename, fsync of the directory) with
// a header that names what it belongs to and a checksum over everything. Resuming from one
// continues bit for bit as the uninterrupted run would have (same thread count), because the
// state includes everything that decides the floating-point order of the next steps: the
// particles (positions, velocities, orientations as quaternions, the last forces and
// torques), the intact beams in their storage order, the Verlet list (pairs, reference
// positions, excluded and pending pairs) with each pair's tangential spring and ξ0, the step,
// the stress monitor's window, peak and stop-rule count, and the time scale. The loading phase
// draws no random numbers, so there is no generator state to keep. Writing a checkpoint changes
// nothing in the state (nothing is rebuilt), so a run with checkpoints equals one without.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include <memory>

#include "rockdem/events.hpp"
#include "rockdem/params.hpp"
#include "rockdem/sample.hpp"
#include "rockdem/simulation.hpp"

namespace rockdem {

/// What a checkpoint must match before it is loaded. The caller decides what the configuration
/// hash covers (everything that shapes the trajectory, thread count included).
struct CheckpointIdentity {
    uint64_t sample_hash = 0;  ///< sample_fingerprint() of the run's sample
    uint64_t config_hash = 0;  ///< the caller's hash of the run configuration
    std::string product;       ///< product_fingerprint() of the writing binary
};

/// FNV-1a over the sample's particles, radii, bonds and container: equal means the same sample.
uint64_t sample_fingerprint(const Sample& sample);
/// Version, git commit and build flags of this binary: another binary may round differently.
std::string product_fingerprint();
/// 64-bit FNV-1a of bytes (the checkpoint's checksum; also for configuration hashes).
uint64_t fnv1a64(const void* data, std::size_t bytes, uint64_t seed = 1469598103934665603ull);

/// The fixed part of a checkpoint file, readable without a simulation.
struct CheckpointHeader {
    uint32_t format = 0;         ///< file format version (kCheckpointFormat)
    std::string product;         ///< product_fingerprint() of the writer
    uint64_t sample_hash = 0, config_hash = 0;
    int32_t lanes = 0;           ///< engine threads (lanes) of the run
    int64_t step = 0;            ///< loading steps done
    int64_t breaks = 0;          ///< beams broken up to and including `step`
    uint64_t payload_bytes = 0;
    uint64_t checksum = 0;       ///< FNV-1a 64 of the payload
};
/// 2: the platen's own step count and hold (adiabatic driving) in the state.
/// 3: orientations as quaternions only (no stored rotation matrices).
inline constexpr uint32_t kCheckpointFormat = 3;

/// A checkpoint that cannot be used: unreadable, truncated, corrupted (checksum), of another
/// format or binary, or of another sample or configuration. Nothing was loaded.
struct CheckpointError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Reads and verifies a checkpoint file (header, length, checksum) without loading it.
/// Throws CheckpointError saying what is wrong.
CheckpointHeader read_checkpoint_header(const std::filesystem::path& file);
/// As read_checkpoint_header, and also refuses a file whose identity differs from `expected`
/// or whose lane count differs from `lanes` (each mismatch named).
CheckpointHeader verify_checkpoint(const std::filesystem::path& file, const CheckpointIdentity& expected, int lanes);

/// When and where run_loading writes checkpoints.
struct CheckpointPolicy {
    int64_t every_steps = 0;     ///< every K steps (0 = no step trigger)
    double every_seconds = 0;    ///< every T wall seconds (0 = no time trigger)
    /// The file of the checkpoint after `step` (its directory must exist).
    std::function<std::filesystem::path(int64_t step)> path_for;
    /// Set (e.g. by SIGTERM): at the next step boundary a checkpoint is written and
    /// run_loading throws Interrupted. Checked before the CancelFlag.
    const std::atomic<bool>* stop = nullptr;
    CheckpointIdentity identity;
};

/// The run stopped on CheckpointPolicy::stop after writing `checkpoint`.
struct Interrupted : std::runtime_error {
    explicit Interrupted(const CheckpointInfo& info)
        : std::runtime_error("interrupted at loading step " + std::to_string(info.step) + " with a checkpoint"),
          checkpoint(info) {}
    CheckpointInfo checkpoint;
};

/// A checkpoint read, verified against the run and loaded into a simulation, ready to continue.
/// Loading reads and checks everything first (header, checksum, identity, every section against
/// the sample), so a refused checkpoint leaves nothing behind.
class ResumePoint {
public:
    ResumePoint(ResumePoint&&) noexcept;
    ResumePoint& operator=(ResumePoint&&) noexcept;
    ~ResumePoint();
    const CheckpointHeader& header() const;
    /// The time scale the run was resolved with (not measured again).
    const TimeScale& time_scale() const;
    struct State;

private:
    friend ResumePoint load_checkpoint(const Sample&, const RunConfig&, const std::filesystem::path&,
                                       const CheckpointIdentity&);
    friend LoadingResult run_loading(ResumePoint&&, EventSink&, const CancelFlag*, const CheckpointPolicy*);
    explicit ResumePoint(std::unique_ptr<State> state);
    std::unique_ptr<State> state_;
};

/// Loads `file` for `sample` and `config` (threads = the run's lanes). Throws CheckpointError.
ResumePoint load_checkpoint(const Sample& sample, const RunConfig& config, const std::filesystem::path& file,
                            const CheckpointIdentity& expected);

/// Runs the loading to its end like run_loading below, writing checkpoints by `policy` (may be
/// null). Throws Interrupted after the checkpoint a stop request asked for, Cancelled,
/// NonFiniteError, std::invalid_argument, or std::runtime_error when a checkpoint cannot be written.
LoadingResult run_loading(const Sample& sample, const RunConfig& config, const TimeScale& time_scale, EventSink& sink,
                          const CancelFlag* cancel, const CheckpointPolicy* policy);
/// Continues a loaded checkpoint to the run's end; the same events follow as in the
/// uninterrupted run, starting with the step after the checkpoint.
LoadingResult run_loading(ResumePoint&& from, EventSink& sink, const CancelFlag* cancel, const CheckpointPolicy* policy);

}  // namespace rockdem
