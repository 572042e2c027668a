#include "analysis/bursts.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "rockdem/enum_names.hpp"

namespace rockdem {
template <>
struct EnumNames<analysis::BurstPhase> {  // the bursts.phase column's and the answers' words
    static constexpr std::array<std::string_view, 2> names{"pre", "post"};
};
}  // namespace rockdem

namespace rockdem::analysis {

const char* phase_name(BurstPhase p) { return c_name_of(p); }

namespace {

// Accumulates one burst from its breaks in time order.
struct BurstBuilder {
    Burst b;
    double sx = 0, sy = 0, sz = 0;

    void start(const EventPoint& e) {
        b = Burst{};
        b.first_t = b.last_t = e.t;
        b.strain = e.strain;
        sx = sy = sz = 0;
        add(e);
    }
    void add(const EventPoint& e) {
        ++b.size;
        b.energy += e.energy;
        b.last_t = e.t;
        sx += e.x, sy += e.y, sz += e.z;
    }
    Burst finish(int64_t index, const std::optional<Peak>& peak) {
        const double n = static_cast<double>(b.size);
        b.index = index;
        b.duration = b.last_t - b.first_t;
        b.x = sx / n, b.y = sy / n, b.z = sz / n;
        if (peak) b.phase = b.first_t < static_cast<double>(peak->step) ? BurstPhase::pre : BurstPhase::post;
        return b;
    }
};

}  // namespace

namespace {

void check_tc(double tc) {
    if (!(tc > 0) || !std::isfinite(tc)) throw std::invalid_argument("find_bursts: tc = " + std::to_string(tc) + " must be > 0");
}

void check_length(const char* name, double v) {
    if (!(v > 0) || !std::isfinite(v))
        throw std::invalid_argument(std::string("find_bursts: ") + name + " = " + std::to_string(v) + " must be a finite number > 0");
}

// The events in time order: a stable order of indices, or none when already sorted (the store
// hands events out in time order).
struct TimeOrder {
    std::span<const EventPoint> events;
    std::vector<uint32_t> order;
    bool sorted = true;

    explicit TimeOrder(std::span<const EventPoint> e) : events(e) {
        sorted = std::is_sorted(e.begin(), e.end(), [](auto& a, auto& b) { return a.t < b.t; });
        if (!sorted) {
            order.resize(e.size());
            std::iota(order.begin(), order.end(), 0u);
            std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return e[a].t < e[b].t; });
        }
    }
    std::size_t index(std::size_t k) const { return sorted ? k : order[k]; }
    const EventPoint& operator[](std::size_t k) const { return events[index(k)]; }
    std::size_t size() const { return events.size(); }
};

void fill_waits(std::vector<Burst>& out) {
    for (std::size_t k = 0; k < out.size(); ++k) {
        if (k > 0) out[k].wait_before = out[k].first_t - out[k - 1].last_t;
        if (k + 1 < out.size()) out[k].wait_after = out[k + 1].first_t - out[k].last_t;
    }
}

std::vector<Burst> temporal_bursts(const TimeOrder& at, double tc, const std::optional<Peak>& peak) {
    std::vector<Burst> out;
    // Count first so the catalogue is allocated once (a 10^6-event run has ~4·10^5 bursts).
    std::size_t count = 1;
    for (std::size_t k = 1; k < at.size(); ++k) count += at[k].t - at[k - 1].t >= tc;
    out.reserve(count);

    BurstBuilder cur;
    cur.start(at[0]);
    for (std::size_t k = 1; k < at.size(); ++k) {
        const EventPoint& e = at[k];
        if (e.t - cur.b.last_t < tc) {
            cur.add(e);
        } else {
            out.push_back(cur.finish(static_cast<int64_t>(out.size()), peak));
            cur.start(e);
        }
    }
    out.push_back(cur.finish(static_cast<int64_t>(out.size()), peak));
    fill_waits(out);
    return out;
}

struct UnionFind {
    std::vector<uint32_t> parent;
    explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    uint32_t find(uint32_t a) {
        while (parent[a] != a) a = parent[a] = parent[parent[a]];
        return a;
    }
    // The smaller root wins, so a component's root is its earliest member.
    void unite(uint32_t a, uint32_t b) {
        a = find(a), b = find(b);
        if (a == b) return;
        if (a < b) parent[b] = a;
        else parent[a] = b;
    }
};

