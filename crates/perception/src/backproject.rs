//! From depth pixels to map-frame points: the pinhole [`Intrinsics`], a borrowed
//! [`DepthView`], [`back_project`] for a whole image or a mask, and [`mask_points`], which
//! also drops mask pixels whose depth is far from the mask's median (the wall behind an
//! object that a box or mask bleeds onto).
//!
//! Conventions: depth is metres along the optical axis, row-major, `NaN` or `0` for "no
//! reading" (negative or infinite depth is an error). Pixel `(u, v)` is column `u`, row
//! `v`, with its centre at `(u, v)` (OpenCV). A pixel with depth `d` is the camera point
//! `((u - cx) d / fx, (v - cy) d / fy, d)` in the optical frame (z forward, x right,
//! y down), which `t_map_camera` takes to the map frame.

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

use crate::error::{PerceptionError, Result};

/// Pinhole intrinsics in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Focal length along columns.
    pub fx: f64,
    /// Focal length along rows.
    pub fy: f64,
    /// Principal point column.
    pub cx: f64,
    /// Principal point row.
    pub cy: f64,
}

impl Intrinsics {
    /// Intrinsics with `fx, fy` finite and positive and `cx, cy` finite.
    ///
    /// # Errors
    /// [`PerceptionError::InvalidParameter`] naming the first bad field.
    pub fn new(fx: f64, fy: f64, cx: f64, cy: f64) -> Result<Self> {
        let k = Self { fx, fy, cx, cy };
        k.validate()?;
        Ok(k)
    }

    /// Checks the fields (they are public, so a literal may skip [`Intrinsics::new`]);
    /// every function taking intrinsics calls it.
    ///
    /// # Errors
    /// [`PerceptionError::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [("intrinsics fx", self.fx), ("intrinsics fy", self.fy)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(PerceptionError::InvalidParameter {
                    name,
                    expected: "finite and positive",
                    value,
                });
            }
        }
        for (name, value) in [("intrinsics cx", self.cx), ("intrinsics cy", self.cy)] {
            if !value.is_finite() {
                return Err(PerceptionError::InvalidParameter {
                    name,
                    expected: "finite",
                    value,
                });
            }
        }
        Ok(())
    }

    /// The pixel coordinates `(u, v)` of a camera-frame point in front of the camera
    /// (`z > 0`); `None` behind it or on its plane.
    #[must_use]
    pub fn project(&self, p_camera: &Point3<f64>) -> Option<(f64, f64)> {
        (p_camera.z > 0.0).then(|| {
            (
                self.fx * p_camera.x / p_camera.z + self.cx,
                self.fy * p_camera.y / p_camera.z + self.cy,
            )
        })
    }
}

/// A borrowed row-major depth image in metres.
#[derive(Debug, Clone, Copy)]
pub struct DepthView<'a> {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width * height` depths, row by row; `NaN` or `0` for no reading.
    pub metres: &'a [f32],
}

impl<'a> DepthView<'a> {
    /// A view after checking the length and every value.
    ///
    /// # Errors
    /// [`PerceptionError::DepthSize`] when `metres.len() != width * height`,
    /// [`PerceptionError::InvalidDepth`] for the first negative or infinite value.
    pub fn new(width: usize, height: usize, metres: &'a [f32]) -> Result<Self> {
        let view = Self {
            width,
            height,
            metres,
        };
        view.pixels()?;
        if let Some(i) = metres.iter().position(|&d| reading(d).is_err()) {
            return Err(view.invalid_depth(i));
        }
        Ok(view)
    }

    /// `width * height` after checking it matches the buffer.
    fn pixels(&self) -> Result<usize> {
        let expected = self.width.saturating_mul(self.height);
        if self.width.checked_mul(self.height) == Some(self.metres.len()) {
            Ok(expected)
        } else {
            Err(PerceptionError::DepthSize {
                len: self.metres.len(),
                width: self.width,
                height: self.height,
                expected,
            })
        }
    }

    fn invalid_depth(&self, i: usize) -> PerceptionError {
        PerceptionError::InvalidDepth {
            u: i % self.width.max(1),
            v: i / self.width.max(1),
            value: self.metres.get(i).copied().unwrap_or(f32::NAN),
        }
    }

