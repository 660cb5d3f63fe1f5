//! `fusemap`: the command-line face of the fusemap libraries. Every subcommand parses its
//! arguments and calls library code; nothing here computes.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::Duration;

#[derive(Parser)]
#[command(
    name = "fusemap",
    version,
    about = "Sensor-fusion mapping: geometric-physical room models and radar odometry"
)]
struct Cli {
    /// More log detail (-v info, -vv debug, -vvv trace).
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    /// Only errors.
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the main job (`fusemap run`) on the bundled room-small dataset with the default
    /// configuration, and say where the outputs are and how to open them.
    Demo {
        /// Output directory (created if missing).
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Build the geometric-physical room model of a dataset: register the LiDAR stations,
    /// filter, estimate normals, colour and label the map, and write map.glb, map.mcap,
    /// map.ply, pipeline.toml and metrics.json into --out (all at once, or nothing on error).
    Run {
        /// Dataset directory (with dataset.toml).
        #[arg(required_unless_present = "print_config")]
        dataset: Option<PathBuf>,
        /// Pipeline configuration (TOML; every key has a default, see docs/pipeline.md).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Print the effective configuration and exit.
        #[arg(long)]
        print_config: bool,
        /// Output directory (created if missing).
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Render a scene file into a dataset: sensor files in their real formats, dataset.toml,
    /// ground truth under truth/ and checksums.sha256.
    Simulate {
        /// The scene (TOML; see docs/simulator.md).
        scene: PathBuf,
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Random seed (default: the scene's `seed`).
        #[arg(long)]
        seed: Option<u64>,
    },
    /// Show what a .glb, .mcap, .ply, .pcd or KITTI .bin file holds.
    Inspect {
        /// The file to inspect.
        file: PathBuf,
    },
    /// Radar processing: focus a SAR capture, calibrate channels on a corner reflector, or
    /// detect targets in raw frames.
    Radar {
        #[command(subcommand)]
        job: RadarJob,
    },
    /// Material classification of multispectral captures: train a random forest, predict, or
    /// train on one capture and evaluate on another.
    Classify {
        #[command(subcommand)]
        job: ClassifyJob,
    },
    /// Sensor calibration.
    Calibrate {
        #[command(subcommand)]
        job: CalibrateJob,
    },
    /// Turn a public recording into a fusemap dataset.
    Import {
        #[command(subcommand)]
        job: ImportJob,
    },
    /// Convert between map and cloud formats (.glb, .mcap, .ply, .pcd, KITTI .bin), chosen by
    /// extension.
    Convert {
        /// Input file.
        input: PathBuf,
        /// Output file; an existing file is replaced only once the new one is complete.
        output: PathBuf,
    },
    /// Register two clouds (PLY, PCD, KITTI .bin, .glb, .mcap) by ICP: transform.txt (the
    /// 4 x 4 T_target_source), transform.tum, metrics.json (fitness, RMSE, why it stopped).
    Register {
        /// The cloud to move.
        source: PathBuf,
        /// The cloud it is moved onto.
        target: PathBuf,
        /// point-to-point, point-to-plane or gicp.
        #[arg(long, default_value = "point-to-plane")]
        method: String,
        /// Voxel edge of a voxel-grid filter applied to both clouds first, metres.
        #[arg(long)]
        voxel: Option<f64>,
        /// Pairs farther apart than this are left out, metres.
        #[arg(long, default_value_t = 1.0)]
        max_distance: f64,
        /// Iteration cap.
        #[arg(long, default_value_t = 30)]
        max_iterations: usize,
        /// Starting T_target_source: a 4 x 4 matrix file (as transform.txt is written).
        #[arg(long)]
        init: Option<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Radar-only odometry from detection frames: trajectory.tum, a radar map (.glb, .mcap,
    /// .ply) with the trajectory, metrics.json (ATE and RPE against the dataset's truth).
    Odometry {
        /// Dataset directory (its radar_frame_* files), a directory of frame CSVs, a directory
        /// of radar folders (radar1/, radar2/, ...: index-named CSV scans and a
        /// timestamp_and_odom.csv each) or one such folder, a CSV recording (frame or stamp
        /// column), an MCAP of foxglove.PointCloud or ROS 2 PointCloud2 detections, or a rig
        /// .toml of several mounted radars.
        input: PathBuf,
        /// landmark-icp (clusters of detections matched by their shape, then ICP), doppler-window (Doppler fused with
        /// scan-to-map matching in a sliding window), doppler-icp (point-to-line onto a local
        /// map), icp or ndt (scan-to-scan baselines) or doppler (dead reckoning).
        #[arg(long, default_value = "landmark-icp")]
        method: String,
        /// planar (SE(2): x, y, heading) or 3d (SE(3); landmark-icp, icp and doppler).
        #[arg(long, default_value = "planar")]
        mode: String,
        /// CSV column names where they differ from fusemap's: key=column pairs (range,
        /// azimuth, elevation, x, y, z, velocity, intensity, frame, stamp) and units
        /// (angles=deg|rad, stamps=ns|s), e.g. "velocity=doppler,intensity=snr,angles=deg".
        #[arg(long, default_value = "")]
        columns: String,
        /// Detect the dataset's raw frame cubes (radar_raw_*, or one capture .json) through
        /// the radar imager (range-Doppler, CFAR, CS-AMP angles) instead of reading detections.
        #[arg(long)]
        raw: bool,
        /// Mounts of a directory of radar folders: CSV radar,x,y,yaw (metres, radians; or
        /// yaw_deg), default INPUT/mounts.csv.
        #[arg(long)]
        mounts: Option<PathBuf>,
        /// The true trajectory (TUM, KITTI poses, or a CSV of timestamp, x, y, yaw), in place of
        /// what the input carries.
        #[arg(long)]
        truth: Option<PathBuf>,
        /// No side slip: the sideways velocity at the platform's origin is zero (a car whose
        /// origin is its rear axle, as RadarScenes').
        #[arg(long)]
        nonholonomic: bool,
        /// The no-side-slip constraint's standard deviation, m/s (0 holds it exactly).
        #[arg(long, default_value_t = 0.1)]
        side_slip: f64,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Trajectory errors as evo computes them (TUM or KITTI pose files).
    Eval {
        #[command(subcommand)]
        job: EvalCommand,
    },
}

/// Options both trajectory errors take.
#[derive(clap::Args)]
struct EvalArgs {
    /// Estimated trajectory (TUM, or KITTI odometry poses).
    estimate: PathBuf,
    /// Reference trajectory, the same format.
    reference: PathBuf,
    /// Alignment of the estimate onto the reference: se3, sim3 or none.
    #[arg(long, default_value = "se3")]
    align: String,
    /// Largest time difference of paired poses, seconds (evo's default).
    #[arg(long, default_value_t = 0.01)]
    max_diff: f64,
    /// Directory for metrics.json, trajectory.png and error.png.
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Subcommand)]
enum EvalCommand {
    /// Absolute trajectory error (translation part), as evo_ape.
    Ate {
        #[command(flatten)]
        args: EvalArgs,
    },
    /// Relative pose error over pairs DELTA poses apart, as evo_rpe (--delta, unit frames).
    Rpe {
        #[command(flatten)]
        args: EvalArgs,
        #[arg(long, default_value_t = 1)]
        delta: usize,
    },
}

/// How to read a raw TI capture.
#[derive(clap::Args)]
struct TiArgs {
    /// The TI mmWave SDK .cfg the raw capture was recorded with (profileCfg, chirpCfg,
    /// frameCfg, channelCfg, adcCfg/adcbufCfg).
    #[arg(long)]
    cfg: Option<PathBuf>,
    /// Board whose antenna layout to use with --cfg: iwr6843isk, iwr1443boost,
    /// iwr1642boost or mmwcas (default: from the band and TX).
    #[arg(long, requires = "cfg")]
    device: Option<String>,
    /// Axis order of a .npy cube with --cfg, outermost first, from frame, loop, chirp (loop
    /// and TX), tx, rx, channel (TX and RX), sample; e.g. chirp,rx,sample (OpenRadar).
    /// Default: inferred from the sizes.
    #[arg(long, requires = "cfg")]
    layout: Option<String>,
}

impl TiArgs {
    fn options(self) -> Option<fusemap_pipeline::ti_frames::TiOptions> {
        self.cfg.map(|cfg| fusemap_pipeline::ti_frames::TiOptions {
            cfg,
            device: self.device,
            layout: self.layout,
        })
    }
}

#[derive(Subcommand)]
enum RadarJob {
    /// Image a capture (a dataset directory or a capture .json naming a DCA1000 .bin or a .npy)
    /// and write volume.npy + volume.json, MIP pictures, points.ply/.pcd and metrics.json.
    /// With --imager range-azimuth, frame captures (raw frames, or a TI .bin/.npy with --cfg)
    /// are imaged frame by frame: range_azimuth.png, peaks.csv, points.ply and metrics.json.
    Image {
        /// Dataset directory or capture description (.json); with --cfg a DCA1000 .bin or a
        /// complex .npy cube.
        input: PathBuf,
        /// rma, backprojection, range-azimuth or cs-amp.
        #[arg(long, default_value = "backprojection")]
        imager: String,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        ti: TiArgs,
        /// Grid extents in metres, radar frame: x0:x1,y0:y1,z0:z1 (default: from the capture).
        #[arg(long, requires = "voxel")]
        grid: Option<String>,
        /// Voxel edge, metres (with --grid).
        #[arg(long, requires = "grid")]
        voxel: Option<f64>,
        /// A channel calibration (.json from `radar calibrate`) to apply first.
        #[arg(long)]
        calibration: Option<PathBuf>,
        /// Imager parameters as TOML, e.g. 'window = "taylor"'.
        #[arg(long, default_value = "")]
        params: String,
    },
    /// Estimate per-channel gain, phase and range offset from a corner-reflector capture.
    Calibrate {
        /// Dataset directory or capture description (.json).
        input: PathBuf,
        /// Reflector position x,y,z in metres, radar frame at the first scan position.
        #[arg(
            long,
            value_delimiter = ',',
            allow_hyphen_values = true,
            required = true
        )]
        reflector: Vec<f64>,
        /// Output calibration file (.json).
        #[arg(long)]
        out: PathBuf,
    },
    /// Detect targets (range, azimuth, elevation, radial velocity) in raw frames of chirp
    /// loops: range-Doppler FFT, CFAR, then FFT or CS-AMP angles. Writes frame_NNNN.csv,
    /// detections.mcap, range_doppler.png and metrics.json.
    Detect {
        /// Dataset directory (all its radar_raw_* frames), a frame capture (.json), or with
        /// --cfg a DCA1000 .bin or a complex .npy cube.
        input: PathBuf,
        #[command(flatten)]
        ti: TiArgs,
        /// Angle estimation: fft or cs-amp.
        #[arg(long, default_value = "fft")]
        angle: String,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Detector parameters as TOML, e.g. 'pfa = 1e-5'.
        #[arg(long, default_value = "")]
        params: String,
    },
}

#[derive(Subcommand)]
enum ImportJob {
    /// KITTI frames (object benchmark: velodyne/, image_2/, calib/; a raw drive:
    /// velodyne_points/, image_02/ and its calib_*.txt; or one folder of NAME.bin, NAME.png,
    /// NAME.txt) as a dataset with camera 2, the Velodyne and the published calibration as
    /// truth.
    Kitti {
        /// The KITTI folder.
        dir: PathBuf,
        /// Frame names to keep, comma-separated (default: all).
        #[arg(long, value_delimiter = ',')]
        frames: Option<Vec<String>>,
        /// Start the camera's initial guess this many degrees (about a random axis) from the
        /// published calibration ...
        #[arg(long, default_value_t = 0.0)]
        perturb_deg: f64,
        /// ... and this many centimetres (in a random direction).
        #[arg(long, default_value_t = 0.0)]
        perturb_cm: f64,
        /// Seed of the random axis and direction.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The dataset directory to write.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum CalibrateJob {
    /// Camera intrinsics from the chessboard in a dataset's RGB captures: writes OpenCV YAML
    /// and, beside it, a .json with per-view errors and parameter standard deviations.
    Intrinsics {
        /// Dataset directory (its captures' rgb images).
        dataset: PathBuf,
        /// Inner corners per row and per column of the board.
        #[arg(long, default_value_t = 8)]
        cols: usize,
        #[arg(long, default_value_t = 6)]
        rows: usize,
        /// Square side, metres.
        #[arg(long, default_value_t = 0.03)]
        square: f64,
        /// Output camera file (.yaml).
        #[arg(long)]
        out: PathBuf,
    },
    /// Radar-to-true-position mappings (similarity, affine, thin-plate spline) between radar
    /// estimates and true positions of the same targets: each fitted on all pairs
    /// (transforms.json, transform_<model>.txt as a 4 x 4 matrix) and evaluated over random
    /// divisions (metrics.json and charts). Example: `fusemap calibrate radar-map --radar
    /// radar.csv --truth truth.csv --out out/map`.
    RadarMap {
        /// Radar estimates, CSV `id,x_m,y_m[,z_m]`.
        #[arg(long)]
        radar: PathBuf,
        /// True positions with the same ids, CSV (3-D truth of 2-D estimates is projected
        /// into its workspace plane).
        #[arg(long)]
        truth: PathBuf,
        /// Ground markers, CSV, defining that plane (default: the truth points' own plane).
        #[arg(long)]
        plane: Option<PathBuf>,
        /// similarity, affine, tps or all.
        #[arg(long, default_value = "all")]
        model: String,
        /// Random 70 / 30 divisions (0: only fit each model on all pairs).
        #[arg(long, default_value_t = 1000)]
        splits: usize,
        /// The spline's data weight in [0, 1] (default: chosen by cross-validation).
        #[arg(long)]
        p: Option<f64>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// The extrinsic of a 2-D radar (range and azimuth) to 3-D targets a LiDAR sees, from
    /// board or reflector poses: writes transform.txt (T_radar_lidar) and metrics.json with
    /// each axis's standard deviation and the axes the layout leaves unfixed. Example:
    /// `fusemap calibrate radar-board --pairs boards.csv --prior z=0.25:0.01 --out out/board`.
    RadarBoard {
        /// Target poses, CSV `id,radar_x_m,radar_y_m,lidar_x_m,lidar_y_m,lidar_z_m`.
        #[arg(long)]
        pairs: PathBuf,
        /// Starting T_radar_lidar: a 4 x 4 matrix file (as transform.txt is written); default
        /// the identity.
        #[arg(long)]
        init: Option<PathBuf>,
        /// A prior on an axis, `AXIS=VALUE:SIGMA` (x, y, z in metres; roll, pitch, yaw in
        /// degrees), e.g. a measured mounting height `z=0.25:0.01`; repeatable.
        #[arg(long = "prior")]
        priors: Vec<String>,
        /// The radar's range noise, metres (one standard deviation).
        #[arg(long, default_value_t = 0.05)]
        range_noise: f64,
        /// The radar's azimuth noise, degrees.
        #[arg(long, default_value_t = 1.0)]
        azimuth_noise_deg: f64,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// The camera's extrinsic to the LiDAR, refined on scene edges from the dataset's initial
    /// guess (or from the DLT of --pairs): writes extrinsic.toml, overlays of the scan before
    /// and after, metrics.json.
    LidarCamera {
        /// Dataset directory (captures with a lidar scan and a camera image).
        dataset: PathBuf,
        /// LiDAR-pixel pairs picked in both (CSV id,x_m,y_m,z_m,u_px,v_px; LiDAR frame, at
        /// least 6, not coplanar): a DLT fit to them is where the edge refinement starts.
        #[arg(long)]
        pairs: Option<PathBuf>,
        /// The camera sensor's name (an RGB camera, or a multispectral one, whose edges are
        /// found in its pseudo-panchromatic image).
        #[arg(long, default_value = "rgb")]
        camera: String,
        /// Voxel side for the LiDAR planes, metres. livox_camera_calib's 0.5 m suits dense
        /// accumulated clouds; a 100,000-point scan with 2 cm range noise needs 1 m.
        #[arg(long, default_value_t = 1.0)]
        voxel: f64,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// The radar's extrinsic to the LiDAR from corner reflectors seen by both (a weighted
    /// rigid fit of their centres): writes extrinsic.toml, reflectors.csv, radar MIPs, metrics.json.
    RadarLidar {
        /// Dataset directory (a lidar scan and a radar scan capture).
        dataset: PathBuf,
        /// A channel calibration from `fusemap radar calibrate` (default: the dataset's
        /// calibration capture, if it has one).
        #[arg(long)]
        calibration: Option<PathBuf>,
        /// The radar imager.
        #[arg(long, default_value = "backprojection")]
        imager: String,
        /// Voxel of the coarse radar image, metres (peaks are refined on 1/8 of it).
        #[arg(long, default_value_t = 0.02)]
        voxel: f64,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum ClassifyJob {
    /// Train a material model on the LabelMe polygons of a capture.
    Train {
        /// Dataset directory.
        dataset: PathBuf,
        /// Which multispectral capture (0-based).
        #[arg(long, default_value_t = 0)]
        capture: usize,
        /// Output model (.json).
        #[arg(long)]
        out: PathBuf,
        /// Settings as TOML: trees, max_depth (or "none"), min_samples_split, min_samples_leaf,
        /// max_features, bootstrap, class_weight ("balanced"), thresholds ("midway"), seed, demosaic.
        #[arg(long, default_value = "")]
        params: String,
        /// Also write the training spectra (class, then one reflectance per band) to this CSV.
        #[arg(long)]
        samples_out: Option<PathBuf>,
    },
    /// Label a capture (labels.png, composite.png, metrics.json), or the rows of a spectra CSV.
    Predict {
        /// Model from `classify train`.
        model: PathBuf,
        /// Dataset directory (with --capture), or omit and give --spectra.
        dataset: Option<PathBuf>,
        /// Which multispectral capture (0-based).
        #[arg(long, default_value_t = 0)]
        capture: usize,
        /// A CSV of spectra (class,b1,...,bB; class may be empty) to classify instead.
        #[arg(long, conflicts_with = "dataset")]
        spectra: Option<PathBuf>,
        /// Output directory (a capture) or CSV file (--spectra).
        #[arg(long)]
        out: PathBuf,
        /// Settings as TOML: demosaic, radius, min_area.
        #[arg(long, default_value = "")]
        params: String,
    },
    /// Train on one capture and evaluate on another (different illumination): per-class
    /// precision and recall, confusion matrix, pictures, labels on the LiDAR scan.
    Eval {
        /// Dataset directory.
        dataset: PathBuf,
        /// Capture to train on (its LabelMe polygons).
        #[arg(long, default_value_t = 0)]
        train: usize,
        /// Capture to score (against its ground-truth material mask).
        #[arg(long, default_value_t = 1)]
        test: usize,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Settings as TOML, as for train and predict.
        #[arg(long, default_value = "")]
        params: String,
    },
}

/// Parses `x0:x1,y0:y1,z0:z1` with voxel `v` into a grid.
fn parse_grid(text: &str, voxel: f64) -> Result<fusemap_core::plugin::VoxelGrid> {
    let axes: Vec<(f64, f64)> = text
        .split(',')
        .map(|a| {
            let (lo, hi) = a.split_once(':').context("each axis is lo:hi")?;
            Ok((lo.trim().parse::<f64>()?, hi.trim().parse::<f64>()?))
        })
        .collect::<Result<_>>()
        .with_context(|| format!("--grid {text:?}"))?;
    anyhow::ensure!(axes.len() == 3, "--grid needs three axes x0:x1,y0:y1,z0:z1");
    anyhow::ensure!(voxel.is_finite() && voxel > 0.0, "--voxel must be > 0");
    let mut dims = [0usize; 3];
    for (d, (lo, hi)) in dims.iter_mut().zip(&axes) {
        anyhow::ensure!(
            lo.is_finite() && hi >= lo,
            "--grid axis {lo}:{hi} must be finite and increasing"
        );
        *d = ((hi - lo) / voxel).floor() as usize + 1;
    }
    anyhow::ensure!(
        dims.iter()
            .try_fold(1usize, |a, &b| a.checked_mul(b))
            .is_some_and(|n| n <= 200_000_000),
        "--grid with --voxel {voxel} makes {dims:?} voxels, too many"
    );
    Ok(fusemap_core::plugin::VoxelGrid {
        origin: nalgebra::Point3::new(axes[0].0, axes[1].0, axes[2].0),
        voxel,
        dims,
    })
}

fn init_logging(verbose: u8, quiet: bool) {
    let level = match (quiet, verbose) {
        (true, _) => "error",
        (false, 0) => "warn",
        (false, 1) => "info",
        (false, 2) => "debug",
        _ => "trace",
    };
    let filter = tracing_subscriber::EnvFilter::try_from_env("FUSEMAP_LOG")
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(level));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .init();
}

/// A spinner on stderr; indicatif draws nothing when stderr is not a terminal.
/// A bar over the `n` stages of a job (hidden when quiet or not on a terminal).
fn stage_bar(quiet: bool, n: usize) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(n as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.enable_steady_tick(Duration::from_millis(120));
    bar
}

fn spinner(quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    bar.enable_steady_tick(Duration::from_millis(120));
    bar
}

/// `println!` into `out`, returning the error instead of panicking (a closed pipe, as when the
/// output goes to `head` or `grep -q`, is then handled in `main`).
macro_rules! sayln {
    ($out:expr, $($arg:tt)*) => {
        writeln!($out, $($arg)*)?
    };
}

/// `print!` into `out`, see [`sayln`].
macro_rules! say {
    ($out:expr, $($arg:tt)*) => {
        write!($out, $($arg)*)?
    };
}

/// Runs the room-model job with a bar over its stages (hidden when quiet or not on a
/// terminal) and a line per finished stage.
fn run_room_with_bar(
    dataset: &std::path::Path,
    config: &fusemap_pipeline::room_job::config::RunConfig,
    out: &std::path::Path,
    quiet: bool,
) -> Result<fusemap_pipeline::room_job::RoomMetrics> {
    use fusemap_pipeline::room_job::{Event, STAGES, run_room};
    let bar = stage_bar(quiet, STAGES.len());
    let metrics = run_room(dataset, config, out, |e| match e {
        Event::Started { index, name } => {
            bar.set_position(index as u64);
            bar.set_message(name.to_owned());
        }
        Event::Skipped { name, reason } => bar.println(format!("  {name}: skipped ({reason})")),
        Event::Finished { name, seconds } => bar.println(format!("  {name:<18} {seconds:>7.2} s")),
    })
    .with_context(|| format!("run {}", dataset.display()))?;
    bar.finish_and_clear();
    Ok(metrics)
}

/// What a room-model run made, for the terminal.
fn summarise_room(
    stdout: &mut impl Write,
    m: &fusemap_pipeline::room_job::RoomMetrics,
    out: &std::path::Path,
) -> Result<()> {
    sayln!(
        stdout,
        "{} map points from {} stations ({} raw), {} triangles, in {:.1} s",
        m.point_count,
        m.stations,
        m.points.raw,
        m.mesh.triangles,
        m.total_seconds
    );
    if let Some(t) = &m.truth {
        if let Some(d) = t.rms_surface_distance_m {
            sayln!(
                stdout,
                "  RMS distance to the true surfaces {:.2} mm",
                d * 1e3
            );
        }
        if let Some(a) = t.label_accuracy {
            sayln!(
                stdout,
                "  material labels {:.1} % right ({} labelled points)",
                a * 100.0,
                t.labelled_points
            );
        }
    }
    for s in &m.skipped {
        sayln!(stdout, "  skipped {s}");
    }
    for w in &m.warnings {
        sayln!(stdout, "  warning: {w}");
    }
    sayln!(stdout, "written to {}:", out.display());
    for o in &m.outputs {
        sayln!(stdout, "  {:<14} {:>10} bytes", o.file, o.bytes);
    }
    sayln!(
        stdout,
        "  pipeline.toml, metrics.json, report.md (plots/), scattering_library.json"
    );
    Ok(())
}

fn run(cli: Cli) -> Result<()> {
    let mut stdout = std::io::stdout().lock();
    match cli.command {
        Command::Demo { out } => {
            let dataset = fusemap_pipeline::demo::default_dataset();
            let metrics = run_room_with_bar(&dataset, &Default::default(), &out, cli.quiet)?;
            if !cli.quiet {
                summarise_room(&mut stdout, &metrics, &out)?;
                sayln!(
                    stdout,
                    "open map.glb in Blender (File > Import > glTF 2.0) or \
                     https://gltf-viewer.donmccurdy.com/, map.mcap in Foxglove (3D panel, \
                     display frame map), map.ply in CloudCompare or MeshLab"
                );
            }
        }
        Command::Run {
            dataset,
            config,
            print_config,
            out,
        } => {
            use fusemap_pipeline::room_job::config::RunConfig;
            let config = match &config {
                Some(path) => RunConfig::read(path)?,
                None => RunConfig::default(),
            };
            if print_config {
                say!(stdout, "{}", config.to_toml()?);
                return Ok(());
            }
            let Some(dataset) = dataset else {
                anyhow::bail!("run: name a dataset directory");
            };
            let metrics = run_room_with_bar(&dataset, &config, &out, cli.quiet)?;
            if !cli.quiet {
                summarise_room(&mut stdout, &metrics, &out)?;
            }
        }
        Command::Simulate { scene, out, seed } => {
            let bar = spinner(cli.quiet);
            let summary =
                fusemap_sim::simulate(&scene, &out, seed, |step| bar.set_message(step.to_owned()))
                    .context("simulate")?;
            bar.finish_and_clear();
            if !cli.quiet {
                sayln!(
                    stdout,
                    "{} files written to {}",
                    summary.files.len() + 1,
                    out.display()
                );
                if summary.lidar_seconds > 0.0 {
                    sayln!(
                        stdout,
                        "  LiDAR: {} rays, {:.0} rays/s",
                        summary.lidar_rays,
                        summary.lidar_rays as f64 / summary.lidar_seconds
                    );
                }
                if summary.radar_seconds > 0.0 {
                    sayln!(
                        stdout,
                        "  radar: {} scatterer-samples, {:.3e} per second",
                        summary.radar_samples,
                        summary.radar_samples as f64 / summary.radar_seconds
                    );
                }
                if summary.camera_seconds > 0.0 {
                    sayln!(
                        stdout,
                        "  RGB: {} pixels, {:.0} pixels/s",
                        summary.camera_pixels,
                        summary.camera_pixels as f64 / summary.camera_seconds
                    );
                }
            }
        }
        Command::Inspect { file } => {
            let summary = fusemap_io::inspect(&file).context("inspect")?;
            say!(stdout, "{summary}");
        }
        Command::Radar {
            job:
                RadarJob::Image {
                    input,
                    imager,
                    out,
                    ti,
                    grid,
                    voxel,
                    calibration,
                    params,
                },
        } => {
            let grid = match (grid, voxel) {
                (Some(g), Some(v)) => Some(parse_grid(&g, v)?),
                _ => None,
            };
            let params: toml::Table = params.parse().context("--params is not TOML")?;
            let ti = ti.options();
            let frames = ti.is_some()
                || fusemap_pipeline::radar_job::holds_frames(&input).context("radar image")?;
            if frames {
                if imager != "range-azimuth" {
                    anyhow::bail!(
                        "radar image: {} holds frames of chirp loops, which --imager \
                         range-azimuth images frame by frame (or `radar detect` detects); \
                         {imager} focuses SAR scans",
                        input.display()
                    );
                }
                if grid.is_some() || calibration.is_some() {
                    anyhow::bail!(
                        "radar image: --grid and --calibration apply to SAR scans, not frames"
                    );
                }
                let bar = spinner(cli.quiet);
                bar.set_message("imaging frames");
                let m = fusemap_pipeline::radar_frames_image::image_frames(
                    &input,
                    ti.as_ref(),
                    &params,
                    &out,
                )
                .context("radar image")?;
                bar.finish_and_clear();
                if !cli.quiet {
                    sayln!(
                        stdout,
                        "range-azimuth: {} frames, {} peaks, {:.2} ms per frame{}",
                        m.frames,
                        m.peaks,
                        m.seconds_per_frame * 1e3,
                        m.device
                            .as_ref()
                            .map(|d| format!(" ({d} layout)"))
                            .unwrap_or_default()
                    );
                    sayln!(
                        stdout,
                        "written to {}: {}",
                        out.display(),
                        m.outputs.join(" ")
                    );
                }
                return Ok(());
            }
            let bar = spinner(cli.quiet);
            bar.set_message(format!("imaging with {imager}"));
            let m = fusemap_pipeline::radar_job::image(
                &input,
                &imager,
                &params,
                grid,
                calibration.as_deref(),
                &out,
            )
            .context("radar image")?;
            bar.finish_and_clear();
            if !cli.quiet {
                sayln!(
                    stdout,
                    "{}: {} channels onto {:?} voxels of {} m in {:.2} s, {} points",
                    m.imager,
                    m.channels,
                    m.grid_dims,
                    m.voxel_m,
                    m.image_seconds,
                    m.points
                );
                sayln!(
                    stdout,
                    "written to {}: {}",
                    out.display(),
                    m.outputs.join(" ")
                );
            }
        }
        Command::Radar {
            job:
                RadarJob::Detect {
                    input,
                    ti,
                    angle,
                    out,
                    params,
                },
        } => {
            let mut params: toml::Table = params.parse().context("--params is not TOML")?;
            params.insert("angle".into(), angle.into());
            let ti = ti.options();
            let bar = spinner(cli.quiet);
            bar.set_message("detecting");
            let m = fusemap_pipeline::radar_job::detect_frames(&input, ti.as_ref(), &params, &out)
                .context("radar detect")?;
            bar.finish_and_clear();
            if !cli.quiet {
                if let Some(d) = &m.device {
                    sayln!(
                        stdout,
                        "read with {} as a {d}{}",
                        m.cfg.as_deref().unwrap_or("?"),
                        m.axis_order
                            .as_ref()
                            .map(|o| format!(", axes {o}"))
                            .unwrap_or_default()
                    );
                }
                sayln!(
                    stdout,
                    "{} frames, {} detections ({} angles), {:.2} ms per frame",
                    m.frames,
                    m.detections,
                    m.angle,
                    m.seconds_per_frame * 1e3
                );
                sayln!(stdout, "written to {}", out.display());
            }
        }
        Command::Radar {
            job:
                RadarJob::Calibrate {
                    input,
                    reflector,
                    out,
                },
        } => {
            let [x, y, z] = reflector[..] else {
                anyhow::bail!(
                    "radar calibrate: --reflector takes x,y,z (three numbers), got {}",
                    reflector.len()
                );
            };
            let r = nalgebra::Point3::new(x, y, z);
            let cal = fusemap_pipeline::radar_job::calibrate(&input, r, &out)
                .context("radar calibrate")?;
            if !cli.quiet {
                for c in &cal.channels {
                    sayln!(
                        stdout,
                        "TX{} RX{}: gain {:.3}, phase {:+.1} deg, range offset {:+.2} mm",
                        c.tx,
                        c.rx,
                        c.gain,
                        c.phase_deg,
                        c.range_offset_m * 1e3
                    );
                }
                sayln!(stdout, "written to {}", out.display());
            }
        }
        Command::Classify { job } => classify(job, cli.quiet, &mut stdout)?,
        Command::Calibrate {
            job:
                CalibrateJob::RadarBoard {
                    pairs,
                    init,
                    priors,
                    range_noise,
                    azimuth_noise_deg,
                    out,
                },
        } => {
            use fusemap_pipeline::radar_board_job::{MeasurementNoise, RadarBoardJob, radar_board};
            let job = RadarBoardJob {
                initial: match &init {
                    Some(path) => fusemap_pipeline::register_job::read_transform(path)
                        .context("calibrate radar-board --init")?,
                    None => fusemap_core::Pose::identity(),
                },
                noise: MeasurementNoise {
                    range_m: range_noise,
                    azimuth_rad: azimuth_noise_deg.to_radians(),
                },
                priors: priors
                    .iter()
                    .map(|p| parse_prior(p))
                    .collect::<anyhow::Result<_>>()?,
                ..Default::default()
            };
            let m = radar_board(&pairs, &job, &out).context("calibrate radar-board")?;
            if !cli.quiet {
                let (t, r) = (m.translation_m, m.rotation_deg);
                let (st, sr) = (m.sd.translation_m, m.sd.rotation_deg);
                sayln!(
                    stdout,
                    "{} targets: x {:.3} +-{:.3}, y {:.3} +-{:.3}, z {:.3} +-{:.3} m; roll {:.2} +-{:.2}, pitch {:.2} +-{:.2}, yaw {:.2} +-{:.2} deg",
                    m.targets,
                    t[0],
                    st[0],
                    t[1],
                    st[1],
                    t[2],
                    st[2],
                    r[0],
                    sr[0],
                    r[1],
                    sr[1],
                    r[2],
                    sr[2]
                );
                // The warnings went to the log already.
                sayln!(stdout, "written to {}", out.display());
            }
        }
        Command::Calibrate {
            job:
                CalibrateJob::RadarMap {
                    radar,
                    truth,
                    plane,
                    model,
                    splits,
                    p,
                    out,
                },
        } => {
            use fusemap_pipeline::radar_map_job::{Models, RadarMapJob, radar_map};
            let models = match model.as_str() {
                "similarity" => Models::Similarity,
                "affine" => Models::Affine,
                "tps" => Models::Tps,
                "all" => Models::All,
                other => anyhow::bail!("--model {other}: expected similarity, affine, tps or all"),
            };
            let mut job = RadarMapJob {
                models,
                p,
                ..Default::default()
            };
            job.splits.count = splits;
            let bar = spinner(cli.quiet);
            bar.set_message("fitting mappings over random divisions");
            let m = radar_map(&radar, &truth, plane.as_deref(), &job, &out)
                .context("calibrate radar-map")?;
            bar.finish_and_clear();
            if !cli.quiet {
                if let Some(p) = m.p {
                    sayln!(
                        stdout,
                        "{} pairs ({}-D), spline p = {:.3}",
                        m.pairs,
                        m.dims,
                        p.used
                    );
                }
                for f in &m.fitted {
                    sayln!(
                        stdout,
                        "{:<10} fitted on all {} pairs: RMS {:.2} mm on them (transform_{}.txt)",
                        f.model,
                        m.pairs,
                        f.rms_on_fitted_pairs_m * 1e3,
                        f.model
                    );
                }
                for s in &m.models {
                    sayln!(
                        stdout,
                        "{:<10} test RMSE median {:.2} mm, mean {:.2} mm (train {:.2} / {:.2} mm)",
                        s.model.name(),
                        s.test_rmse.median * 1e3,
                        s.test_rmse.mean * 1e3,
                        s.train_rmse.median * 1e3,
                        s.train_rmse.mean * 1e3
                    );
                }
                sayln!(stdout, "written to {}", out.display());
            }
        }
        Command::Register {
            source,
            target,
            method,
            voxel,
            max_distance,
            max_iterations,
            init,
            out,
        } => {
            use fusemap_pipeline::register_job::{
                RegisterJob, method_named, read_transform, run_register,
            };
            let job = RegisterJob {
                method: method_named(&method).context("register")?,
                voxel_m: voxel,
                max_correspondence_m: max_distance,
                max_iterations,
                initial: match &init {
                    Some(path) => read_transform(path).context("register --init")?,
                    None => fusemap_core::Pose::identity(),
                },
            };
            let bar = spinner(cli.quiet);
            bar.set_message("registering");
            let m = run_register(&source, &target, &job, &out).context("register")?;
            bar.finish_and_clear();
            if !cli.quiet {
                sayln!(
                    stdout,
                    "{} onto {}: fitness {:.4}, RMSE {:.4} m, {} iterations ({}), {:.2} s; \
                     written to {}",
                    source.display(),
                    target.display(),
                    m.fitness,
                    m.rmse_m,
                    m.iterations,
                    m.stopped,
                    m.seconds,
                    out.display()
                );
            }
        }
        Command::Odometry {
            input,
            method,
            mode,
            columns,
            raw,
            mounts,
            truth,
            nonholonomic,
            side_slip,
            out,
        } => {
            if !(side_slip.is_finite() && side_slip >= 0.0) {
                anyhow::bail!("odometry: --side-slip {side_slip}: expected m/s >= 0");
            }
            use fusemap_pipeline::odometry_job::{OdometryJob, method_named, mode_named};
            let job = OdometryJob {
                method: method_named(&method).context("odometry")?,
                mode: mode_named(&mode).context("odometry")?,
                read: fusemap_pipeline::odometry_input::ReadOptions {
                    columns: fusemap_radar_odometry::frames_csv::Columns::parse(&columns)
                        .context("odometry --columns")?,
                    raw,
                    mounts,
                },
                truth,
                nonholonomic,
                side_slip_mps: side_slip,
            };
            let bar = spinner(cli.quiet);
            bar.set_message("radar odometry");
            let m = fusemap_pipeline::odometry_job::run_odometry(&input, &job, &out)
                .context("odometry")?;
            bar.finish_and_clear();
            if !cli.quiet {
                sayln!(
                    stdout,
                    "{} frames ({} skipped), {:.2} ms a frame ({:.2} with reading), {} map \
                     points; written to {}",
                    m.frames,
                    m.skipped,
                    m.ms_per_frame,
                    m.ms_per_frame_with_io,
                    m.map_points,
                    out.display()
                );
                if let Some(d) = m
                    .divergence
                    .as_ref()
                    .filter(|d| !d.flagged_frames.is_empty())
                {
                    sayln!(
                        stdout,
                        "warning: {} frames depart from the Doppler dead reckoning (see report.md)",
                        d.flagged_frames.len()
                    );
                }
                if let (Some(a), Some(r)) = (&m.ate_m, &m.rpe_translation_m) {
                    sayln!(
                        stdout,
                        "against the truth: ATE RMSE {:.3} m, RPE RMSE {:.3} m per frame",
                        a.rmse,
                        r.rmse
                    );
                }
            }
        }
        Command::Eval { job } => {
            use fusemap_pipeline::eval_job::{EvalJob, Metric, evaluate};
            use fusemap_radar_odometry::trajectory_error::Alignment;
            let (args, metric) = match job {
                EvalCommand::Ate { args } => (args, Metric::Ate),
                EvalCommand::Rpe { args, delta } => (args, Metric::Rpe { delta }),
            };
            let alignment = match args.align.as_str() {
                "se3" => Alignment::Se3,
                "sim3" => Alignment::Sim3,
                "none" => Alignment::None,
                other => anyhow::bail!("eval: --align {other}: expected se3, sim3 or none"),
            };
            if !(args.max_diff >= 0.0 && args.max_diff < 1e6) {
                anyhow::bail!("eval: --max-diff {}: expected seconds >= 0", args.max_diff);
            }
            let job = EvalJob {
                metric,
                alignment,
                max_diff_ns: (args.max_diff * 1e9).round() as u64,
            };
            let m = evaluate(&args.estimate, &args.reference, &job, args.out.as_deref())
                .context("eval")?;
            if !cli.quiet {
                let line =
                    |what: &str,
                     unit: &str,
                     s: &fusemap_radar_odometry::trajectory_error::ErrorStats| {
                        format!(
                            "{what} ({} pairs): rmse {:.6} {unit}, mean {:.6}, median {:.6}, std {:.6}, min {:.6}, max {:.6}",
                            s.count, s.rmse, s.mean, s.median, s.std, s.min, s.max
                        )
                    };
                sayln!(stdout, "{}", line("translation", "m", &m.translation_m));
                if let Some(r) = &m.rotation_deg {
                    sayln!(stdout, "{}", line("rotation", "deg", r));
                }
                if alignment == Alignment::Sim3 {
                    sayln!(stdout, "scale {:.6}", m.scale);
                }
            }
        }
        Command::Calibrate {
            job:
                CalibrateJob::RadarLidar {
                    dataset,
                    calibration,
                    imager,
                    voxel,
                    out,
                },
        } => {
            let bar = spinner(cli.quiet);
            bar.set_message("finding corner reflectors in the LiDAR scan and the radar image");
            let job = fusemap_pipeline::radar_lidar_job::RadarLidarJob {
                calibration,
                imager,
                voxel_m: voxel,
                ..Default::default()
            };
            let m = fusemap_pipeline::radar_lidar_job::calibrate_radar_lidar(&dataset, &job, &out)
                .context("calibrate radar-lidar")?;
            bar.finish_and_clear();
            if !cli.quiet {
                sayln!(
                    stdout,
                    "{} LiDAR reflectors, {} radar peaks, {} pairs, RMS {:.1} mm, {:.2} s; written to {}",
                    m.lidar_reflectors,
                    m.radar_peaks,
                    m.pairs.len(),
                    m.rms_m * 1e3,
                    m.seconds,
                    out.display()
                );
                if let Some(e) = m.error {
                    sayln!(
                        stdout,
                        "against the truth: {:.3} deg, {:.1} mm",
                        e.rotation_deg,
                        e.translation_m * 1e3
                    );
                }
            }
        }
        Command::Calibrate {
            job:
                CalibrateJob::LidarCamera {
                    dataset,
                    pairs,
                    camera,
                    voxel,
                    out,
                },
        } => {
            let bar = spinner(cli.quiet);
            bar.set_message("matching LiDAR and image edges");
            let mut job = fusemap_pipeline::lidar_camera_job::LidarCameraJob {
                camera,
                pairs,
                ..Default::default()
            };
            job.edges.planes.voxel_m = voxel;
            let m =
                fusemap_pipeline::lidar_camera_job::calibrate_lidar_camera(&dataset, &job, &out)
                    .context("calibrate lidar-camera")?;
            bar.finish_and_clear();
            if !cli.quiet {
                if let Some(d) = &m.dlt_start {
                    sayln!(
                        stdout,
                        "DLT start from {} pairs: {:.2} px RMS, focal {:.0} x {:.0} px (camera \
                         {:.0} x {:.0})",
                        d.pairs,
                        d.rms_px,
                        d.focal_px[0],
                        d.focal_px[1],
                        d.camera_focal_px[0],
                        d.camera_focal_px[1]
                    );
                }
                let last = m.stages.last();
                sayln!(
                    stdout,
                    "{} scenes, {} matched edge points, RMS {:.2} px, {:.2} s; written to {}",
                    m.scenes.len(),
                    last.map_or(0, |s| s.matches),
                    last.map_or(0.0, |s| s.rms_px),
                    m.seconds,
                    out.display()
                );
                if let Some(u) = &m.uncertainty {
                    let [rx, ry, rz] = u.rotation_deg;
                    let [tx, ty, tz] = u.translation_m.map(|t| t * 1e3);
                    sayln!(
                        stdout,
                        "standard deviations (camera x, y, z): {rx:.3} {ry:.3} {rz:.3} deg, \
                         {tx:.1} {ty:.1} {tz:.1} mm"
                    );
                }
                if let (Some(a), Some(b)) = (m.initial_error, m.refined_error) {
                    sayln!(
                        stdout,
                        "against the truth: {:.3} deg {:.1} mm before, {:.3} deg {:.1} mm after",
                        a.rotation_deg,
                        a.translation_m * 1e3,
                        b.rotation_deg,
                        b.translation_m * 1e3
                    );
                }
            }
        }
        Command::Calibrate {
            job:
                CalibrateJob::Intrinsics {
                    dataset,
                    cols,
                    rows,
                    square,
                    out,
                },
        } => {
            let bar = spinner(cli.quiet);
            bar.set_message("finding chessboards");
            let board = fusemap_pipeline::calibrate_job::Board {
                cols,
                rows,
                square_m: square,
            };
            let m = fusemap_pipeline::calibrate_job::intrinsics(&dataset, board, &out)
                .context("calibrate intrinsics")?;
            bar.finish_and_clear();
            if !cli.quiet {
                sayln!(
                    stdout,
                    "{} views ({} skipped): fx {:.2} fy {:.2} cx {:.2} cy {:.2}, distortion {:?}, RMS {:.3} px; written to {}",
                    m.views_found.len(),
                    m.views_skipped.len(),
                    m.fx,
                    m.fy,
                    m.cx,
                    m.cy,
                    m.distortion,
                    m.rms_px,
                    out.display()
                );
            }
        }
        Command::Import {
            job:
                ImportJob::Kitti {
                    dir,
                    frames,
                    perturb_deg,
                    perturb_cm,
                    seed,
                    out,
                },
        } => {
            use fusemap_pipeline::kitti_import::{KittiImport, Perturbation, import_kitti};
            let bad = |v: f64| !(v.is_finite() && v >= 0.0);
            if bad(perturb_deg) || bad(perturb_cm) {
                anyhow::bail!(
                    "import kitti: --perturb-deg and --perturb-cm must be finite and >= 0"
                );
            }
            let job = KittiImport {
                frames,
                perturb: (perturb_deg > 0.0 || perturb_cm > 0.0).then_some(Perturbation {
                    deg: perturb_deg,
                    m: perturb_cm / 100.0,
                    seed,
                }),
            };
            let m = import_kitti(&dir, &job, &out).context("import kitti")?;
            for s in &m.skipped {
                tracing::warn!("left out {s}");
            }
            if !cli.quiet {
                sayln!(
                    stdout,
                    "{} frames of a KITTI {} layout ({}) written to {}{}",
                    m.frames.len(),
                    m.layout,
                    m.frames.join(", "),
                    out.display(),
                    if m.per_capture_cameras {
                        "; the frames' camera models differ, so each has its own"
                    } else {
                        ""
                    }
                );
            }
        }
        Command::Convert { input, output } => {
            let (from, to) = (
                fusemap_io::MapFormat::from_path(&input)?,
                fusemap_io::MapFormat::from_path(&output)?,
            );
            let bar = spinner(cli.quiet);
            bar.set_message(format!("reading {}", input.display()));
            let map = if from.keeps_metadata() {
                fusemap_io::read_map(&input).context("convert: reading")?
            } else {
                // A bare cloud: read once, its columns that a map has no place for named.
                let cloud = fusemap_io::read_cloud(&input).context("convert: reading")?;
                let dropped = fusemap_io::format::unmapped_columns(&cloud);
                if !dropped.is_empty() {
                    tracing::warn!(
                        "{}: column(s) {} have no place in a map and are not written",
                        input.display(),
                        dropped.join(", ")
                    );
                }
                fusemap_io::format::map_from_cloud(&cloud, &input).context("convert: reading")?
            };
            bar.set_message(format!("writing {}", output.display()));
            fusemap_io::write_map(&output, &map, None).context("convert: writing")?;
            bar.finish_and_clear();
            let loses_more = from.keeps_metadata() || to == fusemap_io::MapFormat::KittiBin;
            if let Some(lost) = fusemap_io::format::lost_in(to).filter(|_| loses_more) {
                tracing::warn!("{} {lost}", output.display());
            }
            if !cli.quiet {
                sayln!(
                    stdout,
                    "{} points: {} -> {}",
                    map.points.len(),
                    input.display(),
                    output.display()
                );
            }
        }
    }
    Ok(())
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    init_logging(cli.verbose, cli.quiet);
    match run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        // The reader of our output went away (`| head`, `| grep -q`): nothing more to say.
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) =>
        {
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("fusemap: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// Runs a `classify` subcommand.
fn classify(job: ClassifyJob, quiet: bool, stdout: &mut impl std::io::Write) -> Result<()> {
    use fusemap_pipeline::classify_job as cj;
    let table = |p: &str| -> Result<toml::Table> { p.parse().context("--params is not TOML") };
    match job {
        ClassifyJob::Train {
            dataset,
            capture,
            out,
            params,
            samples_out,
        } => {
            let bar = spinner(quiet);
            bar.set_message("training");
            let m = cj::train(
                &dataset,
                capture,
                &table(&params)?,
                &out,
                samples_out.as_deref(),
            )
            .context("classify train")?;
            bar.finish_and_clear();
            if !quiet {
                sayln!(
                    stdout,
                    "{} trees on {} samples of {} classes in {:.2} s, out-of-bag accuracy {:.4}, {:.4} on {} held out; written to {}",
                    m.forest.trees.len(),
                    m.summary.samples,
                    m.classes.len(),
                    m.summary.seconds,
                    m.summary.oob_accuracy,
                    m.summary.held_out_accuracy,
                    m.summary.held_out,
                    out.display()
                );
            }
        }
        ClassifyJob::Predict {
            model,
            dataset,
            capture,
            spectra,
            out,
            params,
        } => {
            if let Some(csv) = spectra {
                let (n, acc) =
                    cj::predict_spectra(&model, &csv, &out).context("classify predict")?;
                if !quiet {
                    match acc {
                        Some(a) => sayln!(
                            stdout,
                            "{n} spectra classified, {:.2} % as labelled; written to {}",
                            a * 100.0,
                            out.display()
                        ),
                        None => sayln!(
                            stdout,
                            "{n} spectra classified; written to {}",
                            out.display()
                        ),
                    }
                }
            } else {
                let dataset = dataset.context("classify predict: give a dataset or --spectra")?;
                let m = cj::predict(&model, &dataset, capture, &table(&params)?, &out)
                    .context("classify predict")?;
                if !quiet {
                    sayln!(
                        stdout,
                        "{} x {} pixels in {:.2} s, {} regions; written to {}",
                        m.width,
                        m.height,
                        m.classify_seconds,
                        m.regions,
                        out.display()
                    );
                }
            }
        }
        ClassifyJob::Eval {
            dataset,
            train,
            test,
            out,
            params,
        } => {
            let bar = spinner(quiet);
            bar.set_message("training and evaluating");
            let m =
                cj::eval(&dataset, train, test, &table(&params)?, &out).context("classify eval")?;
            bar.finish_and_clear();
            if !quiet {
                for c in m.per_class.iter().filter(|c| c.support > 0) {
                    sayln!(
                        stdout,
                        "{:<10} precision {:6.2} %  recall {:6.2} %  ({} px)",
                        c.class,
                        c.precision * 100.0,
                        c.recall * 100.0,
                        c.support
                    );
                }
                sayln!(
                    stdout,
                    "mean precision {:.2} %, mean recall {:.2} %; written to {}",
                    m.mean_precision * 100.0,
                    m.mean_recall * 100.0,
                    out.display()
                );
            }
        }
    }
    Ok(())
}

/// A `--prior AXIS=VALUE:SIGMA` (x, y, z in metres; roll, pitch, yaw in degrees).
fn parse_prior(text: &str) -> anyhow::Result<fusemap_pipeline::radar_board_job::AxisPrior> {
    use fusemap_pipeline::radar_board_job::{Axis, AxisPrior};
    let bad = || {
        anyhow::anyhow!(
            "--prior {text}: expected AXIS=VALUE:SIGMA with AXIS one of x, y, z (m), roll, pitch, yaw (deg)"
        )
    };
    let (name, rest) = text.split_once('=').ok_or_else(bad)?;
    let (value, sigma) = rest.split_once(':').ok_or_else(bad)?;
    let axis = Axis::named(name.trim()).ok_or_else(bad)?;
    let number = |v: &str| v.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    let (value, sigma) = (
        number(value).ok_or_else(bad)?,
        number(sigma).ok_or_else(bad)?,
    );
    let scale = if axis.is_rotation() {
        1f64.to_radians()
    } else {
        1.0
    };
    Ok(AxisPrior {
        axis,
        value: value * scale,
        sigma: sigma * scale,
    })
}
