//! Path smoothing: a convex program (second-order cones plus a quadratic, solved with
//! `clarabel`) that shortens and rounds a path inside per-waypoint boxes of free space,
//! followed by a validity check that falls back to the input, so a valid path never
//! becomes invalid.
//!
//! The path is densified to waypoints `p_0 .. p_N` about `h` apart (the endpoints stay
//! fixed). Each interior waypoint may move inside an axis-aligned box around its input
//! position: half-width `clearance / sqrt(d)` when the checker knows a clearance
//! ([`ValidityChecker::clearance`]: the box then lies in a free ball), otherwise the
//! largest of `max_offset, max_offset / 2, ...` whose probed lattice of `3^d` states and
//! motions from the centre to the corners are valid. The program is
//!
//! ```text
//! minimise   Σ_j t_j  +  (w / h³) Σ_i |p_{i-1} - 2 p_i + p_{i+1}|²
//! subject to |p_{j+1} - p_j| <= t_j          (second-order cones: t_j is segment j's length)
//!            lo_i <= p_i <= hi_i             (the boxes)
//! ```
//!
//! i.e. length plus `w` times a discrete `∫ κ² ds`. The result is accepted only if every
//! waypoint and every motion passes the checker and it is not longer than the input;
//! otherwise the boxes on the input segments of the failing waypoints and motions shrink
//! (to a quarter, the neighbouring segments' to a half; a segment that keeps failing is
//! frozen: kept as the input motion, no waypoints inside, its vertices fixed) and the
//! program is solved again (`retries` times). If nothing passes, the input is returned.

#![allow(
    clippy::needless_range_loop,
    reason = "coordinate loops index several arrays at once"
)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT,
    SolverStatus, SupportedConeT,
};

use crate::postprocess::path_length;
use crate::space::euclidean;
use crate::validity::ValidityChecker;

/// Settings of [`smooth`].
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothingConfig {
    /// Target spacing `h` of the densified waypoints (metres); `0` picks
    /// `length / max_waypoints`.
    pub spacing: f64,
    /// At most this many segments after densification (the program's size).
    pub max_waypoints: usize,
    /// `w`: weight of the curvature term `∫ κ² ds` against the length (square metres).
    pub smoothness_weight: f64,
    /// Largest half-width of a waypoint's box (metres); `0` means the spacing `h`.
    pub max_offset: f64,
    /// How many times the program is solved again with smaller boxes (around the failing
    /// waypoints and motions) after a result fails the validity check.
    pub retries: usize,
}

impl Default for SmoothingConfig {
    fn default() -> Self {
        Self {
            spacing: 0.0,
            max_waypoints: 64,
            smoothness_weight: 0.02,
            max_offset: 0.0,
            retries: 8,
        }
    }
}

/// The result of [`smooth`].
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed<const D: usize> {
    /// The smoothed path, or the input if smoothing was not applied.
    pub path: Vec<[f64; D]>,
    /// Whether the smoothed path replaced the input.
    pub applied: bool,
    /// Length of `path`.
    pub length: f64,
    /// Programs solved (1 + retries used; 0 if none was built).
    pub solves: usize,
}

