#pragma once
// The break events of a run formatted once, as they stream past, into one temporary file per
// VTK array, remembering where each cumulative frame ends: frame k holds the events with
// strain ≤ levels[k]. Because a run's strain never decreases in time (docs/model.md §6.2: the top
// platen only moves down), those events are a prefix of the stream, so a frame is the first
// bytes of every column file, copied into a .vtu without parsing or re-formatting. Memory is
// O(levels × arrays), whatever the number of events.
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <vector>

namespace rockdem::exporter {

/// Codes of the `dominant` array: which term of the breaking rule (§3.7) dominated.
enum DominantCode : int8_t { kStretch = 0, kBend = 1, kDominantUnknown = 2 };

/// One break event as a frame shows it.
struct FrameEvent {
    int64_t seq = 0;
    int64_t step = 0;
    int64_t beam = -1;              ///< beam id, −1 when not recorded
    double x = 0, y = 0, z = 0;     ///< midpoint, R_min
    double strain = 0;
    double energy = 0;              ///< E_b R_min³
    int8_t dominant = kDominantUnknown;
    int8_t clamped = -1;            ///< 1 next to a platen, 0 not, −1 not recorded
    int64_t burst = -1;             ///< burst index at the run's tc, −1 when in none
};

class FrameColumns {
public:
    /// Column files are created in `scratch_dir` and removed by the destructor. `levels` must
    /// increase strictly.
    FrameColumns(const std::filesystem::path& scratch_dir, std::vector<double> levels);
    ~FrameColumns();
    FrameColumns(const FrameColumns&) = delete;
    FrameColumns& operator=(const FrameColumns&) = delete;

    /// Appends one event; throws std::runtime_error when its strain is below the previous one's.
    void add(const FrameEvent& e);
    /// Closes the column files; frames above the last event's strain get every event.
    void finish();

    std::size_t frames() const { return levels_.size(); }
    double level(std::size_t k) const { return levels_.at(k); }
    int64_t events() const { return events_; }
    /// Events in frame k (after finish()).
    int64_t frame_events(std::size_t k) const { return cuts_.at(k).events; }
    /// Frame k as a complete .vtu (after finish()).
    void write_frame(std::size_t k, std::ostream& os) const;
    /// An upper estimate of write_frame(k)'s size in bytes (after finish()): its columns'
    /// formatted bytes, its cells' text and the XML around them.
    std::uint64_t frame_bytes(std::size_t k) const;

private:
    static constexpr std::size_t kColumns = 9;  ///< points + 8 point-data arrays
    struct Cut {
        int64_t events = 0;
        std::array<std::size_t, kColumns> bytes{};
    };
    void put(std::size_t column, const std::string& text, char end);
    void cut_at(std::size_t frame);

    std::vector<double> levels_;
    std::array<std::filesystem::path, kColumns> paths_;
    std::array<std::ofstream, kColumns> out_;
    std::array<std::size_t, kColumns> bytes_{};
    std::vector<Cut> cuts_;
    std::size_t next_cut_ = 0;
    int64_t events_ = 0;
    double last_strain_ = 0;
    bool finished_ = false;
};

}  // namespace rockdem::exporter
