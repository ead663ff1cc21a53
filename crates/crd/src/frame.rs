//! The frame comparators are evaluated in: the viewer frame (the robot's start pose,
//! REP-103: x forward, y left, z up) by default, or the map frame.

use nalgebra::{Isometry3, Point3};

/// Where comparator directions are read (`docs/grounding.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Frame {
    /// The viewer frame: the pose of the viewer (the robot's start pose) in the map frame.
    /// "In front of" is smaller x, "left of" larger y, "above" larger z in this frame.
    Viewer(Isometry3<f64>),
    /// The map frame itself (`--frame map`).
    Map,
}

impl Frame {
    /// The map-frame point `p` expressed in this frame.
    pub fn from_map(&self, p: &Point3<f64>) -> Point3<f64> {
        match self {
            Frame::Viewer(pose) => pose.inverse_transform_point(p),
            Frame::Map => *p,
        }
    }
}

impl Default for Frame {
    /// The viewer frame at the map origin (which equals the map frame).
    fn default() -> Self {
        Frame::Viewer(Isometry3::identity())
    }
}
