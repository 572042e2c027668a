#pragma once
// Plain inputs of the projections: what the analysis needs of a break event and of the
// constitutive curve, independent of where they are stored (SQLite, an imported CSV, a test).
#include <cstdint>
#include <limits>

namespace rockdem::analysis {

/// One break event (docs/model.md §7.1), reduced to what bursts and statistics use.
struct EventPoint {
    double t = 0;           ///< time: integration step (simulated) or the catalogue's own unit
    double x = 0, y = 0, z = 0;  ///< position, R_min (simulated) or the catalogue's unit
    double energy = 0;      ///< released energy U (§3.5), code units
    /// The sample's macroscopic strain at t; NaN when unknown (imported catalogues).
    double strain = std::numeric_limits<double>::quiet_NaN();
};

/// One point of the constitutive curve (docs/model.md §6.3): stress compression-positive.
struct CurveRow {
    int64_t step = 0;
    double strain = 0;
    double stress = 0;
};

}  // namespace rockdem::analysis