// Cubic cells of side `h`; a key packs three cell coordinates (21 bits each). Distant cells
// may share a key: every candidate is checked by its distance, so that only costs time.
struct CellGrid {
    double h;
    static int64_t cell(double v, double h) {
        double c = std::floor(v / h);
        return static_cast<int64_t>(std::clamp(c, -4.0e18, 4.0e18));
    }
    static uint64_t key(int64_t i, int64_t j, int64_t k) {
        constexpr uint64_t m = (1u << 21) - 1;
        return ((static_cast<uint64_t>(i) & m) << 42) | ((static_cast<uint64_t>(j) & m) << 21) | (static_cast<uint64_t>(k) & m);
    }
    // Calls f(key) for the 27 cells around p.
    template <class F>
    void around(const EventPoint& p, F&& f) const {
        const int64_t i = cell(p.x, h), j = cell(p.y, h), k = cell(p.z, h);
        for (int64_t a = -1; a <= 1; ++a)
            for (int64_t b = -1; b <= 1; ++b)
                for (int64_t c = -1; c <= 1; ++c) f(key(i + a, j + b, k + c));
    }
    uint64_t key_of(const EventPoint& p) const { return key(cell(p.x, h), cell(p.y, h), cell(p.z, h)); }
};

double distance2(const EventPoint& a, const EventPoint& b) {
    const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    return dx * dx + dy * dy + dz * dz;
}

// Labels in time order (position k of `at`): the connected components of the graph linking
// breaks closer than tc in time and rc in space. The sweep keeps the breaks of the last tc in a
// grid of cells of side rc; a new break is linked to those within rc among the 27 cells around it.
std::vector<int64_t> spatial_labels_in_time_order(const TimeOrder& at, double tc, double rc) {
    const std::size_t n = at.size();
    UnionFind uf(n);
    struct Cell {
        std::vector<uint32_t> members;  ///< time order; members before `head` have expired
        std::size_t head = 0;
    };
    std::unordered_map<uint64_t, Cell> cells;
    const CellGrid grid{rc};
    const double rc2 = rc * rc;
    std::size_t oldest = 0;  // the first position still within tc of the current break
    for (std::size_t k = 0; k < n; ++k) {
        const EventPoint& e = at[k];
        for (; oldest < k && !(e.t - at[oldest].t < tc); ++oldest) {
            auto it = cells.find(grid.key_of(at[oldest]));
            // Expiry and insertion both run in time order: the oldest member of its cell is it.
            if (++it->second.head == it->second.members.size()) cells.erase(it);
        }
        grid.around(e, [&](uint64_t key) {
            auto it = cells.find(key);
            if (it == cells.end()) return;
            const auto& m = it->second.members;
            for (std::size_t q = it->second.head; q < m.size(); ++q)
                if (distance2(e, at[m[q]]) < rc2) uf.unite(static_cast<uint32_t>(k), m[q]);
        });
        cells[grid.key_of(e)].members.push_back(static_cast<uint32_t>(k));
    }
    // Number the components by their first break (the root is the earliest member).
    std::vector<int64_t> label(n, -1);
    int64_t next = 0;
    for (std::size_t k = 0; k < n; ++k) {
        const uint32_t r = uf.find(static_cast<uint32_t>(k));
        if (label[r] < 0) label[r] = next++;
        label[k] = label[r];
    }
    return label;
}

std::vector<int64_t> temporal_labels_in_time_order(const TimeOrder& at, double tc) {
    std::vector<int64_t> label(at.size());
    int64_t b = 0;
    for (std::size_t k = 0; k < at.size(); ++k) {
        if (k > 0 && at[k].t - at[k - 1].t >= tc) ++b;
        label[k] = b;
    }
    return label;
}

}  // namespace

std::vector<Burst> find_bursts(std::span<const EventPoint> events, double tc, const std::optional<Peak>& peak) {
    check_tc(tc);
    if (events.empty()) return {};
    return temporal_bursts(TimeOrder(events), tc, peak);
}

std::vector<Burst> find_bursts(std::span<const EventPoint> events, const BurstDefinition& def,
                               const std::optional<Peak>& peak) {
    if (!def.rc) return find_bursts(events, def.tc, peak);
    check_tc(def.tc);
    check_length("rc", *def.rc);
    if (events.empty()) return {};
    const TimeOrder at(events);
    const auto label = spatial_labels_in_time_order(at, def.tc, *def.rc);
    // Each burst's breaks are added in time order, so its fields mean what they mean for
    // temporal bursts.
    std::vector<BurstBuilder> builders;
    for (std::size_t k = 0; k < at.size(); ++k) {
        const auto l = static_cast<std::size_t>(label[k]);
        if (l == builders.size()) builders.emplace_back().start(at[k]);
        else builders[l].add(at[k]);
    }
    std::vector<Burst> out;
    out.reserve(builders.size());
    for (auto& b : builders) out.push_back(b.finish(static_cast<int64_t>(out.size()), peak));
    fill_waits(out);
    return out;
}

