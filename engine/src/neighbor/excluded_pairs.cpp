#include <algorithm>

#include "neighbor/pair_search.hpp"

namespace rockdem {

uint64_t ExcludedPairs::key(int32_t i, int32_t j) {
    const auto lo = static_cast<uint32_t>(std::min(i, j));
    const auto hi = static_cast<uint32_t>(std::max(i, j));
    return (static_cast<uint64_t>(lo) << 32) | hi;
}

ExcludedPairs::ExcludedPairs(std::span<const CandidatePair> pairs) {
    keys_.reserve(pairs.size());
    for (const auto& p : pairs) keys_.push_back(key(p.i, p.j));
    std::sort(keys_.begin(), keys_.end());
    keys_.erase(std::unique(keys_.begin(), keys_.end()), keys_.end());
}

bool ExcludedPairs::contains(int32_t i, int32_t j) const {
    return !keys_.empty() && std::binary_search(keys_.begin(), keys_.end(), key(i, j));
}

void ExcludedPairs::insert(int32_t i, int32_t j) {
    const uint64_t k = key(i, j);
    auto it = std::lower_bound(keys_.begin(), keys_.end(), k);
    if (it == keys_.end() || *it != k) keys_.insert(it, k);
}

bool ExcludedPairs::erase(int32_t i, int32_t j) {
    const uint64_t k = key(i, j);
    auto it = std::lower_bound(keys_.begin(), keys_.end(), k);
    if (it == keys_.end() || *it != k) return false;
    keys_.erase(it);
    return true;
}

}  // namespace rockdem
