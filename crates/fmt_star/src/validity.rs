//! State and motion validity (OMPL `StateValidityChecker` + `MotionValidator`).

/// Decides which states and straight motions are collision-free.
///
/// States are coordinate slices so that one checker serves any dimension it supports.
pub trait ValidityChecker {
    /// Whether the state `p` is valid (inside the bounds and collision-free).
    fn is_valid(&self, p: &[f64]) -> bool;

    /// Whether the straight motion from `a` to `b` is valid. Both endpoints are already
    /// known to be valid (the planner only connects valid states), so implementations may
    /// check only the states strictly between them (OMPL `DiscreteMotionValidator` checks
    /// interior states at a fixed resolution).
    fn check_motion(&self, a: &[f64], b: &[f64]) -> bool;

    /// A lower bound on the distance from `p` to the nearest invalid state (every state
    /// closer than that is valid), if the checker knows one (e.g. from a distance field).
    /// [`crate::smooth`] uses it to size the free boxes around waypoints; `None` (the
    /// default) makes it probe instead.
    fn clearance(&self, _p: &[f64]) -> Option<f64> {
        None
    }

    /// A hint that [`ValidityChecker::is_valid`] will soon be asked about `p`: a checker
    /// whose look-ups miss the cache (a large voxel table) may start loading what `p`
    /// needs. [`crate::FmtStar`] announces each sample a few draws before checking it.
    /// The default does nothing.
    fn prefetch(&self, _p: &[f64]) {}

    /// Grid cells that hold every valid state, if the checker knows such a set smaller
    /// than the bounds (the cells of a map that are not wholly occupied): [`crate::FmtStar`]
    /// then draws its samples uniformly from these cells instead of the whole bounds,
    /// which is still uniform over the valid states, with fewer draws rejected. The
    /// default, `None`, draws from the bounds.
    fn sampling_cells(&self) -> Option<&SamplingCells> {
        None
    }
}

/// Equal grid cells outside of which no state is valid (see
/// [`ValidityChecker::sampling_cells`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SamplingCells {
    origin: Vec<f64>,
    cell: f64,
    coords: Vec<u16>,
}

impl SamplingCells {
    /// The cells of side `cell` whose lower corners are `origin + cell * c` for the
    /// integer coordinates `c` in `coords` (`origin.len()` per cell), or `None` if the side
    /// is not finite and positive, `coords` does not hold whole cells, or it holds none.
    #[must_use]
    pub fn new(origin: Vec<f64>, cell: f64, coords: Vec<u16>) -> Option<Self> {
        let dim = origin.len();
        (cell.is_finite()
            && cell > 0.0
            && dim > 0
            && !coords.is_empty()
            && coords.len().is_multiple_of(dim))
        .then_some(Self {
            origin,
            cell,
            coords,
        })
    }

    /// The dimension of the cells.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.origin.len()
    }

    /// Number of cells.
    #[must_use]
    pub fn len(&self) -> usize {
        self.coords.len() / self.dim()
    }

    /// Whether there are no cells (never, by construction).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.coords.is_empty()
    }

    /// Total volume of the cells.
    #[must_use]
    pub fn volume(&self) -> f64 {
        #[allow(
            clippy::cast_precision_loss,
            clippy::cast_possible_truncation,
            clippy::cast_possible_wrap,
            reason = "small counts and dimensions"
        )]
        let v = self.len() as f64 * self.cell.powi(self.dim() as i32);
        v
    }

    /// The integer coordinates of cell `i`.
    #[must_use]
    pub fn coords(&self, i: usize) -> &[u16] {
        &self.coords[i * self.dim()..(i + 1) * self.dim()]
    }

    /// A state drawn uniformly from the cells (a cell uniformly, then a state uniformly in
    /// it), written to `p` (of the cells' dimension).
    pub fn draw(&self, rng: &mut impl rand::Rng, p: &mut [f64]) {
        let i = rng.random_range(0..self.len());
        for ((v, &o), &c) in p.iter_mut().zip(&self.origin).zip(self.coords(i)) {
            let u: f64 = rng.random();
            *v = o + (f64::from(c) + u) * self.cell;
        }
    }

    /// Whether `p` lies in one of the cells (by a scan over them; for tests).
    #[must_use]
    pub fn contains(&self, p: &[f64]) -> bool {
        (0..self.len()).any(|i| {
            p.iter()
                .zip(&self.origin)
                .zip(self.coords(i))
                .all(|((&x, &o), &c)| {
                    let lo = o + f64::from(c) * self.cell;
                    x >= lo && x <= lo + self.cell
                })
        })
    }
}

