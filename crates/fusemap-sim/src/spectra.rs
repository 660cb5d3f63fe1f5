//! Measured reflectance spectra of indoor materials, 600-820 nm, and the spectral quantities
//! built on them (illuminants, Gaussian band responses, band integrals).
//!
//! The spectra are the earthlib ASD subset in `data/material_spectra_600_820nm.csv` (its
//! notice is in `data/NOTICE.md`), compiled into the crate.

use std::collections::BTreeMap;

/// The bundled spectra file.
const SPECTRA_CSV: &str = include_str!("../data/material_spectra_600_820nm.csv");
/// First wavelength of the tables, nm.
pub const START_NM: f64 = 600.0;
/// Spacing of the tables, nm.
pub const STEP_NM: f64 = 10.0;
/// Number of samples per spectrum (600, 610, ..., 820 nm).
pub const SAMPLES: usize = 23;

/// A reflectance spectrum on the 600-820 nm grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spectrum(pub [f64; SAMPLES]);

impl Spectrum {
    /// The same value at every wavelength.
    pub fn flat(v: f64) -> Self {
        Spectrum([v; SAMPLES])
    }

    /// Value at `nm` by linear interpolation, held constant outside 600-820 nm.
    pub fn at(&self, nm: f64) -> f64 {
        let x = ((nm - START_NM) / STEP_NM).clamp(0.0, (SAMPLES - 1) as f64);
        let i = (x.floor() as usize).min(SAMPLES - 2);
        let f = x - i as f64;
        self.0[i] * (1.0 - f) + self.0[i + 1] * f
    }

    /// Mean over the tabulated range (a grey-level summary, e.g. for NIR LiDAR reflectivity).
    pub fn mean(&self) -> f64 {
        self.0.iter().sum::<f64>() / SAMPLES as f64
    }
}

/// The measured samples of each material class (`concrete`, `paint`, `wood`, `metal`,
/// `ceramic_tile`, `glass`).
#[derive(Debug, Clone)]
pub struct SpectralLibrary {
    classes: BTreeMap<String, Vec<Spectrum>>,
}

impl SpectralLibrary {
    /// The bundled library.
    pub fn bundled() -> Self {
        Self::parse(SPECTRA_CSV).unwrap_or_else(|_| SpectralLibrary {
            classes: BTreeMap::new(),
        })
    }

    /// Parses `material,class,sample,r600,...,r820` rows; `#` lines and the header are skipped.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut classes: BTreeMap<String, Vec<Spectrum>> = BTreeMap::new();
        for (n, line) in text.lines().enumerate() {
            if line.starts_with('#') || line.starts_with("material,") || line.trim().is_empty() {
                continue;
            }
            let cols: Vec<&str> = line.split(',').collect();
            if cols.len() != 3 + SAMPLES {
                return Err(format!(
                    "line {}: {} columns, expected {}",
                    n + 1,
                    cols.len(),
                    3 + SAMPLES
                ));
            }
            let mut s = [0.0; SAMPLES];
            for (k, v) in cols[3..].iter().enumerate() {
                s[k] = v
                    .trim()
                    .parse()
                    .map_err(|_| format!("line {}: '{v}' is not a number", n + 1))?;
            }
            classes
                .entry(cols[0].to_owned())
                .or_default()
                .push(Spectrum(s));
        }
        Ok(SpectralLibrary { classes })
    }

    /// Class names.
    pub fn classes(&self) -> impl Iterator<Item = &str> {
        self.classes.keys().map(String::as_str)
    }

    /// The samples of a class.
    pub fn samples(&self, class: &str) -> Option<&[Spectrum]> {
        self.classes.get(class).map(Vec::as_slice)
    }
}

/// Reflectance of clear glass at normal incidence from Fresnel's equation with `n = 1.52`:
/// `R0 = ((n - 1) / (n + 1))^2 = 0.0426`, plus what shows through it (`behind`, attenuated by
/// the two passes through the front surface, `(1 - R0)^2`).
pub fn glass(behind: &Spectrum) -> Spectrum {
    let r0 = ((1.52f64 - 1.0) / (1.52 + 1.0)).powi(2);
    let mut s = [0.0; SAMPLES];
    for (k, v) in s.iter_mut().enumerate() {
        *v = r0 + (1.0 - r0).powi(2) * behind.0[k];
    }
    Spectrum(s)
}

/// Spectral radiance of a black body at `kelvin`, relative units (Planck's law
/// `B(l, T) ~ l^-5 / (exp(hc / l k T) - 1)`), for illuminants such as halogen (~3000 K) or
/// daylight-like (~5500 K) sources.
pub fn blackbody(nm: f64, kelvin: f64) -> f64 {
    const C2: f64 = 1.438_776_877e-2; // h c / k, m K
    let l = nm * 1e-9;
    1.0 / (l.powi(5) * ((C2 / (l * kelvin)).exp() - 1.0)) * 1e-30
}

/// Gaussian band response with centre `centre_nm` and full width at half maximum `fwhm_nm`:
/// `S(l) = exp(-(l - c)^2 / (2 s^2))`, `s = FWHM / (2 sqrt(2 ln 2))`.
pub fn band_response(nm: f64, centre_nm: f64, fwhm_nm: f64) -> f64 {
    let sigma = fwhm_nm / (2.0 * (2.0 * std::f64::consts::LN_2).sqrt());
    (-(nm - centre_nm).powi(2) / (2.0 * sigma * sigma)).exp()
}

/// `sum over l of E(l) R(l) S(l) dl` on a 1 nm grid over +-3 FWHM of the band centre: the signal
/// of band `(centre, fwhm)` for reflectance `r` under illuminant `e`.
pub fn band_signal(r: &Spectrum, e: impl Fn(f64) -> f64, centre_nm: f64, fwhm_nm: f64) -> f64 {
    let half = (3.0 * fwhm_nm).ceil() as i64;
    (-half..=half)
        .map(|d| {
            let nm = centre_nm + d as f64;
            e(nm) * r.at(nm) * band_response(nm, centre_nm, fwhm_nm)
        })
        .sum()
}

/// Band-integrated reflectance `sum E R S / sum E S`: what reflectance calibration recovers.
pub fn band_reflectance(
    r: &Spectrum,
    e: impl Fn(f64) -> f64 + Copy,
    centre_nm: f64,
    fwhm_nm: f64,
) -> f64 {
    band_signal(r, e, centre_nm, fwhm_nm) / band_signal(&Spectrum::flat(1.0), e, centre_nm, fwhm_nm)
}
