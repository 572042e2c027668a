#pragma once
// Read-only store connections for request threads. A Store serialises its calls on one
// connection, so concurrent readers each lease their own; WAL lets them read while the
// workers write. Connections are opened on demand and kept for reuse.
#include <filesystem>
#include <memory>
#include <mutex>
#include <vector>

#include "store/store.hpp"

namespace rockdem::jobs {

class ReaderPool {
public:
    explicit ReaderPool(std::filesystem::path db_path);

    /// A connection owned by the caller until it goes out of scope.
    class Lease {
    public:
        Lease(ReaderPool& pool, std::unique_ptr<store::Store> store) : pool_(&pool), store_(std::move(store)) {}
        Lease(Lease&&) = default;
        Lease(const Lease&) = delete;
        ~Lease();
        store::Store& operator*() const { return *store_; }
        store::Store* operator->() const { return store_.get(); }

    private:
        ReaderPool* pool_;
        std::unique_ptr<store::Store> store_;
    };

    /// Throws StoreError when the file cannot be opened for reading.
    Lease acquire();

private:
    void give_back(std::unique_ptr<store::Store> store);

    std::filesystem::path db_path_;
    std::mutex mutex_;
    std::vector<std::unique_ptr<store::Store>> idle_;
};

}  // namespace rockdem::jobs
