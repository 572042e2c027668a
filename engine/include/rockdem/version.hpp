#pragma once
namespace rockdem {
/// The release version, e.g. "0.1.0".
const char* version();
/// The git commit the binary was built from, or "unknown".
const char* git_commit();
/// The compiler, build type and flags the binary was built with (e.g. whether -march=native).
const char* build_flags();
}  // namespace rockdem
