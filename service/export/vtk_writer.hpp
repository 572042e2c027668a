#pragma once
// VTK XML files written by hand, in the "ascii" data format (no VTK library): an unstructured
// grid (.vtu) streamed piece by piece, and a collection (.pvd) whose `timestep` drives
// ParaView's time slider. Nothing is held in memory beyond the current value: arrays are
// written as their values arrive, and a pre-formatted block of values can be copied in from
// another stream (how cumulative frames reuse one formatting pass).
//
// A .vtu piece must give its sections in the order PointData, CellData, Points, Cells (the two
// data sections optional); every DataArray must hold exactly tuples × components values. The
// writer checks both and throws std::logic_error otherwise, so a file it finishes is complete.
#include <cstdint>
#include <functional>
#include <istream>
#include <ostream>
#include <span>
#include <string>
#include <string_view>

namespace rockdem::vtk {

enum class DataType { Int8, UInt8, Int32, Int64, Float64 };
const char* type_name(DataType t);  ///< "Int8", "UInt8", ... as VTK spells them

/// VTK cell type codes (vtkCellType.h).
enum class CellType : uint8_t { vertex = 1, line = 3 };

/// Shortest text that reads back as exactly `v` (std::to_chars); throws std::invalid_argument
/// for NaN and infinities, which VTK's ascii reader does not accept.
std::string format_number(double v);
std::string format_number(int64_t v);
/// `text` with & < > " escaped for an XML attribute.
std::string xml_escape(std::string_view text);

class VtuWriter {
public:
    /// Writes the XML header up to the opening <Piece> tag.
    VtuWriter(std::ostream& os, int64_t points, int64_t cells);
    VtuWriter(const VtuWriter&) = delete;
    VtuWriter& operator=(const VtuWriter&) = delete;

    int64_t points() const { return points_; }
    int64_t cells() const { return cells_; }

    void begin_point_data();
    void begin_cell_data();
    /// Opens the Points array (Float64, 3 components); add x, y, z per point, then end_array().
    void begin_points();
    /// The whole Cells section for cells that all have the same type and vertex count:
    /// vertex(cell, k) is the point id of vertex k of `cell`.
    void write_uniform_cells(CellType type, int vertices_per_cell,
                             const std::function<int64_t(int64_t cell, int k)>& vertex);
    /// Vertex cells 0..points−1, one per point: what makes a point cloud visible.
    void write_vertex_cells();

    /// A DataArray in the open PointData or CellData section (one tuple per point or cell).
    void begin_array(std::string_view name, DataType type, int components = 1);
    void add(double v);
    void add(int64_t v);
    void add(int v) { add(static_cast<int64_t>(v)); }
    /// Copies `bytes` bytes of already formatted, whitespace-separated values from `in` into
    /// the open array, counted as `values` values (the caller formatted them with add()'s rules).
    void add_formatted(std::istream& in, std::size_t bytes, int64_t values);
    /// Closes the open array; throws std::logic_error unless it holds exactly the expected count.
    void end_array();

    /// Closes the open section, the piece and the file, and flushes. Throws std::logic_error
    /// when Points or Cells are missing; throws std::runtime_error when the stream failed.
    void finish();

private:
    enum class Section { none, point_data, cell_data, points, cells, done };
    void enter(Section s);
    void close_section();
    void separator();
    void write_array_open(std::string_view name, DataType type, int components);

    std::ostream& os_;
    int64_t points_, cells_;
    Section section_ = Section::none;
    bool array_open_ = false;
    std::string array_name_;
    int64_t expected_ = 0, written_ = 0;
    int components_ = 1;
};

/// One dataset of a .pvd collection.
struct PvdEntry {
    double timestep = 0;
    std::string file;   ///< relative to the .pvd
};

/// A complete .pvd collection; throws std::invalid_argument unless the timesteps increase strictly.
void write_pvd(std::ostream& os, std::span<const PvdEntry> entries);

}  // namespace rockdem::vtk
