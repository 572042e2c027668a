#include "rockdem/version.hpp"

#include <cmath>

#include "rockdem/enum_names.hpp"
#include "rockdem/events.hpp"
#include "rockdem/params.hpp"
#include "rockdem_build_info.h"

namespace rockdem {

const char* version() { return ROCKDEM_VERSION; }
const char* git_commit() { return ROCKDEM_GIT_COMMIT; }
const char* build_flags() { return ROCKDEM_BUILD_FLAGS; }

const char* phase_name(Phase p) { return c_name_of(p); }

double SampleParams::scale() const { return std::cbrt(static_cast<double>(particles) / 20000.0); }

}  // namespace rockdem