/// Smooths `path` (see the module doc). The input should be valid under `checker`; the
/// output is either the input or a path whose every waypoint and motion `checker`
/// accepted, not longer than the input, with the same endpoints.
#[must_use]
pub fn smooth<const D: usize, V: ValidityChecker + ?Sized>(
    path: &[[f64; D]],
    checker: &V,
    config: &SmoothingConfig,
) -> Smoothed<D> {
    let input_length = path_length(path);
    let unchanged = |solves| Smoothed {
        path: path.to_vec(),
        applied: false,
        length: input_length,
        solves,
    };
    if path.len() < 2 || !input_length.is_finite() || input_length <= 0.0 || D == 0 {
        return unchanged(0);
    }
    let max_segments = config.max_waypoints.max(2);
    #[allow(clippy::cast_precision_loss, reason = "small")]
    let auto = input_length / max_segments as f64;
    let h = if config.spacing.is_finite() && config.spacing > 0.0 {
        config.spacing.max(auto)
    } else {
        auto
    };
    let max_offset = if config.max_offset.is_finite() && config.max_offset > 0.0 {
        config.max_offset
    } else {
        h
    };
    let weight = if config.smoothness_weight.is_finite() && config.smoothness_weight >= 0.0 {
        config.smoothness_weight / (h * h * h)
    } else {
        0.0
    };
    #[allow(clippy::cast_precision_loss, reason = "small")]
    let inv_sqrt_d = 1.0 / (D as f64).sqrt();
    let base_box = |p: &[f64; D]| match checker.clearance(p) {
        Some(c) if c.is_finite() && c > 0.0 => (c * inv_sqrt_d).min(max_offset),
        Some(_) => 0.0,
        None => probe_box(p, checker, max_offset),
    };
    // Per input segment: a box scale, and whether it is frozen (kept as the input motion,
    // with no waypoints inside and its end vertices fixed).
    let segments = path.len() - 1;
    let mut scale = vec![1.0f64; segments];
    let mut frozen = vec![false; segments];
    let mut solves = 0;
    for _ in 0..=config.retries {
        let (dense, owner) = densify(path, h, &frozen);
        let n = dense.len() - 1;
        if n < 2 {
            break;
        }
        // Box of dense point i (interior): its base box times the scales of the input
        // segments it belongs to; 0 at the ends of frozen segments.
        let delta: Vec<f64> = (1..n)
            .map(|i| {
                let (before, after) = (owner[i - 1], owner[i]);
                if frozen[before] || frozen[after] {
                    0.0
                } else {
                    base_box(&dense[i]) * scale[before].min(scale[after])
                }
            })
            .collect();
        if delta.iter().all(|&d| d <= 0.0) {
            break;
        }
        solves += 1;
        let Some(candidate) = solve_program(&dense, &delta, weight) else {
            break;
        };
        let length = path_length(&candidate);
        // Input segments of the invalid waypoints and motions.
        let mut bad: Vec<usize> = Vec::new();
        for i in 1..n {
            if !checker.is_valid(&candidate[i]) {
                bad.extend([owner[i - 1], owner[i]]);
            }
        }
        for j in 0..n {
            if !checker.check_motion(&candidate[j], &candidate[j + 1]) {
                bad.push(owner[j]);
            }
        }
        if bad.is_empty() && length <= input_length * (1.0 + 1e-12) {
            return Smoothed {
                path: candidate,
                applied: true,
                length,
                solves,
            };
        }
        if bad.is_empty() {
            // Valid but longer (possible only through the curvature term): shrink all.
            for s in &mut scale {
                *s *= 0.5;
            }
        }
        bad.sort_unstable();
        bad.dedup();
        for &s in &bad {
            if scale[s] <= 1.0 / 16.0 {
                frozen[s] = true;
            }
            scale[s] *= 0.25;
            if s > 0 {
                scale[s - 1] *= 0.5;
            }
            if s + 1 < segments {
                scale[s + 1] *= 0.5;
            }
        }
    }
    unchanged(solves)
}

/// The polyline with every segment that is not `frozen` split into `ceil(len / h)`
/// equal pieces (frozen ones stay whole), and the input segment each piece lies on.
fn densify<const D: usize>(
    path: &[[f64; D]],
    h: f64,
    frozen: &[bool],
) -> (Vec<[f64; D]>, Vec<usize>) {
    let mut out = vec![path[0]];
    let mut owner = Vec::new();
    for (s, w) in path.windows(2).enumerate() {
        let len = euclidean(&w[0], &w[1]);
        if len <= 0.0 {
            continue;
        }
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "positive and bounded by the waypoint budget"
        )]
        let pieces = if frozen.get(s).copied().unwrap_or(false) {
            1
        } else {
            ((len / h).ceil() as usize).max(1)
        };
        for i in 1..pieces {
            #[allow(clippy::cast_precision_loss, reason = "small")]
            let t = i as f64 / pieces as f64;
            out.push(std::array::from_fn(|k| w[0][k] + t * (w[1][k] - w[0][k])));
            owner.push(s);
        }
        out.push(w[1]);
        owner.push(s);
    }
    (out, owner)
}

