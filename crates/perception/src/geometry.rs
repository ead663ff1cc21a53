//! Robust geometry of a point set: [`instance_geometry`] gives the per-axis median as
//! the centre and the 2nd–98th percentile box as the extent, so a few stray points
//! (mask edges, depth noise, a pixel on the wall behind) move neither.

use nalgebra::{Point3, Vector3};

/// The quantile of the lower corner of the robust extent, per axis.
pub const EXTENT_LOWER_QUANTILE: f64 = 0.02;

/// The quantile of the upper corner of the robust extent, per axis.
pub const EXTENT_UPPER_QUANTILE: f64 = 0.98;

/// Where an instance is and how big, robust to outliers.
///
/// `center` is the per-axis median: the most robust figure, but for a cloud of
/// surface points it leans towards the faces seen most (a box seen from above: its top
/// pulls the median up by several centimetres). [`InstanceGeometry::box_center`], the
/// middle of the robust extent, is the centre of the box `min..max`, and the better
/// centre of a box-shaped object seen from several sides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InstanceGeometry {
    /// Per-axis median of the points.
    pub center: Point3<f64>,
    /// Per-axis [`EXTENT_LOWER_QUANTILE`] quantile.
    pub min: Point3<f64>,
    /// Per-axis [`EXTENT_UPPER_QUANTILE`] quantile.
    pub max: Point3<f64>,
    /// How many points the figures are taken over (the finite ones).
    pub points: usize,
}

impl InstanceGeometry {
    /// `max - min`, per axis.
    #[must_use]
    pub fn size(&self) -> Vector3<f64> {
        self.max - self.min
    }

    /// The middle of the robust extent, `(min + max) / 2`.
    #[must_use]
    pub fn box_center(&self) -> Point3<f64> {
        nalgebra::center(&self.min, &self.max)
    }
}

/// The robust centre and extent of the finite points; `None` when there are none.
///
/// Quantiles interpolate linearly between order statistics (position `q (n - 1)` in the
/// sorted values), so the median of an even count is the mean of the middle two and a
/// single point gives `min == center == max`.
#[must_use]
pub fn instance_geometry(points: &[Point3<f64>]) -> Option<InstanceGeometry> {
    let finite: Vec<&Point3<f64>> = points
        .iter()
        .filter(|p| p.iter().all(|x| x.is_finite()))
        .collect();
    if finite.is_empty() {
        return None;
    }
    let mut center = Point3::origin();
    let mut min = Point3::origin();
    let mut max = Point3::origin();
    let mut axis = Vec::with_capacity(finite.len());
    for a in 0..3 {
        axis.clear();
        axis.extend(finite.iter().map(|p| p[a]));
        center[a] = quantile(&mut axis, 0.5);
        min[a] = quantile(&mut axis, EXTENT_LOWER_QUANTILE);
        max[a] = quantile(&mut axis, EXTENT_UPPER_QUANTILE);
    }
    Some(InstanceGeometry {
        center,
        min,
        max,
        points: finite.len(),
    })
}

/// The `q` quantile (`0 <= q <= 1`) of non-empty values without NaN, interpolated
/// linearly; reorders `values`. Linear in `values.len()`. An empty slice gives NaN.
pub(crate) fn quantile(values: &mut [f64], q: f64) -> f64 {
    let n = values.len();
    if n == 0 {
        return f64::NAN;
    }
    #[allow(
        clippy::cast_precision_loss,
        reason = "point counts are far below 2^52"
    )]
    let pos = q.clamp(0.0, 1.0) * (n - 1) as f64;
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "0 <= pos <= n - 1"
    )]
    let lo = (pos.floor() as usize).min(n - 1);
    let (_, &mut a, upper) = values.select_nth_unstable_by(lo, f64::total_cmp);
    let frac = pos - pos.floor();
    if frac == 0.0 || upper.is_empty() {
        return a;
    }
    let b = upper.iter().copied().fold(f64::INFINITY, f64::min);
    a + frac * (b - a)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]

    use super::*;

    #[test]
    fn quantiles_interpolate() {
        let mut v = vec![4.0, 1.0, 3.0, 2.0];
        assert!((quantile(&mut v, 0.5) - 2.5).abs() < 1e-12);
        assert!((quantile(&mut v, 0.0) - 1.0).abs() < 1e-12);
        assert!((quantile(&mut v, 1.0) - 4.0).abs() < 1e-12);
        // pos = 0.02 * 3 = 0.06: 1 + 0.06 * (2 - 1).
        assert!((quantile(&mut v, 0.02) - 1.06).abs() < 1e-12);
        assert!(quantile(&mut [], 0.5).is_nan());
        assert!((quantile(&mut [7.0], 0.98) - 7.0).abs() < 1e-12);
    }

    #[test]
    fn geometry_is_robust_to_a_few_outliers() {
        // 100 points on a 1 m x 0.5 m x 0.2 m grid around (2, 3, 0.5), plus one far away.
        let mut pts = Vec::new();
        for i in 0..10 {
            for j in 0..10 {
                let (x, y) = (f64::from(i) / 9.0 - 0.5, f64::from(j) / 9.0 - 0.5);
                let z = if (i + j) % 2 == 0 { -0.1 } else { 0.1 };
                pts.push(Point3::new(2.0 + x, 3.0 + 0.5 * y, 0.5 + z));
            }
        }
        pts.push(Point3::new(50.0, -40.0, 9.0));
        pts.push(Point3::new(f64::NAN, 0.0, 0.0));
        let g = instance_geometry(&pts).unwrap();
        assert_eq!(g.points, 101);
        assert!((g.center.x - 2.0).abs() < 0.06 && (g.center.y - 3.0).abs() < 0.03);
        assert!((0.4..=0.6).contains(&g.center.z), "{g:?}");
        assert!(g.max.x < 2.6 && g.min.x > 1.4, "{g:?}");
        assert!((g.size().y - 0.5).abs() < 0.05, "{g:?}");
        assert!(
            (g.box_center() - Point3::new(2.0, 3.0, 0.5)).norm() < 0.01,
            "{g:?}"
        );
        assert!(instance_geometry(&[]).is_none());
        assert!(instance_geometry(&[Point3::new(f64::INFINITY, 0.0, 0.0)]).is_none());
        let one = instance_geometry(&[Point3::new(1.0, 2.0, 3.0)]).unwrap();
        assert_eq!(one.min, one.center);
        assert_eq!(one.max, one.center);
    }
}
