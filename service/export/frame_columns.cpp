#include "export/frame_columns.hpp"

#include <stdexcept>
#include <string>
#include <unistd.h>

#include "export/vtk_writer.hpp"

namespace rockdem::exporter {

namespace {
// Column 0 holds the points; the others are the point-data arrays in this order.
struct ColumnSpec {
    const char* name;
    vtk::DataType type;
};
constexpr ColumnSpec kData[] = {
    {"step", vtk::DataType::Int64},     {"strain", vtk::DataType::Float64}, {"energy", vtk::DataType::Float64},
    {"dominant", vtk::DataType::Int8},  {"clamped", vtk::DataType::Int8},   {"burst", vtk::DataType::Int64},
    {"seq", vtk::DataType::Int64},      {"beam", vtk::DataType::Int64},
};
}  // namespace

FrameColumns::FrameColumns(const std::filesystem::path& dir, std::vector<double> levels) : levels_(std::move(levels)) {
    for (std::size_t k = 1; k < levels_.size(); ++k)
        if (!(levels_[k] > levels_[k - 1])) throw std::invalid_argument("frame levels must increase strictly");
    cuts_.resize(levels_.size());
    const std::string stem = ".rockdem-export-" + std::to_string(getpid()) + "-";
    for (std::size_t c = 0; c < kColumns; ++c) {
        paths_[c] = dir / (stem + (c == 0 ? std::string("points") : kData[c - 1].name) + ".tmp");
        out_[c].open(paths_[c], std::ios::binary | std::ios::trunc);
        if (!out_[c]) throw std::runtime_error("cannot create scratch file " + paths_[c].string());
    }
}

FrameColumns::~FrameColumns() {
    for (std::size_t c = 0; c < kColumns; ++c) {
        out_[c].close();
        std::error_code ec;
        std::filesystem::remove(paths_[c], ec);
    }
}

void FrameColumns::put(std::size_t column, const std::string& text, char end) {
    out_[column] << text << end;
    bytes_[column] += text.size() + 1;
}

void FrameColumns::cut_at(std::size_t frame) {
    cuts_[frame].events = events_;
    cuts_[frame].bytes = bytes_;
}

void FrameColumns::add(const FrameEvent& e) {
    if (finished_) throw std::logic_error("FrameColumns::add after finish");
    if (events_ > 0 && e.strain < last_strain_)
        throw std::runtime_error("event seq " + std::to_string(e.seq) + ": strain " + vtk::format_number(e.strain) +
                                 " is below the previous event's " + vtk::format_number(last_strain_) +
                                 " (frames need a strain that never decreases)");
    // Frames whose level this event exceeds are complete: they end before it.
    while (next_cut_ < levels_.size() && e.strain > levels_[next_cut_]) cut_at(next_cut_++);
    put(0, vtk::format_number(e.x), ' ');
    put(0, vtk::format_number(e.y), ' ');
    put(0, vtk::format_number(e.z), '\n');
    put(1, vtk::format_number(e.step), '\n');
    put(2, vtk::format_number(e.strain), '\n');
    put(3, vtk::format_number(e.energy), '\n');
    put(4, vtk::format_number(static_cast<int64_t>(e.dominant)), '\n');
    put(5, vtk::format_number(static_cast<int64_t>(e.clamped)), '\n');
    put(6, vtk::format_number(e.burst), '\n');
    put(7, vtk::format_number(e.seq), '\n');
    put(8, vtk::format_number(e.beam), '\n');
    ++events_;
    last_strain_ = e.strain;
}

void FrameColumns::finish() {
    if (finished_) return;
    while (next_cut_ < levels_.size()) cut_at(next_cut_++);
    for (std::size_t c = 0; c < kColumns; ++c) {
        out_[c].close();
        if (!out_[c]) throw std::runtime_error("writing scratch file " + paths_[c].string() + " failed");
    }
    finished_ = true;
}

std::uint64_t FrameColumns::frame_bytes(std::size_t k) const {
    const Cut& cut = cuts_.at(k);
    std::uint64_t bytes = 4096;  // the XML header, array tags and footer
    for (std::size_t b : cut.bytes) bytes += b;
    // Vertex cells: connectivity and offsets (each a number below `events` + 1 and a
    // separator) and a type code with its separator, per event.
    const std::uint64_t digits = std::to_string(cut.events + 1).size();
    bytes += static_cast<std::uint64_t>(cut.events) * (2 * (digits + 1) + 2);
    return bytes;
}

void FrameColumns::write_frame(std::size_t k, std::ostream& os) const {
    if (!finished_) throw std::logic_error("FrameColumns::write_frame before finish");
    const Cut& cut = cuts_.at(k);
    vtk::VtuWriter w(os, cut.events, cut.events);
    auto copy = [&](std::size_t c) {
        std::ifstream in(paths_[c], std::ios::binary);
        if (!in) throw std::runtime_error("cannot read scratch file " + paths_[c].string());
        w.add_formatted(in, cut.bytes[c], c == 0 ? 3 * cut.events : cut.events);
        w.end_array();
    };
    w.begin_point_data();
    for (std::size_t c = 1; c < kColumns; ++c) {
        w.begin_array(kData[c - 1].name, kData[c - 1].type);
        copy(c);
    }
    w.begin_points();
    copy(0);
    w.write_vertex_cells();
    w.finish();
}

}  // namespace rockdem::exporter