/// The largest of `max, max/2, ... (6 halvings)` whose box around `p` passes the probe
/// (the `3^d` lattice states valid, and the motions from `p` to the `2^d` corners), or 0.
fn probe_box<const D: usize, V: ValidityChecker + ?Sized>(
    p: &[f64; D],
    checker: &V,
    max: f64,
) -> f64 {
    let mut delta = max;
    for _ in 0..7 {
        let mut ok = true;
        let lattice = 3usize.pow(u32::try_from(D).unwrap_or(u32::MAX).min(8));
        for code in 0..lattice {
            let mut c = code;
            let mut q = *p;
            let mut corner = true;
            for v in &mut q {
                let digit = c % 3;
                c /= 3;
                corner &= digit != 1;
                #[allow(clippy::cast_precision_loss, reason = "digit is 0..3")]
                let off = (digit as f64 - 1.0) * delta;
                *v += off;
            }
            if !checker.is_valid(&q) || (corner && !checker.check_motion(p, &q)) {
                ok = false;
                break;
            }
        }
        if ok {
            return delta;
        }
        delta *= 0.5;
    }
    0.0
}

/// Solves the program for the densified `p` (endpoints fixed) with box half-widths
/// `delta` (one per interior waypoint) and curvature weight `weight`; `None` if the
/// solver does not report a solution.
fn solve_program<const D: usize>(
    p: &[[f64; D]],
    delta: &[f64],
    weight: f64,
) -> Option<Vec<[f64; D]>> {
    let n = p.len() - 1; // segments; interior waypoints 1..n
    let nx = (n - 1) * D;
    let nv = nx + n;
    // Variable of waypoint i's coordinate k, or None for the fixed endpoints.
    let var = |i: usize, k: usize| (i > 0 && i < n).then(|| (i - 1) * D + k);

    // Objective: Σ t_j + weight Σ_i |a_i|², a_i = p_{i-1} - 2 p_i + p_{i+1}.
    let mut q = vec![0.0; nv];
    for qt in &mut q[nx..] {
        *qt = 1.0;
    }
    let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    if weight > 0.0 {
        for i in 1..n {
            for k in 0..D {
                let mut terms: Vec<(usize, f64)> = Vec::with_capacity(3);
                let mut constant = 0.0;
                for (j, c) in [(i - 1, 1.0), (i, -2.0), (i + 1, 1.0)] {
                    match var(j, k) {
                        Some(v) => terms.push((v, c)),
                        None => constant += c * p[j][k],
                    }
                }
                for &(u, cu) in &terms {
                    q[u] += 2.0 * weight * cu * constant;
                    for &(v, cv) in &terms {
                        if u <= v {
                            pi.push(u);
                            pj.push(v);
                            pv.push(2.0 * weight * cu * cv);
                        }
                    }
                }
            }
        }
    }
    let p_mat = CscMatrix::new_from_triplets(nv, nv, pi, pj, pv);

    // Constraints A v + s = b: boxes (nonnegative cone), then one cone per segment.
    let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::new();
    let mut row = 0usize;
    for i in 1..n {
        let d = delta[i - 1].max(0.0);
        for k in 0..D {
            let v = (i - 1) * D + k;
            // s = hi - x >= 0 and s = x - lo >= 0.
            ai.extend([row, row + 1]);
            aj.extend([v, v]);
            av.extend([1.0, -1.0]);
            b.extend([p[i][k] + d, -(p[i][k] - d)]);
            row += 2;
        }
    }
    let boxes = row;
    for j in 0..n {
        // s = (t_j, p_{j+1} - p_j) in the second-order cone.
        ai.push(row);
        aj.push(nx + j);
        av.push(-1.0);
        b.push(0.0);
        row += 1;
        for k in 0..D {
            let mut constant = 0.0;
            match var(j + 1, k) {
                Some(v) => {
                    ai.push(row);
                    aj.push(v);
                    av.push(-1.0);
                }
                None => constant += p[j + 1][k],
            }
            match var(j, k) {
                Some(v) => {
                    ai.push(row);
                    aj.push(v);
                    av.push(1.0);
                }
                None => constant -= p[j][k],
            }
            b.push(constant);
            row += 1;
        }
    }
    let a_mat = CscMatrix::new_from_triplets(row, nv, ai, aj, av);
    let mut cones: Vec<SupportedConeT<f64>> = vec![NonnegativeConeT(boxes)];
    cones.extend((0..n).map(|_| SecondOrderConeT(D + 1)));
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(100)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(&p_mat, &q, &a_mat, &b, &cones, settings).ok()?;
    solver.solve();
    if !matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return None;
    }
    let x = &solver.solution.x;
    let mut out = Vec::with_capacity(n + 1);
    out.push(p[0]);
    for i in 1..n {
        let mut w = [0.0; D];
        for k in 0..D {
            let v = x[(i - 1) * D + k];
            // Clamp to the box: solver tolerances may leave it by ~1e-8.
            let d = delta[i - 1].max(0.0);
            w[k] = v.clamp(p[i][k] - d, p[i][k] + d);
        }
        out.push(w);
    }
    out.push(p[n]);
    out.iter()
        .all(|w| w.iter().all(|v| v.is_finite()))
        .then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validity::DiscreteMotionChecker;

    fn free() -> DiscreteMotionChecker<impl Fn(&[f64]) -> bool> {
        DiscreteMotionChecker {
            is_valid: |p: &[f64]| p.iter().all(|v| (-10.0..=10.0).contains(v)),
            resolution: 0.01,
        }
    }

    #[test]
    fn zigzag_in_free_space_gets_shorter_and_stays_put_at_the_ends() {
        let path = [[0.0, 0.0], [1.0, 0.3], [2.0, -0.3], [3.0, 0.3], [4.0, 0.0]];
        let s = smooth(&path, &free(), &SmoothingConfig::default());
        assert!(s.applied);
        assert!(s.length < path_length(&path) - 0.1, "{}", s.length);
        assert_eq!(s.path.first(), Some(&path[0]));
        assert_eq!(s.path.last(), Some(&path[4]));
    }

    #[test]
    fn degenerate_paths_are_returned_unchanged() {
        let one = [[1.0, 1.0]];
        assert!(!smooth(&one, &free(), &SmoothingConfig::default()).applied);
        let same = [[1.0, 1.0], [1.0, 1.0]];
        assert!(!smooth(&same, &free(), &SmoothingConfig::default()).applied);
    }

    #[test]
    fn densify_keeps_vertices_and_spacing() {
        let (d, owner) = densify(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.5]], 0.25, &[false, false]);
        assert_eq!(d.len(), 1 + 4 + 2);
        assert_eq!(d[4], [1.0, 0.0]);
        assert_eq!(owner, [0, 0, 0, 0, 1, 1]);
        for w in d.windows(2) {
            assert!(euclidean(&w[0], &w[1]) <= 0.25 + 1e-12);
        }
        let (d, owner) = densify(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.5]], 0.25, &[true, false]);
        assert_eq!(d, [[0.0, 0.0], [1.0, 0.0], [1.0, 0.25], [1.0, 0.5]]);
        assert_eq!(owner, [0, 1, 1]);
    }
}
