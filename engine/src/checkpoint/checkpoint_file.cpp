#include "checkpoint/checkpoint_file.hpp"

#include <cerrno>
#include <fstream>
#include <iterator>

#include <fcntl.h>
#include <unistd.h>

#include "rockdem/version.hpp"

namespace rockdem {

uint64_t fnv1a64(const void* data, std::size_t bytes, uint64_t h) {
    const auto* c = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k) {
        h ^= c[k];
        h *= 1099511628211ull;
    }
    return h;
}

uint64_t sample_fingerprint(const Sample& s) {
    uint64_t h = fnv1a64(s.position.data(), s.position.size() * sizeof(Vec3));
    h = fnv1a64(s.radius.data(), s.radius.size() * sizeof(double), h);
    for (const Bond& b : s.bonds) {
        h = fnv1a64(&b.i, sizeof b.i, h);
        h = fnv1a64(&b.j, sizeof b.j, h);
        h = fnv1a64(&b.rest_length, sizeof b.rest_length, h);
        h = fnv1a64(&b.radius, sizeof b.radius, h);
    }
    h = fnv1a64(&s.diameter, sizeof s.diameter, h);
    return fnv1a64(&s.height, sizeof s.height, h);
}

std::string product_fingerprint() {
    return std::string("rockdem ") + version() + " commit " + git_commit() + " built " + build_flags();
}

CheckpointHeader read_checkpoint_header(const std::filesystem::path& file) {
    return checkpoint::read_checkpoint_file(file).header;
}

CheckpointHeader verify_checkpoint(const std::filesystem::path& file, const CheckpointIdentity& expected, int lanes) {
    CheckpointHeader h = read_checkpoint_header(file);
    checkpoint::check_identity(h, expected, lanes, file);
    return h;
}

namespace checkpoint {

namespace {

constexpr char kMagic[8] = {'R', 'K', 'D', 'M', 'C', 'K', 'P', 'T'};

std::string header_bytes(const CheckpointHeader& h) {
    std::string b(kMagic, sizeof kMagic);
    auto put = [&b](const auto& v) { b.append(reinterpret_cast<const char*>(&v), sizeof v); };
    put(h.format);
    put(static_cast<uint32_t>(h.product.size()));
    b += h.product;
    put(h.sample_hash);
    put(h.config_hash);
    put(h.lanes);
    put(h.step);
    put(h.breaks);
    put(h.payload_bytes);
    put(h.checksum);
    put(fnv1a64(b.data(), b.size()));
    return b;
}

[[noreturn]] void system_error(const std::string& what, const std::filesystem::path& p) {
    throw std::runtime_error("checkpoint: cannot " + what + " '" + p.string() + "': " + std::strerror(errno));
}

void write_all(int fd, const char* p, std::size_t n, const std::filesystem::path& file) {
    while (n > 0) {
        const ssize_t w = ::write(fd, p, n);
        if (w < 0) {
            if (errno == EINTR) continue;
            system_error("write", file);
        }
        p += w;
        n -= static_cast<std::size_t>(w);
    }
}

std::string hex(uint64_t v) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
    return buf;
}

}  // namespace

uint64_t write_checkpoint_file(const std::filesystem::path& file, const CheckpointHeader& header,
                               const std::string& payload) {
    CheckpointHeader h = header;
    h.format = kCheckpointFormat;
    h.payload_bytes = payload.size();
    h.checksum = fnv1a64(payload.data(), payload.size());
    const std::string head = header_bytes(h);
    const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
    const std::filesystem::path tmp = file.string() + ".tmp" + std::to_string(::getpid());
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) system_error("create", tmp);
    try {
        write_all(fd, head.data(), head.size(), tmp);
        write_all(fd, payload.data(), payload.size(), tmp);
        if (::fsync(fd) != 0) system_error("fsync", tmp);
    } catch (...) {
        ::close(fd);
        ::unlink(tmp.c_str());
        throw;
    }
    if (::close(fd) != 0) {
        ::unlink(tmp.c_str());
        system_error("close", tmp);
    }
    if (::rename(tmp.c_str(), file.c_str()) != 0) {
        ::unlink(tmp.c_str());
        system_error("rename into", file);
    }
    // The rename is durable only once the directory entry is.
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd < 0) system_error("open the directory of", file);
    const int rc = ::fsync(dfd);
    ::close(dfd);
    if (rc != 0) system_error("fsync the directory of", file);
    return head.size() + payload.size();
}

