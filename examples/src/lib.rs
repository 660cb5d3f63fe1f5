//! Runnable examples of the fusemap API: see `examples/`.
