#pragma once
namespace rockdem {
/// The release version, e.g. "0.1.0".
const char* version();
/// The git commit the binary was built from, or "unknown".
const char* git_commit();
}  // namespace rockdem