std::vector<int64_t> burst_labels(std::span<const EventPoint> events, const BurstDefinition& def) {
    check_tc(def.tc);
    if (def.rc) check_length("rc", *def.rc);
    if (events.empty()) return {};
    const TimeOrder at(events);
    const auto in_time = def.rc ? spatial_labels_in_time_order(at, def.tc, *def.rc) : temporal_labels_in_time_order(at, def.tc);
    std::vector<int64_t> out(events.size());
    for (std::size_t k = 0; k < at.size(); ++k) out[at.index(k)] = in_time[k];
    return out;
}

namespace {
// Single-linkage clusters of `members` at linking length `link` (pairs closer than link, strict).
int64_t count_clusters(std::span<const EventPoint> events, std::span<const uint32_t> members, double link) {
    const std::size_t n = members.size();
    if (n <= 1) return static_cast<int64_t>(n);
    UnionFind uf(n);
    const double l2 = link * link;
    if (n <= 16) {  // small bursts (most of them): all pairs
        for (std::size_t a = 0; a < n; ++a)
            for (std::size_t b = a + 1; b < n; ++b)
                if (distance2(events[members[a]], events[members[b]]) < l2) uf.unite(static_cast<uint32_t>(a), static_cast<uint32_t>(b));
    } else {
        const CellGrid grid{link};
        std::unordered_map<uint64_t, std::vector<uint32_t>> cells;
        for (std::size_t a = 0; a < n; ++a) {
            const EventPoint& e = events[members[a]];
            grid.around(e, [&](uint64_t key) {
                auto it = cells.find(key);
                if (it == cells.end()) return;
                for (uint32_t b : it->second)
                    if (distance2(e, events[members[b]]) < l2) uf.unite(static_cast<uint32_t>(a), b);
            });
            cells[grid.key_of(e)].push_back(static_cast<uint32_t>(a));
        }
    }
    int64_t roots = 0;
    for (std::size_t a = 0; a < n; ++a) roots += uf.find(static_cast<uint32_t>(a)) == a;
    return roots;
}
}  // namespace

void add_burst_shapes(std::span<const EventPoint> events, std::span<const int64_t> labels, std::span<Burst> bursts,
                      std::optional<double> link) {
    if (link) check_length("link", *link);
    if (labels.size() != events.size()) throw std::invalid_argument("add_burst_shapes: one label per event expected");
    // Members of each burst, by a counting sort on the labels.
    std::vector<std::size_t> start(bursts.size() + 1, 0);
    for (int64_t l : labels) {
        if (l < 0 || static_cast<std::size_t>(l) >= bursts.size())
            throw std::invalid_argument("add_burst_shapes: label " + std::to_string(l) + " names no burst");
        ++start[static_cast<std::size_t>(l) + 1];
    }
    for (std::size_t b = 0; b < bursts.size(); ++b) {
        if (static_cast<int64_t>(start[b + 1]) != bursts[b].size)
            throw std::invalid_argument("add_burst_shapes: burst " + std::to_string(b) + " has " +
                                        std::to_string(bursts[b].size) + " breaks, the labels " +
                                        std::to_string(start[b + 1]));
        start[b + 1] += start[b];
    }
    std::vector<uint32_t> members(events.size());
    {
        auto fill = start;
        for (std::size_t i = 0; i < events.size(); ++i) members[fill[static_cast<std::size_t>(labels[i])]++] = static_cast<uint32_t>(i);
    }
    for (std::size_t b = 0; b < bursts.size(); ++b) {
        std::span<const uint32_t> m(members.data() + start[b], start[b + 1] - start[b]);
        Burst& B = bursts[b];
        double s = 0;  // about the stored centroid: two passes, no cancellation for compact bursts
        for (uint32_t i : m) {
            const double dx = events[i].x - B.x, dy = events[i].y - B.y, dz = events[i].z - B.z;
            s += dx * dx + dy * dy + dz * dz;
        }
        B.rg = std::sqrt(s / static_cast<double>(m.size()));
        if (link) B.clusters = count_clusters(events, m, *link);
        else B.clusters.reset();
    }
}

}  // namespace rockdem::analysis
