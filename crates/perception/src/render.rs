//! A small RGB-D renderer of axis-aligned boxes, for tests and benchmarks of the
//! perception path without a camera: [`render()`] casts one ray per pixel against the
//! boxes with parry3d and writes colour, optical-z depth and instance ids; [`look_at`]
//! places a camera.
//!
//! Each box casts rays only through the pixels inside the rectangle its projected
//! corners span (the whole image for a box that reaches behind the camera, like the
//! floor), and every pixel keeps its nearest hit, so the cost is the boxes' image area
//! rather than pixels times boxes. The ray casts are single precision (parry3d's `f32`
//! build), in a frame centred on the camera so that map coordinates far from the origin
//! lose nothing; the depth of the nearest box is then recomputed in `f64` against that
//! box's faces, so a rendered depth back-projects onto the box surface to `f32`
//! rounding of the depth.

use std::ops::Range;

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use parry3d::bounding_volume::Aabb;
use parry3d::math::Vector;
use parry3d::query::{Ray, RayCast};

use crate::backproject::{DepthView, Intrinsics, Projector};
use crate::error::{PerceptionError, Result};

/// An axis-aligned box to render.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderBox {
    /// Lower corner, map frame, metres.
    pub min: [f64; 3],
    /// Upper corner.
    pub max: [f64; 3],
    /// Its instance id (`Some(i)` is written as `i + 1`), `None` for background
    /// (floor, walls, obstacles).
    pub instance: Option<u32>,
    /// Its colour.
    pub rgb: [u8; 3],
}

/// A rendered RGB-D frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendering {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width * height * 3` bytes, row-major RGB.
    pub rgb: Vec<u8>,
    /// `width * height` depths, metres along the optical z; 0 where no box is hit
    /// within range.
    pub depth: Vec<f32>,
    /// `width * height` ids: 0 for background (no hit, or a box with no instance),
    /// `i + 1` for a box with `instance: Some(i)`.
    pub instance: Vec<u32>,
}

impl Rendering {
    /// The depth image as a [`DepthView`].
    #[must_use]
    pub fn depth_view(&self) -> DepthView<'_> {
        DepthView {
            width: self.width,
            height: self.height,
            metres: &self.depth,
        }
    }

    /// The mask of the pixels showing the boxes with `instance: Some(id)`.
    #[must_use]
    pub fn mask(&self, id: u32) -> Vec<bool> {
        let want = id.checked_add(1);
        self.instance.iter().map(|&i| Some(i) == want).collect()
    }
}

/// How bright a face is: ambient plus diffuse light from a fixed map-frame direction.
const AMBIENT: f64 = 0.45;
const DIFFUSE: f64 = 0.55;
/// The light direction (towards the light), map frame; normalised when used.
const LIGHT: [f64; 3] = [0.3, 0.5, 0.8];

