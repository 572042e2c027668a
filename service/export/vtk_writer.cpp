#include "export/vtk_writer.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace rockdem::vtk {

const char* type_name(DataType t) {
    switch (t) {
        case DataType::Int8: return "Int8";
        case DataType::UInt8: return "UInt8";
        case DataType::Int32: return "Int32";
        case DataType::Int64: return "Int64";
        case DataType::Float64: return "Float64";
    }
    throw std::logic_error("unknown vtk::DataType");
}

std::string format_number(double v) {
    if (!std::isfinite(v)) throw std::invalid_argument("VTK ascii data cannot hold " + std::to_string(v));
    std::array<char, 32> buf{};
    auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
    return {buf.data(), r.ptr};
}

std::string format_number(int64_t v) {
    std::array<char, 24> buf{};
    auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
    return {buf.data(), r.ptr};
}

std::string xml_escape(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

VtuWriter::VtuWriter(std::ostream& os, int64_t points, int64_t cells) : os_(os), points_(points), cells_(cells) {
    if (points < 0 || cells < 0) throw std::invalid_argument("VtuWriter: negative point or cell count");
    os_ << "<?xml version=\"1.0\"?>\n"
        << "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "  <UnstructuredGrid>\n"
        << "    <Piece NumberOfPoints=\"" << points_ << "\" NumberOfCells=\"" << cells_ << "\">\n";
}

namespace {
const char* section_tag(int s) {
    // Indexed by VtuWriter::Section: none, point_data, cell_data, points, cells.
    static const char* tags[] = {"", "PointData", "CellData", "Points", "Cells"};
    return tags[s];
}
}  // namespace

void VtuWriter::enter(Section s) {
    if (array_open_) throw std::logic_error("VtuWriter: array '" + array_name_ + "' is still open");
    if (s <= section_)
        throw std::logic_error(std::string("VtuWriter: section ") + section_tag(static_cast<int>(s)) +
                               " out of order (PointData, CellData, Points, Cells)");
    close_section();
    section_ = s;
    os_ << "      <" << section_tag(static_cast<int>(s)) << ">\n";
}

void VtuWriter::close_section() {
    if (section_ != Section::none && section_ != Section::done)
        os_ << "      </" << section_tag(static_cast<int>(section_)) << ">\n";
}

void VtuWriter::begin_point_data() { enter(Section::point_data); }
void VtuWriter::begin_cell_data() { enter(Section::cell_data); }

void VtuWriter::begin_points() {
    enter(Section::points);
    write_array_open("Points", DataType::Float64, 3);
    expected_ = 3 * points_;
}

void VtuWriter::write_array_open(std::string_view name, DataType type, int components) {
    array_open_ = true;
    array_name_ = std::string(name);
    written_ = 0;
    os_ << "        <DataArray type=\"" << type_name(type) << "\" Name=\"" << xml_escape(name) << "\"";
    if (components != 1) os_ << " NumberOfComponents=\"" << components << "\"";
    os_ << " format=\"ascii\">\n";
    components_ = components;
}

void VtuWriter::begin_array(std::string_view name, DataType type, int components) {
    if (section_ != Section::point_data && section_ != Section::cell_data)
        throw std::logic_error("VtuWriter: array '" + std::string(name) + "' outside PointData/CellData");
    if (array_open_) throw std::logic_error("VtuWriter: array '" + array_name_ + "' is still open");
    if (components < 1) throw std::invalid_argument("VtuWriter: array '" + std::string(name) + "' needs ≥ 1 component");
    write_array_open(name, type, components);
    expected_ = (section_ == Section::point_data ? points_ : cells_) * components;
}

void VtuWriter::separator() {
    // Each value is followed by whitespace: a newline after each tuple, else a space.
    os_ << (++written_ % components_ == 0 ? '\n' : ' ');
}

void VtuWriter::add(double v) {
    if (!array_open_) throw std::logic_error("VtuWriter: value outside an array");
    try {
        os_ << format_number(v);
    } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("array '" + array_name_ + "', value " + std::to_string(written_) + ": " + e.what());
    }
    separator();
}

