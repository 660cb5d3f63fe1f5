//! Tests of `fusemap_multispectral::forest` (src/forest.rs).

use fusemap_multispectral::forest::*;
use fusemap_multispectral::forest_walk::{Packed, pack, proba_sums};
use rand::{Rng, SeedableRng};

/// Three Gaussian classes (sd 0.08) in 4 features, one of them uniform noise: centres are
/// at least 0.46 apart, 2.9 sd to the midway plane, so the Bayes error is about 0.5 % and a
/// forest should exceed 97 % and match its OOB estimate.
fn blobs(n: usize, seed: u64) -> (Vec<f32>, Vec<u16>) {
    use rand_distr::{Distribution, Normal};
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let noise = Normal::new(0.0, 0.08).unwrap();
    let centres = [[0.2, 0.5, 0.3], [0.6, 0.4, 0.5], [0.4, 0.8, 0.2]];
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for i in 0..n {
        let c = i % 3;
        for v in centres[c] {
            x.push(v + noise.sample(&mut rng) as f32);
        }
        x.push(rng.r#gen::<f32>());
        y.push(c as u16);
    }
    (x, y)
}

#[test]
fn a_forest_separates_blobs_reproducibly_and_its_oob_estimate_holds() {
    let (x, y) = blobs(3000, 1);
    let s = Samples {
        features: 4,
        values: &x,
        labels: &y,
    };
    let settings = ForestSettings {
        trees: 30,
        ..Default::default()
    };
    let f = Forest::train(&s, settings).unwrap();
    let (tx, ty) = blobs(3000, 2);
    let pred = f.predict_rows(&tx);
    let right = pred
        .iter()
        .zip(&ty)
        .filter(|(p, t)| p.map(|p| p.0) == Some(**t))
        .count();
    let acc = right as f64 / ty.len() as f64;
    println!("test accuracy {acc:.3}, OOB {:.3}", f.oob_accuracy);
    assert!(acc > 0.97, "{acc}");
    // The OOB estimate is within 3 points of held-out accuracy (3000 samples: sd ~0.5 %).
    assert!((acc - f.oob_accuracy).abs() < 0.03);
    assert_eq!(f, Forest::train(&s, settings).unwrap());
    let (c, conf) = f.predict(&[0.2, 0.5, 0.3, 0.5]);
    assert_eq!(c, 0);
    assert!(conf > 0.8 && conf <= 1.0);
    assert!(pred.iter().all(|p| p.is_some()));
    // The packed, blocked prediction agrees with the plain walk, remainder rows included
    // (17,003 rows are a block of 16,384 and one of 619, not a whole number of groups).
    let tiled: Vec<f32> = tx.iter().copied().cycle().take(17_003 * 4).collect();
    for (x, p) in tiled.chunks_exact(4).zip(&f.predict_rows(&tiled)) {
        assert_eq!(Some(f.predict(x)), *p);
    }
    assert!(f.predict_rows(&[f32::NAN, 0.0, 0.0, 0.0])[0].is_none());
}

/// The packed, blocked walk sums the leaf probabilities of the plain walk, for 4 features
/// and for 20, on 700 rows (not a whole number of its groups), for a depth-limited forest
/// and an unbounded one.
#[test]
fn the_packed_walk_sums_as_the_plain_walk() {
    let (x4, y) = blobs(1500, 3);
    for (f, max_depth) in [(4usize, Some(12)), (20, None)] {
        // Features past the fourth: copies of the noise feature, shifted.
        let x: Vec<f32> = x4
            .chunks_exact(4)
            .flat_map(|r| (0..f).map(move |j| if j < 4 { r[j] } else { r[3] + j as f32 }))
            .collect();
        let s = Samples {
            features: f,
            values: &x,
            labels: &y,
        };
        let forest = Forest::train(
            &s,
            ForestSettings {
                trees: 8,
                max_depth,
                ..Default::default()
            },
        )
        .unwrap();
        let rows = &x[..700 * f];
        let mut plain = vec![0f32; 700 * 3];
        for (r, row) in rows.chunks_exact(f).enumerate() {
            for t in 0..forest.trees.len() {
                forest.add_leaf_proba(t, row, &mut plain[r * 3..r * 3 + 3]);
            }
        }
        let packed: Vec<Packed> = (0..forest.trees.len())
            .map(|t| pack(&forest.trees[t], &forest.leaf_proba[t], f, 3).unwrap())
            .collect();
        // The same leaves, summed in the same order: equal to the bit.
        assert!(proba_sums(&packed, rows, f, 3) == plain, "{f} features");
    }
}

/// The small hard task of `datasets/fixtures/forest-overlap` (six overlapping classes of
/// three clusters each, 3 % of labels flipped; 2,000 training and 4,000 test samples),
/// against scikit-learn's accuracy on the same samples for ten seeds (its `sklearn.json`,
/// written by `bench/forest_vs_sklearn.py --fixture`), at depth 12 and unbounded. The two
/// forests draw different random streams, so their mean accuracies differ by chance by
/// about `sqrt(sd_a^2 + sd_b^2) / sqrt(10)` (the seed spreads, measured here 0.3-0.5 pp
/// each). With scikit-learn's midway thresholds the gap may be three of those standard
/// errors; with the default thresholds at the left value the 0.5 pp more
/// (measured 0.3-0.4 pp below scikit-learn here: on a task without a shift between training
/// and use, midway thresholds keep the most margin).
#[test]
fn as_accurate_as_scikit_learn_on_a_hard_task() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../datasets/fixtures/forest-overlap");
    let read = |name: &str| {
        let p = dir.join(name);
        fusemap_multispectral::training::from_csv(&std::fs::read_to_string(&p).unwrap(), name)
            .unwrap()
    };
    let (train, test) = (read("train.csv"), read("test.csv"));
    let class = |l: &String| l.trim_start_matches('m').parse::<u16>().unwrap();
    let labels: Vec<u16> = train.labels.iter().map(class).collect();
    let truth: Vec<u16> = test.labels.iter().map(class).collect();
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sklearn.json")).unwrap()).unwrap();
    let stats = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
        (m, var.sqrt())
    };
    for (key, max_depth, thresholds, allowed) in [
        ("12", Some(12), Thresholds::Midway, 0.0),
        ("none", None, Thresholds::Midway, 0.0),
        ("12", Some(12), Thresholds::LeftValue, 0.005),
        ("none", None, Thresholds::LeftValue, 0.005),
    ] {
        let theirs: Vec<f64> = reference["accuracy"][key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let ours: Vec<f64> = (1..=theirs.len() as u64)
            .map(|seed| {
                let forest = Forest::train(
                    &Samples {
                        features: train.bands,
                        values: &train.values,
                        labels: &labels,
                    },
                    ForestSettings {
                        max_depth,
                        thresholds,
                        seed,
                        ..Default::default()
                    },
                )
                .unwrap();
                let right = forest
                    .predict_rows(&test.values)
                    .iter()
                    .zip(&truth)
                    .filter(|(p, t)| p.map(|p| p.0) == Some(**t))
                    .count();
                right as f64 / truth.len() as f64
            })
            .collect();
        let ((a, sa), (b, sb)) = (stats(&ours), stats(&theirs));
        let error = (sa.powi(2) + sb.powi(2)).sqrt() / (ours.len() as f64).sqrt();
        println!(
            "depth {key}, {thresholds:?}: fusemap {:.2} +- {:.2} %, scikit-learn {:.2} +- {:.2} %",
            a * 100.0,
            sa * 100.0,
            b * 100.0,
            sb * 100.0
        );
        assert!(
            (a - b).abs() < allowed + 3.0 * error,
            "depth {key}, {thresholds:?}: {a} against {b} (standard error {error})"
        );
    }
}

