//! Tests of `fusemap_sim::workbench` (src/workbench.rs).

use fusemap_sim::scene::PoseDef;
use fusemap_sim::scene::WorkbenchDef;
use fusemap_sim::workbench::*;
use nalgebra::{Vector2, Vector3};
use rand::SeedableRng;

fn def() -> WorkbenchDef {
    WorkbenchDef {
        table: [0.4, 0.6],
        grid: [9, 12],
        targets: 106,
        cylinder_radius: 0.025,
        cylinder_height: 0.1,
        marker_noise_m: 0.001,
        radar_noise_m: 0.004,
        radar: PoseDef {
            translation: [0.2, -0.15, 0.0],
            rpy_deg: [0.0, 0.0, 90.0],
        },
        camera: PoseDef {
            translation: [0.2, 0.3, 0.9],
            rpy_deg: [0.0, 90.0, 0.0],
        },
    }
}

#[test]
fn markers_carry_the_simulated_noise() {
    let set = generate(&def(), &mut rand::rngs::StdRng::seed_from_u64(1));
    assert_eq!(set.targets.len(), 106);
    let err: Vec<f64> = set
        .targets
        .iter()
        .map(|t| (set.t_table_camera * t.camera_marker - (t.truth + Vector3::z() * 0.1)).norm())
        .collect();
    // |3D Gaussian| has mean sigma * 2 sqrt(2 / pi) = 1.6 mm for sigma = 1 mm.
    let mean = err.iter().sum::<f64>() / err.len() as f64;
    assert!((mean - 0.0016).abs() < 0.0003, "{mean}");
}

#[test]
fn similarity_is_worse_than_affine_which_is_worse_than_a_nonlinear_fit() {
    let set = generate(&def(), &mut rand::rngs::StdRng::seed_from_u64(2));
    // Similarity: (a, b, tx, ty) with x' = a x - b y + tx, y' = b x + a y + ty.
    let similarity = fit_rms(&set, |p| {
        [vec![p.x, -p.y, 1.0, 0.0], vec![p.y, p.x, 0.0, 1.0]]
    });
    let separate = |v: Vec<f64>| {
        let z = vec![0.0; v.len()];
        [[v.clone(), z.clone()].concat(), [z, v].concat()]
    };
    let affine = fit_rms(&set, |p| separate(vec![1.0, p.x, p.y]));
    // A cubic polynomial stands in for the spline: smooth, nonlinear, few parameters.
    let cubic = fit_rms(&set, |p| {
        let mut v = vec![1.0];
        for i in 0..=3 {
            for j in 0..=(3 - i) {
                if i + j > 0 {
                    v.push(p.x.powi(i) * p.y.powi(j));
                }
            }
        }
        separate(v)
    });
    assert!(
        similarity > 1.2 * affine,
        "similarity {similarity} vs affine {affine}"
    );
    // Seen with seed 2: 2.03, 1.00 and 0.67 cm (the paper's test errors: 2.78, 1.11, 0.70).
    // An affine fit leaves the ~1 cm warp; the cubic leaves little more than the 4 mm noise.
    assert!(affine > 0.006, "affine rms {affine}");
    assert!(cubic < 0.75 * affine, "cubic {cubic} vs affine {affine}");
    // The affine part is real: the truth-to-radar map is not a similarity.
    let (a, _) = fusemap_sim::workbench::affine();
    let ata = a.transpose() * a;
    assert!((ata[(0, 0)] - ata[(1, 1)]).abs() > 0.05 || ata[(0, 1)].abs() > 0.01);
}

/// Root-mean-square error of the least-squares fit from radar estimates to truth (radar
/// frame) of a model linear in its parameters: `rows(p)` gives the two design rows of estimate
/// `p`.
fn fit_rms(set: &Workbench, rows: impl Fn(&Vector2<f64>) -> [Vec<f64>; 2]) -> f64 {
    use nalgebra::{DMatrix, DVector};
    let n = set.targets.len();
    let cols = rows(&Vector2::zeros())[0].len();
    let mut a = DMatrix::zeros(2 * n, cols);
    let mut y = DVector::zeros(2 * n);
    for (i, t) in set.targets.iter().enumerate() {
        let [rx, ry] = rows(&t.radar);
        for k in 0..cols {
            a[(2 * i, k)] = rx[k];
            a[(2 * i + 1, k)] = ry[k];
        }
        let truth = set.t_table_radar.inverse() * t.truth;
        y[2 * i] = truth.x;
        y[2 * i + 1] = truth.y;
    }
    let sol = a
        .clone()
        .svd(true, true)
        .solve(&y, 1e-12)
        .expect("least squares");
    ((a * sol - y).norm_squared() / n as f64).sqrt()
}
