//! FMCW MIMO radar data: chirp settings, antenna layout, scan aperture, raw cubes, detections.

use crate::{CoreError, Result};
use nalgebra::Point3;
use num_complex::Complex32;
use serde::{Deserialize, Serialize};

/// Speed of light in vacuum, m/s.
pub const SPEED_OF_LIGHT: f64 = 299_792_458.0;

/// One FMCW chirp as programmed into the radar (TI `profileCfg` terms).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChirpConfig {
    /// Carrier at the start of the ramp, Hz (e.g. 77e9).
    pub start_frequency_hz: f64,
    /// Frequency slope S, Hz/s (e.g. 70e12 for 70 MHz/us).
    pub slope_hz_per_s: f64,
    /// ADC sample rate fs, samples/s.
    pub sample_rate_hz: f64,
    /// ADC samples per chirp N.
    pub samples: usize,
    /// Idle time between chirps, s.
    pub idle_time_s: f64,
    /// Ramp end time, s.
    pub ramp_end_time_s: f64,
    /// Delay from ramp start to the first ADC sample, s.
    pub adc_start_time_s: f64,
}

impl ChirpConfig {
    /// Checks that every quantity is finite and positive and that sampling fits in the ramp.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("start_frequency_hz", self.start_frequency_hz),
            ("slope_hz_per_s", self.slope_hz_per_s),
            ("sample_rate_hz", self.sample_rate_hz),
            ("ramp_end_time_s", self.ramp_end_time_s),
        ];
        if let Some((name, v)) = positive.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return Err(CoreError::invalid(
                "chirp config",
                format!("{name} = {v} must be finite and > 0"),
            ));
        }
        if self.samples == 0 || !(self.idle_time_s >= 0.0 && self.adc_start_time_s >= 0.0) {
            return Err(CoreError::invalid(
                "chirp config",
                "samples must be > 0 and idle/ADC start times >= 0",
            ));
        }
        if self.adc_start_time_s + self.sampling_time_s() > self.ramp_end_time_s {
            return Err(CoreError::invalid(
                "chirp config",
                "ADC sampling runs past the end of the ramp",
            ));
        }
        Ok(())
    }

    /// Duration of the ADC sampling window, `N / fs`.
    pub fn sampling_time_s(&self) -> f64 {
        self.samples as f64 / self.sample_rate_hz
    }

    /// Swept bandwidth seen by the ADC, `B = S N / fs`.
    pub fn bandwidth_hz(&self) -> f64 {
        self.slope_hz_per_s * self.sampling_time_s()
    }

    /// Range resolution `c / 2B`.
    pub fn range_resolution_m(&self) -> f64 {
        SPEED_OF_LIGHT / (2.0 * self.bandwidth_hz())
    }

    /// Largest unambiguous range for complex sampling, `fs c / 2S`.
    pub fn max_range_m(&self) -> f64 {
        self.sample_rate_hz * SPEED_OF_LIGHT / (2.0 * self.slope_hz_per_s)
    }

    /// Wavelength at the centre of the sampled sweep.
    pub fn centre_wavelength_m(&self) -> f64 {
        let fc = self.start_frequency_hz
            + self.slope_hz_per_s * (self.adc_start_time_s + 0.5 * self.sampling_time_s());
        SPEED_OF_LIGHT / fc
    }
}

/// TX and RX antenna phase centres, metres, in the radar frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArrayGeometry {
    pub tx: Vec<Point3<f64>>,
    pub rx: Vec<Point3<f64>>,
}

impl ArrayGeometry {
    /// Virtual (monostatic-equivalent) channel positions, TX-major: element `t * rx + r` is the
    /// midpoint of TX `t` and RX `r`, the usual far-field approximation of a bistatic pair.
    pub fn virtual_channels(&self) -> Vec<Point3<f64>> {
        self.tx
            .iter()
            .flat_map(|t| self.rx.iter().map(move |r| nalgebra::center(t, r)))
            .collect()
    }
}

/// Radar positions at which frames were recorded (a rail or stage scan), metres in the scan
/// frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Aperture {
    pub positions: Vec<Point3<f64>>,
}

/// How the axes of a [`RadarCube`] are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CubeLayout {
    /// `[scan position][tx][rx][fast-time sample]` (SAR scans).
    Scan {
        positions: usize,
        tx: usize,
        rx: usize,
        samples: usize,
    },
    /// `[frame][chirp][tx][rx][sample]` (a sequence of frames for Doppler processing).
    Frames {
        frames: usize,
        chirps: usize,
        tx: usize,
        rx: usize,
        samples: usize,
    },
}

impl CubeLayout {
    /// The dimensions, outermost first (the C-order shape of the cube as an array).
    pub fn shape(&self) -> Vec<usize> {
        match *self {
            CubeLayout::Scan {
                positions,
                tx,
                rx,
                samples,
            } => vec![positions, tx, rx, samples],
            CubeLayout::Frames {
                frames,
                chirps,
                tx,
                rx,
                samples,
            } => vec![frames, chirps, tx, rx, samples],
        }
    }