CheckpointContents read_checkpoint_file(const std::filesystem::path& file) {
    const std::string name = "checkpoint '" + file.string() + "'";
    std::ifstream in(file, std::ios::binary);
    if (!in) throw CheckpointError(name + " cannot be read: " + std::strerror(errno));
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::string_view rest(bytes);
    auto take = [&](void* out, std::size_t n, const char* what) {
        if (rest.size() < n) throw CheckpointError(name + " is truncated (it ends inside the header's " + what + ")");
        std::memcpy(out, rest.data(), n);
        rest.remove_prefix(n);
    };
    char magic[8];
    take(magic, sizeof magic, "magic");
    if (std::memcmp(magic, kMagic, sizeof magic) != 0) throw CheckpointError(name + " is not a rockdem checkpoint");
    CheckpointContents c;
    CheckpointHeader& h = c.header;
    take(&h.format, sizeof h.format, "format");
    if (h.format != kCheckpointFormat)
        throw CheckpointError(name + " has format version " + std::to_string(h.format) + "; this rockdem reads version " +
                              std::to_string(kCheckpointFormat));
    uint32_t n = 0;
    take(&n, sizeof n, "product length");
    if (n > 4096) throw CheckpointError(name + " is corrupted (bad product length)");
    if (n > rest.size()) throw CheckpointError(name + " is truncated (it ends inside the header's product)");
    h.product.assign(rest.data(), n);
    rest.remove_prefix(n);
    take(&h.sample_hash, sizeof h.sample_hash, "sample hash");
    take(&h.config_hash, sizeof h.config_hash, "configuration hash");
    take(&h.lanes, sizeof h.lanes, "threads");
    take(&h.step, sizeof h.step, "step");
    take(&h.breaks, sizeof h.breaks, "break count");
    take(&h.payload_bytes, sizeof h.payload_bytes, "payload length");
    take(&h.checksum, sizeof h.checksum, "checksum");
    const std::size_t covered = bytes.size() - rest.size();
    uint64_t head_sum = 0;
    take(&head_sum, sizeof head_sum, "header checksum");
    if (head_sum != fnv1a64(bytes.data(), covered))
        throw CheckpointError(name + " is corrupted (header checksum mismatch)");
    if (rest.size() != h.payload_bytes)
        throw CheckpointError(name + (rest.size() < h.payload_bytes ? " is truncated" : " has trailing bytes") + " (" +
                              std::to_string(rest.size()) + " payload bytes, the header says " +
                              std::to_string(h.payload_bytes) + ")");
    const uint64_t sum = fnv1a64(rest.data(), rest.size());
    if (sum != h.checksum)
        throw CheckpointError(name + " is corrupted (payload checksum " + hex(sum) + ", the header says " +
                              hex(h.checksum) + ")");
    c.payload.assign(rest.data(), rest.size());
    return c;
}

void check_identity(const CheckpointHeader& h, const CheckpointIdentity& expected, int lanes,
                    const std::filesystem::path& file) {
    const std::string name = "checkpoint '" + file.string() + "'";
    if (h.product != expected.product)
        throw CheckpointError(name + " was written by another binary (" + h.product + "); this is " + expected.product +
                              ": another build may round differently, so it is not resumed");
    if (h.sample_hash != expected.sample_hash)
        throw CheckpointError(name + " belongs to another sample (hash " + hex(h.sample_hash) + ", the run's is " +
                              hex(expected.sample_hash) + ")");
    if (h.config_hash != expected.config_hash)
        throw CheckpointError(name + " belongs to another configuration (hash " + hex(h.config_hash) +
                              ", the run's is " + hex(expected.config_hash) + ")");
    if (h.lanes != lanes)
        throw CheckpointError(name + " was written with " + std::to_string(h.lanes) + " threads, the run has " +
                              std::to_string(lanes) + " (results depend on the thread count)");
}

}  // namespace checkpoint
}  // namespace rockdem
