//! Writes every fuzz target's valid seed as the first file of its `cargo fuzz` corpus:
//! `cargo run -p fusemap-fuzz --bin seed-corpus [-- DIR]` (default `fuzz/corpus`).

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let dir = std::env::args_os()
        .nth(1)
        .map_or_else(|| PathBuf::from("fuzz/corpus"), PathBuf::from);
    match fusemap_fuzz::write_corpus(&dir) {
        Ok(()) => {
            println!("seeds written under {}", dir.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("seed-corpus: {}: {e}", dir.display());
            ExitCode::FAILURE
        }
    }
}
