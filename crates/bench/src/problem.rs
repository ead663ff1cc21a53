//! The benchmark problem format `fmt-bench-problem/1` (see `shared/bench/README.md`).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// An axis-aligned box of a problem file, `[min, max]`, with one coordinate per dimension
/// (2 or 3); checked against the problem's `dim` when the problem is read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoxSpec {
    /// Lower corner.
    pub min: Vec<f64>,
    /// Upper corner.
    pub max: Vec<f64>,
}

/// The goal: a ball around `center`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GoalSpec {
    /// Centre.
    pub center: Vec<f64>,
    /// Radius.
    pub radius: f64,
}

/// The validity rule of a problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type")]
pub enum Collision {
    /// 2D: valid iff inside `state_bounds` and the Euclidean distance to every box is
    /// greater than `robot_radius`.
    #[serde(rename = "disc_vs_boxes")]
    DiscVsBoxes,
    /// 3D: voxels whose centre lies in a box are occupied; a state is valid iff inside
    /// `state_bounds` and the squared EDT (voxel units) of its voxel exceeds
    /// `clearance_vox2`.
    #[serde(rename = "voxel_edt")]
    VoxelEdt {
        /// Voxel side.
        resolution: f64,
        /// Corner of voxel (0, 0, 0).
        origin: Vec<f64>,
        /// Voxels per axis.
        dims: Vec<usize>,
        /// Squared clearance in voxel units.
        clearance_vox2: f64,
    },
}

/// The reference (near-optimal) cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// How it was computed.
    #[serde(default)]
    pub method: String,
    /// Near-optimal cost (an upper bound on the optimum).
    pub cost: f64,
    /// Straight-line lower bound.
    #[serde(default)]
    pub lb_straight: Option<f64>,
}

/// One benchmark problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Problem {
    /// Always `fmt-bench-problem/1`.
    pub format: String,
    /// Problem name.
    pub name: String,
    /// Dimension.
    pub dim: usize,
    /// Generator seed.
    #[serde(default)]
    pub seed: u64,
    /// The world box.
    pub world_bounds: BoxSpec,
    /// The world shrunk by the robot radius: where states may be.
    pub state_bounds: BoxSpec,
    /// Robot disc/sphere radius.
    pub robot_radius: f64,
    /// Obstacles.
    pub obstacles: Vec<BoxSpec>,
    /// Start state.
    pub start: Vec<f64>,
    /// Goal ball.
    pub goal: GoalSpec,
    /// Sample counts to run.
    #[serde(default)]
    pub samples: Vec<usize>,
    /// Maximum spacing of checked states along an edge.
    pub edge_check_resolution: f64,
    /// Validity rule.
    pub collision: Collision,
    /// Reference cost.
    #[serde(default)]
    pub reference: Option<Reference>,
}

impl Problem {
    /// Parses and validates a problem.
    ///
    /// # Errors
    /// [`Error::Json`] for malformed JSON, [`Error::Format`] or [`Error::Field`] for a
    /// problem that violates the format.
    pub fn from_json(text: &str) -> Result<Self> {
        let p: Problem = serde_json::from_str(text)?;
        p.validate()?;
        Ok(p)
    }

    /// Checks lengths and values of all fields.
    ///
    /// # Errors
    /// [`Error::Format`] or [`Error::Field`].
    pub fn validate(&self) -> Result<()> {
        if self.format != "fmt-bench-problem/1" {
            return Err(Error::Format(self.format.clone()));
        }
        let d = self.dim;
        let field = |field: &str, reason: String| {
            Err(Error::Field {
                field: field.to_owned(),
                reason,
            })
        };
        if d == 0 || d > 3 {
            return field("dim", format!("must be 1, 2 or 3, got {d}"));
        }
        let len = |name: &str, v: &[f64]| -> Result<()> {
            if v.len() != d {
                return field(name, format!("has {} coordinates, dim is {d}", v.len()));
            }
            if v.iter().any(|x| !x.is_finite()) {
                return field(name, "has a non-finite coordinate".to_owned());
            }
            Ok(())
        };
        let check_box = |name: &str, b: &BoxSpec| -> Result<()> {
            len(&format!("{name}.min"), &b.min)?;
            len(&format!("{name}.max"), &b.max)?;
            if b.min.iter().zip(&b.max).any(|(a, b)| a > b) {
                return field(name, "min exceeds max".to_owned());
            }
            Ok(())
        };
        check_box("world_bounds", &self.world_bounds)?;
        check_box("state_bounds", &self.state_bounds)?;
        if self
            .state_bounds
            .min
            .iter()
            .zip(&self.state_bounds.max)
            .any(|(a, b)| a >= b)
        {
            return field("state_bounds", "is empty".to_owned());
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            check_box(&format!("obstacles[{i}]"), o)?;
        }
        len("start", &self.start)?;
        len("goal.center", &self.goal.center)?;
        if !(self.goal.radius >= 0.0 && self.goal.radius.is_finite()) {
            return field(
                "goal.radius",
                format!("must be finite and >= 0, got {}", self.goal.radius),
            );
        }
        if !(self.robot_radius >= 0.0 && self.robot_radius.is_finite()) {
            return field(
                "robot_radius",
                format!("must be finite and >= 0, got {}", self.robot_radius),
            );
        }
        if !(self.edge_check_resolution > 0.0 && self.edge_check_resolution.is_finite()) {
            return field(
                "edge_check_resolution",
                format!("must be > 0, got {}", self.edge_check_resolution),
            );
        }
        if let Collision::VoxelEdt {
            resolution,
            origin,
            dims,
            clearance_vox2,
        } = &self.collision
        {
            len("collision.origin", origin)?;
            if dims.len() != d || dims.contains(&0) {
                return field(
                    "collision.dims",
                    format!("must be {d} positive counts, got {dims:?}"),
                );
            }
            if dims
                .iter()
                .try_fold(1usize, |a, &b| a.checked_mul(b))
                .is_none_or(|c| c > 1 << 28)
            {
                return field("collision.dims", format!("too many voxels: {dims:?}"));
            }
            if !(*resolution > 0.0 && resolution.is_finite()) {
                return field(
                    "collision.resolution",
                    format!("must be > 0, got {resolution}"),
                );
            }
            if !clearance_vox2.is_finite() {
                return field("collision.clearance_vox2", "must be finite".to_owned());
            }
        }
        Ok(())
    }
}
