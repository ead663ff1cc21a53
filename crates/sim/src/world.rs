//! The rapier3d world built from a scene: a floor, static boxes for the obstacles and
//! obstacle objects (and, for scenes read from point clouds, the occupied voxels of the
//! robot's height band that no box explains), a rigid body per object, the robot base as
//! a kinematic cylinder; and the queries the simulator needs (is the footprint at a point
//! blocked, where is an object).
//!
//! Collision groups: static geometry (`STATIC`) blocks the base; the floor (`FLOOR`) and
//! the objects that are not obstacles (`MOVABLE`: mugs, cans, the open doors of a scene)
//! do not, as in the planner's navigation grid. A held object collides with nothing.
//! Objects start as fixed bodies (scene data often has them slightly sunk into their
//! support, which a dynamic start would turn into a jump); an object becomes dynamic once
//! it is moved by an event or released, and kinematic while held.

use std::collections::HashMap;

use limp_scene_io::{Aabb, Scene};
use nalgebra::{Point2, Point3, Vector3};
use rapier3d::prelude::{
    ColliderBuilder, ColliderHandle, Group, IVector, InteractionGroups, InteractionTestMode,
    PhysicsWorld, Pose, QueryFilter, RigidBodyBuilder, RigidBodyHandle, RigidBodyType, Rotation,
    SharedShape, Vector,
};

/// Size of an object whose box size the scene does not know, metres.
pub(crate) const DEFAULT_OBJECT_SIZE: f64 = 0.1;
/// Height above the floor where the base's collision cylinder starts, metres.
const BASE_LIFT: f64 = 0.02;

const G_STATIC: Group = Group::GROUP_1;
const G_FLOOR: Group = Group::GROUP_2;
const G_MOVABLE: Group = Group::GROUP_3;
const G_BASE: Group = Group::GROUP_4;
const G_PROBE: Group = Group::GROUP_5;

fn v(p: &Point3<f64>) -> Vector {
    Vector::new(p.x as f32, p.y as f32, p.z as f32)
}

/// One scene object in the world.
#[derive(Debug, Clone)]
pub(crate) struct Body {
    pub id: String,
    pub body: RigidBodyHandle,
    pub collider: ColliderHandle,
    pub size: Vector3<f64>,
    /// Whether the object blocks the base (an obstacle object with a known box).
    pub blocks: bool,
}

/// The physics world and what the simulator knows about it.
pub(crate) struct World {
    pub physics: PhysicsWorld,
    pub floor: f64,
    pub height: f64,
    pub base: RigidBodyHandle,
    probe: SharedShape,
    pub objects: Vec<Body>,
    names: HashMap<ColliderHandle, String>,
    /// How many voxels were added as a voxel collider.
    pub voxel_count: usize,
}

