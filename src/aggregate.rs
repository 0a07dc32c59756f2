//! Plot series of any length in constant memory: the points as they are while there are few, and
//! beyond that bins along the x axis holding each bin's mean, minimum and maximum, which the plots
//! draw as a line inside a band.
//!
//! A [`Series`] keeps up to [`RAW_POINTS`] points. The next one turns it into at most [`BINS`] bins
//! of equal width over x (operation numbers, from 0); a point beyond the last bin doubles the
//! width, merging the bins pairwise. A bin's statistics do not depend on when it was merged, so
//! the result is the same for any order of the bins' merges.
//!
//! ```
//! use contact_station::aggregate::{Series, Shape, BINS, RAW_POINTS};
//! let mut s = Series::default();
//! for op in 1..=100_000u32 {
//!     s.push(op as f64, (op % 7) as f64);
//! }
//! match s.shape() {
//!     Shape::Bins(b) => {
//!         assert!(b.len() <= BINS);
//!         assert!(b.iter().all(|b| b.min == 0.0 && b.max == 6.0));
//!         assert_eq!(b.iter().map(|b| b.n).sum::<u64>(), 100_000);
//!     }
//!     Shape::Points(_) => unreachable!("more than {RAW_POINTS} points"),
//! }
//! ```
//!
//! # Contract
//! - Memory is bounded: at most [`RAW_POINTS`] points or [`BINS`] bins, whatever is pushed.
//! - A series of at most [`RAW_POINTS`] points is exactly those points, in order.
//! - Every finite point pushed is in exactly one bin: the counts add up, each bin's min and max
//!   bound every point in it, its mean is theirs. Non-finite points are not kept.
//! - x is expected to be >= 0 and to grow (operation numbers); a smaller one goes to the first bin.

use serde::{Deserialize, Serialize};

/// Points a series keeps as they are.
pub const RAW_POINTS: usize = 1_000;
/// Most bins of an aggregated series.
pub const BINS: usize = 400;

/// One bin of an aggregated series.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bin {
    /// Points in it.
    pub n: u64,
    /// Their sum (the mean is `sum / n`).
    pub sum: f64,
    /// Their minimum.
    pub min: f64,
    /// Their maximum.
    pub max: f64,
    /// The centre of the bin's x span.
    pub x: f64,
}

impl Bin {
    /// The mean of its points.
    pub fn mean(&self) -> f64 {
        self.sum / self.n.max(1) as f64
    }
}

/// What a series holds now.
pub enum Shape<'a> {
    /// Few points: all of them.
    Points(&'a [(f64, f64)]),
    /// Many: the bins that hold points, in x order.
    Bins(Vec<Bin>),
}

/// A plot series (see the module docs).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Series {
    points: Vec<(f64, f64)>,
    /// `Some` once aggregated: the bin width and the bins (`n == 0` for empty ones).
    bins: Option<(f64, Vec<Bin>)>,
}

impl Series {
    /// Adds a point.
    pub fn push(&mut self, x: f64, y: f64) {
        if !(x.is_finite() && y.is_finite()) {
            return;
        }
        match &mut self.bins {
            None if self.points.len() < RAW_POINTS => self.points.push((x, y)),
            None => {
                let x_max = self.points.iter().map(|p| p.0).fold(x, f64::max);
                let mut width = 1.0;
                while x_max >= width * BINS as f64 {
                    width *= 2.0;
                }
                let mut bins = (width, empty_bins(width));
                for (px, py) in std::mem::take(&mut self.points) {
                    add(&mut bins, px, py);
                }
                add(&mut bins, x, y);
                self.bins = Some(bins);
            }
            Some(bins) => add(bins, x, y),
        }
    }

