#include "jobs/burst_cache.hpp"

namespace rockdem::jobs {

std::shared_ptr<const analysis::RunBursts> BurstCache::find(int64_t run_id, double tc,
                                                            const analysis::BurstOptions& options) {
    std::lock_guard lock(mutex_);
    for (auto it = lru_.begin(); it != lru_.end(); ++it) {
        if ((*it)->run_id != run_id || (*it)->tc != tc || !((*it)->options == options)) continue;
        auto hit = *it;
        lru_.splice(lru_.begin(), lru_, it);
        return hit;
    }
    return nullptr;
}

void BurstCache::put(std::shared_ptr<const analysis::RunBursts> bursts) {
    if (!bursts || bursts->bursts.size() > max_bursts_ || max_entries_ == 0) return;
    std::lock_guard lock(mutex_);
    for (auto it = lru_.begin(); it != lru_.end(); ++it) {
        if ((*it)->run_id == bursts->run_id && (*it)->tc == bursts->tc && (*it)->options == bursts->options) {
            bursts_ -= (*it)->bursts.size();
            lru_.erase(it);
            break;
        }
    }
    bursts_ += bursts->bursts.size();
    lru_.push_front(std::move(bursts));
    while (lru_.size() > max_entries_ || bursts_ > max_bursts_) {
        bursts_ -= lru_.back()->bursts.size();
        lru_.pop_back();
    }
}

std::size_t BurstCache::entries() const {
    std::lock_guard lock(mutex_);
    return lru_.size();
}

}  // namespace rockdem::jobs