impl<T: ValidityChecker + ?Sized> ValidityChecker for &T {
    fn is_valid(&self, p: &[f64]) -> bool {
        (**self).is_valid(p)
    }
    fn check_motion(&self, a: &[f64], b: &[f64]) -> bool {
        (**self).check_motion(a, b)
    }
    fn clearance(&self, p: &[f64]) -> Option<f64> {
        (**self).clearance(p)
    }
    fn prefetch(&self, p: &[f64]) {
        (**self).prefetch(p);
    }
    fn sampling_cells(&self) -> Option<&SamplingCells> {
        (**self).sampling_cells()
    }
}

/// A [`ValidityChecker`] from a state predicate, checking motions at interior states spaced
/// at most `resolution` apart (bisection order, so collisions are found early).
#[derive(Debug, Clone)]
pub struct DiscreteMotionChecker<F> {
    /// The state predicate.
    pub is_valid: F,
    /// Maximum spacing of checked states along a motion.
    pub resolution: f64,
}

impl<F: Fn(&[f64]) -> bool> ValidityChecker for DiscreteMotionChecker<F> {
    fn is_valid(&self, p: &[f64]) -> bool {
        (self.is_valid)(p)
    }

    fn check_motion(&self, a: &[f64], b: &[f64]) -> bool {
        let mut buf = [0.0; 8];
        let dim = a.len();
        if dim > buf.len() {
            let mut v = vec![0.0; dim];
            return check_motion_discrete(a, b, self.resolution, &mut v, |p| (self.is_valid)(p));
        }
        check_motion_discrete(a, b, self.resolution, &mut buf[..dim], |p| {
            (self.is_valid)(p)
        })
    }
}

/// Checks the states strictly between `a` and `b` at spacing at most `resolution`, in
/// bisection (van der Corput) order: `m = ceil(|ab| / resolution)` segments, interior
/// states `a + (i/m)(b - a)` for `i = 1..m`. `scratch` has the dimension of `a`.
pub fn check_motion_discrete(
    a: &[f64],
    b: &[f64],
    resolution: f64,
    scratch: &mut [f64],
    valid: impl FnMut(&[f64]) -> bool,
) -> bool {
    // Fixed-size fast paths for the usual dimensions (the same states, in the same order).
    match (a.len(), b.len(), scratch.len()) {
        (2, 2, 2) => check_fixed::<2>(a, b, resolution, scratch, valid),
        (3, 3, 3) => check_fixed::<3>(a, b, resolution, scratch, valid),
        _ => check_dyn(a, b, resolution, scratch, valid),
    }
}

/// The number of segments `m` of a motion of squared length `len2`, if there are interior
/// states to check (`m >= 2`).
#[inline]
fn segments(len2: f64, resolution: f64) -> Option<usize> {
    let segments = (len2.sqrt() / resolution).ceil();
    if !(segments.is_finite()) || segments < 2.0 {
        return None;
    }
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "segments >= 2 and finite"
    )]
    Some(segments as usize)
}

/// Calls `visit(i)` for `i = 1..m` in bisection order (odd multiples of the largest power
/// of two below `m`, then of half of it, ...); stops at the first `false`.
#[inline]
fn bisection(m: usize, mut visit: impl FnMut(usize) -> bool) -> bool {
    let mut step = m.next_power_of_two() / 2;
    let mut first = true;
    while step >= 1 {
        let stride = if first { step } else { 2 * step };
        let mut i = step;
        while i < m {
            if !visit(i) {
                return false;
            }
            i += stride;
        }
        first = false;
        step /= 2;
    }
    true
}

fn check_fixed<const N: usize>(
    a: &[f64],
    b: &[f64],
    resolution: f64,
    scratch: &mut [f64],
    mut valid: impl FnMut(&[f64]) -> bool,
) -> bool {
    let mut pa = [0.0; N];
    let mut d = [0.0; N];
    let mut len2 = 0.0;
    for k in 0..N {
        pa[k] = a[k];
        d[k] = b[k] - a[k];
        len2 += d[k] * d[k];
    }
    let Some(m) = segments(len2, resolution) else {
        return true;
    };
    #[allow(clippy::cast_precision_loss, reason = "m is small")]
    let inv = 1.0 / m as f64;
    let mut p = [0.0; N];
    bisection(m, |i| {
        #[allow(clippy::cast_precision_loss, reason = "i < m, small")]
        let t = i as f64 * inv;
        for k in 0..N {
            p[k] = pa[k] + t * d[k];
        }
        scratch[..N].copy_from_slice(&p);
        valid(&scratch[..N])
    })
}

