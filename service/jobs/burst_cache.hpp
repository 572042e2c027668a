#pragma once
// Burst catalogues of finished runs computed for a read (a tc other than the stored one, or a
// run whose catalogue is not stored), kept in memory so that a read never writes the store.
// Bounded: at most `max_entries` catalogues and `max_bursts` bursts in all; the least
// recently used go first.
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <utility>

#include "analysis/stats.hpp"

namespace rockdem::jobs {

class BurstCache {
public:
    BurstCache(std::size_t max_entries, std::size_t max_bursts) : max_entries_(max_entries), max_bursts_(max_bursts) {}

    /// The catalogue of (run, tc, options) when kept.
    std::shared_ptr<const analysis::RunBursts> find(int64_t run_id, double tc, const analysis::BurstOptions& options = {});
    /// Keeps `bursts` unless it alone exceeds the bound.
    void put(std::shared_ptr<const analysis::RunBursts> bursts);

    std::size_t entries() const;

private:
    std::size_t max_entries_;
    std::size_t max_bursts_;
    mutable std::mutex mutex_;
    std::list<std::shared_ptr<const analysis::RunBursts>> lru_;  ///< most recent first
    std::size_t bursts_ = 0;
};

}  // namespace rockdem::jobs
