#pragma once
// Reading our VTK XML files back in tests: just enough XML (attributes, DataArray contents by
// section and name, .pvd entries) to check what was written, independently of the writer.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace rockdem::exporter::test {

inline std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + p.string());
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The value of the first `name="..."` attribute at or after `from`.
inline std::string attribute(const std::string& xml, const std::string& name, std::size_t from = 0) {
    const std::string key = " " + name + "=\"";
    auto p = xml.find(key, from);
    if (p == std::string::npos) throw std::runtime_error("no attribute " + name);
    p += key.size();
    return xml.substr(p, xml.find('"', p) - p);
}

inline long long attribute_int(const std::string& xml, const std::string& name) {
    return std::stoll(attribute(xml, name));
}

/// The text between <section> and </section> ("PointData", "CellData", "Points", "Cells");
/// empty when the section is absent.
inline std::string section(const std::string& xml, const std::string& tag) {
    auto b = xml.find("<" + tag + ">");
    if (b == std::string::npos) return {};
    auto e = xml.find("</" + tag + ">", b);
    return xml.substr(b, e - b);
}

inline bool has_array(const std::string& xml_section, const std::string& name) {
    return xml_section.find("Name=\"" + name + "\"") != std::string::npos;
}

/// The values of DataArray `name` inside `xml_section`, as doubles.
inline std::vector<double> array(const std::string& xml_section, const std::string& name) {
    auto p = xml_section.find("Name=\"" + name + "\"");
    if (p == std::string::npos) throw std::runtime_error("no DataArray " + name);
    auto b = xml_section.find('>', p) + 1;
    auto e = xml_section.find("</DataArray>", b);
    std::istringstream in(xml_section.substr(b, e - b));
    std::vector<double> out;
    std::string tok;
    while (in >> tok) out.push_back(std::strtod(tok.c_str(), nullptr));
    return out;
}

struct PvdDataSet {
    double timestep;
    std::string file;
};

inline std::vector<PvdDataSet> pvd_entries(const std::string& xml) {
    std::vector<PvdDataSet> out;
    for (auto p = xml.find("<DataSet"); p != std::string::npos; p = xml.find("<DataSet", p + 1))
        out.push_back({std::strtod(attribute(xml, "timestep", p).c_str(), nullptr), attribute(xml, "file", p)});
    return out;
}

/// xmllint's verdict on well-formedness, or true when xmllint is not installed (not a dependency).
inline bool well_formed(const std::filesystem::path& p) {
    if (std::system("command -v xmllint >/dev/null 2>&1") != 0) return true;
    return std::system(("xmllint --noout '" + p.string() + "' 2>/dev/null").c_str()) == 0;
}

}  // namespace rockdem::exporter::test
