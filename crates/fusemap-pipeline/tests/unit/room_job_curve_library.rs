//! Tests of `fusemap_pipeline::room_job::curve_library` (src/room_job/curve_library.rs).

use fusemap_pipeline::room_job::curve_library::*;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// The simulator's Gaussian-slope backscatter, `R0 exp(-tan^2 t / 2 s^2) / (2 s^2 cos^4 t)`
/// plus the diffuse floor `0.02 R0 cos^2 t`, in dB, on 5-degree bins to 40 degrees.
fn model(name: &str, r0: f64, s: f64, noise_db: f64, seed: u64) -> LibraryCurve {
    let edges: Vec<f64> = (0..=8).map(|k| (5.0 * k as f64).to_radians()).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let noise = Normal::new(0.0, noise_db).unwrap();
    let values = edges
        .windows(2)
        .map(|w| {
            let t: f64 = 0.5 * (w[0] + w[1]);
            let c = t.cos();
            let sigma = r0 * (-(t.tan().powi(2)) / (2.0 * s * s)).exp() / (2.0 * s * s * c.powi(4))
                + 0.02 * r0 * c * c;
            Some(10.0 * sigma.log10() + noise.sample(&mut rng))
        })
        .collect();
    LibraryCurve {
        name: name.into(),
        bin_edges_rad: edges,
        intensity_db: values,
    }
}

/// Metal (R0 1, slope 0.08), glass (0.185, 0.08) and cement (0.154, 0.33): with 1 dB of
/// noise on the measured curves, each is identified as itself by both measures.
#[test]
fn noisy_curves_find_their_material() {
    let materials = [
        ("metal", 1.0, 0.08),
        ("glass", 0.185, 0.08),
        ("cement", 0.154, 0.33),
    ];
    let library = CurveLibrary {
        curves: materials
            .iter()
            .map(|&(n, r, s)| model(n, r, s, 0.0, 0))
            .collect(),
    };
    for (k, &(name, r0, s)) in materials.iter().enumerate() {
        let id = library.identify(
            &model("measured", r0, s, 1.0, 10 + k as u64),
            40f64.to_radians(),
        );
        assert_eq!(id.by_distance.as_deref(), Some(name), "{id:?}");
        assert_eq!(id.by_ssim.as_deref(), Some(name), "{id:?}");
    }
}

/// A metal curve whose bins past 30 degrees are swamped (25 dB up, as a bright neighbour's
/// sidelobes would make them) matches metal exactly when the comparison stops at 30
/// degrees; over every bin the swamped ones count.
#[test]
fn bins_past_the_incidence_limit_are_left_out() {
    let library = CurveLibrary {
        curves: vec![
            model("metal", 1.0, 0.08, 0.0, 0),
            model("cement", 0.154, 0.33, 0.0, 0),
        ],
    };
    let mut measured = model("measured", 1.0, 0.08, 0.0, 0);
    for v in measured.intensity_db.iter_mut().skip(6) {
        *v = v.map(|db| db + 25.0);
    }
    let near = library.identify(&measured, 30f64.to_radians());
    assert_eq!(near.by_distance.as_deref(), Some("metal"), "{near:?}");
    assert!(near.matches.iter().all(|m| m.shared_bins == 6));
    assert!(near.matches[0].rms_distance_db < 1e-9, "{near:?}");
    let all = library.identify(&measured, 90f64.to_radians());
    let metal = &all.matches[0];
    assert_eq!(metal.shared_bins, 8);
    // Two of eight bins 25 dB off: an RMS of 25 / 2.
    assert!((metal.rms_distance_db - 12.5).abs() < 1e-9, "{all:?}");
}

#[test]
fn library_files_round_trip_and_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let lib = CurveLibrary {
        curves: vec![model("metal", 1.0, 0.08, 0.0, 0)],
    };
    let path = dir.path().join("lib.json");
    lib.write(&path).unwrap();
    assert_eq!(CurveLibrary::read(&path).unwrap(), lib);
    std::fs::write(
        &path,
        r#"{"curves":[{"name":"x","bin_edges_rad":[0,1],"intensity_db":[1,2]}]}"#,
    )
    .unwrap();
    let e = CurveLibrary::read(&path).unwrap_err();
    assert!(e.to_string().contains("bin edges"), "{e}");
}
