#pragma once
// A prepared specimen as a plain value: what sample preparation produces, what the loading
// phase consumes, and what the store saves. Particles are indexed by dense ids 0..N-1.
#include <cstdint>
#include <string>
#include <vector>

#include "rockdem/vec3.hpp"

namespace rockdem {

/// One cemented bond, i < j (docs/model.md §2.3, §3.1).
struct Bond {
    int32_t i = 0, j = 0;
    double rest_length = 0;  ///< L0 in R_min: centre distance at bonding
    double radius = 0;       ///< r_b in R_min: λ min(R_i, R_j)
};

/// Figures measured on the sample (docs/model.md §2.1/§2.2), for README, store and page.
struct SampleFigures {
    int64_t particles = 0;
    int64_t beams = 0;
    double porosity = 0;            ///< 1 − ΣV_i / V_cyl with V_cyl = π (D/2)² H
    double mean_contacts = 0;       ///< ⟨n_c⟩ = 2 beams / N
    std::vector<int64_t> contact_histogram;  ///< [n] = particles with n beams
    std::vector<double> radius_bin_edges;    ///< log bins of R
    std::vector<double> radius_density;      ///< measured p(R) per bin
    std::vector<double> radius_target;       ///< target p(R) per bin (the paper's form)
    double final_height = 0;        ///< max(z + R) after trimming
    int64_t deposition_steps = 0;
    double wall_seconds = 0;        ///< preparation wall time
    std::string method;             ///< "dynamic", "geometric" or "file"
    // Added by sample preparation:
    int64_t triangulation_edges = 0;  ///< edges of the triangulation the beams were chosen from
    int64_t added_contacts = 0;     ///< contact network: overlapping pairs that were no Delaunay edge
    double max_overlap = 0;         ///< max over overlapping pairs of ξ/min(R_i, R_j)
    double contact_tail_rate = 0;   ///< λ of the least-squares fit ln p(n_c) = a − λ n_c for n_c > 3
    bool relaxed = true;            ///< deposition met the §2.2 rest criterion (false: step cap hit)
    int64_t inserted = 0;           ///< particles sedimented before trimming at H
};

struct Sample {
    std::vector<Vec3> position;     ///< particle centres, cylinder axis z, base at z = 0
    std::vector<double> radius;     ///< R_i in R_min (smallest = 1 for prepared samples)
    std::vector<Bond> bonds;
    double diameter = 0;            ///< container D
    double height = 0;              ///< container H
    SampleFigures figures;

    std::size_t size() const { return radius.size(); }
};

}  // namespace rockdem
