#include "jobs/catalogue_csv.hpp"

#include <charconv>
#include <cmath>

#include "jobs/problem.hpp"

namespace rockdem::jobs {

namespace {

constexpr std::size_t kMaxReported = 20;

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
    return s;
}

std::vector<std::string_view> split(std::string_view line) {
    std::vector<std::string_view> cells;
    std::size_t start = 0;
    while (true) {
        auto comma = line.find(',', start);
        cells.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
        if (comma == std::string_view::npos) return cells;
        start = comma + 1;
    }
}

bool parse_number(std::string_view cell, double& out) {
    if (cell.empty()) return false;
    if (cell.front() == '+') cell.remove_prefix(1);
    auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), out);
    return ec == std::errc() && ptr == cell.data() + cell.size() && std::isfinite(out);
}

}  // namespace

std::vector<store::ImportedEvent> parse_catalogue_csv(const std::string& text) {
    static const char* kColumns[] = {"t", "x", "y", "z", "energy"};
    std::vector<config::FieldError> errors;
    std::vector<store::ImportedEvent> rows;
    std::string_view rest(text);
    int64_t line_no = 0;
    bool header_seen = false;
    while (!rest.empty() && errors.size() < kMaxReported) {
        auto nl = rest.find('\n');
        std::string_view line = rest.substr(0, nl);
        rest = nl == std::string_view::npos ? std::string_view() : rest.substr(nl + 1);
        ++line_no;
        std::string field = "line " + std::to_string(line_no);
        if (trim(line).empty()) continue;
        auto cells = split(line);
        if (!header_seen) {
            header_seen = true;
            bool ok = cells.size() == 5;
            for (std::size_t k = 0; ok && k < 5; ++k) ok = cells[k] == kColumns[k];
            if (!ok) {
                errors.push_back({field, "the header must be exactly t,x,y,z,energy"});
                break;  // rows under an unknown header cannot be read
            }
            continue;
        }
        if (cells.size() != 5) {
            errors.push_back({field, "expected 5 columns, got " + std::to_string(cells.size())});
            continue;
        }
        double v[5];
        bool ok = true;
        for (std::size_t k = 0; k < 5; ++k) {
            if (!parse_number(cells[k], v[k])) {
                errors.push_back({field, std::string("column ") + kColumns[k] + " is not a finite number: '" +
                                             excerpt(std::string(cells[k])) + "'"});
                ok = false;
                break;
            }
        }
        // The store's own rule (a break's energy is never negative), checked here where the
        // line is known, so the caller gets a 422 naming it instead of a store failure.
        if (ok && v[4] < 0) {
            errors.push_back({field, "column energy must be >= 0, got '" + excerpt(std::string(cells[4])) + "'"});
            ok = false;
        }
        if (ok) rows.push_back({v[0], v[1], v[2], v[3], v[4]});
    }
    if (!header_seen) errors.push_back({"body", "empty catalogue: expected the header t,x,y,z,energy and rows"});
    else if (errors.empty() && rows.empty()) errors.push_back({"body", "the catalogue has a header but no events"});
    if (!errors.empty()) throw unprocessable("the catalogue is not valid CSV with columns t,x,y,z,energy", errors);
    return rows;
}

}  // namespace rockdem::jobs
