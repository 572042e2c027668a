#include "jobs/tar_archive.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace rockdem::jobs {

namespace {

constexpr std::size_t kBlock = 512;

/// `value` as `width - 1` octal digits and a NUL, the ustar numeric field format.
void put_octal(char* field, std::size_t width, unsigned long long value) {
    std::snprintf(field, width, "%0*llo", static_cast<int>(width - 1), value);
}

std::string header(const std::string& name, unsigned long long size, long long mtime) {
    std::string h(kBlock, '\0');
    char* b = h.data();
    std::memcpy(b, name.data(), name.size());    // name[100]
    put_octal(b + 100, 8, 0644);                 // mode
    put_octal(b + 108, 8, 0);                    // uid
    put_octal(b + 116, 8, 0);                    // gid
    put_octal(b + 124, 12, size);                // size
    put_octal(b + 136, 12, static_cast<unsigned long long>(mtime < 0 ? 0 : mtime));
    std::memset(b + 148, ' ', 8);                // checksum counts as spaces while summed
    b[156] = '0';                                // regular file
    std::memcpy(b + 257, "ustar", 6);            // magic "ustar\0"
    std::memcpy(b + 263, "00", 2);               // version
    unsigned sum = 0;
    for (unsigned char c : h) sum += c;
    std::snprintf(b + 148, 8, "%06o", sum);      // six digits, NUL, then the space kept
    b[155] = ' ';
    return h;
}

}  // namespace

TarStream::TarStream(std::vector<TarMember> members, long long mtime_seconds)
    : members_(std::move(members)), mtime_(mtime_seconds) {
    for (const auto& m : members_) {
        if (m.name.empty() || m.name.size() > 100 || m.name.front() == '/')
            throw std::invalid_argument("tar member name '" + m.name + "' must be 1 to 100 bytes, relative");
        std::error_code ec;
        auto bytes = std::filesystem::file_size(m.path, ec);
        if (ec) throw std::runtime_error("cannot read " + m.path.string() + " for the archive: " + ec.message());
        sizes_.push_back(bytes);
        size_ += kBlock + bytes + (kBlock - bytes % kBlock) % kBlock;
    }
    size_ += 2 * kBlock;
}

bool TarStream::next(std::string& out, std::size_t max_bytes) {
    if (finished_) return false;
    const std::size_t start = out.size();
    while (out.size() - start < max_bytes) {
        if (member_ == members_.size()) {
            out.append(2 * kBlock, '\0');
            finished_ = true;
            return false;
        }
        const auto& m = members_[member_];
        const std::uint64_t bytes = sizes_[member_];
        if (!header_given_) {
            in_ = std::ifstream(m.path, std::ios::binary);
            if (!in_) throw std::runtime_error("cannot read " + m.path.string() + " for the archive");
            out += header(m.name, bytes, mtime_);
            header_given_ = true;
            done_ = 0;
            continue;
        }
        const std::size_t room = max_bytes - (out.size() - start);
        const auto want = static_cast<std::size_t>(std::min<std::uint64_t>(room, bytes - done_));
        if (want > 0) {
            const std::size_t at = out.size();
            out.resize(at + want);
            in_.read(out.data() + at, static_cast<std::streamsize>(want));
            if (static_cast<std::size_t>(in_.gcount()) != want)
                throw std::runtime_error("reading " + m.path.string() + " for the archive failed (did it change?)");
            done_ += want;
        }
        if (done_ == bytes) {
            out.append((kBlock - bytes % kBlock) % kBlock, '\0');
            in_.close();
            header_given_ = false;
            ++member_;
        }
    }
    return true;
}

std::string tar_archive(const std::vector<TarMember>& members, long long mtime_seconds) {
    TarStream tar(members, mtime_seconds);
    std::string out;
    while (tar.next(out)) {
    }
    return out;
}

}  // namespace rockdem::jobs