    /// The points, or the bins that hold points.
    pub fn shape(&self) -> Shape<'_> {
        match &self.bins {
            None => Shape::Points(&self.points),
            Some((_, bins)) => Shape::Bins(bins.iter().copied().filter(|b| b.n > 0).collect()),
        }
    }

    /// Points pushed (finite ones).
    pub fn len(&self) -> u64 {
        match &self.bins {
            None => self.points.len() as u64,
            Some((_, bins)) => bins.iter().map(|b| b.n).sum(),
        }
    }

    /// True before the first point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The bounce-time series of the plots: total and first bounce, mechanical and electrical.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct OperationSeries {
    /// Total bounce T of the mechanical operations.
    pub total_mechanical: Series,
    /// Total bounce T of the electrical operations.
    pub total_electrical: Series,
    /// First bounce B1 of the mechanical operations.
    pub first_mechanical: Series,
    /// First bounce B1 of the electrical operations.
    pub first_electrical: Series,
}

fn empty_bins(width: f64) -> Vec<Bin> {
    (0..BINS)
        .map(|i| Bin {
            n: 0,
            sum: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            x: (i as f64 + 0.5) * width,
        })
        .collect()
}

fn add(bins: &mut (f64, Vec<Bin>), x: f64, y: f64) {
    while x >= bins.0 * BINS as f64 {
        widen(bins);
    }
    let i = ((x.max(0.0) / bins.0) as usize).min(BINS - 1);
    let b = &mut bins.1[i];
    b.n += 1;
    b.sum += y;
    b.min = b.min.min(y);
    b.max = b.max.max(y);
}

/// Doubles the bin width: bins 2k and 2k + 1 become bin k.
fn widen(bins: &mut (f64, Vec<Bin>)) {
    let width = bins.0 * 2.0;
    let mut out = empty_bins(width);
    for (i, b) in bins.1.iter().enumerate() {
        let o = &mut out[i / 2];
        o.n += b.n;
        o.sum += b.sum;
        o.min = o.min.min(b.min);
        o.max = o.max.max(b.max);
    }
    *bins = (width, out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn few_points_are_kept_as_they_are() {
        let mut s = Series::default();
        for i in 0..RAW_POINTS {
            s.push(i as f64, -(i as f64));
        }
        s.push(f64::NAN, 1.0);
        match s.shape() {
            Shape::Points(p) => {
                assert_eq!(p.len(), RAW_POINTS);
                assert_eq!(p[7], (7.0, -7.0));
            }
            Shape::Bins(_) => panic!("aggregated too early"),
        }
    }

    proptest! {
        /// The bins account for every point, whatever the lengths and values.
        #[test]
        fn bins_hold_every_point(n in 0usize..20_000, step in 1u32..50, seed in 0u64..1000) {
            let mut s = Series::default();
            let mut ys = Vec::new();
            for i in 0..n {
                let x = (i as u32 * step) as f64;
                let y = ((i as u64).wrapping_mul(seed | 1) % 1000) as f64 / 7.0;
                ys.push((x, y));
                s.push(x, y);
            }
            prop_assert_eq!(s.len(), n as u64);
            match s.shape() {
                Shape::Points(p) => prop_assert_eq!(p, &ys[..]),
                Shape::Bins(bins) => {
                    prop_assert!(bins.len() <= BINS);
                    let total: u64 = bins.iter().map(|b| b.n).sum();
                    prop_assert_eq!(total, n as u64);
                    let sum: f64 = bins.iter().map(|b| b.sum).sum();
                    let want: f64 = ys.iter().map(|p| p.1).sum();
                    prop_assert!((sum - want).abs() <= 1e-6 * want.abs().max(1.0));
                    let lo = ys.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
                    let hi = ys.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
                    prop_assert_eq!(bins.iter().map(|b| b.min).fold(f64::INFINITY, f64::min), lo);
                    prop_assert_eq!(bins.iter().map(|b| b.max).fold(f64::NEG_INFINITY, f64::max), hi);
                    prop_assert!(bins.windows(2).all(|w| w[0].x < w[1].x));
                    for b in &bins {
                        prop_assert!(b.min <= b.mean() + 1e-9 && b.mean() <= b.max + 1e-9);
                    }
                }
            }
        }
    }
}
