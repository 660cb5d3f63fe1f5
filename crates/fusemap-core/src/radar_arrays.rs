//! Antenna layouts of the radar boards fusemap knows: TI's IWR6843ISK, IWR1443BOOST and
//! IWR1642BOOST evaluation modules and the MMWCAS 4-chip cascade. A capture of another board
//! names its positions in its JSON description instead.
//!
//! The radar frame is x forward (boresight), y left, z up; the antennas lie in the y-z plane.
//! TI lists positions in half wavelengths at a design frequency, azimuth increasing to one side;
//! here azimuth index `a` maps to `y = -a d` (so a larger index is to the radar's right) and
//! elevation index `e` to `z = e d`, `d = c / (2 f_design)`.

use crate::radar::{ArrayGeometry, SPEED_OF_LIGHT};
use nalgebra::Point3;

/// MMWCAS-RF-EVM design frequency, Hz (half wavelength 1.952 mm).
pub const MMWCAS_DESIGN_HZ: f64 = 76.8e9;
/// IWR6843ISK design frequency, Hz (the 60-64 GHz band's centre; half wavelength 2.42 mm).
pub const IWR6843_DESIGN_HZ: f64 = 62e9;
/// Design frequency of TI's 77 GHz evaluation modules (IWR1443BOOST, IWR1642BOOST), Hz.
pub const EVM_77_DESIGN_HZ: f64 = 77e9;

fn layout(tx: &[(f64, f64)], rx: &[(f64, f64)], design_hz: f64) -> ArrayGeometry {
    let d = SPEED_OF_LIGHT / (2.0 * design_hz);
    let at = |&(az, el): &(f64, f64)| Point3::new(0.0, -az * d, el * d);
    ArrayGeometry {
        tx: tx.iter().map(at).collect(),
        rx: rx.iter().map(at).collect(),
    }
}

/// TI MMWCAS-RF-EVM, 12 TX x 16 RX (TI `module_param.m`): TX azimuth
/// `11 10 9 32 28 24 20 16 12 8 4 0`, TX elevation `6 4 1 0 ...`, RX azimuth
/// `11 12 13 14 50 51 52 53 46 47 48 49 0 1 2 3`, RX elevation 0.
pub fn mmwcas() -> ArrayGeometry {
    let tx_az = [
        11.0, 10.0, 9.0, 32.0, 28.0, 24.0, 20.0, 16.0, 12.0, 8.0, 4.0, 0.0,
    ];
    let tx_el = [6.0, 4.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let rx_az = [
        11.0, 12.0, 13.0, 14.0, 50.0, 51.0, 52.0, 53.0, 46.0, 47.0, 48.0, 49.0, 0.0, 1.0, 2.0, 3.0,
    ];
    let tx: Vec<(f64, f64)> = tx_az.iter().zip(tx_el).map(|(&a, e)| (a, e)).collect();
    let rx: Vec<(f64, f64)> = rx_az.iter().map(|&a| (a, 0.0)).collect();
    layout(&tx, &rx, MMWCAS_DESIGN_HZ)
}

/// TI IWR6843ISK with all three TX, 3 x 4. In TI's virtual geometry (`antGeometry0/1`, TX+RX in
/// half wavelengths) TX1 pairs give azimuth `0 -1 -2 -3`, TX2 `-2 -3 -4 -5` raised by 1, TX3
/// `-4 -5 -6 -7`: so RX sit at azimuth `0 -1 -2 -3` and TX1, TX2, TX3 at `0`, `-2`, `-4` with
/// TX2 one half wavelength higher than TX1 and TX3. Negative TI azimuth is to the left here.
pub fn iwr6843isk() -> ArrayGeometry {
    layout(
        &[(0.0, -1.0), (-2.0, 0.0), (-4.0, -1.0)],
        &[(0.0, 0.0), (-1.0, 0.0), (-2.0, 0.0), (-3.0, 0.0)],
        IWR6843_DESIGN_HZ,
    )
}

/// TI IWR1443BOOST, 3 TX x 4 RX at 77 GHz: the IWR6843ISK's layout (TX1 and TX3 two
/// wavelengths apart in azimuth, TX2 between them and half a wavelength higher; RX half a
/// wavelength apart), as its EVM guide and the SDK's `antGeometry` give it.
pub fn iwr1443boost() -> ArrayGeometry {
    let isk = iwr6843isk();
    let scale = IWR6843_DESIGN_HZ / EVM_77_DESIGN_HZ;
    let shrink = |p: &Point3<f64>| Point3::from(p.coords * scale);
    ArrayGeometry {
        tx: isk.tx.iter().map(shrink).collect(),
        rx: isk.rx.iter().map(shrink).collect(),
    }
}

/// TI IWR1642BOOST, 2 TX x 4 RX at 77 GHz: TX1 and TX2 two wavelengths apart, RX half a
/// wavelength apart, all at one height (an 8-element azimuth array).
pub fn iwr1642boost() -> ArrayGeometry {
    layout(
        &[(0.0, 0.0), (-4.0, 0.0)],
        &[(0.0, 0.0), (-1.0, 0.0), (-2.0, 0.0), (-3.0, 0.0)],
        EVM_77_DESIGN_HZ,
    )
}

/// The IWR6843ISK with TX1 and TX3 only, as seed 001 uses it: an 8-element azimuth array.
pub fn iwr6843isk_azimuth() -> ArrayGeometry {
    let full = iwr6843isk();
    ArrayGeometry {
        tx: vec![full.tx[0], full.tx[2]],
        rx: full.rx,
    }
}

/// The seed 001 array with the board rolled 90 degrees about boresight, so that its 8 virtual
/// elements run vertically (radar-frame z) and a horizontal rail along y completes a planar
/// aperture, as in seed 001's rail set-up: `(x, y, z) -> (x, -z, y)`.
pub fn iwr6843isk_vertical() -> ArrayGeometry {
    let roll = |p: &Point3<f64>| Point3::new(p.x, -p.z, p.y);
    let a = iwr6843isk_azimuth();
    ArrayGeometry {
        tx: a.tx.iter().map(roll).collect(),
        rx: a.rx.iter().map(roll).collect(),
    }
}

/// The names [`named`] knows.
pub const NAMES: [&str; 6] = [
    "iwr6843isk",
    "iwr6843isk-azimuth",
    "iwr6843isk-vertical",
    "iwr1443boost",
    "iwr1642boost",
    "mmwcas",
];

/// A layout by name (one of [`NAMES`]).
pub fn named(name: &str) -> Option<ArrayGeometry> {
    match name {
        "iwr6843isk" => Some(iwr6843isk()),
        "iwr1443boost" => Some(iwr1443boost()),
        "iwr1642boost" => Some(iwr1642boost()),
        "iwr6843isk-azimuth" => Some(iwr6843isk_azimuth()),
        "iwr6843isk-vertical" => Some(iwr6843isk_vertical()),
        "mmwcas" => Some(mmwcas()),
        _ => None,
    }
}
