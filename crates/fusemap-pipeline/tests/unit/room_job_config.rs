//! Tests of `fusemap_pipeline::room_job::config` (src/room_job/config.rs).

use fusemap_pipeline::room_job::config::*;

/// NaN, infinities, negative and zero sizes are refused with their key and unit.
#[test]
fn numbers_out_of_range_are_named() {
    for (text, want) in [
        (
            "[radar]\nfov_deg = -1.0\n",
            "radar.fov_deg = -1 deg: must be > 0",
        ),
        (
            "[radar]\nvoxel_m = nan\n",
            "radar.voxel_m = NaN: must be a finite number m",
        ),
        ("[radar]\nmax_range_m = inf\n", "radar.max_range_m = inf"),
        (
            "[voxel_filter]\nvoxel_m = 0.0\n",
            "voxel_filter.voxel_m = 0 m: must be > 0",
        ),
        ("[radar]\ncurve_bin_deg = 400.0\n", "at most 360"),
    ] {
        let e = RunConfig::parse(text, "p.toml").unwrap_err().to_string();
        assert!(e.contains("p.toml") && e.contains(want), "{text}: {e}");
    }
    assert!(RunConfig::parse("[radar]\ncurve_guard_m = 0.0\n", "p.toml").is_ok());
}

#[test]
fn empty_is_default_and_printing_round_trips() {
    let c = RunConfig::parse("", "empty").unwrap();
    assert_eq!(c, RunConfig::default());
    let mut changed = c.clone();
    changed.voxel_filter.voxel_m = 0.02;
    changed.materials.params.insert("trees".into(), 10.into());
    let text = changed.to_toml().unwrap();
    assert_eq!(RunConfig::parse(&text, "printed").unwrap(), changed);
}

#[test]
fn unknown_keys_and_values_are_named() {
    let e = RunConfig::parse("[voxel_filter]\nvoxel = 0.01\n", "p.toml").unwrap_err();
    assert!(
        e.to_string().contains("p.toml") && e.to_string().contains("voxel"),
        "{e}"
    );
    let e = RunConfig::parse("[colour]\nextrinsic = \"guess\"\n", "p.toml").unwrap_err();
    assert!(e.to_string().contains("guess"), "{e}");
}
