// The start-up check of cpu_check.hpp. This file is compiled for the x86-64 baseline
// (engine/CMakeLists.txt), and uses only C library calls and functions of its own: an inline
// function or template from a C++ header could be merged at link time with a copy compiled for
// the native target, and run an instruction the processor lacks before the check is done.
#include "platform/cpu_check.hpp"

#include <cstring>
#include <unistd.h>

namespace rockdem {

bool cpu_has_feature(const char* name) {
    // __builtin_cpu_supports takes string literals only.
#define ROCKDEM_FEATURE(lit) \
    if (std::strcmp(name, lit) == 0) return __builtin_cpu_supports(lit) != 0;
    ROCKDEM_FEATURE("sse3")
    ROCKDEM_FEATURE("ssse3")
    ROCKDEM_FEATURE("sse4.1")
    ROCKDEM_FEATURE("sse4.2")
    ROCKDEM_FEATURE("popcnt")
    ROCKDEM_FEATURE("avx")
    ROCKDEM_FEATURE("avx2")
    ROCKDEM_FEATURE("fma")
    ROCKDEM_FEATURE("f16c")
    ROCKDEM_FEATURE("bmi")
    ROCKDEM_FEATURE("bmi2")
    ROCKDEM_FEATURE("lzcnt")
    ROCKDEM_FEATURE("movbe")
    ROCKDEM_FEATURE("avx512f")
    ROCKDEM_FEATURE("avx512dq")
    ROCKDEM_FEATURE("avx512cd")
    ROCKDEM_FEATURE("avx512bw")
    ROCKDEM_FEATURE("avx512vl")
    ROCKDEM_FEATURE("avx512ifma")
    ROCKDEM_FEATURE("avx512vbmi")
    ROCKDEM_FEATURE("avx512vbmi2")
    ROCKDEM_FEATURE("avx512vnni")
    ROCKDEM_FEATURE("avx512bitalg")
    ROCKDEM_FEATURE("avx512vpopcntdq")
    ROCKDEM_FEATURE("avx512bf16")
    ROCKDEM_FEATURE("avx512fp16")
    ROCKDEM_FEATURE("avx512vp2intersect")
#undef ROCKDEM_FEATURE
    return true;
}

std::size_t missing_cpu_features(const char* const* required, bool (*has)(const char*), const char** missing,
                                 std::size_t capacity) {
    std::size_t count = 0;
    for (const char* const* f = required; *f != nullptr; ++f)
        if (!has(*f)) {
            if (count < capacity) missing[count] = *f;
            ++count;
        }
    return count;
}

namespace {
/// Appends `s` at out[*at] within `size` (keeping room for the NUL).
void append(char* out, std::size_t size, std::size_t* at, const char* s) {
    for (; *s != '\0' && *at + 1 < size; ++s) out[(*at)++] = *s;
    out[*at] = '\0';
}
}  // namespace

void format_cpu_refusal(const char* const* missing, std::size_t count, char* out, std::size_t size) {
    if (size == 0) return;
    std::size_t at = 0;
    out[0] = '\0';
    append(out, size, &at, "rockdem: this binary was compiled for processor instructions that this processor lacks (");
    for (std::size_t k = 0; k < count; ++k) {
        if (k > 0) append(out, size, &at, ", ");
        append(out, size, &at, missing[k]);
    }
    append(out, size, &at,
           "); it would stop with an illegal instruction. Build it on this machine, or build a portable binary "
           "(cmake -DROCKDEM_NATIVE=OFF, or ROCKDEM_NATIVE=OFF bash deploy/build.sh).\n");
}

namespace {
// Priority 101: before every C++ static initialiser of the program (default priority 65535),
// which may already use the native target's instructions.
__attribute__((constructor(101))) void refuse_foreign_processor() {
    __builtin_cpu_init();  // needed before __builtin_cpu_supports in a constructor
    const char* missing[64];
    const std::size_t count = missing_cpu_features(kBuildCpuFeatures, cpu_has_feature, missing, 64);
    if (count == 0) return;
    char message[1024];
    format_cpu_refusal(missing, count < 64 ? count : 64, message, sizeof message);
    const ssize_t written = write(2, message, std::strlen(message));
    (void)written;
    _exit(1);
}
}  // namespace

// Referenced by the link option of rockdem_engine (engine/CMakeLists.txt), so that every program
// linking the engine carries this file and its constructor.
extern "C" {
extern const int rockdem_cpu_check_anchor;
const int rockdem_cpu_check_anchor = 1;
}

}  // namespace rockdem
