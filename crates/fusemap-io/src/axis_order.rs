//! The axis order of a radar cube handed over as an array (a NumPy `.npy` from Python tools
//! such as OpenRadar, or a MATLAB export): named, or inferred from the sizes a TI `.cfg` gives,
//! and turned into fusemap's frames layout `[frame][loop][tx][rx][sample]`.
//!
//! Axis names: `frame`, `loop` (chirp loop), `tx`, `rx`, `sample`, and two folded axes:
//! `chirp` (loop and TX, TX fastest: the order chirps leave the radar, so `chirp = loop x T +
//! tx`) and `channel` (TX and RX, RX fastest: the virtual channel `tx x R + rx`). An order
//! names every one of loop, TX, RX and sample once, directly or folded, and may name `frame`
//! once (without it the array holds one frame). OpenRadar's `organize` gives `chirp,rx,sample`;
//! `loop,channel,sample` and `frame,loop,tx,rx,sample` are the same memory order.

use std::fmt;

/// One named axis of an array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    Frame,
    Loop,
    Chirp,
    Tx,
    Rx,
    Channel,
    Sample,
}

impl Axis {
    const ALL: [(&'static str, Axis); 7] = [
        ("frame", Axis::Frame),
        ("loop", Axis::Loop),
        ("chirp", Axis::Chirp),
        ("tx", Axis::Tx),
        ("rx", Axis::Rx),
        ("channel", Axis::Channel),
        ("sample", Axis::Sample),
    ];

    fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, a)| *a == self)
            .map_or("?", |(n, _)| n)
    }

    /// How many of each base coordinate (loop, tx, rx, sample) one step of this axis spans
    /// from its innermost part: the folded axes hold two coordinates.
    fn parts(self) -> &'static [usize] {
        match self {
            Axis::Frame => &[],
            Axis::Loop => &[0],
            Axis::Tx => &[1],
            Axis::Rx => &[2],
            Axis::Sample => &[3],
            // Outer coordinate first.
            Axis::Chirp => &[0, 1],
            Axis::Channel => &[1, 2],
        }
    }
}

/// The counts of loops, TX, RX and samples a frame holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameDims {
    pub loops: usize,
    pub tx: usize,
    pub rx: usize,
    pub samples: usize,
}

impl FrameDims {
    fn base(&self) -> [usize; 4] {
        [self.loops, self.tx, self.rx, self.samples]
    }

    fn per_frame(&self) -> usize {
        self.base().iter().product()
    }

    fn size(&self, axis: Axis) -> Option<usize> {
        (axis != Axis::Frame).then(|| axis.parts().iter().map(|&p| self.base()[p]).product())
    }
}

/// An array's axis order, outermost first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AxisOrder(pub Vec<Axis>);

impl fmt::Display for AxisOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = self.0.iter().map(|a| a.name()).collect();
        write!(f, "{}", names.join(","))
    }
}

impl std::str::FromStr for AxisOrder {
    type Err = String;

