//! `report.md` and its plots under `plots/`: the stage times, the point counts, the station
//! fits, the truth figures with the confusion matrix, the material area table (seed 002,
//! Table 3), the scattering curves per material (seed 002, Fig. 18) with their values, the
//! curve matches, the radar MIPs and top views of the coloured and of the labelled map. The
//! charts carry no text; the report gives their axes and colours.

use super::RoomMetrics;
use super::curve_library::CurveMatch;
use super::top_view::top_view;
use crate::Result;
use crate::chart::{Chart, Ranges};
use fusemap_core::LabelledMap;
use fusemap_multispectral::report::Confusion;
use std::fmt::Write;
use std::path::Path;

/// Incidence range of the scattering chart, degrees, and its dB floor below the strongest.
const CURVE_DEG: f64 = 90.0;
const CURVE_SPAN_DB: f64 = 40.0;

fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Writes the plots into `dir/plots` and returns the report's text.
pub fn write_report(dir: &Path, map: &LabelledMap, m: &RoomMetrics) -> Result<String> {
    let plots = dir.join("plots");
    crate::outputs::create_dir(&plots)?;
    let materials = &map.meta.materials;
    let name = |id: u16| {
        materials
            .get(id)
            .map_or_else(|| id.to_string(), |x| x.name.clone())
    };
    let mut r = String::new();
    // `write!` into a String cannot fail.
    let _ = writeln!(r, "# Room model of `{}`\n", m.dataset);
    let _ = writeln!(
        r,
        "{} map points from {} stations ({} raw, {} after the voxel filter), {} mesh triangles, in {:.1} s.\n",
        m.point_count,
        m.stations,
        m.points.raw,
        m.points.after_voxel_filter,
        m.mesh.triangles,
        m.total_seconds
    );
    let _ = writeln!(r, "## Stages\n\n| stage | seconds |\n|---|---|");
    for s in &m.stages {
        let _ = writeln!(r, "| {} | {:.3} |", s.stage, s.seconds);
    }
    for s in &m.skipped {
        let _ = writeln!(r, "| {s} | skipped |");
    }
    for w in &m.warnings {
        let _ = writeln!(r, "\nWarning: {w}");
    }
    if !m.registration.is_empty() {
        let _ = writeln!(
            r,
            "\n## Station registration\n\n| station | fitness | RMSE (mm) | iterations | moved (deg, mm) | kept |\n|---|---|---|---|---|---|"
        );
        for f in &m.registration {
            let _ = writeln!(
                r,
                "| {} | {:.3} | {:.1} | {} | {:.3}, {:.1} | {} |",
                f.station,
                f.fitness,
                f.rmse_m * 1e3,
                f.iterations,
                f.moved_deg,
                f.moved_m * 1e3,
                f.refused
                    .as_deref()
                    .map_or("yes".to_owned(), |w| format!("no: {w}"))
            );
        }
    }
    if let Some(t) = &m.truth {
        let _ = writeln!(r, "\n## Against the truth\n");
        if let (Some(raw), Some(d)) = (t.rms_surface_distance_raw_m, t.rms_surface_distance_m) {
            let _ = writeln!(
                r,
                "- RMS distance to the true surfaces: {:.2} mm (raw scans {:.2} mm)",
                d * 1e3,
                raw * 1e3
            );
        }
        if let Some(a) = t.label_accuracy {
            let _ = writeln!(
                r,
                "- material labels right: {:.2} % of {} labelled points",
                a * 100.0,
                t.labelled_points
            );
        }
        let ids: Vec<u16> = t
            .confusion
            .keys()
            .chain(t.confusion.values().flat_map(|row| row.keys()))
            .copied()
            .collect::<std::collections::BTreeSet<u16>>()
            .into_iter()
            .collect();
        let mut c = Confusion::new(ids.iter().map(|&id| name(id)).collect());
        for (ti, row) in &t.confusion {
            for (pi, &n) in row {
                let (a, b) = (ids.binary_search(ti), ids.binary_search(pi));
                if let (Ok(a), Ok(b)) = (a, b) {
                    c.counts[a][b] += n as u64;
                }
            }
        }
        fusemap_io::png::write_png(&plots.join("confusion.png"), &c.picture()?)?;
        let _ = writeln!(
            r,
            "\n![confusion](plots/confusion.png)\n\nRows are the true materials, columns the labels, both in the order {}; darker is a larger share of the row.",
            c.classes.join(", ")
        );
    }
    let true_area = |n: &str| {
        let t = m.truth.as_ref()?;
        Some(t.true_area_m2.get(n).copied().unwrap_or(0.0))
    };
    let _ = writeln!(
        r,
        "\n## Material areas (mesh)\n\nThe mesh's area per label; against the truth, the labelled part of the same mesh per true material (each labelled vertex takes its point's true material; `unknown` is what the multispectral camera did not see).\n\n| material | m^2 | true m^2 | error |\n|---|---|---|---|"
    );
    for (n, a) in &m.mesh.area_per_material_m2 {
        match true_area(n) {
            Some(t) if t > 0.0 => {
                let _ = writeln!(
                    r,
                    "| {n} | {a:.3} | {t:.3} | {:+.1} % |",
                    (a - t) / t * 100.0
                );
            }
            _ => {
                let _ = writeln!(r, "| {n} | {a:.3} | | |");
            }
        }
    }
    let _ = writeln!(r, "| all | {:.3} | | |", m.mesh.area_m2);
    let top = m
        .mesh
        .area_per_material_m2
        .values()
        .fold(0.0f64, |a, &b| a.max(b));
    let mut bars = Chart::new(
        480,
        240,
        Ranges {
            x: [0.0, m.mesh.area_per_material_m2.len() as f64],
            y: [0.0, top * 1.05],
        },
    );
    for (k, n) in m.mesh.area_per_material_m2.keys().enumerate() {
        let colour = materials.by_name(n).map_or([128; 3], |x| x.colour);
        bars.bar(
            k as f64 + 0.1,
            k as f64 + 0.9,
            m.mesh.area_per_material_m2[n],
            colour,
        );
    }
    bars.write(&plots.join("areas.png"))?;
    let _ = writeln!(
        r,
        "\n![areas](plots/areas.png)\n\nOne bar a material in the table's order, 0 to {:.2} m^2.",
        top * 1.05
    );
    let curves = &map.meta.scattering;
    if !curves.is_empty() {
        let db = |v: f64| 10.0 * v.log10();
        let peak = curves
            .iter()
            .flat_map(|c| c.mean_intensity.iter().copied())
            .filter(|v| *v > 0.0)
            .fold(f64::MIN, |a, b| a.max(db(b)));
        let mut chart = Chart::new(
            640,
            360,
            Ranges {
                x: [0.0, CURVE_DEG],
                y: [peak - CURVE_SPAN_DB, peak],
            },
        );
        let _ = writeln!(
            r,
            "\n## Scattering curves\n\nMean radar intensity by incidence angle, dB of the voxel power per unit coherent gain (the radar's own units); bins of {:.0} deg.\n",
            (curves[0].bin_edges_rad[1] - curves[0].bin_edges_rad[0]).to_degrees()
        );
        let _ = write!(r, "| material |");
        for w in curves[0].bin_edges_rad.windows(2) {
            let _ = write!(r, " {:.0} |", w[0].to_degrees());
        }
        let _ = writeln!(
            r,
            "\n|---|{}",
            "---|".repeat(curves[0].bin_edges_rad.len() - 1)
        );
        for c in curves {
            let colour = materials.colour(c.material);
            let points: Vec<(f64, f64)> = c
                .bin_edges_rad
                .windows(2)
                .zip(c.mean_intensity.iter().zip(&c.count))
                .filter(|(_, (v, n))| **n >= 5 && **v > 0.0)
                .map(|(w, (v, _))| (0.5 * (w[0] + w[1]).to_degrees(), db(*v)))
                .collect();
            chart.line(&points, colour);
            chart.dots(&points, 3, colour);
            let _ = write!(r, "| {} ({}) |", name(c.material), hex(colour));
            for (v, n) in c.mean_intensity.iter().zip(&c.count) {
                if *n >= 5 && *v > 0.0 {
                    let _ = write!(r, " {:.1} |", db(*v));
                } else {
                    let _ = write!(r, " |");
                }
            }
            let _ = writeln!(r);
        }
        chart.write(&plots.join("scattering.png"))?;
        let _ = writeln!(
            r,
            "\n![scattering](plots/scattering.png)\n\nx: incidence 0 to {CURVE_DEG} deg; y: {:.1} to {:.1} dB; one line a material in its colour (bins with 5 samples or more).",
            peak - CURVE_SPAN_DB,
            peak
        );
    }
    if !m.curve_shapes.is_empty() {
        let _ = writeln!(
            r,
            "\n| material | at normal incidence (first bin), dB | fall-off to {:.0} deg, dB per 10 deg |\n|---|---|---|",
            m.curve_max_incidence_deg
        );
        let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1}"));
        for c in &m.curve_shapes {
            let _ = writeln!(
                r,
                "| {} | {} | {} |",
                c.material,
                opt(c.normal_incidence_db),
                opt(c.falloff_db_per_10deg)
            );
        }
    }
    if !m.identification.is_empty() {
        let _ = writeln!(
            r,
            "\n## Curve matching\n\nEach material's curve against the library, over the bins to {:.0} deg.\n\n| material's curve | by distance | RMS distance, dB | by SSIM | SSIM |\n|---|---|---|---|---|",
            m.curve_max_incidence_deg
        );
        for (n, id) in &m.identification {
            let of = |best: &Option<String>, f: fn(&CurveMatch) -> f64| {
                let hit = id.matches.iter().find(|c| Some(&c.name) == best.as_ref());
                hit.map_or("-".to_string(), |c| format!("{:.2}", f(c)))
            };
            let _ = writeln!(
                r,
                "| {n} | {} | {} | {} | {} |",
                id.by_distance.as_deref().unwrap_or("-"),
                of(&id.by_distance, |c| c.rms_distance_db),
                id.by_ssim.as_deref().unwrap_or("-"),
                of(&id.by_ssim, |c| c.ssim)
            );
        }
    }
    let radar_mips = m.radar.as_ref().map_or(&[][..], |r| &r.mips[..]);
    if !radar_mips.is_empty() {
        let _ = writeln!(
            r,
            "\n## Radar images\n\nMaximum-intensity projections of each scan's volume (40 dB range), in the radar frame.\n"
        );
        for f in radar_mips {
            let _ = writeln!(r, "![{f}](plots/{f})");
        }
    }
    let _ = writeln!(
        r,
        "\n## Top views\n\n1 pixel = 1 cm, x to the right, y up; the ceiling left out.\n"
    );
    let positions = map.points.positions();
    // The map's own colours, then its labels in the material colours.
    let by_material: Vec<[u8; 3]> = map
        .points
        .material()
        .iter()
        .map(|&id| materials.colour(id))
        .collect();
    for (f, colours) in [
        ("top_colour.png", map.points.rgb()),
        ("top_material.png", &by_material[..]),
    ] {
        if let Some(img) = top_view(positions, |i| colours[i], 0.01, 0.25)? {
            fusemap_io::png::write_png(&plots.join(f), &img)?;
            let _ = writeln!(r, "![{f}](plots/{f})");
        }
    }
    let _ = writeln!(
        r,
        "\nMaterial colours: {}.",
        materials
            .iter()
            .map(|x| format!("{} {}", x.name, hex(x.colour)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(r)
}
