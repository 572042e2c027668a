#include "jobs/reader_pool.hpp"

namespace rockdem::jobs {

namespace {
constexpr std::size_t kMaxIdle = 32;  // more than the HTTP thread pool, so none is reopened in steady state
}

ReaderPool::ReaderPool(std::filesystem::path db_path) : db_path_(std::move(db_path)) {}

ReaderPool::Lease::~Lease() {
    if (store_) pool_->give_back(std::move(store_));
}

ReaderPool::Lease ReaderPool::acquire() {
    {
        std::lock_guard lock(mutex_);
        if (!idle_.empty()) {
            auto s = std::move(idle_.back());
            idle_.pop_back();
            return Lease(*this, std::move(s));
        }
    }
    return Lease(*this, std::make_unique<store::Store>(store::Store::open_readonly(db_path_)));
}

void ReaderPool::give_back(std::unique_ptr<store::Store> store) {
    std::lock_guard lock(mutex_);
    if (idle_.size() < kMaxIdle) idle_.push_back(std::move(store));
}

}  // namespace rockdem::jobs
