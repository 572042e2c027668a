-- rockdem store, schema version 1. Applied in one transaction by the store, which then sets
-- PRAGMA user_version = 1. Every table and column is documented in schema/README.md.
-- Units: lengths in R_min, energies in E_b R_min^3, stresses in E_b, time in integration
-- steps for simulated runs (imported runs: the catalogue's own unit, runs.time_unit).

CREATE TABLE samples (
    id                INTEGER PRIMARY KEY,
    key               TEXT    NOT NULL UNIQUE,
    seed              INTEGER NOT NULL,
    config            TEXT    NOT NULL CHECK (json_valid(config)),
    method            TEXT    NOT NULL,
    particles         INTEGER NOT NULL CHECK (particles >= 0),
    beams             INTEGER NOT NULL CHECK (beams >= 0),
    porosity          REAL    NOT NULL,
    mean_contacts     REAL    NOT NULL,
    diameter          REAL    NOT NULL,
    height            REAL    NOT NULL,
    final_height      REAL    NOT NULL,
    deposition_steps  INTEGER NOT NULL,
    wall_seconds      REAL    NOT NULL,
    contact_histogram TEXT    NOT NULL CHECK (json_valid(contact_histogram)),
    radius_bin_edges  TEXT    NOT NULL CHECK (json_valid(radius_bin_edges)),
    radius_density    TEXT    NOT NULL CHECK (json_valid(radius_density)),
    radius_target     TEXT    NOT NULL CHECK (json_valid(radius_target)),
    created_at        TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
) STRICT;

CREATE TABLE particles (
    sample_id INTEGER NOT NULL REFERENCES samples(id),
    id        INTEGER NOT NULL,
    x         REAL    NOT NULL,
    y         REAL    NOT NULL,
    z         REAL    NOT NULL,
    radius    REAL    NOT NULL,
    PRIMARY KEY (sample_id, id)
) STRICT, WITHOUT ROWID;

CREATE TABLE beams (
    sample_id   INTEGER NOT NULL REFERENCES samples(id),
    id          INTEGER NOT NULL,
    i           INTEGER NOT NULL,
    j           INTEGER NOT NULL,
    rest_length REAL    NOT NULL,
    radius      REAL    NOT NULL,
    PRIMARY KEY (sample_id, id),
    CHECK (i < j)
) STRICT, WITHOUT ROWID;

CREATE TABLE runs (
    id                 INTEGER PRIMARY KEY,
    sample_id          INTEGER REFERENCES samples(id),
    kind               TEXT    NOT NULL CHECK (kind IN ('simulated', 'imported')),
    config             TEXT    NOT NULL CHECK (json_valid(config)),
    tc                 REAL    NOT NULL CHECK (tc > 0),
    time_unit          TEXT    NOT NULL DEFAULT 'step',
    status             TEXT    NOT NULL
        CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled', 'interrupted')),
    reason             TEXT,
    created_at         TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    finished_at        TEXT,
    sample_reused      INTEGER NOT NULL DEFAULT 0 CHECK (sample_reused IN (0, 1)),
    source             TEXT,
    version            TEXT    NOT NULL,
    git_commit         TEXT    NOT NULL,
    host               TEXT    NOT NULL,
    pid                INTEGER NOT NULL,
    process_token      TEXT    NOT NULL,
    threads            INTEGER NOT NULL DEFAULT 0,
    dt                 REAL,
    prepare_seconds    REAL,
    load_seconds       REAL,
    wall_seconds       REAL,
    peak_stress        REAL,
    peak_strain        REAL,
    peak_step          INTEGER,
    first_break_strain REAL,
    final_strain       REAL,
    breaks             INTEGER NOT NULL DEFAULT 0,
    steps              INTEGER NOT NULL DEFAULT 0,
    -- An imported run never has a sample. A simulated run has one from the moment it runs; it
    -- lacks one only while queued (a job's run exists from POST /jobs on) or when it ended
    -- failed or cancelled before its sample was made.
    CHECK (kind = 'simulated' OR sample_id IS NULL),
    CHECK (kind = 'imported' OR sample_id IS NOT NULL OR status IN ('queued', 'failed', 'cancelled')),
    CHECK (kind = 'simulated' OR status <> 'queued')
) STRICT;
CREATE INDEX runs_by_status ON runs(status);

CREATE TABLE break_events (
    run_id         INTEGER NOT NULL REFERENCES runs(id),
    seq            INTEGER NOT NULL CHECK (seq >= 1),
    t              REAL    NOT NULL,
    beam_id        INTEGER,
    i              INTEGER,
    j              INTEGER,
    x              REAL    NOT NULL,
    y              REAL    NOT NULL,
    z              REAL    NOT NULL,
    energy         REAL    NOT NULL,
    energy_axial   REAL,
    energy_bend    REAL,
    energy_torsion REAL,
    axial_strain   REAL,
    theta_i        REAL,
    theta_j        REAL,
    psi            REAL,
    stretch_term   REAL,
    bend_term      REAL,
    mode           TEXT CHECK (mode IN ('stretch', 'bend')),
    clamped        INTEGER CHECK (clamped IN (0, 1)),
    strain         REAL,
    PRIMARY KEY (run_id, seq)
) STRICT, WITHOUT ROWID;

-- The stream of break events is the source of truth: the database itself refuses to edit it.
CREATE TRIGGER break_events_no_update BEFORE UPDATE ON break_events
BEGIN
    SELECT RAISE(ABORT, 'break_events is append-only: UPDATE is not allowed');
END;
CREATE TRIGGER break_events_no_delete BEFORE DELETE ON break_events
BEGIN
    SELECT RAISE(ABORT, 'break_events is append-only: DELETE is not allowed');
END;

CREATE TABLE curve_points (
    run_id         INTEGER NOT NULL REFERENCES runs(id),
    step           INTEGER NOT NULL,
    strain         REAL    NOT NULL,
    stress         REAL    NOT NULL,
    stress_top     REAL    NOT NULL,
    stress_bottom  REAL    NOT NULL,
    broken         INTEGER NOT NULL,
    kinetic_energy REAL    NOT NULL,
    beam_energy    REAL    NOT NULL,
    PRIMARY KEY (run_id, step)
) STRICT, WITHOUT ROWID;

-- One row per cached (run, tc): distinguishes "not cached" from "cached, zero bursts".
CREATE TABLE burst_sets (
    run_id     INTEGER NOT NULL REFERENCES runs(id),
    tc         REAL    NOT NULL CHECK (tc > 0),
    bursts     INTEGER NOT NULL CHECK (bursts >= 0),
    created_at TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    PRIMARY KEY (run_id, tc)
) STRICT, WITHOUT ROWID;

CREATE TABLE bursts (
    run_id      INTEGER NOT NULL,
    tc          REAL    NOT NULL,
    idx         INTEGER NOT NULL CHECK (idx >= 0),
    first_t     REAL    NOT NULL,
    last_t      REAL    NOT NULL,
    size        INTEGER NOT NULL CHECK (size >= 1),
    energy      REAL    NOT NULL,
    duration    REAL    NOT NULL,
    wait_before REAL,
    wait_after  REAL,
    x           REAL    NOT NULL,
    y           REAL    NOT NULL,
    z           REAL    NOT NULL,
    strain      REAL,
    phase       TEXT CHECK (phase IN ('pre', 'post')),
    PRIMARY KEY (run_id, tc, idx),
    FOREIGN KEY (run_id, tc) REFERENCES burst_sets(run_id, tc) ON DELETE CASCADE
) STRICT, WITHOUT ROWID;

CREATE TABLE jobs (
    id                INTEGER PRIMARY KEY,
    state             TEXT    NOT NULL
        CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    config            TEXT    NOT NULL CHECK (json_valid(config)),
    idempotency_key   TEXT UNIQUE,
    created_at        TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    started_at        TEXT,
    finished_at       TEXT,
    progress_phase    TEXT,
    progress_step     INTEGER NOT NULL DEFAULT 0,
    progress_strain   REAL    NOT NULL DEFAULT 0,
    progress_fraction REAL    NOT NULL DEFAULT 0,
    error             TEXT,
    run_id            INTEGER REFERENCES runs(id),
    worker_pid        INTEGER,
    worker_host       TEXT,
    worker_token      TEXT,
    attempts          INTEGER NOT NULL DEFAULT 0,
    cancel_requested  INTEGER NOT NULL DEFAULT 0 CHECK (cancel_requested IN (0, 1))
) STRICT;
CREATE INDEX jobs_by_state ON jobs(state, id);
