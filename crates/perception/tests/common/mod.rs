//! Synthetic RGB-D scenes for the integration tests: boxes on a floor rendered from
//! cameras around them, with seeded Gaussian depth noise.
#![allow(dead_code, clippy::unwrap_used)]

use limp_perception::{Intrinsics, RenderBox, Rendering, View, look_at, mask_points, render};
use nalgebra::{Isometry3, Point3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub const WIDTH: usize = 320;
pub const HEIGHT: usize = 240;

/// A 320x240 camera with a 63° horizontal field of view.
pub fn k() -> Intrinsics {
    Intrinsics::new(260.0, 260.0, 159.5, 119.5).unwrap()
}

/// The floor: the slab under z = 0, background.
pub fn floor() -> RenderBox {
    RenderBox {
        min: [-20.0, -20.0, -0.1],
        max: [20.0, 20.0, 0.0],
        instance: None,
        rgb: [120, 120, 120],
    }
}

/// A box on the floor with its footprint centred at `(x, y)`.
pub fn object(id: u32, x: f64, y: f64, size: [f64; 3]) -> RenderBox {
    RenderBox {
        min: [x - size[0] / 2.0, y - size[1] / 2.0, 0.0],
        max: [x + size[0] / 2.0, y + size[1] / 2.0, size[2]],
        instance: Some(id),
        rgb: [200, 60, 40],
    }
}

/// The centre of a box.
pub fn centre(b: &RenderBox) -> Point3<f64> {
    Point3::new(
        (b.min[0] + b.max[0]) / 2.0,
        (b.min[1] + b.max[1]) / 2.0,
        (b.min[2] + b.max[2]) / 2.0,
    )
}

/// A camera at `height` m, `distance` m from `target` (horizontally) at azimuth
/// `degrees`, looking at `target`.
pub fn camera(target: Point3<f64>, degrees: f64, distance: f64, height: f64) -> Isometry3<f64> {
    let a = degrees.to_radians();
    let eye = Point3::new(
        target.x + distance * a.cos(),
        target.y + distance * a.sin(),
        height,
    );
    look_at(eye, target)
}

pub fn shoot(boxes: &[RenderBox], pose: &Isometry3<f64>) -> Rendering {
    render(boxes, &k(), WIDTH, HEIGHT, pose, 20.0).unwrap()
}

/// Adds N(0, sigma²) to every reading (Box–Muller), seeded.
pub fn add_noise(r: &mut Rendering, sigma: f64, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for d in &mut r.depth {
        let (u1, u2): (f64, f64) = (rng.random(), rng.random());
        let n = (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        if *d > 0.0 {
            *d = (f64::from(*d) + sigma * n).max(1e-3) as f32;
        }
    }
}

/// The view of instance `id` in a rendering.
pub fn view(frame: &str, label: &str, r: &Rendering, pose: &Isometry3<f64>, id: u32) -> View {
    View {
        frame: frame.into(),
        label: label.into(),
        score: 0.8,
        points: mask_points(&r.depth_view(), &k(), pose, &r.mask(id)).unwrap(),
    }
}

/// Distance from `p` to the surface of the box.
pub fn surface_distance(b: &RenderBox, p: &Point3<f64>) -> f64 {
    let mut outside = 0.0_f64;
    let mut inside = f64::INFINITY;
    for a in 0..3 {
        let below = b.min[a] - p[a];
        let above = p[a] - b.max[a];
        let out = below.max(above).max(0.0);
        outside += out * out;
        inside = inside.min((p[a] - b.min[a]).min(b.max[a] - p[a]));
    }
    if outside > 0.0 {
        outside.sqrt()
    } else {
        inside
    }
}
