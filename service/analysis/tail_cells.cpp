#include "analysis/tail_cells.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace rockdem::analysis {

namespace {
int grid_slot(const TailCells& t, double lx, int cells) {
    return std::clamp(static_cast<int>((lx - t.grid_l0) / t.grid_width), 0, cells - 1);
}
}  // namespace

double TailCells::n() const { return std::accumulate(weight.begin(), weight.end(), 0.0); }


TailCells make_tail_cells(const SortedSample& s, double xmin, int max_cells) {
    const std::size_t from = s.lower(xmin);
    if (from >= s.size()) throw std::invalid_argument("make_tail_cells: no value ≥ xmin = " + std::to_string(xmin));
    auto x = s.values();
    auto lx = s.logs();
    TailCells t;
    t.xmin = xmin;
    t.discrete = s.discrete();
    t.below = static_cast<double>(from);
    t.max_x = x.back();
    std::size_t distinct = 0;
    for (std::size_t k = from; k < x.size(); ++k)
        if (k == from || x[k] != x[k - 1]) ++distinct;
    if (distinct <= static_cast<std::size_t>(std::max(1, max_cells))) {
        for (std::size_t k = from; k < x.size(); ++k) {
            if (k == from || x[k] != x[k - 1]) {
                t.log_x.push_back(lx[k]);
                t.weight.push_back(0);
            }
            t.weight.back() += 1;
        }
        return t;
    }
    t.grid_l0 = std::log(xmin);
    t.grid_width = (lx.back() - t.grid_l0) / max_cells * (1 + 1e-12);
    std::vector<double> sum(max_cells, 0), cnt(max_cells, 0);
    for (std::size_t k = from; k < x.size(); ++k) {
        int c = grid_slot(t, lx[k], max_cells);
        sum[c] += lx[k];
        cnt[c] += 1;
    }
    t.grid_to_cell.assign(max_cells, -1);
    for (int c = 0; c < max_cells; ++c)
        if (cnt[c] > 0) {
            t.grid_to_cell[c] = static_cast<int>(t.log_x.size());
            t.log_x.push_back(sum[c] / cnt[c]);
            t.weight.push_back(cnt[c]);
        }
    return t;
}

std::vector<double> cell_counts(const TailCells& cells, std::span<const double> values, double& below) {
    std::vector<double> counts(cells.log_x.size(), 0);
    below = 0;
    const int slots = static_cast<int>(cells.grid_to_cell.size());
    for (double v : values) {
        if (v < cells.xmin) {
            below += 1;
            continue;
        }
        const double lv = std::log(v);
        int k = -1;
        if (slots > 0) {
            k = cells.grid_to_cell[grid_slot(cells, lv, slots)];
        } else {
            // One cell per distinct value: its ln x is the same double std::log gave before.
            auto it = std::lower_bound(cells.log_x.begin(), cells.log_x.end(), lv);
            if (it != cells.log_x.end() && *it == lv) k = static_cast<int>(it - cells.log_x.begin());
        }
        if (k < 0)
            throw std::invalid_argument("cell_counts: value " + std::to_string(v) +
                                        " is not in the sample the cells were made from");
        counts[k] += 1;
    }
    return counts;
}

TailCells resample(const TailCells& cells, std::mt19937_64& rng) {
    TailCells r = cells;
    const double total = cells.below + cells.n();
    int64_t remaining = static_cast<int64_t>(std::llround(total));
    double mass_left = total;
    auto draw = [&](double w) -> double {
        if (remaining <= 0 || w <= 0) return 0;
        double p = std::min(1.0, w / mass_left);
        mass_left -= w;
        int64_t k = p >= 1 ? remaining : std::binomial_distribution<int64_t>(remaining, p)(rng);
        remaining -= k;
        return static_cast<double>(k);
    };
    r.below = draw(cells.below);
    for (std::size_t k = 0; k < cells.weight.size(); ++k) r.weight[k] = draw(cells.weight[k]);
    return r;
}

}  // namespace rockdem::analysis