/// Renders the boxes from the camera at `t_map_camera` with intrinsics `k`.
///
/// Each pixel's ray (through the pixel centre) is cast against the boxes up to an
/// optical depth of `max_range` metres; the nearest box wins. A camera inside a box
/// sees its inner faces (a room box renders as walls). Colour is the box colour times
/// `0.45 + 0.55 max(0, n · l)`, `n` the face normal towards the camera and `l` a fixed
/// light direction from above, so faces of different orientation differ.
///
/// # Errors
/// [`PerceptionError::InvalidParameter`] for bad intrinsics or a `max_range` that is
/// not finite and positive, [`PerceptionError::InvalidPose`] for a non-finite pose,
/// [`PerceptionError::ImageTooLarge`], and [`PerceptionError::InvalidBox`] for a box
/// with non-finite or inverted bounds or the instance id `u32::MAX` (which has no
/// `+ 1`).
pub fn render(
    boxes: &[RenderBox],
    k: &Intrinsics,
    width: usize,
    height: usize,
    t_map_camera: &Isometry3<f64>,
    max_range: f64,
) -> Result<Rendering> {
    let projector = Projector::new(k, t_map_camera)?;
    if !(max_range.is_finite() && max_range > 0.0) {
        return Err(PerceptionError::InvalidParameter {
            name: "max_range",
            expected: "finite and positive",
            value: max_range,
        });
    }
    let pixels = width
        .checked_mul(height)
        .filter(|n| n.checked_mul(3).is_some())
        .ok_or(PerceptionError::ImageTooLarge { width, height })?;
    let origin = projector.origin();
    // Boxes relative to the camera centre, in f64 (exact depth) and f32 (the BVH).
    let mut local = Vec::with_capacity(boxes.len());
    let mut aabbs = Vec::with_capacity(boxes.len());
    for (index, b) in boxes.iter().enumerate() {
        check_box(index, b)?;
        let lo = Vector3::from(b.min) - origin;
        let hi = Vector3::from(b.max) - origin;
        local.push((lo, hi));
        aabbs.push(Aabb::new(to_f32(&lo), to_f32(&hi)));
    }
    let mut out = Rendering {
        width,
        height,
        rgb: vec![0; pixels * 3],
        depth: vec![0.0; pixels],
        instance: vec![0; pixels],
    };
    if boxes.is_empty() {
        return Ok(out);
    }
    #[allow(
        clippy::cast_possible_truncation,
        reason = "a range in metres fits f32"
    )]
    let range = max_range as f32;
    // Visibility: every box casts parry3d rays through the pixels its image covers,
    // keeping per pixel the nearest box.
    let mut nearest = vec![(f32::INFINITY, u32::MAX); pixels];
    for (index, (b, aabb)) in boxes.iter().zip(&aabbs).enumerate() {
        let Some((us, vs)) = footprint(b, k, t_map_camera, width, height) else {
            continue;
        };
        #[allow(
            clippy::cast_possible_truncation,
            reason = "checked: no instance id is u32::MAX, and boxes are indexed by u32 below"
        )]
        let index = index as u32;
        for v in vs {
            for u in us.clone() {
                let ray = Ray::new(Vector::ZERO, to_f32(&pixel_ray(&projector, u, v)));
                if let Some(t) = aabb.cast_local_ray(&ray, range, false) {
                    let best = &mut nearest[v * width + u];
                    if t < best.0 {
                        *best = (t, index);
                    }
                }
            }
        }
    }
    // Shading, with the depth of the nearest box recomputed in f64.
    let light = Vector3::from(LIGHT).normalize();
    for (i, &(_, index)) in nearest.iter().enumerate() {
        let (Some(b), Some((lo, hi))) = (boxes.get(index as usize), local.get(index as usize))
        else {
            continue;
        };
        let dir = pixel_ray(&projector, i % width, i / width);
        let Some((t, axis)) = slab(lo, hi, &dir) else {
            continue;
        };
        if t > max_range {
            continue;
        }
        #[allow(clippy::cast_possible_truncation, reason = "depth is stored as f32")]
        let depth = t as f32;
        out.depth[i] = depth;
        out.instance[i] = b.instance.map_or(0, |id| id + 1);
        let mut normal = Vector3::zeros();
        normal[axis] = -dir[axis].signum();
        let shade = AMBIENT + DIFFUSE * normal.dot(&light).max(0.0);
        for (c, &base) in out.rgb[3 * i..3 * i + 3].iter_mut().zip(&b.rgb) {
            #[allow(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "0 <= shade * 255 <= 255"
            )]
            let shaded = (f64::from(base) * shade).round().clamp(0.0, 255.0) as u8;
            *c = shaded;
        }
    }
    Ok(out)
}

#[inline]
fn pixel_ray(projector: &Projector, u: usize, v: usize) -> Vector3<f64> {
    #[allow(
        clippy::cast_precision_loss,
        reason = "pixel indices are far below 2^52"
    )]
    projector.ray(u as f64, v as f64)
}

/// The columns and rows whose pixel centres can see the box: the bounding rectangle of
/// its projected corners, one pixel wider on every side; the whole image when the box
/// reaches behind the camera's plane, and `None` when it is wholly behind or off the
/// image.
fn footprint(
    b: &RenderBox,
    k: &Intrinsics,
    t_map_camera: &Isometry3<f64>,
    width: usize,
    height: usize,
) -> Option<(Range<usize>, Range<usize>)> {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    let mut in_front = 0;
    for c in 0..8 {
        let corner = Point3::new(
            if c & 1 == 0 { b.min[0] } else { b.max[0] },
            if c & 2 == 0 { b.min[1] } else { b.max[1] },
            if c & 4 == 0 { b.min[2] } else { b.max[2] },
        );
        let p = t_map_camera.inverse_transform_point(&corner);
        if let Some((u, v)) = k.project(&p).filter(|_| p.z > 1e-9) {
            in_front += 1;
            lo = [lo[0].min(u), lo[1].min(v)];
            hi = [hi[0].max(u), hi[1].max(v)];
        }
    }
    match in_front {
        0 => None,
        8 => {
            let span = |lo: f64, hi: f64, n: usize| {
                #[allow(
                    clippy::cast_possible_truncation,
                    clippy::cast_sign_loss,
                    clippy::cast_precision_loss,
                    reason = "clamped to 0..=n before the cast"
                )]
                let r = (lo.floor() - 1.0).clamp(0.0, n as f64) as usize
                    ..(hi.ceil() + 2.0).clamp(0.0, n as f64) as usize;
                (!r.is_empty()).then_some(r)
            };
            Some((span(lo[0], hi[0], width)?, span(lo[1], hi[1], height)?))
        }
        _ => Some((0..width, 0..height)),
    }
}

