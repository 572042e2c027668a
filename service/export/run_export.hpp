#pragma once
// A stored run as ParaView files (docs/model.md §14, `rockdem export`): sample.vtu (particles as vertex
// cells), beams.vtu (beams as line cells with when they broke), breaks_NNNN.vtu (the break
// events cumulative up to evenly spaced strain levels) and breaks.pvd (those frames with
// timestep = strain). Reads the store only; events stream through, page by page.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "store/store.hpp"

namespace rockdem::exporter {

/// The run cannot be exported as asked (unknown, imported, no sample, no strain yet, bad
/// options): the CLI exits 2.
struct ExportInputError : std::invalid_argument {
    using std::invalid_argument::invalid_argument;
};

/// The frames asked for would write more than ExportOptions::max_frame_bytes: nothing was
/// written but the scratch columns. `frame_bytes` is the estimate.
struct ExportBudgetError : ExportInputError {
    ExportBudgetError(const std::string& what, std::uint64_t bytes) : ExportInputError(what), frame_bytes(bytes) {}
    std::uint64_t frame_bytes;
};

struct ExportOptions {
    int frames = 50;                    ///< K ≥ 1 strain levels (at most kMaxFrames)
    int64_t page_events = 8192;         ///< events read from the store at a time
    /// Bound on the frame files' total size, checked (from the formatted columns) before any
    /// frame is written: each frame repeats the events before it, so K frames of E events
    /// grow as K·E. 0 = no bound.
    std::uint64_t max_frame_bytes = 0;
};
inline constexpr int kMaxFrames = 10000;  ///< frame names carry four digits

/// Frame k (0-based) of K is at strain ε_end·(k+1)/K, ε_end being the largest strain the run
/// reached (its last curve point or last break event, whichever is larger): the last frame
/// holds every event.
std::vector<double> frame_levels(double strain_end, int frames);

struct ExportSummary {
    int64_t particles = 0;
    int64_t beams = 0;
    int64_t broken_beams = 0;           ///< beams with a break event
    int64_t events = 0;                 ///< break events exported
    bool clamped_known = false;         ///< sample.vtu has the `clamped` array
    double strain_end = 0;
    std::vector<double> levels;         ///< strain of each frame
    std::vector<int64_t> frame_events;  ///< events in each frame
    std::vector<std::filesystem::path> files;  ///< everything written, in order
};

/// Writes the files into `dir` (created if missing; existing files of the same names are
/// replaced, each written to a temporary name first and renamed when complete).
/// Throws ExportInputError for what the caller asked wrongly, std::runtime_error for failures.
ExportSummary export_run_vtk(store::Store& store, int64_t run_id, const std::filesystem::path& dir,
                             const ExportOptions& options = {});

}  // namespace rockdem::exporter
