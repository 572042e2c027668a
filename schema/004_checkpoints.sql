-- Checkpoints of a loading run: the last checkpoint the store vouches for (every break event
-- and curve point up to its step is stored) and how often the run was resumed. Null while a
-- run has no checkpoint; checkpoint_path is cleared when the run ends otherwise than
-- interrupted (its file is removed then).
ALTER TABLE runs ADD COLUMN checkpoint_step INTEGER CHECK (checkpoint_step IS NULL OR checkpoint_step >= 0);
ALTER TABLE runs ADD COLUMN checkpoint_breaks INTEGER CHECK (checkpoint_breaks IS NULL OR checkpoint_breaks >= 0);
ALTER TABLE runs ADD COLUMN checkpoint_path TEXT;
ALTER TABLE runs ADD COLUMN checkpoint_bytes INTEGER;
ALTER TABLE runs ADD COLUMN checkpoint_at TEXT;
ALTER TABLE runs ADD COLUMN resumes INTEGER NOT NULL DEFAULT 0 CHECK (resumes >= 0);
-- FNV-1a of the final state (positions, velocities, orientations, intact beams), 16 hex digits:
-- equal for bit-identical runs (a resumed run and the uninterrupted one).
ALTER TABLE runs ADD COLUMN state_hash TEXT;