impl World {
    /// Builds the world of `scene`. `margin` shrinks the footprint of the blocked check.
    pub fn new(scene: &Scene, dt: f64, margin: f64) -> Self {
        let mut physics = PhysicsWorld {
            gravity: Vector::new(0.0, 0.0, -9.81),
            ..PhysicsWorld::default()
        };
        physics.integration_parameters.dt = dt as f32;
        let robot = scene.robot();
        let floor = robot.start.z;
        let height = robot.height.max(2.0 * BASE_LIFT + 0.01);
        let bounds = scene.bounds();
        let mut names = HashMap::new();

        // Floor: a slab whose top is the robot's floor.
        let c = bounds.center();
        let s = bounds.size();
        let floor_col =
            ColliderBuilder::cuboid((s.x / 2.0 + 1.0) as f32, (s.y / 2.0 + 1.0) as f32, 0.05)
                .translation(Vector::new(c.x as f32, c.y as f32, (floor - 0.05) as f32))
                .collision_groups(InteractionGroups::new(
                    G_FLOOR,
                    Group::ALL,
                    InteractionTestMode::And,
                ));
        let h = physics.insert_collider(floor_col, None);
        names.insert(h, "the floor".to_string());

        let static_groups = InteractionGroups::new(G_STATIC, Group::ALL, InteractionTestMode::And);
        let mut boxes: Vec<Aabb> = Vec::new();
        for (i, o) in scene.obstacles().iter().enumerate() {
            let h = physics.insert_collider(cuboid(&o.aabb).collision_groups(static_groups), None);
            let name = match &o.id {
                Some(id) => format!("obstacle {id}"),
                None => format!("scene obstacle {i}"),
            };
            names.insert(h, name);
            boxes.push(o.aabb);
        }

        let mut objects = Vec::new();
        for o in scene.objects() {
            let size = o
                .size
                .unwrap_or_else(|| Vector3::repeat(DEFAULT_OBJECT_SIZE));
            let blocks = o.obstacle && o.size.is_some();
            let groups = if blocks {
                static_groups
            } else {
                InteractionGroups::new(G_MOVABLE, Group::ALL, InteractionTestMode::And)
            };
            let body = RigidBodyBuilder::fixed()
                .translation(v(&o.center))
                .can_sleep(true);
            let col = ColliderBuilder::cuboid(
                (size.x / 2.0) as f32,
                (size.y / 2.0) as f32,
                (size.z / 2.0) as f32,
            )
            .collision_groups(groups)
            .friction(0.8)
            .restitution(0.0);
            let (bh, ch) = physics.insert(body, col);
            names.insert(ch, format!("object {}", o.id));
            if blocks {
                boxes.push(Aabb::from_center_size(o.center, size));
            }
            objects.push(Body {
                id: o.id.clone(),
                body: bh,
                collider: ch,
                size,
                blocks,
            });
        }

        // Occupied voxels of the height band that no box explains (point-cloud scenes).
        let vm = scene.voxels();
        let res = vm.resolution();
        let origin = vm.origin();
        let slack = res / 2.0 + 1e-6;
        let mut keys = Vec::new();
        for cell in vm.occupied_cells() {
            let p = vm.cell_center(cell);
            if p.z < floor - 1e-6 || p.z > floor + height + 1e-6 {
                continue;
            }
            let explained = boxes
                .iter()
                .any(|b| (0..3).all(|a| p[a] >= b.min[a] - slack && p[a] <= b.max[a] + slack));
            if !explained {
                keys.push(IVector::new(cell[0] as i32, cell[1] as i32, cell[2] as i32));
            }
        }
        let voxel_count = keys.len();
        if !keys.is_empty() {
            let col = ColliderBuilder::voxels(Vector::splat(res as f32), &keys)
                .translation(v(&origin))
                .collision_groups(static_groups);
            let h = physics.insert_collider(col, None);
            names.insert(h, "occupied voxels".to_string());
        }

        // The base: a kinematic cylinder over the height band.
        let radius = scene.robot_radius();
        let half = (height - BASE_LIFT) / 2.0;
        let start = robot.start;
        let base_body = RigidBodyBuilder::kinematic_position_based().pose(base_pose(
            Point2::new(start.x, start.y),
            robot.yaw,
            floor,
            height,
        ));
        let base_col = ColliderBuilder::cylinder(half as f32, radius as f32).collision_groups(
            InteractionGroups::new(G_BASE, G_MOVABLE, InteractionTestMode::And),
        );
        let (base, _) = physics.insert(base_body, base_col);
        let probe = SharedShape::cylinder(half as f32, (radius - margin).max(0.01) as f32);

        let mut world = Self {
            physics,
            floor,
            height,
            base,
            probe,
            objects,
            names,
            voxel_count,
        };
        world.refresh();
        world
    }

    /// Brings the broad phase up to date after colliders were added or moved, so that
    /// queries see them before the next step.
    pub fn refresh(&mut self) {
        self.physics.detect_collisions(&(), &());
    }