void VtuWriter::add(int64_t v) {
    if (!array_open_) throw std::logic_error("VtuWriter: value outside an array");
    os_ << format_number(v);
    separator();
}

void VtuWriter::add_formatted(std::istream& in, std::size_t bytes, int64_t values) {
    if (!array_open_) throw std::logic_error("VtuWriter: values outside an array");
    std::array<char, 1 << 16> buf{};
    std::size_t left = bytes;
    while (left > 0) {
        const auto n = static_cast<std::streamsize>(std::min(left, buf.size()));
        if (!in.read(buf.data(), n))
            throw std::runtime_error("array '" + array_name_ + "': the formatted values ended early");
        os_.write(buf.data(), n);
        left -= static_cast<std::size_t>(n);
    }
    written_ += values;
}

void VtuWriter::end_array() {
    if (!array_open_) throw std::logic_error("VtuWriter: no open array");
    if (written_ != expected_)
        throw std::logic_error("VtuWriter: array '" + array_name_ + "' holds " + std::to_string(written_) +
                               " values, expected " + std::to_string(expected_));
    os_ << "        </DataArray>\n";
    array_open_ = false;
}

void VtuWriter::write_uniform_cells(CellType type, int vertices_per_cell,
                                    const std::function<int64_t(int64_t, int)>& vertex) {
    enter(Section::cells);
    write_array_open("connectivity", DataType::Int64, 1);
    expected_ = cells_ * vertices_per_cell;
    for (int64_t c = 0; c < cells_; ++c)
        for (int k = 0; k < vertices_per_cell; ++k) {
            const int64_t p = vertex(c, k);
            if (p < 0 || p >= points_)
                throw std::invalid_argument("cell " + std::to_string(c) + " refers to point " + std::to_string(p) +
                                            " of " + std::to_string(points_));
            add(p);
        }
    end_array();
    write_array_open("offsets", DataType::Int64, 1);
    expected_ = cells_;
    for (int64_t c = 1; c <= cells_; ++c) add(c * vertices_per_cell);
    end_array();
    write_array_open("types", DataType::UInt8, 1);
    expected_ = cells_;
    for (int64_t c = 0; c < cells_; ++c) add(static_cast<int64_t>(type));
    end_array();
}

void VtuWriter::write_vertex_cells() {
    if (cells_ != points_) throw std::logic_error("VtuWriter: vertex cells need as many cells as points");
    write_uniform_cells(CellType::vertex, 1, [](int64_t c, int) { return c; });
}

void VtuWriter::finish() {
    if (array_open_) throw std::logic_error("VtuWriter: array '" + array_name_ + "' is still open");
    if (section_ != Section::cells) throw std::logic_error("VtuWriter: a piece needs Points and Cells");
    close_section();
    section_ = Section::done;
    os_ << "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    os_.flush();
    if (!os_) throw std::runtime_error("writing the .vtu failed");
}

void write_pvd(std::ostream& os, std::span<const PvdEntry> entries) {
    for (std::size_t k = 1; k < entries.size(); ++k)
        if (!(entries[k].timestep > entries[k - 1].timestep))
            throw std::invalid_argument("pvd: timestep " + format_number(entries[k].timestep) + " of entry " +
                                        std::to_string(k) + " does not exceed the previous one");
    os << "<?xml version=\"1.0\"?>\n"
       << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
       << "  <Collection>\n";
    for (const auto& e : entries)
        os << "    <DataSet timestep=\"" << format_number(e.timestep) << "\" group=\"\" part=\"0\" file=\""
           << xml_escape(e.file) << "\"/>\n";
    os << "  </Collection>\n</VTKFile>\n";
    os.flush();
    if (!os) throw std::runtime_error("writing the .pvd failed");
}

}  // namespace rockdem::vtk
