//! Drives every fuzz target with proptest: a seed file changed by one to three mutations
//! (bit flips, inserts, deletes, truncation, troublesome tokens and counts, duplicated runs,
//! noise). A failing case is shrunk to a small reproducer. Cases per target:
//! `FUSEMAP_FUZZ_CASES` (default 96; `.ci/run` runs the default), seeded by
//! `FUSEMAP_FUZZ_SEED` (default 28).

use fusemap_fuzz::mutate::Op;
use fusemap_fuzz::target;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(at, bit)| Op::Flip { at, bit }),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..12))
            .prop_map(|(at, bytes)| Op::Insert { at, bytes }),
        (any::<usize>(), 1usize..64).prop_map(|(at, len)| Op::Delete { at, len }),
        any::<usize>().prop_map(|keep| Op::Truncate { keep }),
        (any::<usize>(), any::<usize>()).prop_map(|(at, token)| Op::Token { at, token }),
        (any::<usize>(), any::<usize>()).prop_map(|(at, value)| Op::Word32 { at, value }),
        (any::<usize>(), 1usize..64).prop_map(|(at, len)| Op::Duplicate { at, len }),
        prop::collection::vec(any::<u8>(), 0..256).prop_map(|bytes| Op::Noise { bytes }),
    ]
}

fn cases() -> u32 {
    std::env::var("FUSEMAP_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(96)
}

/// The campaign's seed: `FUSEMAP_FUZZ_SEED` (default 28), so that a run repeats exactly.
fn seed_number() -> u64 {
    std::env::var("FUSEMAP_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(28)
}

/// Runs `name`'s target on `cases()` mutated seeds.
fn fuzz(name: &str) {
    let target = target(name).expect("a target of that name");
    let seed = target.seed();
    let config = Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    };
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed_number().to_le_bytes());
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &key);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let result = runner.run(&prop::collection::vec(op(), 1..4), |ops| {
        let mut bytes = seed.clone();
        for op in &ops {
            op.apply(&mut bytes);
        }
        target
            .check(&bytes, ops.iter().all(Op::moves_bytes))
            .map_err(TestCaseError::fail)
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

macro_rules! fuzz_tests {
    ($($test:ident => $name:literal),* $(,)?) => {
        $(#[test]
        fn $test() {
            fuzz($name);
        })*
    };
}

fuzz_tests! {
    pcd_binary => "pcd-binary",
    pcd_ascii => "pcd-ascii",
    ply_binary => "ply-binary",
    ply_ascii => "ply-ascii",
    glb => "glb",
    mcap => "mcap",
    npy => "npy",
    dca1000_bin => "dca1000-bin",
    dca1000_json => "dca1000-json",
    labelme => "labelme",
    tum => "tum",
    csv_frames => "csv-frames",
    kitti_velodyne => "kitti-velodyne",
    kitti_calib => "kitti-calib",
    kitti_poses => "kitti-poses",
    toml_config => "toml-config",
}

#[test]
fn every_seed_reads() {
    for t in fusemap_fuzz::targets() {
        let seed = t.seed();
        assert!(t.check(&seed, false).is_ok(), "{}", t.name);
        assert!(
            matches!(t.read(&seed), fusemap_fuzz::Reading::Value { .. }),
            "{}: its seed is refused",
            t.name
        );
    }
}

/// The `cargo fuzz` side: the corpus starts from every seed, and a libFuzzer case that keeps
/// the properties (a seed, or bytes that are no file of the format) returns.
#[test]
fn libfuzzer_entry_and_corpus() {
    let dir = tempfile::tempdir().unwrap();
    fusemap_fuzz::write_corpus(dir.path()).unwrap();
    for t in fusemap_fuzz::targets() {
        let seed = std::fs::read(dir.path().join(t.name).join("seed")).unwrap();
        assert_eq!(seed, t.seed(), "{}", t.name);
        fusemap_fuzz::fuzz_one(t.name, &seed);
        fusemap_fuzz::fuzz_one(t.name, b"\x00\xffnot a file of any format\n");
    }
}

#[test]
#[should_panic(expected = "no fuzz target called nothing")]
fn an_unknown_libfuzzer_target_is_named() {
    fusemap_fuzz::fuzz_one("nothing", b"");
}
