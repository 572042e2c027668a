#pragma once
// The checkpoint file: a fixed header, then the payload (named sections written by the state's
// owners through ByteWriter). Layout, little-endian, no padding:
//   "RKDMCKPT"  u32 format  u32 n + n bytes product  u64 sample_hash  u64 config_hash
//   i32 lanes  i64 step  i64 breaks  u64 payload_bytes  u64 payload_checksum  u64 header_checksum
//   payload (payload_bytes)
// Both checksums are FNV-1a 64. The payload is a sequence of sections `u32 n + n bytes name,
// u64 bytes, bytes`; a reader asks for each by name, so a missing, reordered or resized
// section is refused with its name, never read as something else.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "rockdem/checkpoint.hpp"

namespace rockdem::checkpoint {

class ByteWriter {
public:
    template <class T>
    void value(const char* name, const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        array(name, std::span<const T>(&v, 1));
    }
    template <class T>
    void array(const char* name, std::span<const T> values) {
        static_assert(std::is_trivially_copyable_v<T>);
        raw_name(name);
        const uint64_t n = values.size_bytes();
        append(&n, sizeof n);
        append(values.data(), values.size_bytes());
    }
    template <class T>
    void array(const char* name, const std::vector<T>& values) {
        array(name, std::span<const T>(values));
    }
    const std::string& bytes() const { return buf_; }
    std::string take() { return std::move(buf_); }

private:
    void raw_name(const char* name) {
        const uint32_t n = static_cast<uint32_t>(std::strlen(name));
        append(&n, sizeof n);
        append(name, n);
    }
    void append(const void* p, std::size_t n) { buf_.append(static_cast<const char*>(p), n); }
    std::string buf_;
};

/// Reads sections in the order written; every mismatch throws CheckpointError naming the section.
class ByteReader {
public:
    explicit ByteReader(std::string_view bytes) : rest_(bytes) {}
    template <class T>
    T value(const char* name) {
        std::vector<T> v = array<T>(name);
        if (v.size() != 1) throw CheckpointError("checkpoint section '" + std::string(name) + "' has the wrong size");
        return v[0];
    }
    template <class T>
    std::vector<T> array(const char* name) {
        static_assert(std::is_trivially_copyable_v<T>);
        const std::string_view found = section_name();
        if (found != name)
            throw CheckpointError("checkpoint section '" + std::string(name) + "' expected, found '" + std::string(found) +
                                  "'");
        const uint64_t n = scalar<uint64_t>(name);
        if (n % sizeof(T) != 0 || n > rest_.size())
            throw CheckpointError("checkpoint section '" + std::string(name) + "' has a bad length");
        std::vector<T> out(n / sizeof(T));
        if (n) std::memcpy(out.data(), rest_.data(), n);
        rest_.remove_prefix(n);
        return out;
    }
    /// An array that must have exactly `count` elements (e.g. one per particle).
    template <class T>
    std::vector<T> array(const char* name, std::size_t count) {
        std::vector<T> v = array<T>(name);
        if (v.size() != count)
            throw CheckpointError("checkpoint section '" + std::string(name) + "' holds " + std::to_string(v.size()) +
                                  " elements, the run has " + std::to_string(count));
        return v;
    }
    bool at_end() const { return rest_.empty(); }

private:
    template <class T>
    T scalar(const char* what) {
        if (rest_.size() < sizeof(T)) throw CheckpointError(std::string("checkpoint ends inside section '") + what + "'");
        T v;
        std::memcpy(&v, rest_.data(), sizeof(T));
        rest_.remove_prefix(sizeof(T));
        return v;
    }
    std::string_view section_name() {
        const uint32_t n = scalar<uint32_t>("name");
        if (n > 256 || n > rest_.size()) throw CheckpointError("checkpoint section name has a bad length");
        std::string_view s = rest_.substr(0, n);
        rest_.remove_prefix(n);
        return s;
    }
    std::string_view rest_;
};

/// Writes header + payload to `file` atomically: a temporary file in the same directory,
/// fsync, rename over `file`, fsync of the directory. Throws std::runtime_error with the
/// system's reason. Returns the file size.
uint64_t write_checkpoint_file(const std::filesystem::path& file, const CheckpointHeader& header,
                               const std::string& payload);

struct CheckpointContents {
    CheckpointHeader header;
    std::string payload;
};
/// Reads and verifies a file (magic, format, header checksum, length, payload checksum).
CheckpointContents read_checkpoint_file(const std::filesystem::path& file);

/// Refuses `header` when it does not belong to `expected` / `lanes`.
void check_identity(const CheckpointHeader& header, const CheckpointIdentity& expected, int lanes,
                    const std::filesystem::path& file);

}  // namespace rockdem::checkpoint
