#include <string>

#include "store/connection.hpp"
#include "store/db.hpp"
#include "store/migrations.hpp"

namespace rockdem::store {

void apply_migrations(Db& db) {
    for (const auto& m : migrations()) {
        if (db.query_int("PRAGMA user_version", "reading the schema version") >= m.version) continue;
        Tx tx(db);
        // Re-read under the write lock: another process may have applied it meanwhile.
        if (db.query_int("PRAGMA user_version", "reading the schema version") >= m.version) continue;
        db.exec(m.sql, std::string("applying migration schema/") + m.file);
        if (m.version == 1)
            db.exec("PRAGMA application_id = " + std::to_string(kApplicationId), "setting the application id");
        db.exec("PRAGMA user_version = " + std::to_string(m.version), "setting the schema version");
        tx.commit();
    }
}

}  // namespace rockdem::store