    /// Parses `name,name,...` and checks that loop, TX, RX and sample each appear once.
    fn from_str(s: &str) -> Result<Self, String> {
        let axes = s
            .split(',')
            .map(|w| {
                let w = w.trim().to_ascii_lowercase();
                Axis::ALL
                    .iter()
                    .find(|(n, _)| *n == w)
                    .map(|(_, a)| *a)
                    .ok_or_else(|| {
                        let names: Vec<&str> = Axis::ALL.iter().map(|(n, _)| *n).collect();
                        format!("axis {w:?} is not one of {}", names.join(", "))
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut seen = [0usize; 4];
        for a in &axes {
            for &p in a.parts() {
                seen[p] += 1;
            }
        }
        let frames = axes.iter().filter(|a| **a == Axis::Frame).count();
        if seen != [1; 4] || frames > 1 {
            return Err(format!(
                "{s:?} must name loop, tx, rx and sample once each (chirp = loop and tx, \
                 channel = tx and rx) and frame at most once"
            ));
        }
        Ok(AxisOrder(axes))
    }
}

impl AxisOrder {
    /// The memory stride of each of frame, loop, TX, RX and sample in an array of `shape`
    /// laid out in this order; `None` when the sizes disagree with `dims` (the frame axis
    /// takes whatever count its size is).
    fn strides(&self, shape: &[usize], dims: &FrameDims) -> Option<[usize; 5]> {
        if shape.len() != self.0.len() {
            return None;
        }
        let base = dims.base();
        let mut strides = [0usize; 5];
        let mut step = 1usize;
        for (axis, &size) in self.0.iter().zip(shape).rev() {
            match dims.size(*axis) {
                Some(want) if want != size => return None,
                _ => {}
            }
            let mut inner = step;
            for &p in axis.parts().iter().rev() {
                strides[1 + p] = inner;
                inner *= base[p];
            }
            if *axis == Axis::Frame {
                strides[0] = step;
            }
            step *= size;
        }
        Some(strides)
    }

    /// The frame count of an array of `shape` in this order, if the sizes fit `dims`.
    fn frames(&self, shape: &[usize], dims: &FrameDims) -> Option<usize> {
        self.strides(shape, dims)?;
        let total: usize = shape.iter().product();
        total
            .is_multiple_of(dims.per_frame().max(1))
            .then(|| total / dims.per_frame().max(1))
    }

    /// Reorders `data` (C order in `shape`) into `[frame][loop][tx][rx][sample]`; returns the
    /// frame count with it, or `None` when `shape` does not fit this order and `dims`.
    pub fn to_frames<T: Copy>(
        &self,
        shape: &[usize],
        dims: &FrameDims,
        data: &[T],
    ) -> Option<(usize, Vec<T>)> {
        let s = self.strides(shape, dims)?;
        let frames = self.frames(shape, dims)?;
        if data.len() != shape.iter().product::<usize>() {
            return None;
        }
        let mut out = Vec::with_capacity(data.len());
        for f in 0..frames {
            for l in 0..dims.loops {
                for t in 0..dims.tx {
                    for r in 0..dims.rx {
                        let o = f * s[0] + l * s[1] + t * s[2] + r * s[3];
                        out.extend((0..dims.samples).map(|n| data[o + n * s[4]]));
                    }
                }
            }
        }
        Some((frames, out))
    }

    /// The orders that fit an array of `shape` holding frames of `dims`, most common first,
    /// one of each distinct memory order: fusemap's and TI's order (loops outside channels
    /// outside samples) first, then its permutations.
    pub fn candidates(shape: &[usize], dims: &FrameDims) -> Vec<AxisOrder> {
        use Axis::*;
        let triples = [[Loop, Channel, Sample], [Chirp, Rx, Sample]];
        let perms = [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
        ];
        let mut orders = vec![vec![Loop, Tx, Rx, Sample]];
        for p in perms {
            for t in triples {
                orders.push(p.iter().map(|&i| t[i]).collect());
            }
        }
        let mut found: Vec<(AxisOrder, [usize; 5])> = Vec::new();
        for axes in orders {
            for with_frame in [false, true] {
                let mut a = axes.clone();
                if with_frame {
                    a.insert(0, Frame);
                }
                let order = AxisOrder(a);
                if let (Some(s), Some(_)) = (order.strides(shape, dims), order.frames(shape, dims))
                    && !found.iter().any(|(_, t)| *t == s)
                {
                    found.push((order, s));
                }
            }
        }
        found.into_iter().map(|(o, _)| o).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DIMS: FrameDims = FrameDims {
        loops: 3,
        tx: 2,
        rx: 4,
        samples: 5,
    };

    /// The value at frame f, loop l, tx t, rx r, sample n, unique per cell.
    fn code(f: usize, l: usize, t: usize, r: usize, n: usize) -> usize {
        (((f * 10 + l) * 10 + t) * 10 + r) * 10 + n
    }

    #[test]
    fn every_order_reads_back_to_the_frames_layout() {
        let native: Vec<usize> = (0..2)
            .flat_map(|f| {
                (0..3).flat_map(move |l| {
                    (0..2).flat_map(move |t| {
                        (0..4).flat_map(move |r| (0..5).map(move |n| code(f, l, t, r, n)))
                    })
                })
            })
            .collect();
        // The same data written sample-outermost, as MATLAB exports often are:
        // [sample][channel][loop] per frame, frame outermost.
        let mut permuted = Vec::new();
        for f in 0..2 {
            for n in 0..5 {
                for c in 0..8 {
                    for l in 0..3 {
                        permuted.push(code(f, l, c / 4, c % 4, n));
                    }
                }
            }
        }
        let order: AxisOrder = "frame,sample,channel,loop".parse().unwrap();
        let (frames, back) = order.to_frames(&[2, 5, 8, 3], &DIMS, &permuted).unwrap();
        assert_eq!(frames, 2);
        assert_eq!(back, native);
        // OpenRadar's chirp,rx,sample is the native memory order.
        let order: AxisOrder = "chirp,rx,sample".parse().unwrap();
        let (frames, back) = order.to_frames(&[6, 4, 5], &DIMS, &native[..120]).unwrap();
        assert_eq!((frames, back), (1, native[..120].to_vec()));
        // Sizes that do not fit are refused.
        assert!(order.to_frames(&[6, 5, 4], &DIMS, &native[..120]).is_none());
    }

    #[test]
    fn inference_lists_each_distinct_fitting_order_native_first() {
        let c = AxisOrder::candidates(&[2, 5, 8, 3], &DIMS);
        assert_eq!(c, ["frame,sample,channel,loop".parse().unwrap()]);
        let c = AxisOrder::candidates(&[3, 8, 5], &DIMS);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].to_string(), "loop,channel,sample");
        // Loops and samples of one count leave two memory orders, native first.
        let square = FrameDims { samples: 3, ..DIMS };
        let c = AxisOrder::candidates(&[3, 8, 3], &square);
        let names: Vec<String> = c.iter().map(ToString::to_string).collect();
        assert_eq!(names, ["loop,channel,sample", "sample,channel,loop"]);
        assert!(AxisOrder::candidates(&[7, 8, 5], &DIMS).is_empty());
    }

    #[test]
    fn malformed_orders_are_refused() {
        for bad in [
            "loop,tx,sample",
            "chirp,channel,sample",
            "loop,tx,rx,sample,x",
        ] {
            assert!(bad.parse::<AxisOrder>().is_err(), "{bad}");
        }
        let e = "frame,frame,loop,channel,sample"
            .parse::<AxisOrder>()
            .unwrap_err();
        assert!(e.contains("at most once"), "{e}");
    }
}
