//! The environment cloud: every frame's depth, back-projected and voxel-downsampled into
//! one map-frame point cloud (one centroid per voxel), which is what a point-cloud
//! scene is built from.

use nalgebra::{Isometry3, Point3};

use crate::backproject::{DepthView, Intrinsics, back_project};
use crate::error::{PerceptionError, Result};
use crate::voxel::VoxelGrid;

/// A voxel-downsampled map-frame point cloud, built frame by frame.
#[derive(Debug, Clone)]
pub struct EnvironmentMap {
    voxel: f64,
    grid: VoxelGrid,
}

impl EnvironmentMap {
    /// An empty map with voxels of edge `voxel` metres.
    ///
    /// # Errors
    /// [`PerceptionError::InvalidParameter`] unless `voxel` is finite and positive.
    pub fn new(voxel: f64) -> Result<Self> {
        if !(voxel.is_finite() && voxel > 0.0) {
            return Err(PerceptionError::InvalidParameter {
                name: "environment voxel",
                expected: "finite and positive",
                value: voxel,
            });
        }
        Ok(Self {
            voxel,
            grid: VoxelGrid::new(voxel),
        })
    }

    /// The voxel edge, metres.
    #[must_use]
    pub fn voxel(&self) -> f64 {
        self.voxel
    }

    /// Adds map-frame points; non-finite ones are skipped.
    pub fn add(&mut self, points: &[Point3<f64>]) {
        self.grid.extend(points);
    }

    /// Adds every `stride`-th row and column pixel of a depth frame with a reading.
    ///
    /// # Errors
    /// As [`back_project`]; nothing is added on error.
    pub fn add_frame(
        &mut self,
        depth: &DepthView,
        k: &Intrinsics,
        t_map_camera: &Isometry3<f64>,
        stride: usize,
    ) -> Result<()> {
        let points = back_project(depth, k, t_map_camera, None, stride)?;
        self.grid.extend(&points);
        Ok(())
    }

    /// One centroid per voxel, ordered by voxel (x index, then y, then z).
    #[must_use]
    pub fn points(&self) -> Vec<[f64; 3]> {
        self.grid
            .centroids()
            .into_iter()
            .map(|p| [p.x, p.y, p.z])
            .collect()
    }

    /// The number of occupied voxels.
    #[must_use]
    pub fn len(&self) -> usize {
        self.grid.len()
    }

    /// Whether no point was added.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.grid.is_empty()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]

    use super::*;

    #[test]
    fn downsamples_and_orders() {
        let mut m = EnvironmentMap::new(0.5).unwrap();
        assert!(m.is_empty());
        m.add(&[
            Point3::new(1.1, 0.0, 0.0),
            Point3::new(1.3, 0.2, 0.4),
            Point3::new(-0.2, 0.0, 0.0),
            Point3::new(0.0, f64::NAN, 0.0),
        ]);
        assert_eq!(m.len(), 2);
        let p = m.points();
        let want = [[-0.2, 0.0, 0.0], [1.2, 0.1, 0.2]];
        assert_eq!(p.len(), 2);
        for (p, w) in p.iter().zip(want) {
            assert!((0..3).all(|a| (p[a] - w[a]).abs() < 1e-12), "{p:?}");
        }
        // A 2x2 frame at 1 m, camera at (0.25, 0.25, 0) looking along map z.
        let d = [1.0_f32; 4];
        let depth = DepthView::new(2, 2, &d).unwrap();
        let k = Intrinsics::new(100.0, 100.0, 0.5, 0.5).unwrap();
        let pose = Isometry3::translation(0.25, 0.25, 0.0);
        m.add_frame(&depth, &k, &pose, 1).unwrap();
        // All four at z = 1 within 5 mm of the optical axis: one new voxel.
        assert_eq!(m.len(), 3);
        assert!(m.add_frame(&depth, &k, &pose, 0).is_err());
        assert_eq!(m.len(), 3);
        assert!(EnvironmentMap::new(-1.0).is_err());
        assert!(EnvironmentMap::new(f64::INFINITY).is_err());
    }
}