fn check_box(index: usize, b: &RenderBox) -> Result<()> {
    let bad = |reason: String| Err(PerceptionError::InvalidBox { index, reason });
    if !b.min.iter().chain(&b.max).all(|x| x.is_finite()) {
        return bad(format!(
            "bounds must be finite, got min {:?} max {:?}",
            b.min, b.max
        ));
    }
    if (0..3).any(|a| b.min[a] > b.max[a]) {
        return bad(format!(
            "min {:?} is above max {:?} on an axis",
            b.min, b.max
        ));
    }
    if b.instance == Some(u32::MAX) {
        return bad("instance id u32::MAX cannot be written as id + 1".to_owned());
    }
    Ok(())
}

#[allow(
    clippy::cast_possible_truncation,
    reason = "the BVH is single precision"
)]
fn to_f32(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// The ray parameter where the ray from the origin along `dir` first meets the box
/// surface (its exit when the origin is inside), and the axis of that face.
fn slab(lo: &Vector3<f64>, hi: &Vector3<f64>, dir: &Vector3<f64>) -> Option<(f64, usize)> {
    let (mut t_in, mut axis_in) = (f64::NEG_INFINITY, 0);
    let (mut t_out, mut axis_out) = (f64::INFINITY, 0);
    for a in 0..3 {
        if dir[a] == 0.0 {
            if lo[a] > 0.0 || hi[a] < 0.0 {
                return None;
            }
            continue;
        }
        let (t1, t2) = (lo[a] / dir[a], hi[a] / dir[a]);
        let (near, far) = if t1 <= t2 { (t1, t2) } else { (t2, t1) };
        if near > t_in {
            (t_in, axis_in) = (near, a);
        }
        if far < t_out {
            (t_out, axis_out) = (far, a);
        }
    }
    if t_in > t_out || t_out < 0.0 {
        None
    } else if t_in > 0.0 {
        Some((t_in, axis_in))
    } else {
        Some((t_out, axis_out))
    }
}

/// The optical-frame pose of a camera at `eye` looking at `target`, with image up
/// towards map +z (optical z forward, x right, y down). Looking straight up or down,
/// image up is map +x. When `eye == target` or either is not finite the camera looks
/// along map +x from `eye`.
#[must_use]
pub fn look_at(eye: Point3<f64>, target: Point3<f64>) -> Isometry3<f64> {
    let forward = (target - eye)
        .try_normalize(1e-12)
        .filter(|f| f.iter().all(|x| x.is_finite()))
        .unwrap_or_else(Vector3::x);
    let right = forward
        .cross(&Vector3::z())
        .try_normalize(1e-9)
        .unwrap_or_else(|| forward.cross(&Vector3::x()).normalize());
    let down = forward.cross(&right);
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[right, down, forward]));
    Isometry3::from_parts(
        Translation3::from(eye.coords),
        UnitQuaternion::from_rotation_matrix(&rotation),
    )
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]

    use super::*;

    fn k() -> Intrinsics {
        Intrinsics::new(100.0, 100.0, 3.0, 2.0).unwrap()
    }

    #[test]
    fn look_at_along_x_and_down() {
        let pose = look_at(Point3::new(1.0, 2.0, 1.5), Point3::new(5.0, 2.0, 1.5));
        let r = pose.rotation.to_rotation_matrix();
        // Optical z = map x, optical x = map -y, optical y = map -z.
        assert!((r * Vector3::z() - Vector3::x()).norm() < 1e-12);
        assert!((r * Vector3::x() + Vector3::y()).norm() < 1e-12);
        assert!((r * Vector3::y() + Vector3::z()).norm() < 1e-12);
        assert!((pose.translation.vector - Vector3::new(1.0, 2.0, 1.5)).norm() < 1e-12);
        // Straight down: image up (optical -y) is map +x.
        let down = look_at(Point3::new(0.0, 0.0, 3.0), Point3::origin());
        let r = down.rotation.to_rotation_matrix();
        assert!((r * Vector3::z() + Vector3::z()).norm() < 1e-12);
        assert!((r * -Vector3::y() - Vector3::x()).norm() < 1e-12);
        let same = look_at(Point3::origin(), Point3::origin());
        assert!((same.rotation * Vector3::z() - Vector3::x()).norm() < 1e-12);
        let nan = look_at(Point3::origin(), Point3::new(f64::NAN, 0.0, 0.0));
        assert!((nan.rotation * Vector3::z() - Vector3::x()).norm() < 1e-12);
    }

    #[test]
    fn a_box_ahead_renders_with_hand_computed_depth() {
        // 7x5 image, principal point (3, 2); the camera at the origin looks along map
        // +x; a box whose near face is the plane x = 2, spanning y, z in [-1, 1].
        let pose = look_at(Point3::origin(), Point3::new(1.0, 0.0, 0.0));
        let boxes = [
            RenderBox {
                min: [2.0, -1.0, -1.0],
                max: [3.0, 1.0, 1.0],
                instance: Some(4),
                rgb: [200, 100, 0],
            },
            // Behind the camera: never seen.
            RenderBox {
                min: [-3.0, -1.0, -1.0],
                max: [-2.0, 1.0, 1.0],
                instance: None,
                rgb: [9, 9, 9],
            },
        ];
        let r = render(&boxes, &k(), 7, 5, &pose, 10.0).unwrap();
        // Every pixel hits the near face (it spans ±1 m at 2 m, the image ±0.06 m).
        assert!(
            r.depth.iter().all(|&d| (d - 2.0).abs() < 1e-6),
            "{:?}",
            r.depth
        );
        assert!(r.instance.iter().all(|&i| i == 5));
        assert_eq!(r.mask(4).iter().filter(|&&m| m).count(), 35);
        // The face looks along -x: n · l = -0.3 / |l| < 0, so ambient only.
        assert_eq!(&r.rgb[..3], &[90, 45, 0]);
        // Out of range: nothing.
        let r = render(&boxes, &k(), 7, 5, &pose, 1.5).unwrap();
        assert!(r.depth.iter().all(|&d| d == 0.0));
        assert!(r.instance.iter().all(|&i| i == 0));
        assert!(r.rgb.iter().all(|&c| c == 0));
    }

    #[test]
    fn depth_is_optical_z_and_the_nearest_box_wins() {
        let pose = look_at(Point3::origin(), Point3::new(1.0, 0.0, 0.0));
        let wall = RenderBox {
            min: [4.0, -10.0, -10.0],
            max: [4.1, 10.0, 10.0],
            instance: None,
            rgb: [255, 255, 255],
        };
        // A small box in front of the wall, seen at pixel (0, 2): optical x = -0.03 at
        // 1 m, i.e. map y = +0.03.
        let small = RenderBox {
            min: [1.0, 0.025, -0.005],
            max: [1.05, 0.035, 0.005],
            instance: Some(0),
            rgb: [255, 0, 0],
        };
        let r = render(&[wall, small], &k(), 7, 5, &pose, 10.0).unwrap();
        // The wall plane x = 4 is at optical depth 4 everywhere (not the ray length).
        assert!((r.depth[2 * 7 + 6] - 4.0).abs() < 1e-6);
        assert!((r.depth[0] - 4.0).abs() < 1e-6);
        assert!((r.depth[2 * 7] - 1.0).abs() < 1e-6);
        assert_eq!(r.instance[2 * 7], 1);
        assert_eq!(r.mask(0).iter().filter(|&&m| m).count(), 1);
        // A camera inside a room box sees the inner walls.
        let room = RenderBox {
            min: [-2.0, -2.0, -2.0],
            max: [3.0, 2.0, 2.0],
            instance: None,
            rgb: [100, 100, 100],
        };
        let r = render(&[room], &k(), 7, 5, &pose, 10.0).unwrap();
        assert!((r.depth[2 * 7 + 3] - 3.0).abs() < 1e-6);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let pose = Isometry3::identity();
        let ok = RenderBox {
            min: [0.0; 3],
            max: [1.0; 3],
            instance: None,
            rgb: [0; 3],
        };
        let nan = RenderBox {
            min: [f64::NAN, 0.0, 0.0],
            ..ok
        };
        let inverted = RenderBox {
            min: [2.0, 0.0, 0.0],
            ..ok
        };
        let max_id = RenderBox {
            instance: Some(u32::MAX),
            ..ok
        };
        for b in [nan, inverted, max_id] {
            assert!(matches!(
                render(&[ok, b], &k(), 4, 4, &pose, 5.0),
                Err(PerceptionError::InvalidBox { index: 1, .. })
            ));
        }
        assert!(render(&[ok], &k(), 4, 4, &pose, f64::NAN).is_err());
        assert!(render(&[ok], &k(), 4, 4, &pose, 0.0).is_err());
        assert!(matches!(
            render(&[ok], &k(), usize::MAX, 2, &pose, 5.0),
            Err(PerceptionError::ImageTooLarge { .. })
        ));
        let bad_k = Intrinsics { fx: -1.0, ..k() };
        assert!(render(&[ok], &bad_k, 4, 4, &pose, 5.0).is_err());
        let empty = render(&[], &k(), 0, 0, &pose, 5.0).unwrap();
        assert!(empty.depth.is_empty());
    }
}
