//! End-to-end tests across crates and FMUs live in `tests/tests/`.
