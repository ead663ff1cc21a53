//! The simulator's settings ([`SimConfig`]): control period, speed and acceleration
//! limits, tolerances, reach, sensing range, the collision margin and the seed.

use crate::error::{Error, Result};

/// Settings of a [`crate::Sim`]. Every length is in metres, every time in seconds.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Control (and physics) period, s (0.05).
    pub dt: f64,
    /// Largest base speed, m/s (1.0).
    pub max_speed: f64,
    /// Largest base acceleration (the norm of the velocity change per second, centripetal
    /// part included), m/s² (0.5).
    pub max_accel: f64,
    /// Largest turn rate of the heading, rad/s (1.5). The base is holonomic: the heading
    /// turns towards the direction of motion and does not limit the translation.
    pub max_yaw_rate: f64,
    /// The path's end counts as reached within this distance, m (0.05).
    pub arrive_tolerance: f64,
    /// Pure-pursuit lookahead along the path, m (0.3).
    pub lookahead: f64,
    /// Allowed cut at a path corner: the corner speed is chosen so that turning at the
    /// acceleration limit deviates about this much, m (0.05).
    pub corner_deviation: f64,
    /// Pick and release reach: planar distance base → object centre (pick) or base →
    /// the place's footprint (release), m (1.0, the planner's default θ).
    pub reach: f64,
    /// Objects and added obstacles within this planar distance are observed, m (4.0).
    pub sensing_range: f64,
    /// The footprint used for the blocked check is the robot's disc shrunk by this much,
    /// m (0.05): the planner's grid discretisation lets planned paths graze obstacles by
    /// up to about a cell.
    pub collision_margin: f64,
    /// Physics steps run after a release for the object to settle (20).
    pub settle_steps: u32,
    /// Seed of the localisation noise (0).
    pub seed: u64,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt: 0.05,
            max_speed: 1.0,
            max_accel: 0.5,
            max_yaw_rate: 1.5,
            arrive_tolerance: 0.05,
            lookahead: 0.3,
            corner_deviation: 0.05,
            reach: 1.0,
            sensing_range: 4.0,
            collision_margin: 0.05,
            settle_steps: 20,
            seed: 0,
        }
    }
}

impl SimConfig {
    /// Checks every value is finite and in range.
    ///
    /// # Errors
    /// [`Error::Config`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("dt", self.dt),
            ("max_speed", self.max_speed),
            ("max_accel", self.max_accel),
            ("max_yaw_rate", self.max_yaw_rate),
            ("arrive_tolerance", self.arrive_tolerance),
            ("lookahead", self.lookahead),
            ("corner_deviation", self.corner_deviation),
            ("reach", self.reach),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::Config {
                    field,
                    message: format!("must be a positive number, got {v}"),
                });
            }
        }
        for (field, v) in [
            ("sensing_range", self.sensing_range),
            ("collision_margin", self.collision_margin),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::Config {
                    field,
                    message: format!("must be a non-negative number, got {v}"),
                });
            }
        }
        if self.dt > 1.0 {
            return Err(Error::Config {
                field: "dt",
                message: format!("at most 1 s, got {}", self.dt),
            });
        }
        Ok(())
    }
}
