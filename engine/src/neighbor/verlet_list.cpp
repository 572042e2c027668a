#include "neighbor/verlet_list.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rockdem {

VerletList::VerletList(std::unique_ptr<PairSearch> search, double skin) : search_(std::move(search)), skin_(skin) {
    if (!search_) throw std::invalid_argument("VerletList: no pair search given");
    if (!(skin >= 0)) throw std::invalid_argument("VerletList: skin " + std::to_string(skin) + " must be >= 0");
}

void VerletList::set_excluded(ExcludedPairs excluded) {
    excluded_ = std::move(excluded);
    valid_ = false;
}

void VerletList::allow(int32_t i, int32_t j) {
    if (excluded_.erase(i, j)) pending_.push_back({std::min(i, j), std::max(i, j)});
}

bool VerletList::needs_rebuild(std::span<const Vec3> x) const {
    if (!valid_ || x.size() != x_at_build_.size()) return true;
    const double limit2 = 0.25 * skin_ * skin_;
    const std::size_t n = x.size();
    for (std::size_t i = 0; i < n; ++i)
        if (norm2(x[i] - x_at_build_[i]) > limit2) return true;
    return false;
}

bool VerletList::needs_rebuild(std::span<const Vec3> x, std::span<const int32_t> movers) const {
    if (!valid_ || x.size() != x_at_build_.size()) return true;
    // A pair closes its gap by at most d_i + d_j. The list stays complete while the largest
    // mover's displacement plus the larger of the second mover's and the largest retired one's
    // is at most the skin (pairs of two retired particles are never used). One fast sphere among
    // slow ones (a fine falling through a pore) thus uses up the whole skin, not half of it.
    double first2 = 0, second2 = 0;
    for (const int32_t i : movers) {
        const double d2 = norm2(x[i] - x_at_build_[i]);
        if (d2 > second2) {
            if (d2 > first2) {
                second2 = first2;
                first2 = d2;
            } else {
                second2 = d2;
            }
        }
    }
    return std::sqrt(first2) + std::sqrt(std::max(second2, retired2_)) > skin_;
}

void VerletList::retire(std::span<const Vec3> x, int32_t i) {
    if (!valid_ || x.size() != x_at_build_.size()) return;  // the next check rebuilds anyway
    retired2_ = std::max(retired2_, norm2(x[i] - x_at_build_[i]));
}

void VerletList::rebuild(std::span<const Vec3> x, std::span<const double> radius, std::span<const int32_t> window,
                         std::span<const uint8_t> moving) {
    if (x.size() != radius.size() || moving.size() != x.size())
        throw std::invalid_argument("VerletList: " + std::to_string(x.size()) + " positions, " +
                                    std::to_string(radius.size()) + " radii, " + std::to_string(moving.size()) +
                                    " moving flags");
    if (!excluded_.empty()) throw std::logic_error("VerletList: the window form takes no excluded pairs");
    window_x_.resize(window.size());
    window_r_.resize(window.size());
    window_moving_.resize(window.size());
    for (std::size_t k = 0; k < window.size(); ++k) {
        window_x_[k] = x[window[k]];
        window_r_[k] = radius[window[k]];
        window_moving_[k] = moving[window[k]];
    }
    search_->find_moving(window_x_, window_r_, skin_, window_moving_, window_pairs_);
    previous_.swap(pairs_);
    pairs_.clear();
    // The window is ascending, so the mapped pairs stay sorted by (i, j).
    for (const auto& wp : window_pairs_) pairs_.push_back({window[wp.i], window[wp.j]});
    x_at_build_.assign(x.begin(), x.end());
    retired2_ = 0;
    pending_.clear();
    valid_ = true;
    ++builds_;
}

bool VerletList::update(std::span<const Vec3> x, std::span<const double> radius) {
    if (x.size() != radius.size())
        throw std::invalid_argument("VerletList: " + std::to_string(x.size()) + " positions but " +
                                    std::to_string(radius.size()) + " radii");
    if (needs_rebuild(x)) {
        previous_.swap(pairs_);
        search_->find(x, radius, skin_, excluded_, pairs_);
        x_at_build_.assign(x.begin(), x.end());
        pending_.clear();
        valid_ = true;
        ++builds_;
        return true;
    }
    if (pending_.empty()) return false;
    // A formerly excluded pair (a broken beam) sits at contact distance: list it now rather than
    // pay a rebuild. Merge keeps pairs_ sorted.
    std::sort(pending_.begin(), pending_.end());
    previous_ = pairs_;
    std::vector<CandidatePair> merged;
    merged.reserve(pairs_.size() + pending_.size());
    std::merge(pairs_.begin(), pairs_.end(), pending_.begin(), pending_.end(), std::back_inserter(merged));
    merged.erase(std::unique(merged.begin(), merged.end()), merged.end());
    pairs_.swap(merged);
    pending_.clear();
    return true;
}

}  // namespace rockdem