fn check_dyn(
    a: &[f64],
    b: &[f64],
    resolution: f64,
    scratch: &mut [f64],
    mut valid: impl FnMut(&[f64]) -> bool,
) -> bool {
    let len2: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let Some(m) = segments(len2, resolution) else {
        return true;
    };
    #[allow(clippy::cast_precision_loss, reason = "m is small")]
    let inv = 1.0 / m as f64;
    bisection(m, |i| {
        #[allow(clippy::cast_precision_loss, reason = "i < m, small")]
        let t = i as f64 * inv;
        for k in 0..scratch.len() {
            scratch[k] = a[k] + t * (b[k] - a[k]);
        }
        valid(scratch)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bisection_order_visits_each_interior_state_once() {
        for len in [0.0, 0.04, 0.05, 0.06, 0.1, 0.37, 1.0, 2.55] {
            let mut seen = Vec::new();
            let mut s = [0.0];
            assert!(check_motion_discrete(&[0.0], &[len], 0.05, &mut s, |p| {
                seen.push(p[0]);
                true
            }));
            let m = (len / 0.05_f64).ceil() as usize;
            let expected = m.saturating_sub(1);
            assert_eq!(seen.len(), expected, "len {len}");
            seen.sort_by(f64::total_cmp);
            for (i, v) in seen.iter().enumerate() {
                let want = (i + 1) as f64 * len / m as f64;
                assert!((v - want).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn fixed_size_paths_visit_the_same_states_as_the_generic_one() {
        let cases: [(&[f64], &[f64]); 4] = [
            (&[0.1, 0.2], &[0.7, -0.4]),
            (&[0.0, 0.0], &[0.0, 0.0]),
            (&[0.3, 0.1, 2.0], &[-0.2, 0.5, 1.1]),
            (&[1.0, 1.0, 1.0], &[1.0, 1.0, 1.07]),
        ];
        for (a, b) in cases {
            let (mut fixed, mut generic) = (Vec::new(), Vec::new());
            let mut s = vec![0.0; a.len()];
            check_motion_discrete(a, b, 0.05, &mut s, |p| {
                fixed.push(p.to_vec());
                true
            });
            check_dyn(a, b, 0.05, &mut s, |p| {
                generic.push(p.to_vec());
                true
            });
            assert_eq!(fixed, generic);
        }
    }

    #[test]
    fn motion_through_wall_rejected() {
        let c = DiscreteMotionChecker {
            is_valid: |p: &[f64]| !(0.5..0.52).contains(&p[0]),
            resolution: 0.01,
        };
        assert!(!c.check_motion(&[0.0, 0.0], &[1.0, 0.0]));
        assert!(c.check_motion(&[0.0, 0.0], &[0.4, 0.0]));
    }

    #[test]
    fn sampling_cells_are_validated_and_drawn_from_uniformly() {
        assert!(SamplingCells::new(vec![0.0; 2], 0.5, vec![]).is_none());
        assert!(SamplingCells::new(vec![0.0; 2], 0.5, vec![1, 2, 3]).is_none());
        assert!(SamplingCells::new(vec![0.0; 2], 0.0, vec![1, 2]).is_none());
        assert!(SamplingCells::new(vec![0.0; 2], f64::NAN, vec![1, 2]).is_none());
        assert!(SamplingCells::new(vec![], 1.0, vec![1, 2]).is_none());
        // Two cells of side 0.5 at (1, 0) and (3, 2) from the origin (-1, 1).
        let cells = SamplingCells::new(vec![-1.0, 1.0], 0.5, vec![1, 0, 3, 2]).unwrap();
        assert_eq!((cells.dim(), cells.len()), (2, 2));
        assert!((cells.volume() - 0.5).abs() < 1e-15);
        assert_eq!(cells.coords(1), &[3, 2]);
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(3);
        let mut first = 0;
        let mut p = [0.0; 2];
        for _ in 0..4000 {
            cells.draw(&mut rng, &mut p);
            assert!(cells.contains(&p), "{p:?}");
            let in_first = (-0.5..=0.0).contains(&p[0]) && (1.0..=1.5).contains(&p[1]);
            let in_second = (0.5..=1.0).contains(&p[0]) && (2.0..=2.5).contains(&p[1]);
            assert!(in_first != in_second, "{p:?}");
            first += usize::from(in_first);
        }
        // Each cell gets half of the draws (binomial: 2000 +- 32 at one sigma).
        assert!((1850..=2150).contains(&first), "{first}");
        assert!(!cells.contains(&[0.2, 1.2]));
    }
}
