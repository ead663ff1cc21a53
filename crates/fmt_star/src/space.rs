//! State spaces: where states live, how they are sampled, measured and interpolated.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use wide::f64x2;

/// A bounded state space of dimension `D` (OMPL `StateSpace`).
///
/// [`crate::FmtStar`] finds neighbours with a uniform grid over [`StateSpace::bounds`], so
/// `distance` must be the Euclidean metric on the coordinates (or dominate it); costs are
/// path lengths under `distance`.
pub trait StateSpace<const D: usize> {
    /// Axis-aligned bounds `(min, max)` of the space.
    fn bounds(&self) -> ([f64; D], [f64; D]);
    /// A state drawn uniformly from the bounds.
    fn sample_uniform(&self, rng: &mut ChaCha8Rng) -> [f64; D];
    /// The metric (and edge cost).
    fn distance(&self, a: &[f64; D], b: &[f64; D]) -> f64;
    /// `[distance(a[0], b), .., distance(a[3], b)]`: the parent search of
    /// [`crate::FmtStar`] asks four at a time, which a space may compute together (vector
    /// instructions); the results must equal those of [`StateSpace::distance`].
    fn distances4(&self, a: [&[f64; D]; 4], b: &[f64; D]) -> [f64; 4] {
        a.map(|a| self.distance(a, b))
    }
    /// The state a fraction `t ∈ [0, 1]` of the way from `a` to `b`.
    fn interpolate(&self, a: &[f64; D], b: &[f64; D], t: f64) -> [f64; D];
    /// Lebesgue measure (volume) of the bounds.
    fn measure(&self) -> f64 {
        let (lo, hi) = self.bounds();
        lo.iter().zip(hi.iter()).map(|(l, h)| h - l).product()
    }
}

/// The box `[min, max] ⊂ R^D` with the Euclidean metric (OMPL `RealVectorStateSpace`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EuclideanSpace<const D: usize> {
    /// Lower corner.
    pub min: [f64; D],
    /// Upper corner.
    pub max: [f64; D],
}

impl<const D: usize> EuclideanSpace<D> {
    /// The box with corners `min` and `max`.
    #[must_use]
    pub fn new(min: [f64; D], max: [f64; D]) -> Self {
        Self { min, max }
    }
}

/// Euclidean distance between two points.
#[inline]
#[must_use]
pub fn euclidean<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    squared_euclidean(a, b).sqrt()
}

/// Squared Euclidean distance between two points.
#[inline]
#[must_use]
pub fn squared_euclidean<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        let d = a[k] - b[k];
        s += d * d;
    }
    s
}

impl<const D: usize> StateSpace<D> for EuclideanSpace<D> {
    fn bounds(&self) -> ([f64; D], [f64; D]) {
        (self.min, self.max)
    }

    fn sample_uniform(&self, rng: &mut ChaCha8Rng) -> [f64; D] {
        let mut p = [0.0; D];
        for (k, v) in p.iter_mut().enumerate() {
            let u: f64 = rng.random();
            *v = self.min[k] + u * (self.max[k] - self.min[k]);
        }
        p
    }

    #[inline]
    fn distance(&self, a: &[f64; D], b: &[f64; D]) -> f64 {
        euclidean(a, b)
    }

    /// Two `f64x2` lanes per pair of states, the same operations in the same order as
    /// [`euclidean`] in each lane (so the same bits).
    #[inline]
    fn distances4(&self, a: [&[f64; D]; 4], b: &[f64; D]) -> [f64; 4] {
        let mut lo = f64x2::ZERO;
        let mut hi = f64x2::ZERO;
        for k in 0..D {
            let q = f64x2::splat(b[k]);
            let dl = f64x2::new([a[0][k], a[1][k]]) - q;
            let dh = f64x2::new([a[2][k], a[3][k]]) - q;
            lo += dl * dl;
            hi += dh * dh;
        }
        let [d0, d1] = lo.sqrt().to_array();
        let [d2, d3] = hi.sqrt().to_array();
        [d0, d1, d2, d3]
    }

    fn interpolate(&self, a: &[f64; D], b: &[f64; D], t: f64) -> [f64; D] {
        let mut p = [0.0; D];
        for k in 0..D {
            p[k] = a[k] + t * (b[k] - a[k]);
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn same_bits<const D: usize>(pts: [[f64; D]; 4], b: [f64; D]) {
        let space = EuclideanSpace::new([0.0; D], [1.0; D]);
        let four = space.distances4([&pts[0], &pts[1], &pts[2], &pts[3]], &b);
        for (p, d) in pts.iter().zip(four) {
            assert_eq!(d.to_bits(), space.distance(p, &b).to_bits());
        }
    }

    proptest! {
        #[test]
        fn distances4_are_the_distances_2d(pts in prop::array::uniform4(prop::array::uniform2(-1e3..1e3f64)),
                                           b in prop::array::uniform2(-1e3..1e3f64)) {
            same_bits(pts, b);
        }
        #[test]
        fn distances4_are_the_distances_3d(pts in prop::array::uniform4(prop::array::uniform3(-1e3..1e3f64)),
                                           b in prop::array::uniform3(-1e3..1e3f64)) {
            same_bits(pts, b);
        }
    }

    #[test]
    fn distances4_of_equal_and_extreme_states() {
        same_bits(
            [[0.0, 0.0], [1e-300, 0.0], [1e300, -1e300], [3.0, 4.0]],
            [0.0, 0.0],
        );
        same_bits([[1.0; 3]; 4], [1.0; 3]);
    }
}
