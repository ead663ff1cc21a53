//! The path-tracking controller: pure pursuit on a holonomic base with speed and
//! acceleration limits. It knows nothing of physics; the simulator asks it for the next
//! command, giving it a hazard test for points of the path ahead.
//!
//! Each tick the controller
//! 1. projects the base onto the path (arc length, never going back),
//! 2. aims at the point `lookahead` metres further along the path,
//! 3. picks a target speed: at most `max_speed`; low enough to stop at the path's end,
//!    before each coming corner (the speed at which turning at the acceleration limit cuts
//!    the corner by about `corner_deviation`) and before the first hazard on the path,
//! 4. moves the velocity vector towards that target by at most `max_accel · dt` (so the
//!    finite-difference acceleration, centripetal part included, never exceeds
//!    `max_accel`, and the speed never exceeds `max_speed`),
//! 5. turns the heading towards the direction of motion at most `max_yaw_rate · dt`.

use nalgebra::{Point2, Vector2};

use crate::config::SimConfig;

/// Spacing of the hazard samples along the path, metres.
const HAZARD_STEP: f64 = 0.1;
/// Extra distance beyond the stopping distance that is checked for hazards, metres.
const HAZARD_MARGIN: f64 = 0.4;
/// Gap kept to a hazard when braking for it, metres.
const HAZARD_GAP: f64 = 0.1;
/// Half-width of the window over which a corner's turning angle is measured, metres.
const CORNER_WINDOW: f64 = 0.5;
/// Fraction of `max_accel` planned for braking, leaving room for steering.
const BRAKE_FRACTION: f64 = 0.7;

/// The base's kinematic state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BaseState {
    pub pos: Point2<f64>,
    pub vel: Vector2<f64>,
    pub yaw: f64,
}

/// What the controller decided for the next tick.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Decision {
    /// Move to `next` (and record `progress` as the new arc length).
    Move { next: BaseState, progress: f64 },
    /// At the path's end and stopped.
    Arrive,
    /// A hazard ahead, the base stopped (or stopping would not avoid it): stay.
    Block { reason: String },
}

/// A path being followed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tracker {
    points: Vec<Point2<f64>>,
    /// Cumulative arc length at each point.
    cum: Vec<f64>,
    /// Arc length of the base's projection (monotone).
    progress: f64,
}

impl Tracker {
    /// A path from `start` through `points` (consecutive duplicates dropped).
    pub fn new(start: Point2<f64>, points: &[Point2<f64>]) -> Self {
        let mut pts = vec![start];
        for p in points {
            if pts.last().is_none_or(|q| (p - q).norm() > 1e-9) {
                pts.push(*p);
            }
        }
        let mut cum = vec![0.0];
        for w in pts.windows(2) {
            let l = cum.last().copied().unwrap_or(0.0) + (w[1] - w[0]).norm();
            cum.push(l);
        }
        Self {
            points: pts,
            cum,
            progress: 0.0,
        }
    }

    /// Total length, metres.
    pub fn length(&self) -> f64 {
        self.cum.last().copied().unwrap_or(0.0)
    }

    /// The path's end.
    pub fn end(&self) -> Point2<f64> {
        self.points.last().copied().unwrap_or_else(Point2::origin)
    }

    /// Sets the projection's arc length.
    pub fn set_progress(&mut self, s: f64) {
        self.progress = s.clamp(0.0, self.length());
    }

    /// The point at arc length `s`.
    pub fn point_at(&self, s: f64) -> Point2<f64> {
        let s = s.clamp(0.0, self.length());
        let k = self.cum.partition_point(|&c| c <= s);
        if k == 0 {
            return self.points[0];
        }
        if k >= self.points.len() {
            return self.end();
        }
        let (a, b) = (self.points[k - 1], self.points[k]);
        let seg = self.cum[k] - self.cum[k - 1];
        if seg <= 0.0 {
            return a;
        }
        a + (b - a) * ((s - self.cum[k - 1]) / seg)
    }

