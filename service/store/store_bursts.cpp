// The burst projection cache: burst_sets says which (run, tc) are cached (and how many bursts),
// bursts holds them. Replacing is one transaction, so readers see the old set or the new one.
#include <cmath>

#include "store/store_impl.hpp"

namespace rockdem::store {

std::optional<int64_t> count_cached_bursts(Db& db, int64_t run_id, double tc) {
    Stmt s(db, "SELECT bursts FROM burst_sets WHERE run_id = ?1 AND tc = ?2");
    s.bind(1, run_id).bind(2, tc);
    if (!s.step()) return std::nullopt;
    return s.int64(0);
}

void Store::replace_bursts(int64_t run_id, double tc, std::span<const BurstRow> rows) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("replace_bursts");
    if (!(tc > 0) || !std::isfinite(tc))
        throw StoreError(impl_->path, "replace_bursts: tc must be a finite number > 0, got " + std::to_string(tc));
    Db& db = *impl_->db;
    Tx tx(db);
    Stmt del(db, "DELETE FROM burst_sets WHERE run_id = ?1 AND tc = ?2");  // cascades to bursts
    del.bind(1, run_id).bind(2, tc).run();
    Stmt set(db, "INSERT INTO burst_sets (run_id, tc, bursts) VALUES (?1, ?2, ?3)");
    set.bind(1, run_id).bind(2, tc).bind(3, static_cast<int64_t>(rows.size())).run();
    Stmt ins(db,
             "INSERT INTO bursts (run_id, tc, idx, first_t, last_t, size, energy, duration, wait_before, wait_after, "
             "x, y, z, strain, phase) VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15)");
    for (const auto& b : rows)
        ins.bind(1, run_id)
            .bind(2, tc)
            .bind(3, b.idx)
            .bind(4, b.first_t)
            .bind(5, b.last_t)
            .bind(6, b.size)
            .bind(7, b.energy)
            .bind(8, b.duration)
            .bind(9, b.wait_before)
            .bind(10, b.wait_after)
            .bind(11, b.x)
            .bind(12, b.y)
            .bind(13, b.z)
            .bind(14, b.strain)
            .bind(15, b.phase)
            .run();
    tx.commit();
}

std::optional<std::vector<BurstRow>> Store::load_bursts(int64_t run_id, double tc) const {
    std::lock_guard lock(impl_->mutex);
    Db& db = *impl_->db;
    // One read transaction: the set's presence and its rows come from the same snapshot.
    db.exec("BEGIN", "starting a read transaction");
    std::optional<std::vector<BurstRow>> out;
    try {
        if (count_cached_bursts(db, run_id, tc)) {
            out.emplace();
            Stmt s(db,
                   "SELECT idx, first_t, last_t, size, energy, duration, wait_before, wait_after, x, y, z, strain, "
                   "phase FROM bursts WHERE run_id = ?1 AND tc = ?2 ORDER BY idx");
            s.bind(1, run_id).bind(2, tc);
            while (s.step()) {
                BurstRow b;
                b.idx = s.int64(0);
                b.first_t = s.real(1);
                b.last_t = s.real(2);
                b.size = s.int64(3);
                b.energy = s.real(4);
                b.duration = s.real(5);
                b.wait_before = s.opt_real(6);
                b.wait_after = s.opt_real(7);
                b.x = s.real(8);
                b.y = s.real(9);
                b.z = s.real(10);
                b.strain = s.opt_real(11);
                b.phase = s.opt_text(12);
                out->push_back(std::move(b));
            }
        }
    } catch (...) {
        sqlite3_exec(db.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
        throw;
    }
    db.exec("COMMIT", "ending a read transaction");
    return out;
}

std::optional<int64_t> Store::count_bursts(int64_t run_id, double tc) const {
    std::lock_guard lock(impl_->mutex);
    return count_cached_bursts(*impl_->db, run_id, tc);
}

}  // namespace rockdem::store