    /// Number of complex values the layout holds (`None` on overflow).
    pub fn value_count(&self) -> Option<usize> {
        self.shape()
            .iter()
            .try_fold(1usize, |a, &b| a.checked_mul(b))
    }
}

/// Raw complex baseband ADC samples, row-major in the order of its [`CubeLayout`].
#[derive(Debug, Clone, PartialEq)]
pub struct RadarCube {
    layout: CubeLayout,
    data: Vec<Complex32>,
}

impl RadarCube {
    /// A cube whose data length must equal the layout's product of dimensions.
    pub fn new(layout: CubeLayout, data: Vec<Complex32>) -> Result<Self> {
        let expected = layout
            .value_count()
            .ok_or_else(|| CoreError::invalid("radar cube", "dimensions overflow"))?;
        if data.len() != expected {
            return Err(CoreError::length("radar cube data", data.len(), expected));
        }
        Ok(RadarCube { layout, data })
    }

    /// The axis layout.
    pub fn layout(&self) -> CubeLayout {
        self.layout
    }

    /// True when every sample's imaginary part is zero: a real-sampled capture (the ADC's
    /// real mode stored as complex), whose range spectrum is mirrored about its middle, so
    /// only its first half carries ranges. A complex (IQ) capture's whole axis does.
    pub fn is_real(&self) -> bool {
        self.data.iter().all(|v| v.im == 0.0)
    }

    /// All samples, row-major.
    pub fn data(&self) -> &[Complex32] {
        &self.data
    }

    /// For a [`CubeLayout::Scan`] cube, the fast-time samples of one position, TX and RX.
    pub fn scan_samples(&self, position: usize, tx: usize, rx: usize) -> Option<&[Complex32]> {
        let CubeLayout::Scan {
            positions,
            tx: ntx,
            rx: nrx,
            samples,
        } = self.layout
        else {
            return None;
        };
        if position >= positions || tx >= ntx || rx >= nrx {
            return None;
        }
        let start = ((position * ntx + tx) * nrx + rx) * samples;
        self.data.get(start..start + samples)
    }
    /// For a [`CubeLayout::Frames`] cube, the fast-time samples of one frame, chirp loop, TX and
    /// RX.
    pub fn frame_samples(
        &self,
        frame: usize,
        chirp: usize,
        tx: usize,
        rx: usize,
    ) -> Option<&[Complex32]> {
        let CubeLayout::Frames {
            frames,
            chirps,
            tx: ntx,
            rx: nrx,
            samples,
        } = self.layout
        else {
            return None;
        };
        if frame >= frames || chirp >= chirps || tx >= ntx || rx >= nrx {
            return None;
        }
        let start = (((frame * chirps + chirp) * ntx + tx) * nrx + rx) * samples;
        self.data.get(start..start + samples)
    }
}

/// A synthetic-aperture capture: what an imager needs to focus a scan. The cube is
/// [`CubeLayout::Scan`]; `aperture.positions[k]` is where the radar was for scan position `k`,
/// in the frame of the radar at the first position (x is boresight).
#[derive(Debug, Clone, PartialEq)]
pub struct SarCapture {
    pub chirp: ChirpConfig,
    pub array: ArrayGeometry,
    pub aperture: Aperture,
    pub cube: RadarCube,
}

impl SarCapture {
    /// Checks that the parts agree: a scan layout whose positions, TX, RX and samples match the
    /// aperture, array and chirp, at least one position, finite geometry and samples.
    pub fn validate(&self) -> Result<()> {
        self.chirp.validate()?;
        let CubeLayout::Scan {
            positions,
            tx,
            rx,
            samples,
        } = self.cube.layout()
        else {
            return Err(CoreError::invalid(
                "SAR capture",
                "the cube holds frames, not scan positions",
            ));
        };
        check_counts(
            "SAR capture",
            &[
                ("scan positions", positions, self.aperture.positions.len()),
                ("TX", tx, self.array.tx.len()),
                ("RX", rx, self.array.rx.len()),
                ("samples", samples, self.chirp.samples),
            ],
        )?;
        if positions == 0 {
            return Err(CoreError::invalid(
                "SAR capture",
                "the aperture is empty (no scan positions)",
            ));
        }
        check_finite(
            "SAR capture",
            &self.aperture.positions,
            &self.array,
            &self.cube,
        )
    }
}

/// Frames of TDM-MIMO chirp loops from a radar that is not scanned (odometry, people
/// tracking): the cube is [`CubeLayout::Frames`]; within a loop the TX fire one after another,
/// every `idle + ramp end` time.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameCapture {
    pub chirp: ChirpConfig,
    pub array: ArrayGeometry,
    pub cube: RadarCube,
    /// Time of the first chirp, ns.
    pub stamp_ns: u64,
    /// Time from one frame's start to the next, s (TI `frameCfg` periodicity); `None` when
    /// the frames follow each other without gaps.
    pub frame_period_s: Option<f64>,
}