    /// Arc length of the closest point to `p` within `[progress, progress + window]`.
    fn project(&self, p: Point2<f64>, window: f64) -> f64 {
        let (lo, hi) = (self.progress, self.progress + window);
        let mut best = (f64::INFINITY, self.progress);
        for k in 1..self.points.len() {
            let (s0, s1) = (self.cum[k - 1], self.cum[k]);
            if s1 < lo || s0 > hi || s1 <= s0 {
                continue;
            }
            let (a, b) = (self.points[k - 1], self.points[k]);
            let ab = b - a;
            let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            let s = (s0 + t * (s1 - s0)).clamp(lo, hi);
            let d = (self.point_at(s) - p).norm_squared();
            if d < best.0 {
                best = (d, s);
            }
        }
        best.1.max(self.progress)
    }

    /// The command for the next tick from `state`. `hazard(p)` says why the footprint
    /// at `p` would collide, if it would.
    pub fn decide(
        &self,
        state: &BaseState,
        cfg: &SimConfig,
        hazard: &dyn Fn(Point2<f64>) -> Option<String>,
    ) -> Decision {
        let dt = cfg.dt;
        let a_step = cfg.max_accel * dt;
        let a_brake = cfg.max_accel * BRAKE_FRACTION;
        let speed = state.vel.norm();
        let window = cfg.max_speed * dt * 4.0 + cfg.lookahead + 0.5;
        let s = self.project(state.pos, window);
        let total = self.length();
        let end = self.end();
        let d_end = (end - state.pos).norm();
        if d_end <= cfg.arrive_tolerance && speed <= a_step + 1e-9 {
            return Decision::Arrive;
        }
        let to_go = (total - s).max(d_end);

        // Hazards on the path ahead, within the stopping distance and a margin.
        let horizon = speed * speed / (2.0 * a_brake) + HAZARD_MARGIN;
        let mut hazard_at: Option<(f64, String)> = None;
        let mut ds = 0.0;
        while ds <= horizon {
            let q = self.point_at(s + ds);
            if let Some(why) = hazard(q) {
                hazard_at = Some((ds, why));
                break;
            }
            if s + ds >= total {
                break;
            }
            ds += HAZARD_STEP;
        }

        // Target speed.
        let mut v_t = cfg.max_speed.min((2.0 * a_brake * to_go).sqrt());
        v_t = v_t.min(d_end / dt);
        // Corners ahead.
        let corner_horizon = cfg.max_speed * cfg.max_speed / (2.0 * a_brake) + cfg.lookahead;
        for k in 1..self.points.len().saturating_sub(1) {
            let sk = self.cum[k];
            if sk <= s {
                continue;
            }
            if sk > s + corner_horizon {
                break;
            }
            // The turn over a window around the vertex, so that close vertices that
            // together make one sharp turn count as one.
            let u = self.points[k] - self.point_at(sk - CORNER_WINDOW);
            let w = self.point_at(sk + CORNER_WINDOW) - self.points[k];
            if u.norm() < 1e-9 || w.norm() < 1e-9 {
                continue;
            }
            let cos = (u.dot(&w) / (u.norm() * w.norm())).clamp(-1.0, 1.0);
            let half = (cos.acos() / 2.0).sin();
            if half < 1e-3 {
                continue;
            }
            let v_c = ((cfg.corner_deviation * cfg.max_accel).sqrt() / half).min(cfg.max_speed);
            v_t = v_t.min((v_c * v_c + 2.0 * a_brake * (sk - s)).sqrt());
        }
        if let Some((dh, why)) = &hazard_at {
            let room = (dh - HAZARD_GAP).max(0.0);
            v_t = v_t.min((2.0 * a_brake * room).sqrt());
            if speed <= 1e-9 && v_t < a_step {
                return Decision::Block {
                    reason: format!("path blocked {dh:.2} m ahead: {why}"),
                };
            }
        }

        // Hazards straight ahead along the current velocity (the base may leave the
        // path, cutting a corner): they only slow it down.
        if speed > 1e-6 {
            let dir = state.vel / speed;
            let mut d = HAZARD_STEP;
            while d <= horizon {
                if hazard(state.pos + dir * d).is_some() {
                    let room = (d - HAZARD_GAP).max(0.0);
                    v_t = v_t.min((2.0 * a_brake * room).sqrt());
                    break;
                }
                d += HAZARD_STEP;
            }
        }

        // Pure pursuit: head for the lookahead point.
        let target = self.point_at(s + cfg.lookahead);
        let aim = if (target - state.pos).norm() > 1e-9 {
            target - state.pos
        } else {
            end - state.pos
        };
        let dir = if aim.norm() > 1e-12 {
            aim / aim.norm()
        } else {
            Vector2::zeros()
        };
        let v_des = dir * v_t;
        let mut dv = v_des - state.vel;
        if dv.norm() > a_step {
            dv *= a_step / dv.norm();
        }
        let vel = state.vel + dv;
        let pos = state.pos + vel * dt;

        let mut yaw = state.yaw;
        if vel.norm() > 0.05 {
            let want = vel.y.atan2(vel.x);
            let turn = wrap(want - yaw).clamp(-cfg.max_yaw_rate * dt, cfg.max_yaw_rate * dt);
            yaw = wrap(yaw + turn);
        }
        if let Some(why) = hazard(pos) {
            return Decision::Block {
                reason: format!("emergency stop, the next pose would collide: {why}"),
            };
        }
        let next = BaseState { pos, vel, yaw };
        let progress = self.project(pos, window);
        Decision::Move { next, progress }
    }
}

