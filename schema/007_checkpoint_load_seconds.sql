-- The loading time of a run up to its last checkpoint, summed over every sitting it was loaded
-- in. A resumed run's load_seconds starts from the value of the checkpoint it continues from,
-- so a process killed between two checkpoints loses only the time since the last one (whose
-- steps are computed again), not the whole sitting. Null for runs checkpointed before this
-- migration (their resumed load_seconds adds the sittings that ended by a stop request only).
ALTER TABLE runs ADD COLUMN checkpoint_load_seconds REAL
    CHECK (checkpoint_load_seconds IS NULL OR checkpoint_load_seconds >= 0);