/// A forest from a file with a cycle, a child out of range or a shared child is refused by
/// `check`, and predicting with it anyway neither panics nor reads outside its trees.
#[test]
fn a_malformed_forest_is_refused_and_still_safe_to_walk() {
    let (x, y) = blobs(300, 4);
    let s = Samples {
        features: 4,
        values: &x,
        labels: &y,
    };
    let good = Forest::train(
        &s,
        ForestSettings {
            trees: 3,
            ..Default::default()
        },
    )
    .unwrap();
    good.check("model.json").unwrap();
    let breaks: [fn(&mut Vec<Node>); 4] = [
        |t| t[0].left = 0,
        |t| t[0].left = 60_000,
        |t| {
            let l = t[0].left;
            let last = t.len() - 1;
            t[last] = Node {
                feature: 1,
                class: 0,
                threshold: 0.5,
                left: l,
                right: l + 1,
            };
        },
        |t| t[0].feature = 9,
    ];
    for (k, brk) in breaks.iter().enumerate() {
        let mut bad = good.clone();
        brk(&mut bad.trees[1]);
        let e = bad.check("model.json").unwrap_err().to_string();
        assert!(
            e.contains("model.json") && e.contains("tree 1"),
            "break {k}: {e}"
        );
        let p = bad.predict_rows(&x[..40 * 4]);
        assert!(p.iter().all(|p| p.is_some_and(|(c, _)| c < 3)), "break {k}");
    }
}

#[test]
fn bad_samples_are_refused() {
    let s = Samples {
        features: 2,
        values: &[0.0, 1.0, 2.0],
        labels: &[0, 1],
    };
    assert!(Forest::train(&s, ForestSettings::default()).is_err());
    let s = Samples {
        features: 1,
        values: &[0.0, f32::NAN],
        labels: &[0, 1],
    };
    let e = Forest::train(&s, ForestSettings::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("sample 1"), "{e}");
    let ok = Samples {
        features: 1,
        values: &[0.0, 1.0],
        labels: &[0, 1],
    };
    for (settings, says) in [
        (
            ForestSettings {
                max_depth: Some(0),
                ..ForestSettings::default()
            },
            "max_depth 0",
        ),
        (
            ForestSettings {
                min_samples_leaf: 0,
                ..ForestSettings::default()
            },
            "min_samples_leaf 0",
        ),
    ] {
        let e = Forest::train(&ok, settings).unwrap_err().to_string();
        assert!(e.contains(says), "{e}");
    }
}