/// `a` wrapped into `(-π, π]`.
pub(crate) fn wrap(a: f64) -> f64 {
    let r = a.rem_euclid(std::f64::consts::TAU);
    if r > std::f64::consts::PI {
        r - std::f64::consts::TAU
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(path: &[Point2<f64>], cfg: &SimConfig) -> (Vec<BaseState>, bool) {
        let mut st = BaseState {
            pos: path[0],
            vel: Vector2::zeros(),
            yaw: 0.0,
        };
        let mut tr = Tracker::new(path[0], &path[1..]);
        let mut out = vec![st];
        for _ in 0..5000 {
            match tr.decide(&st, cfg, &|_| None) {
                Decision::Move { next, progress } => {
                    st = next;
                    tr.set_progress(progress);
                    out.push(st);
                }
                Decision::Arrive => return (out, true),
                Decision::Block { .. } => return (out, false),
            }
        }
        (out, false)
    }

    #[test]
    fn straight_line_arrives_within_limits() {
        let cfg = SimConfig::default();
        let path = [Point2::new(0.0, 0.0), Point2::new(5.0, 0.0)];
        let (states, arrived) = run(&path, &cfg);
        assert!(arrived);
        let last = states.last().unwrap();
        assert!((last.pos - path[1]).norm() <= cfg.arrive_tolerance);
        for w in states.windows(2) {
            assert!((w[1].vel - w[0].vel).norm() / cfg.dt <= cfg.max_accel + 1e-9);
            assert!(w[1].vel.norm() <= cfg.max_speed + 1e-9);
        }
    }

    #[test]
    fn right_angle_corner_is_cut_by_little() {
        let cfg = SimConfig::default();
        let path = [
            Point2::new(0.0, 0.0),
            Point2::new(4.0, 0.0),
            Point2::new(4.0, 4.0),
        ];
        let (states, arrived) = run(&path, &cfg);
        assert!(arrived);
        let worst = states
            .iter()
            .map(|s| {
                let a = (s.pos.y).abs();
                let b = (s.pos.x - 4.0).abs();
                if s.pos.x <= 4.0 && s.pos.y <= 0.0 {
                    a
                } else {
                    a.min(b)
                }
            })
            .fold(0.0, f64::max);
        assert!(worst < 0.2, "corner deviation {worst}");
    }

    #[test]
    fn wrap_is_in_range() {
        for k in -20..20 {
            let w = wrap(k as f64 * 0.7);
            assert!(w > -std::f64::consts::PI - 1e-12 && w <= std::f64::consts::PI + 1e-12);
        }
    }
}
