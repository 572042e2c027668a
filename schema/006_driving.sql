-- How the platen was driven (docs/model.md §6.2): 'constant' (it moves in every step) or
-- 'adiabatic' (it stands still from each break until the sample has been quiet for hold_steps,
-- so it never moves while an avalanche runs). held_steps counts the steps it stood still; under
-- constant driving it is 0. All null for imported runs and for runs stored before this migration.
ALTER TABLE runs ADD COLUMN driving TEXT CHECK (driving IN ('constant', 'adiabatic'));
ALTER TABLE runs ADD COLUMN hold_steps INTEGER CHECK (hold_steps >= 0);
ALTER TABLE runs ADD COLUMN held_steps INTEGER CHECK (held_steps >= 0);
