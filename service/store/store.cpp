// Store: opening, versions and recovery. The other parts of Store live in store_samples.cpp,
// store_runs.cpp, store_bursts.cpp and store_jobs.cpp.
#include "store/store.hpp"

#include "store/connection.hpp"
#include "store/migrations.hpp"
#include "store/store_impl.hpp"

namespace rockdem::store {

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;
Store::~Store() = default;

Store Store::open(const std::filesystem::path& path, OpenOptions options) {
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->db = open_writer_connection(path, options);
    impl->recovery = recover_dead_writers(*impl->db);
    return Store(std::move(impl));
}

Store Store::open_readonly(const std::filesystem::path& path, OpenOptions options) {
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->read_only = true;
    impl->db = open_reader_connection(path, options);
    return Store(std::move(impl));
}

const std::filesystem::path& Store::path() const { return impl_->path; }
bool Store::read_only() const { return impl_->read_only; }

int Store::schema_version() const {
    std::lock_guard lock(impl_->mutex);
    return static_cast<int>(impl_->db->query_int("PRAGMA user_version", "reading the schema version"));
}

int Store::latest_schema_version() { return migrations().empty() ? 0 : migrations().back().version; }

const RecoveryReport& Store::recovery() const { return impl_->recovery; }

RecoveryReport Store::recover() {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("recover");
    return recover_dead_writers(*impl_->db);
}

}  // namespace rockdem::store
