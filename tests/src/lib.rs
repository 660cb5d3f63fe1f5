//! End-to-end tests of fusemap live in `tests/`.