    /// Why the base's footprint at `p` would collide, if it would.
    pub fn blocked_at(&self, p: Point2<f64>) -> Option<String> {
        let pose = Pose::from_parts(
            Vector::new(p.x as f32, p.y as f32, self.base_z() as f32),
            Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2),
        );
        let filter = QueryFilter::default().groups(InteractionGroups::new(
            G_PROBE,
            G_STATIC,
            InteractionTestMode::And,
        ));
        self.physics
            .intersect_shape(pose, &*self.probe, filter)
            .next()
            .map(|(h, _)| {
                self.names
                    .get(&h)
                    .cloned()
                    .unwrap_or_else(|| "an obstacle".to_string())
            })
    }

    fn base_z(&self) -> f64 {
        self.floor + BASE_LIFT + (self.height - BASE_LIFT) / 2.0
    }

    /// Commands the base's pose for the next step.
    pub fn move_base(&mut self, p: Point2<f64>, yaw: f64) {
        let pose = base_pose(p, yaw, self.floor, self.height);
        if let Some(b) = self.physics.bodies.get_mut(self.base) {
            b.set_next_kinematic_position(pose);
        }
    }

    /// Adds a static box (an event's obstacle).
    pub fn add_static_box(&mut self, b: &Aabb, name: String) {
        let groups = InteractionGroups::new(G_STATIC, Group::ALL, InteractionTestMode::And);
        let h = self
            .physics
            .insert_collider(cuboid(b).collision_groups(groups), None);
        self.names.insert(h, name);
    }

    /// Current box centre of object `k`.
    pub fn object_center(&self, k: usize) -> Option<Point3<f64>> {
        let o = self.objects.get(k)?;
        let t = self.physics.bodies.get(o.body)?.translation();
        Some(Point3::new(f64::from(t.x), f64::from(t.y), f64::from(t.z)))
    }

    /// Teleports object `k` to `center` and lets it settle by physics from there.
    pub fn place_object(&mut self, k: usize, center: &Point3<f64>) {
        let Some(o) = self.objects.get(k) else { return };
        let groups = if o.blocks {
            InteractionGroups::new(G_STATIC, Group::ALL, InteractionTestMode::And)
        } else {
            InteractionGroups::new(G_MOVABLE, Group::ALL, InteractionTestMode::And)
        };
        let (bh, ch) = (o.body, o.collider);
        if let Some(c) = self.physics.colliders.get_mut(ch) {
            c.set_collision_groups(groups);
        }
        if let Some(b) = self.physics.bodies.get_mut(bh) {
            b.set_body_type(RigidBodyType::Dynamic, true);
            b.set_position(Pose::from_translation(v(center)), true);
            b.set_linvel(Vector::ZERO, true);
            b.set_angvel(Vector::ZERO, true);
        }
    }

    /// Makes object `k` held: kinematic, colliding with nothing.
    pub fn hold_object(&mut self, k: usize) {
        let Some(o) = self.objects.get(k) else { return };
        let (bh, ch) = (o.body, o.collider);
        if let Some(c) = self.physics.colliders.get_mut(ch) {
            c.set_collision_groups(InteractionGroups::none());
        }
        if let Some(b) = self.physics.bodies.get_mut(bh) {
            b.set_body_type(RigidBodyType::KinematicPositionBased, true);
            b.set_linvel(Vector::ZERO, true);
            b.set_angvel(Vector::ZERO, true);
        }
    }

    /// Where a held object `k` rides for a base at `p`: on top of the robot.
    pub fn carry_center(&self, k: usize, p: Point2<f64>) -> Point3<f64> {
        let hz = self
            .objects
            .get(k)
            .map_or(DEFAULT_OBJECT_SIZE, |o| o.size.z)
            / 2.0;
        Point3::new(p.x, p.y, self.floor + self.height + hz + 0.02)
    }

    /// Commands a held object's position for the next step.
    pub fn move_held(&mut self, k: usize, center: &Point3<f64>) {
        let Some(o) = self.objects.get(k) else { return };
        if let Some(b) = self.physics.bodies.get_mut(o.body) {
            b.set_next_kinematic_translation(v(center));
        }
    }

    /// Teleports a held object (used when it is picked, before the first step).
    pub fn set_held_position(&mut self, k: usize, center: &Point3<f64>) {
        let Some(o) = self.objects.get(k) else { return };
        if let Some(b) = self.physics.bodies.get_mut(o.body) {
            b.set_position(Pose::from_translation(v(center)), true);
        }
    }

    /// The box of object `k` now (its current centre, its size).
    pub fn object_box(&self, k: usize) -> Option<Aabb> {
        let c = self.object_center(k)?;
        Some(Aabb::from_center_size(c, self.objects.get(k)?.size))
    }

    /// One physics step.
    pub fn step(&mut self) {
        self.physics.step();
    }
}

fn cuboid(b: &Aabb) -> ColliderBuilder {
    let s = b.size();
    ColliderBuilder::cuboid((s.x / 2.0) as f32, (s.y / 2.0) as f32, (s.z / 2.0) as f32)
        .translation(v(&b.center()))
}

/// The base body's pose: the cylinder's axis (y in parry) turned onto z, then the yaw.
fn base_pose(p: Point2<f64>, yaw: f64, floor: f64, height: f64) -> Pose {
    let z = floor + BASE_LIFT + (height - BASE_LIFT) / 2.0;
    let rot = Rotation::from_rotation_z(yaw as f32)
        * Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2);
    Pose::from_parts(Vector::new(p.x as f32, p.y as f32, z as f32), rot)
}
