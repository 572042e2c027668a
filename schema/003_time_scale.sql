-- How a simulated run kept time: the mode (literal or physical) and the wave speed that set
-- the physical rate and t_c. All null for imported runs and for runs stored before this
-- migration.
ALTER TABLE runs ADD COLUMN time_mode TEXT CHECK (time_mode IN ('literal', 'physical'));
ALTER TABLE runs ADD COLUMN strain_per_step REAL;
ALTER TABLE runs ADD COLUMN wave_speed REAL;
ALTER TABLE runs ADD COLUMN wave_speed_affine REAL;
ALTER TABLE runs ADD COLUMN crossing_steps REAL;
ALTER TABLE runs ADD COLUMN q_h REAL;
