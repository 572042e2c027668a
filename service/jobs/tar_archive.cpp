#include "jobs/tar_archive.hpp"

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

std::string tar_archive(const std::vector<TarMember>& members, long long mtime_seconds) {
    std::string out;
    for (const auto& m : members) {
        if (m.name.empty() || m.name.size() > 100 || m.name.front() == '/')
            throw std::invalid_argument("tar member name '" + m.name + "' must be 1 to 100 bytes, relative");
        std::ifstream in(m.path, std::ios::binary);
        if (!in) throw std::runtime_error("cannot read " + m.path.string() + " for the archive");
        std::string content{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
        if (in.bad()) throw std::runtime_error("reading " + m.path.string() + " failed");
        out += header(m.name, content.size(), mtime_seconds);
        out += content;
        out.append((kBlock - content.size() % kBlock) % kBlock, '\0');
    }
    out.append(2 * kBlock, '\0');
    return out;
}

}  // namespace rockdem::jobs