    /// Checks a mask against the image size.
    fn check_mask(&self, mask: &[bool]) -> Result<()> {
        let expected = self.pixels()?;
        if mask.len() == expected {
            Ok(())
        } else {
            Err(PerceptionError::MaskSize {
                len: mask.len(),
                expected,
                width: self.width,
                height: self.height,
            })
        }
    }
}

/// A depth value read as metres: `Ok(None)` for no reading (`NaN`, `0`), an error for a
/// negative or infinite value.
#[inline]
fn reading(d: f32) -> Result<Option<f64>, ()> {
    if d > 0.0 {
        if d.is_finite() {
            Ok(Some(f64::from(d)))
        } else {
            Err(())
        }
    } else if d < 0.0 {
        Err(())
    } else {
        Ok(None)
    }
}

/// Checks a pose is finite.
pub(crate) fn check_pose(pose: &Isometry3<f64>) -> Result<()> {
    let finite = pose.translation.vector.iter().all(|x| x.is_finite())
        && pose.rotation.coords.iter().all(|x| x.is_finite());
    if finite {
        Ok(())
    } else {
        Err(PerceptionError::InvalidPose {
            pose: format!("{pose}"),
        })
    }
}

/// Pixel + depth → map point, with the rotation expanded to a matrix once.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Projector {
    k: Intrinsics,
    rotation: Matrix3<f64>,
    translation: Vector3<f64>,
}

impl Projector {
    pub(crate) fn new(k: &Intrinsics, pose: &Isometry3<f64>) -> Result<Self> {
        k.validate()?;
        check_pose(pose)?;
        Ok(Self {
            k: *k,
            rotation: *pose.rotation.to_rotation_matrix().matrix(),
            translation: pose.translation.vector,
        })
    }

    /// The map-frame direction of the ray through pixel `(u, v)`, scaled so that its
    /// optical-frame z is 1 (a point at depth `d` is `origin + d * ray`).
    #[inline]
    pub(crate) fn ray(&self, u: f64, v: f64) -> Vector3<f64> {
        self.rotation
            * Vector3::new(
                (u - self.k.cx) / self.k.fx,
                (v - self.k.cy) / self.k.fy,
                1.0,
            )
    }

    /// The camera centre in the map frame.
    pub(crate) fn origin(&self) -> Vector3<f64> {
        self.translation
    }

    #[inline]
    fn point(&self, u: usize, v: usize, d: f64) -> Point3<f64> {
        #[allow(
            clippy::cast_precision_loss,
            reason = "pixel indices are far below 2^52"
        )]
        let (u, v) = (u as f64, v as f64);
        Point3::from(self.translation + self.ray(u, v) * d)
    }
}

/// Visits every `stride`-th row and column pixel (in the mask, when given) with a
/// reading, as `(pixel index, u, v, depth)`.
fn visit(
    depth: &DepthView,
    mask: Option<&[bool]>,
    stride: usize,
    mut f: impl FnMut(usize, usize, f64),
) -> Result<()> {
    depth.pixels()?;
    if let Some(m) = mask {
        depth.check_mask(m)?;
    }
    if stride == 0 {
        return Err(PerceptionError::InvalidParameter {
            name: "stride",
            expected: "at least 1",
            value: 0.0,
        });
    }
    let w = depth.width;
    let mut read = |i: usize, u: usize, v: usize| match reading(depth.metres[i]) {
        Ok(Some(d)) => {
            f(u, v, d);
            Ok(())
        }
        Ok(None) => Ok(()),
        Err(()) => Err(depth.invalid_depth(i)),
    };
    for v in (0..depth.height).step_by(stride) {
        let row = v * w;
        let Some(m) = mask else {
            for u in (0..w).step_by(stride) {
                read(row + u, u, v)?;
            }
            continue;
        };
        // Masks are sparse: skip blocks of pixels with no mask bit (an or-reduction the
        // compiler vectorises) before looking at pixels one by one.
        let m = &m[row..row + w];
        let mut start = 0;
        while start < w {
            let end = (start + MASK_BLOCK).min(w);
            if m[start..end].iter().fold(false, |any, &b| any | b) {
                for u in (start.div_ceil(stride) * stride..end).step_by(stride) {
                    if m[u] {
                        read(row + u, u, v)?;
                    }
                }
            }
            start = end;
        }
    }
    Ok(())
}

/// Pixels per block of the mask scan.
const MASK_BLOCK: usize = 64;

