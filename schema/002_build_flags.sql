-- Which build wrote a run: the compiler, build type and flags of the binary (for example
-- whether it was compiled for the build machine's CPU with -march=native), beside version and
-- git_commit. NULL for runs written before this column existed.
ALTER TABLE runs ADD COLUMN build_flags TEXT;
