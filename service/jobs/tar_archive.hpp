#pragma once
// A POSIX ustar archive in memory: regular files only, read from disk in order. Enough for a
// download of a few generated files (the ParaView export) that any `tar` or ParaView user's
// archive tool unpacks; no compression, so no dependency.
#include <filesystem>
#include <string>
#include <vector>

namespace rockdem::jobs {

/// One archive member: `name` inside the archive (at most 100 bytes, no leading '/'), `path`
/// the file on disk whose bytes it holds.
struct TarMember {
    std::string name;
    std::filesystem::path path;
};

/// The archive bytes: a 512-byte header and the content padded to 512 bytes per member, then
/// two zero blocks. Throws std::invalid_argument for a bad name, std::runtime_error when a file
/// cannot be read.
std::string tar_archive(const std::vector<TarMember>& members, long long mtime_seconds);

}  // namespace rockdem::jobs
