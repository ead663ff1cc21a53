//! # limp-perception: RGB-D detections to 3-D object instances
//!
//! The pure core of perception (no I/O): a detector and segmenter elsewhere give masks
//! with labels and scores; this crate lifts them into the map frame and fuses the views
//! of one object into one instance.
//!
//! - [`backproject`]: [`Intrinsics`], [`DepthView`], [`back_project`] (pixels → map
//!   points) and [`mask_points`] (a mask's points without the wall behind it).
//! - [`geometry`]: [`instance_geometry`], a robust centre (per-axis median) and extent
//!   (2nd–98th percentile) of a point set.
//! - [`fusion`]: [`Fusion`] merges [`View`]s into [`Instance`]s by label similarity and
//!   voxel overlap, containment or centroid distance; [`label_similarity`] is in
//!   [`label`].
//! - [`environment`]: [`EnvironmentMap`], the voxel-downsampled cloud of all frames.
//! - [`mod@render`]: a box renderer ([`render()`], [`look_at`]) giving RGB, depth and
//!   instance masks, for tests and benchmarks.
//! - [`error`]: the crate's [`PerceptionError`].
//!
//! Conventions: depth in metres (`f32`, row-major, `NaN` or `0` for no reading), pixel
//! `(u, v)` = column `u`, row `v` with its centre at `(u, v)`, and `t_map_camera` from
//! the camera's optical frame (z forward, x right, y down) to the map frame (z up).
//!
//! ```
//! use limp_perception::{
//!     Fusion, FusionConfig, Intrinsics, RenderBox, View, look_at, mask_points, render,
//! };
//! use nalgebra::Point3;
//!
//! // A 0.4 m cube on the floor, seen from two sides.
//! let cube = RenderBox { min: [1.8, -0.2, 0.0], max: [2.2, 0.2, 0.4], instance: Some(0), rgb: [200, 40, 40] };
//! let k = Intrinsics::new(80.0, 80.0, 39.5, 29.5)?;
//! let mut fusion = Fusion::new(FusionConfig::default())?;
//! for (frame, eye) in [("a", Point3::new(0.5, 0.0, 1.2)), ("b", Point3::new(2.0, 1.3, 1.2))] {
//!     let pose = look_at(eye, Point3::new(2.0, 0.0, 0.2));
//!     let image = render(&[cube], &k, 80, 60, &pose, 10.0)?;
//!     let points = mask_points(&image.depth_view(), &k, &pose, &image.mask(0))?;
//!     fusion.add(View { frame: frame.into(), label: "box".into(), score: 0.9, points });
//! }
//! let instances = fusion.finish();
//! assert_eq!(instances.len(), 1);
//! assert_eq!(instances[0].frames(), 2);
//! // Two partial views: the median centre lies inside the cube, nearer the seen faces.
//! let c = instances[0].geometry().center;
//! assert!((1.8..2.2).contains(&c.x) && (-0.2..0.2).contains(&c.y) && (0.0..0.4).contains(&c.z));
//! # Ok::<(), limp_perception::PerceptionError>(())
//! ```
#![warn(missing_docs)]
#![warn(clippy::disallowed_methods, reason = "core crates are pure")]

pub mod backproject;
pub mod environment;
pub mod error;
pub mod fusion;
pub mod geometry;
pub mod label;
pub mod render;
mod voxel;

pub use backproject::{
    DepthView, Intrinsics, MIN_DEPTH_GAP, RELATIVE_DEPTH_GAP, SPARSE_SHARE, back_project,
    mask_points, mask_points_strided,
};
pub use environment::EnvironmentMap;
pub use error::{PerceptionError, Result};
pub use fusion::{Evidence, Fusion, FusionConfig, Instance, View};
pub use geometry::{
    EXTENT_LOWER_QUANTILE, EXTENT_UPPER_QUANTILE, InstanceGeometry, instance_geometry,
};
pub use label::label_similarity;
pub use nalgebra;
pub use render::{RenderBox, Rendering, look_at, render};
