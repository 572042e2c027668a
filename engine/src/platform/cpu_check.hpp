#pragma once
// Refusing to run on a processor that lacks instructions the binary was compiled for. A native
// build (-march=native, ROCKDEM_NATIVE=ON) uses every vector extension of the build machine,
// e.g. AVX-512 in the batched beam kernel; started on an older processor it would die with
// SIGILL somewhere inside a step. Instead, before any other code of the program runs (an ELF
// constructor of the highest priority, in a file compiled for the x86-64 baseline), the
// features of the build are compared with the processor's, and the program stops with a
// message naming the missing ones (exit status 1). Portable builds need nothing beyond the
// baseline and always pass.
#include <cstddef>

namespace rockdem {

/// The extensions this build's flags allow, nullptr-terminated (cpu_target.cpp).
extern const char* const kBuildCpuFeatures[];

/// Whether the running processor has extension `name` (names as in kBuildCpuFeatures;
/// an unknown name counts as present).
bool cpu_has_feature(const char* name);

/// Writes into `missing` (at most `capacity`) the names of `required` (nullptr-terminated)
/// for which `has` is false; returns how many there are.
std::size_t missing_cpu_features(const char* const* required, bool (*has)(const char*), const char** missing,
                                 std::size_t capacity);

/// The refusal message for `count` missing names, NUL-terminated in `out` (truncated to `size`).
void format_cpu_refusal(const char* const* missing, std::size_t count, char* out, std::size_t size);

}  // namespace rockdem
