//! Radar reflectance of building materials from their ITU-R P.2040 electrical properties.

use num_complex::Complex64;

/// ITU-R P.2040-3 Table 3 coefficients: `eps' = a f^b`, `sigma = c f^d` (f in GHz, sigma in S/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct P2040 {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
}

impl P2040 {
    pub const CONCRETE: P2040 = P2040 {
        a: 5.24,
        b: 0.0,
        c: 0.0462,
        d: 0.7822,
    };
    pub const GLASS: P2040 = P2040 {
        a: 6.31,
        b: 0.0,
        c: 0.0036,
        d: 1.3394,
    };
    pub const WOOD: P2040 = P2040 {
        a: 1.99,
        b: 0.0,
        c: 0.0047,
        d: 1.0718,
    };
    pub const METAL: P2040 = P2040 {
        a: 1.0,
        b: 0.0,
        c: 1e7,
        d: 0.0,
    };
    pub const PLASTERBOARD: P2040 = P2040 {
        a: 2.73,
        b: 0.0,
        c: 0.0085,
        d: 0.9395,
    };
    pub const MARBLE: P2040 = P2040 {
        a: 7.074,
        b: 0.0,
        c: 0.0055,
        d: 0.9262,
    };
    /// Ceiling board, the closest P.2040 entry to cardboard.
    pub const CEILING_BOARD: P2040 = P2040 {
        a: 1.48,
        b: 0.0,
        c: 0.0011,
        d: 1.075,
    };

    /// The entry called `name` (`concrete`, `glass`, `wood`, `metal`, `plasterboard`, `marble`, `ceiling_board`).
    pub fn named(name: &str) -> Option<P2040> {
        Some(match name {
            "concrete" => P2040::CONCRETE,
            "glass" => P2040::GLASS,
            "wood" => P2040::WOOD,
            "metal" => P2040::METAL,
            "plasterboard" => P2040::PLASTERBOARD,
            "marble" => P2040::MARBLE,
            "ceiling_board" => P2040::CEILING_BOARD,
            _ => return None,
        })
    }

    /// Complex relative permittivity `eps = eps' - j eps''` with `eps'' = 17.98 sigma / f`.
    pub fn permittivity(&self, f_ghz: f64) -> Complex64 {
        let real = self.a * f_ghz.powf(self.b);
        let sigma = self.c * f_ghz.powf(self.d);
        Complex64::new(real, -17.98 * sigma / f_ghz)
    }

    /// Power reflection coefficient at normal incidence, `|(1 - sqrt(eps)) / (1 + sqrt(eps))|^2`.
    pub fn normal_reflectance(&self, f_ghz: f64) -> f64 {
        let n = self.permittivity(f_ghz).sqrt();
        ((1.0 - n) / (1.0 + n)).norm_sqr()
    }
}