impl FrameCapture {
    /// Checks that the cube holds frames whose TX, RX and samples match the array and chirp,
    /// with at least one frame and chirp loop, and that geometry and samples are finite.
    pub fn validate(&self) -> Result<()> {
        self.chirp.validate()?;
        let CubeLayout::Frames {
            frames,
            chirps,
            tx,
            rx,
            samples,
        } = self.cube.layout()
        else {
            return Err(CoreError::invalid(
                "frame capture",
                "the cube holds scan positions, not frames of chirp loops",
            ));
        };
        check_counts(
            "frame capture",
            &[
                ("TX", tx, self.array.tx.len()),
                ("RX", rx, self.array.rx.len()),
                ("samples", samples, self.chirp.samples),
            ],
        )?;
        if frames == 0 || chirps == 0 {
            return Err(CoreError::invalid(
                "frame capture",
                "the cube holds no frames or no chirp loops",
            ));
        }
        if let Some(period) = self.frame_period_s {
            let busy = chirps as f64 * self.loop_period_s();
            if !(period.is_finite() && period >= busy) {
                return Err(CoreError::invalid(
                    "frame capture",
                    format!(
                        "frame period {period} s is shorter than the frame's {chirps} loops ({busy} s)"
                    ),
                ));
            }
        }
        check_finite("frame capture", &[], &self.array, &self.cube)
    }

    /// Start of frame `frame` after the first chirp, seconds: `frame x` the frame period, or
    /// `frame x loops x` the loop period when the frames follow each other without gaps.
    pub fn frame_offset_s(&self, frame: usize) -> f64 {
        let loops = self.cube.layout().shape()[1] as f64;
        frame as f64 * self.frame_period_s.unwrap_or(loops * self.loop_period_s())
    }

    /// Time stamp of frame `frame`: the capture's stamp plus [`Self::frame_offset_s`], ns.
    pub fn frame_stamp_ns(&self, frame: usize) -> u64 {
        self.stamp_ns + (self.frame_offset_s(frame) * 1e9).round() as u64
    }

    /// Time from one chirp loop to the next, `TX count x (idle + ramp end)`, seconds.
    pub fn loop_period_s(&self) -> f64 {
        self.array.tx.len() as f64 * (self.chirp.idle_time_s + self.chirp.ramp_end_time_s)
    }
}

/// The cube's count of each named axis must equal the description's.
fn check_counts(what: &str, counts: &[(&str, usize, usize)]) -> Result<()> {
    if let Some((name, cube, other)) = counts.iter().find(|(_, a, b)| a != b) {
        return Err(CoreError::invalid(
            what,
            format!("the cube has {cube} {name} but the description {other}"),
        ));
    }
    if counts.iter().any(|&(_, n, _)| n == 0) {
        return Err(CoreError::invalid(
            what,
            "the array is empty (no TX, RX or samples)",
        ));
    }
    Ok(())
}

/// Antenna and scan positions and every sample must be finite.
fn check_finite(
    what: &str,
    positions: &[Point3<f64>],
    array: &ArrayGeometry,
    cube: &RadarCube,
) -> Result<()> {
    let mut points = positions.iter().chain(&array.tx).chain(&array.rx);
    if points.any(|p| !p.coords.iter().all(|v| v.is_finite())) {
        return Err(CoreError::invalid(
            what,
            "an antenna or scan position is not finite",
        ));
    }
    if let Some(i) = cube
        .data()
        .iter()
        .position(|v| !(v.re.is_finite() && v.im.is_finite()))
    {
        return Err(CoreError::invalid(
            what,
            format!("sample {i} of the cube is not finite"),
        ));
    }
    Ok(())
}

/// One detection of a radar point cloud.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// Metres.
    pub range: f64,
    /// Radians, positive to the left (about +z).
    pub azimuth: f64,
    /// Radians, positive up.
    pub elevation: f64,
    /// m/s, positive moving away from the radar.
    pub radial_velocity: f64,
    /// Linear power.
    pub intensity: f64,
}

impl Detection {
    /// Cartesian position in the radar frame:
    /// `(r cos(el) cos(az), r cos(el) sin(az), r sin(el))`.
    pub fn position(&self) -> Point3<f64> {
        let (se, ce) = self.elevation.sin_cos();
        let (sa, ca) = self.azimuth.sin_cos();
        Point3::new(self.range * ce * ca, self.range * ce * sa, self.range * se)
    }
}

/// One radar frame of detections.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RadarScan {
    pub stamp_ns: u64,
    pub frame_id: String,
    pub detections: Vec<Detection>,
}
