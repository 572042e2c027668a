#include "rockdem/version.hpp"

#include <cmath>

#include "rockdem/events.hpp"
#include "rockdem/params.hpp"
#include "rockdem_build_info.h"

namespace rockdem {

const char* version() { return ROCKDEM_VERSION; }
const char* git_commit() { return ROCKDEM_GIT_COMMIT; }
const char* build_flags() { return ROCKDEM_BUILD_FLAGS; }

const char* phase_name(Phase p) {
    switch (p) {
        case Phase::preparing: return "preparing";
        case Phase::bonding: return "bonding";
        case Phase::loading: return "loading";
        case Phase::done: return "done";
    }
    return "unknown";
}

double SampleParams::scale() const { return std::cbrt(static_cast<double>(particles) / 20000.0); }

}  // namespace rockdem