/// The map-frame points of every `stride`-th row and column pixel that is in `mask`
/// (all pixels when `None`) and has a reading, in row-major order.
///
/// # Errors
/// [`PerceptionError::DepthSize`] or [`PerceptionError::MaskSize`] for mismatched
/// sizes, [`PerceptionError::InvalidParameter`] for `stride == 0` or bad intrinsics,
/// [`PerceptionError::InvalidPose`] for a non-finite pose,
/// [`PerceptionError::InvalidDepth`] for a negative or infinite depth at a pixel read.
pub fn back_project(
    depth: &DepthView,
    k: &Intrinsics,
    t_map_camera: &Isometry3<f64>,
    mask: Option<&[bool]>,
    stride: usize,
) -> Result<Vec<Point3<f64>>> {
    let projector = Projector::new(k, t_map_camera)?;
    let mut points = Vec::new();
    visit(depth, mask, stride, |u, v, d| {
        points.push(projector.point(u, v, d));
    })?;
    Ok(points)
}

/// The smallest depth gap that separates an object from what lies behind or before it
/// in its mask, metres.
pub const MIN_DEPTH_GAP: f64 = 0.1;

/// The depth gap as a share of the mask's median depth, for far objects whose depth
/// noise and pixel footprint grow with distance.
pub const RELATIVE_DEPTH_GAP: f64 = 0.05;

/// The share of a mask's pixels that must lie within the depth gap ahead for the kept
/// run to go on: fewer are flying pixels (mixed depths along a depth edge), not surface.
pub const SPARSE_SHARE: f64 = 0.01;

/// [`mask_points_strided`] with stride 1.
///
/// # Errors
/// As [`back_project`].
pub fn mask_points(
    depth: &DepthView,
    k: &Intrinsics,
    t_map_camera: &Isometry3<f64>,
    mask: &[bool],
) -> Result<Vec<Point3<f64>>> {
    mask_points_strided(depth, k, t_map_camera, mask, 1)
}

