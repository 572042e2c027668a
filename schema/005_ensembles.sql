-- Ensembles: one run configuration run once per seed, by the service's job queue ('local') or
-- as one Slurm array job ('slurm', each task writing its own member store, collected later).
CREATE TABLE ensembles (
    id              INTEGER PRIMARY KEY,
    config          TEXT    NOT NULL CHECK (json_valid(config)),
    seeds           TEXT    NOT NULL CHECK (json_valid(seeds) AND json_type(seeds) = 'array'),
    executor        TEXT    NOT NULL CHECK (executor IN ('local', 'slurm')),
    tc              REAL    NOT NULL CHECK (tc > 0),
    work_dir        TEXT,
    slurm_job_id    TEXT,
    slurm_options   TEXT CHECK (slurm_options IS NULL OR json_valid(slurm_options)),
    idempotency_key TEXT UNIQUE,
    created_at      TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    CHECK (executor = 'local' OR work_dir IS NOT NULL)
) STRICT;

CREATE TABLE ensemble_members (
    ensemble_id      INTEGER NOT NULL REFERENCES ensembles(id),
    idx              INTEGER NOT NULL CHECK (idx >= 0),
    seed             INTEGER NOT NULL,
    job_id           INTEGER REFERENCES jobs(id),
    run_id           INTEGER REFERENCES runs(id),
    store_path       TEXT,
    slurm_state      TEXT,
    slurm_restarts   INTEGER,
    slurm_checked_at TEXT,
    PRIMARY KEY (ensemble_id, idx),
    UNIQUE (ensemble_id, seed)
) STRICT, WITHOUT ROWID;

-- Runs copied from another store (`rockdem ensemble collect`): where each came from and the
-- hash of what was copied, so a second collect recognises it and copies nothing.
CREATE TABLE collected_runs (
    source        TEXT    NOT NULL,
    source_run_id INTEGER NOT NULL,
    run_id        INTEGER NOT NULL UNIQUE REFERENCES runs(id),
    sample_id     INTEGER REFERENCES samples(id),
    events        INTEGER NOT NULL CHECK (events >= 0),
    curve_points  INTEGER NOT NULL CHECK (curve_points >= 0),
    content_hash  TEXT    NOT NULL,
    collected_at  TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    PRIMARY KEY (source, source_run_id)
) STRICT;
