#pragma once
// A POSIX ustar archive of files on disk, produced piece by piece: regular files only, in
// order. Enough for a download of a few generated files (the ParaView export) that any `tar`
// or ParaView user's archive tool unpacks; no compression, so no dependency. Its size is known
// before the first byte (from the files' sizes), so it can be sent with a Content-Length, and
// it is never held in memory whole.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace rockdem::jobs {

/// One archive member: `name` inside the archive (at most 100 bytes, no leading '/'), `path`
/// the file on disk whose bytes it holds.
struct TarMember {
    std::string name;
    std::filesystem::path path;
};

class TarStream {
public:
    /// Checks the names and takes the files' sizes now: the files must not change until the
    /// archive is read. Throws std::invalid_argument for a bad name, std::runtime_error when a
    /// file cannot be read.
    TarStream(std::vector<TarMember> members, long long mtime_seconds);

    /// The archive's size in bytes: a 512-byte header and the content padded to 512 bytes per
    /// member, then two zero blocks.
    std::uint64_t size() const { return size_; }

    /// Appends the next at most `max_bytes` of the archive to `out`; false once all of it has
    /// been given. Throws std::runtime_error when a file cannot be read or changed size.
    bool next(std::string& out, std::size_t max_bytes = 1 << 16);

private:
    std::vector<TarMember> members_;
    std::vector<std::uint64_t> sizes_;
    long long mtime_;
    std::uint64_t size_ = 0;
    std::size_t member_ = 0;    ///< the member being written
    std::uint64_t done_ = 0;    ///< bytes of its content given so far
    bool header_given_ = false;
    bool finished_ = false;
    std::ifstream in_;
};

/// The whole archive in memory (small archives; tests).
std::string tar_archive(const std::vector<TarMember>& members, long long mtime_seconds);

}  // namespace rockdem::jobs
