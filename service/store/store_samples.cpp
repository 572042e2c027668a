// Samples: figures in `samples`, particles and beams in their own tables (schema/README.md).
#include <nlohmann/json.hpp>

#include "store/store_impl.hpp"

namespace rockdem::store {

namespace {

constexpr const char* kSampleColumns =
    "id, key, seed, config, method, particles, beams, porosity, mean_contacts, diameter, height, "
    "final_height, deposition_steps, wall_seconds, contact_histogram, radius_bin_edges, radius_density, "
    "radius_target, created_at";

template <class T>
std::vector<T> json_vector(const std::string& text) {
    return nlohmann::json::parse(text).get<std::vector<T>>();
}

SampleRecord read_sample(const Stmt& s) {
    SampleRecord r;
    r.id = s.int64(0);
    r.key = s.text(1);
    r.seed = s.int64(2);
    r.config_json = s.text(3);
    r.figures.method = s.text(4);
    r.figures.particles = s.int64(5);
    r.figures.beams = s.int64(6);
    r.figures.porosity = s.real(7);
    r.figures.mean_contacts = s.real(8);
    r.diameter = s.real(9);
    r.height = s.real(10);
    r.figures.final_height = s.real(11);
    r.figures.deposition_steps = s.int64(12);
    r.figures.wall_seconds = s.real(13);
    r.figures.contact_histogram = json_vector<int64_t>(s.text(14));
    r.figures.radius_bin_edges = json_vector<double>(s.text(15));
    r.figures.radius_density = json_vector<double>(s.text(16));
    r.figures.radius_target = json_vector<double>(s.text(17));
    r.created_at = s.text(18);
    return r;
}

std::optional<SampleRecord> select_sample(Db& db, const char* where, auto&& bind_key) {
    std::string sql = std::string("SELECT ") + kSampleColumns + " FROM samples WHERE " + where;
    Stmt s(db, sql.c_str());
    bind_key(s);
    if (!s.step()) return std::nullopt;
    return read_sample(s);
}

}  // namespace

std::optional<SampleRecord> Store::find_sample(const std::string& key) const {
    std::lock_guard lock(impl_->mutex);
    return select_sample(*impl_->db, "key = ?1", [&](Stmt& s) { s.bind(1, key); });
}

std::optional<SampleRecord> Store::get_sample(int64_t sample_id) const {
    std::lock_guard lock(impl_->mutex);
    return select_sample(*impl_->db, "id = ?1", [&](Stmt& s) { s.bind(1, sample_id); });
}

Sample Store::load_sample(int64_t sample_id) const {
    std::lock_guard lock(impl_->mutex);
    Db& db = *impl_->db;
    auto record = select_sample(db, "id = ?1", [&](Stmt& s) { s.bind(1, sample_id); });
    if (!record) throw StoreError(impl_->path, "no sample with id " + std::to_string(sample_id));
    Sample sample;
    sample.diameter = record->diameter;
    sample.height = record->height;
    sample.figures = record->figures;
    sample.position.reserve(static_cast<std::size_t>(record->figures.particles));
    sample.radius.reserve(static_cast<std::size_t>(record->figures.particles));
    // Reading inside one transaction gives figures, particles and beams of one snapshot.
    db.exec("BEGIN", "starting a read transaction");
    try {
        Stmt p(db, "SELECT id, x, y, z, radius FROM particles WHERE sample_id = ?1 ORDER BY id");
        p.bind(1, sample_id);
        for (int64_t expect = 0; p.step(); ++expect) {
            if (p.int64(0) != expect)
                throw StoreError(impl_->path, "sample " + std::to_string(sample_id) + ": particle ids are not dense (id " +
                                                  std::to_string(p.int64(0)) + " where " + std::to_string(expect) +
                                                  " was expected)");
            sample.position.push_back({p.real(1), p.real(2), p.real(3)});
            sample.radius.push_back(p.real(4));
        }
        Stmt b(db, "SELECT id, i, j, rest_length, radius FROM beams WHERE sample_id = ?1 ORDER BY id");
        b.bind(1, sample_id);
        sample.bonds.reserve(static_cast<std::size_t>(record->figures.beams));
        while (b.step())
            sample.bonds.push_back({static_cast<int32_t>(b.int64(1)), static_cast<int32_t>(b.int64(2)), b.real(3),
                                    b.real(4)});
    } catch (...) {
        sqlite3_exec(db.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
        throw;
    }
    db.exec("COMMIT", "ending a read transaction");
    return sample;
}

int64_t Store::save_sample(const std::string& key, int64_t seed, const std::string& config_json,
                           const Sample& sample) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("save_sample");
    if (sample.position.size() != sample.radius.size())
        throw StoreError(impl_->path, "save_sample: " + std::to_string(sample.position.size()) + " positions but " +
                                          std::to_string(sample.radius.size()) + " radii");
    Db& db = *impl_->db;
    Tx tx(db);
    {
        Stmt existing(db, "SELECT id FROM samples WHERE key = ?1");
        existing.bind(1, key);
        if (existing.step()) return existing.int64(0);  // Tx rolls back: nothing written
    }
    const auto& f = sample.figures;
    Stmt ins(db,
             "INSERT INTO samples (key, seed, config, method, particles, beams, porosity, mean_contacts, diameter, "
             "height, final_height, deposition_steps, wall_seconds, contact_histogram, radius_bin_edges, "
             "radius_density, radius_target) VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17)");
    ins.bind(1, key)
        .bind(2, seed)
        .bind(3, config_json)
        .bind(4, f.method)
        .bind(5, static_cast<int64_t>(sample.size()))
        .bind(6, static_cast<int64_t>(sample.bonds.size()))
        .bind(7, f.porosity)
        .bind(8, f.mean_contacts)
        .bind(9, sample.diameter)
        .bind(10, sample.height)
        .bind(11, f.final_height)
        .bind(12, f.deposition_steps)
        .bind(13, f.wall_seconds)
        .bind(14, nlohmann::json(f.contact_histogram).dump())
        .bind(15, nlohmann::json(f.radius_bin_edges).dump())
        .bind(16, nlohmann::json(f.radius_density).dump())
        .bind(17, nlohmann::json(f.radius_target).dump());
    ins.run();
    int64_t id = sqlite3_last_insert_rowid(db.handle());
    Stmt p(db, "INSERT INTO particles (sample_id, id, x, y, z, radius) VALUES (?1,?2,?3,?4,?5,?6)");
    for (std::size_t k = 0; k < sample.size(); ++k)
        p.bind(1, id)
            .bind(2, static_cast<int64_t>(k))
            .bind(3, sample.position[k].x)
            .bind(4, sample.position[k].y)
            .bind(5, sample.position[k].z)
            .bind(6, sample.radius[k])
            .run();
    Stmt b(db, "INSERT INTO beams (sample_id, id, i, j, rest_length, radius) VALUES (?1,?2,?3,?4,?5,?6)");
    for (std::size_t k = 0; k < sample.bonds.size(); ++k) {
        const auto& bond = sample.bonds[k];
        b.bind(1, id)
            .bind(2, static_cast<int64_t>(k))
            .bind(3, bond.i)
            .bind(4, bond.j)
            .bind(5, bond.rest_length)
            .bind(6, bond.radius)
            .run();
    }
    tx.commit();
    return id;
}

}  // namespace rockdem::store