/// The points of a detection's mask, without the pixels that belong to something
/// farther or nearer than the object.
///
/// The rule: over the mask's pixels with a reading (every `stride`-th row and column),
/// sort the depths and keep the run around the median depth `m` that grows outward only
/// while the next `SPARSE_SHARE` of the pixels (1 %, at least one) lie within
/// `max(MIN_DEPTH_GAP, RELATIVE_DEPTH_GAP * m)` (10 cm, or 5 % of the distance). An
/// empty depth interval of that width stops it, and so does a sparse one: the flying
/// pixels a sensor strews along a depth edge, between an object and the wall, do not
/// bridge them (the run may stop up to 1 % of the pixels short of the object's far or
/// near end). An object's own surfaces are continuous and dense in depth,
/// however deep it is (a desk top seen from its front edge keeps its far side), while a
/// mask that bleeds onto the wall behind the object, or onto a chair in front of it,
/// meets a depth discontinuity there and loses those pixels, as long as the object
/// holds the median (most of the mask). Empty masks give no points.
///
/// # Errors
/// As [`back_project`].
pub fn mask_points_strided(
    depth: &DepthView,
    k: &Intrinsics,
    t_map_camera: &Isometry3<f64>,
    mask: &[bool],
    stride: usize,
) -> Result<Vec<Point3<f64>>> {
    let projector = Projector::new(k, t_map_camera)?;
    let mut pixels = Vec::new();
    visit(depth, Some(mask), stride, |u, v, d| pixels.push((u, v, d)))?;
    if pixels.is_empty() {
        return Ok(Vec::new());
    }
    let mut depths: Vec<f64> = pixels.iter().map(|p| p.2).collect();
    depths.sort_unstable_by(f64::total_cmp);
    let mid = depths.len() / 2;
    let gap = MIN_DEPTH_GAP.max(RELATIVE_DEPTH_GAP * depths[mid]);
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss,
        reason = "a pixel count"
    )]
    let dense = ((SPARSE_SHARE * depths.len() as f64).ceil() as usize).max(1);
    // Step outward while the next `dense` depths lie within `gap`: a continuous surface
    // is dense in depth, the flying pixels strewn along a depth edge are not.
    let mut lo = mid;
    while lo > 0 && depths[lo] - depths[lo.saturating_sub(dense)] <= gap {
        lo -= 1;
    }
    let mut hi = mid;
    let last = depths.len() - 1;
    while hi < last && depths[(hi + dense).min(last)] - depths[hi] <= gap {
        hi += 1;
    }
    let (near, far) = (depths[lo], depths[hi]);
    Ok(pixels
        .iter()
        .filter(|p| p.2 >= near && p.2 <= far)
        .map(|&(u, v, d)| projector.point(u, v, d))
        .collect())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]

    use nalgebra::{Translation3, UnitQuaternion};

    use super::*;

    fn k() -> Intrinsics {
        Intrinsics::new(500.0, 400.0, 2.0, 1.0).unwrap()
    }

    #[test]
    fn one_pixel_with_a_known_pose() {
        // 5x3 image; pixel (u=4, v=0) at 2 m. Camera point: x = (4-2)*2/500 = 0.008,
        // y = (0-1)*2/400 = -0.005, z = 2.
        let mut d = vec![0.0_f32; 15];
        d[4] = 2.0;
        let depth = DepthView::new(5, 3, &d).unwrap();
        // The camera looks along map +x from (1, 2, 3): optical z = map x, optical
        // x = map -y, optical y = map -z.
        let r = Matrix3::new(0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0);
        let rot = UnitQuaternion::from_matrix(&r);
        let pose = Isometry3::from_parts(Translation3::new(1.0, 2.0, 3.0), rot);
        let pts = back_project(&depth, &k(), &pose, None, 1).unwrap();
        assert_eq!(pts.len(), 1);
        let want = Point3::new(1.0 + 2.0, 2.0 - 0.008, 3.0 + 0.005);
        assert!((pts[0] - want).norm() < 1e-12, "{}", pts[0]);
    }

    #[test]
    fn stride_and_mask_select_pixels() {
        let d = vec![1.0_f32; 5 * 3];
        let depth = DepthView::new(5, 3, &d).unwrap();
        let id = Isometry3::identity();
        // Stride 2 reads columns 0, 2, 4 of rows 0 and 2.
        assert_eq!(back_project(&depth, &k(), &id, None, 2).unwrap().len(), 6);
        let mut mask = vec![false; 15];
        mask[7] = true; // (u=2, v=1): on the principal point
        mask[8] = true;
        let pts = back_project(&depth, &k(), &id, Some(&mask), 1).unwrap();
        assert_eq!(pts.len(), 2);
        assert!((pts[0] - Point3::new(0.0, 0.0, 1.0)).norm() < 1e-12);
        // At stride 2 row 1 is skipped, so neither masked pixel is read.
        assert!(
            back_project(&depth, &k(), &id, Some(&mask), 2)
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn no_reading_is_skipped_and_bad_depth_is_named() {
        let d = [f32::NAN, 0.0, -0.0, 1.5];
        let depth = DepthView::new(2, 2, &d).unwrap();
        let id = Isometry3::identity();
        assert_eq!(back_project(&depth, &k(), &id, None, 1).unwrap().len(), 1);
        let bad = [1.0, 1.0, 1.0, -2.0];
        let e = DepthView::new(2, 2, &bad).unwrap_err();
        assert_eq!(
            e.to_string(),
            "depth at pixel (u=1, v=1) is -2; depth must be non-negative metres (NaN or 0 for no reading)"
        );
        // A literal view skips the check; back-projection still reports it.
        let inf = [1.0, f32::INFINITY, 1.0, 1.0];
        let view = DepthView {
            width: 2,
            height: 2,
            metres: &inf,
        };
        assert!(matches!(
            back_project(&view, &k(), &id, None, 1),
            Err(PerceptionError::InvalidDepth { u: 1, v: 0, .. })
        ));
    }

    #[test]
    fn sizes_stride_intrinsics_and_pose_are_checked() {
        let d = vec![1.0_f32; 640 * 480];
        let e = DepthView::new(640, 481, &d).unwrap_err();
        assert_eq!(
            e.to_string(),
            "depth has 307200 values but 640x481 needs 307840"
        );
        assert!(DepthView::new(usize::MAX, 2, &d).is_err());
        let depth = DepthView::new(640, 480, &d).unwrap();
        let id = Isometry3::identity();
        let mask = vec![true; 640 * 480 - 1];
        let e = back_project(&depth, &k(), &id, Some(&mask), 1).unwrap_err();
        assert_eq!(
            e.to_string(),
            "mask has 307199 pixels but depth has 307200 (640x480)"
        );
        assert!(mask_points(&depth, &k(), &id, &mask).is_err());
        let e = back_project(&depth, &k(), &id, None, 0).unwrap_err();
        assert_eq!(e.to_string(), "stride must be at least 1, got 0");
        let e = Intrinsics::new(500.0, -1.0, 2.0, 1.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "intrinsics fy must be finite and positive, got -1"
        );
        assert!(Intrinsics::new(f64::NAN, 1.0, 0.0, 0.0).is_err());
        assert!(Intrinsics::new(1.0, 1.0, f64::INFINITY, 0.0).is_err());
        let literal = Intrinsics { fx: 0.0, ..k() };
        assert!(back_project(&depth, &literal, &id, None, 1).is_err());
        let nan_pose = Isometry3::translation(f64::NAN, 0.0, 0.0);
        assert!(matches!(
            back_project(&depth, &k(), &nan_pose, None, 1),
            Err(PerceptionError::InvalidPose { .. })
        ));
        // A literal view whose buffer is short.
        let short = DepthView {
            width: 3,
            height: 3,
            metres: &d[..8],
        };
        assert!(matches!(
            back_project(&short, &k(), &id, None, 1),
            Err(PerceptionError::DepthSize { .. })
        ));
    }

    #[test]
    fn empty_images_and_masks_give_no_points() {
        let depth = DepthView::new(0, 7, &[]).unwrap();
        let id = Isometry3::identity();
        assert!(back_project(&depth, &k(), &id, None, 3).unwrap().is_empty());
        assert!(mask_points(&depth, &k(), &id, &[]).unwrap().is_empty());
        let d = [1.0_f32; 4];
        let depth = DepthView::new(2, 2, &d).unwrap();
        assert!(
            mask_points(&depth, &k(), &id, &[false; 4])
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn mask_points_drop_the_far_wall() {
        // 10 pixels: 7 on an object at 1.00..1.06 m, 3 on a wall at 3 m.
        let d = [1.0, 1.01, 1.02, 1.03, 1.04, 1.05, 1.06, 3.0, 3.0, 3.0_f32];
        let depth = DepthView::new(10, 1, &d).unwrap();
        let id = Isometry3::identity();
        let pts = mask_points(&depth, &k(), &id, &[true; 10]).unwrap();
        assert_eq!(pts.len(), 7);
        assert!(pts.iter().all(|p| p.z < 1.1));
        // A desk seen from its front: 20 pixels on the front panel at 1.0 m, its top
        // receding from 1.02 to 1.70 m in 2 cm steps (35 pixels), the wall at 2.5 m
        // (5 pixels) and a chair leg in front at 0.6 m (3). The top is continuous in
        // depth and stays, however deep; the wall and the leg are cut at their gaps.
        let mut d: Vec<f32> = vec![1.0; 20];
        d.extend((1..=35).map(|i| 1.0 + 0.02 * i as f32));
        d.extend([2.5_f32; 5]);
        d.extend([0.6_f32; 3]);
        let n = d.len();
        let depth = DepthView::new(n, 1, &d).unwrap();
        let pts = mask_points(&depth, &k(), &id, &vec![true; n]).unwrap();
        assert_eq!(pts.len(), 55);
        assert!(pts.iter().all(|p| p.z > 0.99 && p.z < 1.71));
    }

    #[test]
    fn flying_pixels_do_not_bridge_an_object_to_the_wall() {
        // 2,000 pixels on an object at 1.00..1.05 m, 40 flying pixels every 5 cm from
        // 1.10 to 3.05 m (each within the 10 cm gap of the next), 500 on the wall at
        // 3.1 m. A run of 26 pixels (1 %) spans 1.3 m of flying pixels: they are cut,
        // with the object's farthest 1 % (the run looks past them).
        let mut d: Vec<f32> = (0..2000)
            .map(|i| 1.0 + 0.05 * (i as f32) / 2000.0)
            .collect();
        d.extend((0..40).map(|i| 1.1 + 0.05 * i as f32));
        d.extend([3.1_f32; 500]);
        let n = d.len();
        let depth = DepthView::new(n, 1, &d).unwrap();
        let id = Isometry3::identity();
        let pts = mask_points(&depth, &k(), &id, &vec![true; n]).unwrap();
        assert!((1974..=2000).contains(&pts.len()), "{}", pts.len());
        assert!(pts.iter().all(|p| p.z < 1.06));
    }
}
