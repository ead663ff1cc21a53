//! # limp-tpsm: environment maps and Task Progression Semantic Maps
//!
//! 1. [`voxel`]: the 3-D voxel occupancy map of a scene (boxes and point clouds voxelised at
//!    the scene's resolution), with the cell ↔ metre convention.
//! 2. [`nav`]: the 2-D navigation view for the robot's height band, with a clearance map
//!    for inflating obstacles by the robot's radius.
//! 3. [`edt`]: the exact Euclidean distance transform (Felzenszwalb–Huttenlocher) behind it.
//! 4. [`tpsm`]: Task Progression Semantic Maps (seed Alg. 2): per-cell letters of `near`
//!    atoms and their progress / stay / violate value for one automaton transition.
//!
//! ```
//! use limp_tpsm::{VoxelMap, nalgebra::{Point2, Point3}};
//! let mut map = VoxelMap::new(Point3::origin(), Point3::new(4.0, 3.0, 2.0), 0.05)?;
//! map.fill_box(&Point3::new(2.0, 0.0, 0.0), &Point3::new(2.1, 3.0, 2.0)); // a wall
//! let nav = map.nav_grid(0.0, 0.9)?;
//! assert!(nav.is_free(Point2::new(1.0, 1.5), 0.35));
//! assert!(!nav.is_free(Point2::new(1.8, 1.5), 0.35));
//! # Ok::<(), limp_tpsm::Error>(())
//! ```
#![warn(missing_docs)]
#![warn(clippy::disallowed_methods, reason = "core crates are pure")]

pub mod edt;
pub mod error;
pub mod nav;
pub mod tpsm;
pub mod voxel;

pub use error::{Error, Result};
pub use nalgebra;
pub use nav::NavGrid;
pub use tpsm::{CellValue, LetterGrid, NearDisc, Tpsm};
pub use voxel::{PointImport, VoxelMap};
