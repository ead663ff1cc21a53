//! The validated scene: what a spec or a scene MCAP becomes once every value is checked,
//! with its derived maps (voxel occupancy, navigation grid, referent semantic map).

use std::path::Path;

use limp_crd::shown::compact;
use limp_crd::{Instance, SemanticMap};
use limp_tpsm::{NavGrid, VoxelMap};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use crate::error::{Error, FieldError, Result};
use crate::spec::{BoundsSpec, Evidence, ObjectSpec, ObstacleSpec, RobotSpec, SceneSpec};
use crate::urdf::{self, Footprint};

/// Largest accepted scene extent per axis, metres.
pub const MAX_EXTENT: f64 = 1000.0;
/// Finest accepted resolution, metres.
pub const MIN_RESOLUTION: f64 = 0.005;
/// Coarsest accepted resolution, metres.
pub const MAX_RESOLUTION: f64 = 1.0;
/// Largest accepted robot radius or height, metres.
pub const MAX_ROBOT_SIZE: f64 = 5.0;
/// Longest accepted id or label, bytes.
pub const MAX_NAME_LEN: usize = 256;
/// Slack, metres, when checking that boxes lie inside the bounds.
const BOUNDS_TOL: f64 = 1e-6;

/// Axis-aligned box given by its corners (map frame, metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: Point3<f64>,
    /// Upper corner.
    pub max: Point3<f64>,
}

impl Aabb {
    /// The box with this centre and full extents.
    pub fn from_center_size(center: Point3<f64>, size: Vector3<f64>) -> Self {
        Self {
            min: center - size / 2.0,
            max: center + size / 2.0,
        }
    }

    /// Centre of the box.
    pub fn center(&self) -> Point3<f64> {
        nalgebra::center(&self.min, &self.max)
    }

    /// Full extents.
    pub fn size(&self) -> Vector3<f64> {
        self.max - self.min
    }

    fn contains_box(&self, other: &Aabb) -> bool {
        (0..3).all(|a| {
            other.min[a] >= self.min[a] - BOUNDS_TOL && other.max[a] <= self.max[a] + BOUNDS_TOL
        })
    }

    fn contains_point(&self, p: &Point3<f64>) -> bool {
        (0..3).all(|a| p[a] >= self.min[a] - BOUNDS_TOL && p[a] <= self.max[a] + BOUNDS_TOL)
    }
}

/// What changed in a scene while a plan was carried out ([`Scene::with_changes`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneChanges {
    /// Objects seen elsewhere: scene id and new box centre.
    pub moved: Vec<(String, Point3<f64>)>,
    /// Obstacle boxes the scene did not have.
    pub added: Vec<Aabb>,
    /// Where the robot stands now: x, y and heading.
    pub robot_at: Option<(f64, f64, f64)>,
}

/// The robot: where it starts and how big it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Base position at the start; `z` is the floor it stands on.
    pub start: Point3<f64>,
    /// Heading about z at the start, radians.
    pub yaw: f64,
    /// Radius of the disc footprint used for navigation, metres.
    pub radius: f64,
    /// Height of the band that blocks navigation, metres above the floor.
    pub height: f64,
    /// The URDF the footprint came from, as written in the spec.
    pub urdf: Option<String>,
    /// The footprint measured from the URDF, when one was given.
    pub footprint: Option<Footprint>,
}

impl Robot {
    /// Start pose in the map frame: translation `start`, rotation `yaw` about z. This is the
    /// viewer frame of `docs/grounding.md`.
    pub fn start_pose(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.start.coords),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.yaw),
        )
    }
}

/// An unlabelled obstacle box (never a referent).
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Optional id.
    pub id: Option<String>,
    /// Optional label.
    pub label: Option<String>,
    /// The box.
    pub aabb: Aabb,
}

/// A labelled object instance of the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObject {
    /// Unique id.
    pub id: String,
    /// Label.
    pub label: String,
    /// Box centre (map frame, metres).
    pub center: Point3<f64>,
    /// Full box extents, when known.
    pub size: Option<Vector3<f64>>,
    /// Detection confidence in `[0, 1]`, when known.
    pub score: Option<f64>,
    /// Whether the box is voxelised as an obstacle.
    pub obstacle: bool,
    /// The detections perception fused into the object (empty for hand-written ones).
    pub evidence: Vec<Evidence>,
}

impl SceneObject {
    /// The object's box, when its size is known.
    pub fn aabb(&self) -> Option<Aabb> {
        self.size.map(|s| Aabb::from_center_size(self.center, s))
    }

    /// The object as an instance of the referent semantic map.
    pub fn to_instance(&self) -> Instance {
        Instance {
            id: self.id.clone(),
            label: self.label.clone(),
            center: self.center,
            size: self.size,
            score: self.score,
        }
    }
}

/// A validated scene with its derived maps.
///
/// Built from a spec ([`Scene::from_spec`], [`Scene::from_spec_file`]) or read from a
/// scene MCAP ([`crate::read_scene_mcap`]). Every value has been checked: finite, inside
/// the bounds, sensible sizes, unique ids, and a robot that starts in free space.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    name: String,
    frame: String,
    description: Option<String>,
    bounds: Aabb,
    resolution: f64,
    robot: Robot,
    obstacles: Vec<Obstacle>,
    objects: Vec<SceneObject>,
    voxels: VoxelMap,
    nav: NavGrid,
}

/// Everything of a scene but its derived maps, before validation, with the field path of
/// each part for error messages (spec paths or MCAP topic paths).
pub(crate) struct Draft {
    pub name: String,
    pub frame: String,
    pub description: Option<String>,
    pub bounds: Aabb,
    pub resolution: f64,
    pub robot: Robot,
    pub obstacles: Vec<Obstacle>,
    pub objects: Vec<SceneObject>,
    pub fields: DraftFields,
}

/// Where a scene's voxels come from.
pub(crate) enum Geometry<'a> {
    /// Voxelise the obstacle boxes and obstacle objects (scene specs).
    Boxes,
    /// Fill an empty grid over the bounds (a point cloud of a scene MCAP), refusing grids of
    /// more than `max_cells` voxels before allocating them.
    Fill {
        max_cells: usize,
        fill: &'a dyn Fn(&mut VoxelMap) -> Result<()>,
    },
    /// The voxels and navigation grid of a scene whose geometry is unchanged (objects that
    /// are not obstacles moved, the robot elsewhere at the same floor and height).
    Reuse {
        voxels: &'a VoxelMap,
        nav: &'a NavGrid,
    },
}

/// Field paths of a draft's parts.
pub(crate) struct DraftFields {
    /// Prefix for the header fields (`""` for specs, `"metadata limp.scene: "` for MCAPs).
    pub header: String,
    /// Path of the robot (`robot`).
    pub robot: String,
    /// Path of each obstacle (`obstacles[3]`).
    pub obstacles: Vec<String>,
    /// Path of each object (`objects[3]`).
    pub objects: Vec<String>,
}

impl Scene {
    /// Validate a parsed spec. `base_dir` is the directory of the spec file, against which
    /// a `robot.urdf` path is resolved (required when the spec names a URDF).
    ///
    /// # Errors
    /// [`Error::Invalid`] listing every invalid field; [`Error::Urdf`] / [`Error::Io`] for
    /// the robot's URDF.
    pub fn from_spec(spec: &SceneSpec, base_dir: Option<&Path>) -> Result<Self> {
        let footprint = match &spec.robot.urdf {
            None => None,
            Some(rel) => {
                let Some(dir) = base_dir else {
                    return Err(Error::invalid(vec![FieldError::new(
                        "robot.urdf",
                        "a URDF path needs the spec's directory; load the spec from a file",
                    )]));
                };
                Some(urdf::footprint_from_file(&dir.join(rel))?)
            }
        };
        let draft = draft_from_spec(spec, footprint);
        Self::validate(draft, Geometry::Boxes, true)
    }

    /// A scene from a point cloud, as perception produces it. `spec` gives the header,
    /// the robot and the objects (and any obstacle boxes); the voxels are the cells of
    /// `points` (`[x, y, z]` rows, map frame) plus the spec's obstacle boxes and obstacle
    /// objects. Points outside the bounds are left out; [`SceneSpec::fit_bounds`] gives
    /// bounds that hold them all. The scene MCAP stores the voxels, so the scene round
    /// trips exactly.
    ///
    /// # Errors
    /// As [`Scene::from_spec`] (a `robot.urdf` is refused: there is no spec directory);
    /// [`Error::Invalid`] naming the first non-finite point (`points[17]`).
    pub fn from_points(spec: &SceneSpec, points: &[[f64; 3]]) -> Result<Self> {
        if let Some(k) = points.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
            return Err(Error::invalid(vec![FieldError::new(
                format!("points[{k}]"),
                format!("non-finite coordinate {}", fmt3(&points[k])),
            )]));
        }
        if spec.robot.urdf.is_some() {
            return Err(Error::invalid(vec![FieldError::new(
                "robot.urdf",
                "a URDF path needs the spec's directory; give robot.radius and robot.height",
            )]));
        }
        let draft = draft_from_spec(spec, None);
        let boxes: Vec<Aabb> = draft
            .obstacles
            .iter()
            .map(|o| o.aabb)
            .chain(
                draft
                    .objects
                    .iter()
                    .filter(|o| o.obstacle)
                    .filter_map(SceneObject::aabb),
            )
            .collect();
        let fill = |v: &mut VoxelMap| -> Result<()> {
            v.insert_points(points.iter().map(|p| Point3::from(*p)));
            for b in &boxes {
                v.fill_box(&b.min, &b.max);
            }
            Ok(())
        };
        Self::validate(
            draft,
            Geometry::Fill {
                max_cells: usize::MAX,
                fill: &fill,
            },
            true,
        )
    }

    /// Read, parse and validate a spec file.
    ///
    /// # Errors
    /// [`Error::Io`], [`Error::SpecSyntax`], then as [`Scene::from_spec`].
    pub fn from_spec_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let spec = SceneSpec::from_json(&text)?;
        Self::from_spec(&spec, Some(path.parent().unwrap_or(Path::new("."))))
    }

    /// Validate a draft and derive its maps: the voxels come from `geometry` (the obstacle
    /// boxes, or a point cloud for scene MCAPs). `strict_start` also requires the robot's
    /// disc to fit at its start.
    pub(crate) fn validate(
        draft: Draft,
        geometry: Geometry<'_>,
        strict_start: bool,
    ) -> Result<Self> {
        let mut errors = Vec::new();
        let f = &draft.fields;
        let h = &f.header;
        check_name(&mut errors, &format!("{h}name"), None, &draft.name);
        check_name(&mut errors, &format!("{h}frame"), None, &draft.frame);
        let b = draft.bounds;
        let bounds_ok = check_bounds(&mut errors, &format!("{h}bounds"), &b);
        let r = draft.resolution;
        if !(r.is_finite() && (MIN_RESOLUTION..=MAX_RESOLUTION).contains(&r)) {
            errors.push(FieldError::new(
                format!("{h}resolution"),
                format!(
                    "must be between {MIN_RESOLUTION} and {MAX_RESOLUTION} m, got {}",
                    compact(r)
                ),
            ));
        }
        check_robot(&mut errors, &f.robot, &draft.robot, bounds_ok.then_some(&b));
        let mut ids: std::collections::HashMap<&str, &str> = std::collections::HashMap::new();
        for (o, field) in draft.obstacles.iter().zip(&f.obstacles) {
            let id = o.id.as_deref();
            if let Some(id) = id {
                check_name(&mut errors, &format!("{field}.id"), Some(id), id);
                if let Some(prev) = ids.insert(id, field) {
                    errors.push(
                        FieldError::new(
                            format!("{field}.id"),
                            format!("duplicate id, first used by {prev}"),
                        )
                        .with_id(Some(id)),
                    );
                }
            }
            if let Some(label) = &o.label {
                check_name(&mut errors, &format!("{field}.label"), id, label);
            }
            check_box(&mut errors, field, id, &o.aabb, bounds_ok.then_some(&b));
        }
        for (o, field) in draft.objects.iter().zip(&f.objects) {
            let id = Some(o.id.as_str());
            check_name(&mut errors, &format!("{field}.id"), id, &o.id);
            if let Some(prev) = ids.insert(&o.id, field) {
                errors.push(
                    FieldError::new(
                        format!("{field}.id"),
                        format!("duplicate id, first used by {prev}"),
                    )
                    .with_id(id),
                );
            }
            check_name(&mut errors, &format!("{field}.label"), id, &o.label);
            check_object(&mut errors, field, o, bounds_ok.then_some(&b));
        }
        if !errors.is_empty() {
            return Err(Error::invalid(errors));
        }

        let mut reused_nav = None;
        let voxels = match geometry {
            Geometry::Reuse { voxels, nav } => {
                reused_nav = Some(nav.clone());
                voxels.clone()
            }
            Geometry::Fill { max_cells, fill } => {
                let cells = (0..3)
                    .map(|a| ((b.max[a] - b.min[a]) / r).ceil())
                    .product::<f64>();
                if cells > max_cells as f64 {
                    return Err(Error::invalid(vec![FieldError::new(
                        format!("{h}bounds"),
                        format!(
                            "a grid of {cells} voxels is more than this file can describe (at most {max_cells})"
                        ),
                    )]));
                }
                let mut v = VoxelMap::new(b.min, b.max, r)
                    .map_err(|e| map_error(&format!("{h}bounds"), e))?;
                fill(&mut v)?;
                v
            }
            Geometry::Boxes => {
                let mut v = VoxelMap::new(b.min, b.max, r)
                    .map_err(|e| map_error(&format!("{h}bounds"), e))?;
                for o in &draft.obstacles {
                    v.fill_box(&o.aabb.min, &o.aabb.max);
                }
                for o in draft.objects.iter().filter(|o| o.obstacle) {
                    if let Some(bx) = o.aabb() {
                        v.fill_box(&bx.min, &bx.max);
                    }
                }
                v
            }
        };
        let robot = &draft.robot;
        let nav = match reused_nav {
            Some(nav) => nav,
            None => voxels
                .nav_grid(robot.start.z, robot.height)
                .map_err(|e| map_error(&f.robot, e))?,
        };
        let start2 = nalgebra::Point2::new(robot.start.x, robot.start.y);
        match nav.cell_of(start2) {
            Some(cell) if nav.is_occupied(cell) => {
                let culprits = blocking_boxes(&draft, &start2);
                return Err(Error::invalid(vec![FieldError::new(
                    format!("{}.start", f.robot),
                    format!(
                        "the robot starts inside an obstacle at [{}, {}]{}",
                        robot.start.x,
                        robot.start.y,
                        if culprits.is_empty() {
                            String::new()
                        } else {
                            format!(" ({})", culprits.join(", "))
                        }
                    ),
                )]));
            }
            Some(cell) if strict_start && nav.clearance(cell) < robot.radius => {
                return Err(Error::invalid(vec![FieldError::new(
                    format!("{}.start", f.robot),
                    format!(
                        "the robot (radius {} m) does not fit at its start: the nearest obstacle or the bounds' edge is {:.3} m away",
                        robot.radius,
                        nav.clearance(cell)
                    ),
                )]));
            }
            _ => {}
        }
        Ok(Self {
            name: draft.name,
            frame: draft.frame,
            description: draft.description,
            bounds: b,
            resolution: r,
            robot: draft.robot,
            obstacles: draft.obstacles,
            objects: draft.objects,
            voxels,
            nav,
        })
    }

    /// Scene name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Name of the map frame.
    pub fn frame(&self) -> &str {
        &self.frame
    }

    /// Free-text description.
    pub fn description(&self) -> Option<&str> {
        self.description.as_deref()
    }

    /// Scene bounds (map frame).
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Voxel edge length, metres.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Robot start pose in the map frame (the viewer frame of `docs/grounding.md`).
    pub fn robot_start(&self) -> Isometry3<f64> {
        self.robot.start_pose()
    }

    /// Robot footprint radius, metres.
    pub fn robot_radius(&self) -> f64 {
        self.robot.radius
    }

    /// Obstacle boxes (empty for scenes whose geometry is only a point cloud).
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Labelled objects, in scene order.
    pub fn objects(&self) -> &[SceneObject] {
        &self.objects
    }

    /// The referent semantic map: one instance per object, in scene order.
    pub fn semantic_map(&self) -> SemanticMap {
        SemanticMap::new(self.objects.iter().map(SceneObject::to_instance).collect())
    }

    /// The 3-D voxel occupancy map.
    pub fn voxels(&self) -> &VoxelMap {
        &self.voxels
    }

    /// The 2-D navigation grid for the robot's height band, with clearance.
    pub fn nav_grid(&self) -> &NavGrid {
        &self.nav
    }

    /// The scene as the robot found it while carrying out a plan: objects moved, obstacle
    /// boxes added, and the robot standing elsewhere. The voxels are this scene's, with
    /// the old boxes of moved obstacle objects cleared and the new boxes filled, so a
    /// point-cloud scene keeps its geometry. The robot need not fit where it stands (it
    /// may have stopped beside a new obstacle), but it must not stand inside one.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the change that does not fit the scene (an unknown
    /// object id, a box outside the bounds, a robot inside an obstacle).
    pub fn with_changes(&self, changes: &SceneChanges) -> Result<Self> {
        let mut spec = self.to_spec();
        let mut errors = Vec::new();
        let mut vacated = Vec::new();
        let mut filled = Vec::new();
        for (k, (id, center)) in changes.moved.iter().enumerate() {
            match spec.objects.iter_mut().find(|o| &o.id == id) {
                None => errors.push(FieldError::new(
                    format!("moved[{k}]"),
                    format!("the scene has no object \"{id}\""),
                )),
                Some(o) => {
                    let object = self.objects.iter().find(|x| &x.id == id);
                    // The box keeps its size (an object lying on its side still has the
                    // box the scene knows), so it is kept inside the bounds.
                    let mut center = *center;
                    if let Some(size) = object.and_then(|x| x.size) {
                        for a in 0..3 {
                            let (lo, hi) = (
                                self.bounds.min[a] + size[a] / 2.0,
                                self.bounds.max[a] - size[a] / 2.0,
                            );
                            if lo <= hi {
                                center[a] = center[a].clamp(lo, hi);
                            }
                        }
                    }
                    let center = &center;
                    if let Some(old) = object.filter(|x| x.obstacle).and_then(SceneObject::aabb) {
                        vacated.push(old);
                        filled.push(Aabb::from_center_size(*center, old.size()));
                    }
                    o.center = [center.x, center.y, center.z];
                }
            }
        }
        if !errors.is_empty() {
            return Err(Error::invalid(errors));
        }
        let known = spec.obstacles.len();
        spec.obstacles
            .extend(changes.added.iter().enumerate().map(|(k, b)| ObstacleSpec {
                id: Some(format!("observed_{}", known + k)),
                label: Some("observed obstacle".to_string()),
                min: [b.min.x, b.min.y, b.min.z],
                max: [b.max.x, b.max.y, b.max.z],
            }));
        filled.extend(changes.added.iter().copied());
        if let Some((x, y, yaw)) = changes.robot_at {
            spec.robot.start[0] = x;
            spec.robot.start[1] = y;
            spec.robot.yaw = yaw;
        }
        // Boxes that stay: filled again, in case a vacated box's cells overlapped them.
        let kept: Vec<Aabb> = spec
            .obstacles
            .iter()
            .map(|o| Aabb {
                min: Point3::from(o.min),
                max: Point3::from(o.max),
            })
            .chain(
                self.objects
                    .iter()
                    .filter(|o| o.obstacle && !changes.moved.iter().any(|(id, _)| *id == o.id))
                    .filter_map(SceneObject::aabb),
            )
            .collect();
        let half = self.resolution / 2.0;
        // A cell overlaps a box (as `VoxelMap::fill_box` marks it) when its centre lies
        // within half a cell of the box on every axis.
        let overlaps = |b: &Aabb, c: &Point3<f64>| {
            (0..3).all(|a| c[a] > b.min[a] - half && c[a] < b.max[a] + half)
        };
        let draft = draft_from_spec(&spec, self.robot.footprint);
        let fill = |v: &mut VoxelMap| -> Result<()> {
            for cell in self.voxels.occupied_cells() {
                let c = self.voxels.cell_center(cell);
                if !vacated.iter().any(|b| overlaps(b, &c))
                    && let Some(cell) = v.cell_of(&c)
                {
                    v.set_occupied(cell, true);
                }
            }
            for b in kept.iter().chain(&filled) {
                v.fill_box(&b.min, &b.max);
            }
            Ok(())
        };
        // Moving objects that are not obstacles changes no geometry.
        let same_floor = (spec.robot.start[2] - self.robot.start.z).abs() < 1e-12;
        let geometry = if vacated.is_empty() && filled.is_empty() && same_floor {
            Geometry::Reuse {
                voxels: &self.voxels,
                nav: &self.nav,
            }
        } else {
            Geometry::Fill {
                max_cells: usize::MAX,
                fill: &fill,
            }
        };
        Self::validate(draft, geometry, false)
    }

    /// The scene as a spec (the inverse of [`Scene::from_spec`] for box-based scenes; the
    /// voxel geometry of point-cloud scenes is not representable in a spec).
    pub fn to_spec(&self) -> SceneSpec {
        let arr = |p: &Point3<f64>| [p.x, p.y, p.z];
        SceneSpec {
            name: self.name.clone(),
            frame: self.frame.clone(),
            description: self.description.clone(),
            bounds: BoundsSpec {
                min: arr(&self.bounds.min),
                max: arr(&self.bounds.max),
            },
            resolution: self.resolution,
            robot: RobotSpec {
                start: arr(&self.robot.start),
                yaw: self.robot.yaw,
                radius: Some(self.robot.radius),
                height: Some(self.robot.height),
                urdf: self.robot.urdf.clone(),
            },
            obstacles: self
                .obstacles
                .iter()
                .map(|o| ObstacleSpec {
                    id: o.id.clone(),
                    label: o.label.clone(),
                    min: arr(&o.aabb.min),
                    max: arr(&o.aabb.max),
                })
                .collect(),
            objects: self
                .objects
                .iter()
                .map(|o| ObjectSpec {
                    id: o.id.clone(),
                    label: o.label.clone(),
                    center: arr(&o.center),
                    size: o.size.map(|s| [s.x, s.y, s.z]),
                    score: o.score,
                    obstacle: o.obstacle,
                    evidence: o.evidence.clone(),
                })
                .collect(),
        }
    }
}

fn draft_from_spec(spec: &SceneSpec, footprint: Option<Footprint>) -> Draft {
    let p = |a: [f64; 3]| Point3::from(a);
    let robot = Robot {
        start: p(spec.robot.start),
        yaw: spec.robot.yaw,
        radius: spec
            .robot
            .radius
            .or(footprint.map(|f| f.radius))
            .unwrap_or(f64::NAN),
        height: spec
            .robot
            .height
            .or(footprint.map(|f| f.height))
            .unwrap_or(f64::NAN),
        urdf: spec.robot.urdf.clone(),
        footprint,
    };
    Draft {
        name: spec.name.clone(),
        frame: spec.frame.clone(),
        description: spec.description.clone(),
        bounds: Aabb {
            min: p(spec.bounds.min),
            max: p(spec.bounds.max),
        },
        resolution: spec.resolution,
        robot,
        obstacles: spec
            .obstacles
            .iter()
            .map(|o| Obstacle {
                id: o.id.clone(),
                label: o.label.clone(),
                aabb: Aabb {
                    min: p(o.min),
                    max: p(o.max),
                },
            })
            .collect(),
        objects: spec
            .objects
            .iter()
            .map(|o| SceneObject {
                id: o.id.clone(),
                label: o.label.clone(),
                center: p(o.center),
                size: o.size.map(Vector3::from),
                score: o.score,
                obstacle: o.obstacle,
                evidence: o.evidence.clone(),
            })
            .collect(),
        fields: DraftFields {
            header: String::new(),
            robot: "robot".to_owned(),
            obstacles: (0..spec.obstacles.len())
                .map(|i| format!("obstacles[{i}]"))
                .collect(),
            objects: (0..spec.objects.len())
                .map(|i| format!("objects[{i}]"))
                .collect(),
        },
    }
}

fn map_error(field: &str, e: limp_tpsm::Error) -> Error {
    Error::invalid(vec![FieldError::new(field, e.to_string())])
}

fn fmt3(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter()
            .map(|x| compact(*x).to_string())
            .collect::<Vec<_>>()
            .join(", ")
    )
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn check_name(errors: &mut Vec<FieldError>, field: &str, id: Option<&str>, value: &str) {
    if value.trim().is_empty() {
        errors.push(FieldError::new(field, "must not be empty").with_id(id));
    } else if value.len() > MAX_NAME_LEN {
        errors
            .push(FieldError::new(field, format!("longer than {MAX_NAME_LEN} bytes")).with_id(id));
    } else if value.chars().any(char::is_control) {
        errors.push(FieldError::new(field, "contains control characters").with_id(id));
    }
}

/// Returns whether the bounds are usable for the containment checks.
fn check_bounds(errors: &mut Vec<FieldError>, field: &str, b: &Aabb) -> bool {
    let (min, max) = (b.min.coords.as_slice(), b.max.coords.as_slice());
    if !all_finite(min) || !all_finite(max) {
        errors.push(FieldError::new(
            field,
            format!("must be finite, got min {}, max {}", fmt3(min), fmt3(max)),
        ));
        return false;
    }
    if (0..3).any(|a| min[a] >= max[a]) {
        errors.push(FieldError::new(
            field,
            format!(
                "min must be below max on every axis, got min {}, max {}",
                fmt3(min),
                fmt3(max)
            ),
        ));
        return false;
    }
    if (0..3).any(|a| max[a] - min[a] > MAX_EXTENT) {
        errors.push(FieldError::new(
            field,
            format!(
                "extent {} exceeds {MAX_EXTENT} m",
                fmt3((b.max - b.min).as_slice())
            ),
        ));
        return false;
    }
    true
}

fn check_robot(errors: &mut Vec<FieldError>, field: &str, robot: &Robot, bounds: Option<&Aabb>) {
    let start = robot.start.coords.as_slice();
    if !all_finite(start) {
        errors.push(FieldError::new(
            format!("{field}.start"),
            format!("must be finite, got {}", fmt3(start)),
        ));
    } else if bounds.is_some_and(|b| !b.contains_point(&robot.start)) {
        errors.push(FieldError::new(
            format!("{field}.start"),
            format!("{} is outside the bounds", fmt3(start)),
        ));
    }
    if !robot.yaw.is_finite() {
        errors.push(FieldError::new(
            format!("{field}.yaw"),
            format!("must be finite, got {}", compact(robot.yaw)),
        ));
    }
    for (name, v) in [("radius", robot.radius), ("height", robot.height)] {
        if v.is_nan() && robot.urdf.is_none() {
            errors.push(FieldError::new(
                format!("{field}.{name}"),
                "required (or give robot.urdf)",
            ));
        } else if !(v.is_finite() && v > 0.0 && v <= MAX_ROBOT_SIZE) {
            errors.push(FieldError::new(
                format!("{field}.{name}"),
                format!("must be in (0, {MAX_ROBOT_SIZE}] m, got {}", compact(v)),
            ));
        }
    }
}

fn check_box(
    errors: &mut Vec<FieldError>,
    field: &str,
    id: Option<&str>,
    b: &Aabb,
    bounds: Option<&Aabb>,
) {
    let (min, max) = (b.min.coords.as_slice(), b.max.coords.as_slice());
    if !all_finite(min) || !all_finite(max) {
        errors.push(
            FieldError::new(
                field,
                format!("must be finite, got min {}, max {}", fmt3(min), fmt3(max)),
            )
            .with_id(id),
        );
    } else if (0..3).any(|a| min[a] >= max[a]) {
        errors.push(
            FieldError::new(
                field,
                format!(
                    "min must be below max on every axis, got min {}, max {}",
                    fmt3(min),
                    fmt3(max)
                ),
            )
            .with_id(id),
        );
    } else if bounds.is_some_and(|bb| !bb.contains_box(b)) {
        errors.push(
            FieldError::new(
                field,
                format!(
                    "box min {}, max {} is outside the bounds",
                    fmt3(min),
                    fmt3(max)
                ),
            )
            .with_id(id),
        );
    }
}

fn check_object(errors: &mut Vec<FieldError>, field: &str, o: &SceneObject, bounds: Option<&Aabb>) {
    let id = Some(o.id.as_str());
    let c = o.center.coords.as_slice();
    if !all_finite(c) {
        errors.push(
            FieldError::new(
                format!("{field}.center"),
                format!("must be finite, got {}", fmt3(c)),
            )
            .with_id(id),
        );
        return;
    }
    if let Some(s) = o.score
        && !(0.0..=1.0).contains(&s)
    {
        errors.push(
            FieldError::new(
                format!("{field}.score"),
                format!("must be in [0, 1], got {}", compact(s)),
            )
            .with_id(id),
        );
    }
    for (k, e) in o.evidence.iter().enumerate() {
        if !(0.0..=1.0).contains(&e.score) {
            errors.push(
                FieldError::new(
                    format!("{field}.evidence[{k}].score"),
                    format!("must be in [0, 1], got {}", compact(e.score)),
                )
                .with_id(id),
            );
        }
    }
    match o.size {
        None if o.obstacle => errors.push(
            FieldError::new(
                format!("{field}.size"),
                "required for an obstacle object (or set \"obstacle\": false)",
            )
            .with_id(id),
        ),
        None => {
            if bounds.is_some_and(|b| !b.contains_point(&o.center)) {
                errors.push(
                    FieldError::new(
                        format!("{field}.center"),
                        format!("{} is outside the bounds", fmt3(c)),
                    )
                    .with_id(id),
                );
            }
        }
        Some(s) => {
            let sv = s.as_slice();
            if !all_finite(sv) || sv.iter().any(|&x| x <= 0.0) {
                errors.push(
                    FieldError::new(
                        format!("{field}.size"),
                        format!("must be positive and finite, got {}", fmt3(sv)),
                    )
                    .with_id(id),
                );
            } else if sv.iter().any(|&x| x > MAX_EXTENT) {
                errors.push(
                    FieldError::new(
                        format!("{field}.size"),
                        format!("{} is absurdly large", fmt3(sv)),
                    )
                    .with_id(id),
                );
            } else if bounds.is_some_and(|b| !b.contains_box(&Aabb::from_center_size(o.center, s)))
            {
                let bx = Aabb::from_center_size(o.center, s);
                errors.push(
                    FieldError::new(
                        field,
                        format!(
                            "box (centre {}, size {}) reaches outside the bounds: min {}, max {}",
                            fmt3(c),
                            fmt3(sv),
                            fmt3(bx.min.coords.as_slice()),
                            fmt3(bx.max.coords.as_slice())
                        ),
                    )
                    .with_id(id),
                );
            }
        }
    }
}

/// Names of the boxes whose footprint contains `p` and that reach into the robot's band.
fn blocking_boxes(draft: &Draft, p: &nalgebra::Point2<f64>) -> Vec<String> {
    let lo = draft.robot.start.z;
    let hi = lo + draft.robot.height;
    let hits = |b: &Aabb| {
        p.x >= b.min.x
            && p.x <= b.max.x
            && p.y >= b.min.y
            && p.y <= b.max.y
            && b.max.z >= lo
            && b.min.z <= hi
    };
    let mut names = Vec::new();
    for (o, field) in draft.obstacles.iter().zip(&draft.fields.obstacles) {
        if hits(&o.aabb) {
            names.push(match &o.id {
                Some(id) => format!("{field} `{id}`"),
                None => field.clone(),
            });
        }
    }
    for (o, field) in draft.objects.iter().zip(&draft.fields.objects) {
        if o.obstacle && o.aabb().is_some_and(|b| hits(&b)) {
            names.push(format!("{field} `{}`", o.id));
        }
    }
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"{ "name": "office", "frame": "map",
      "bounds": {"min": [0, 0, 0], "max": [12, 10, 2.5]}, "resolution": 0.05,
      "robot": {"start": [1.0, 1.0, 0.0], "yaw": 0.5, "radius": 0.35, "height": 0.9},
      "obstacles": [{"min": [0, 0, 0], "max": [12, 0.1, 2.5]}],
      "objects": [
        {"id": "sofa_1", "label": "red sofa", "center": [3, 4, 0.4], "size": [2.0, 0.9, 0.8]},
        {"id": "mug_1", "label": "mug", "center": [3, 4, 0.85], "size": [0.1, 0.1, 0.12],
         "obstacle": false, "score": 0.9}
      ] }"#;

    fn scene(text: &str) -> Result<Scene> {
        Scene::from_spec(&SceneSpec::from_json(text)?, None)
    }

    fn errors(text: &str) -> String {
        scene(text).unwrap_err().to_string()
    }

    #[test]
    fn builds_the_design_example() {
        let s = scene(BASE).unwrap();
        assert_eq!(s.voxels().dims(), [240, 200, 50]);
        // Wall 240 x 2 x 50 cells + sofa 40 x 18 x 16 cells; the mug is not an obstacle.
        assert_eq!(s.voxels().occupied_count(), 240 * 2 * 50 + 40 * 18 * 16);
        let map = s.semantic_map();
        assert_eq!(map.len(), 2);
        let mug = map.get("mug_1").unwrap();
        assert_eq!(mug.label, "mug");
        assert_eq!(mug.score, Some(0.9));
        assert_eq!(mug.size, Some(Vector3::new(0.1, 0.1, 0.12)));
        let pose = s.robot_start();
        assert!((pose.translation.vector - Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-12);
        assert!((pose.rotation.angle() - 0.5).abs() < 1e-12);
        assert_eq!(s.robot_radius(), 0.35);
        assert!(s.nav_grid().is_free(nalgebra::Point2::new(1.0, 1.0), 0.35));
        assert!(!s.nav_grid().is_free(nalgebra::Point2::new(3.0, 4.0), 0.0));
        assert_eq!(Scene::from_spec(&s.to_spec(), None).unwrap(), s);
    }

    #[test]
    fn reports_every_bad_field_with_path_and_id() {
        let text = BASE
            .replace("[2.0, 0.9, 0.8]", "[2.0, -0.9, 0.8]")
            .replace("\"score\": 0.9", "\"score\": 1.5")
            .replace("\"yaw\": 0.5", "\"yaw\": 0.5e400");
        // 0.5e400 is not even valid JSON in serde_json: a syntax error comes first.
        assert!(errors(&text).contains("robot.yaw"), "{}", errors(&text));
        let text = BASE
            .replace("[2.0, 0.9, 0.8]", "[2.0, -0.9, 0.8]")
            .replace("\"score\": 0.9", "\"score\": 1.5");
        let msg = errors(&text);
        assert!(
            msg.contains("objects[0].size (id `sofa_1`): must be positive"),
            "{msg}"
        );
        assert!(
            msg.contains("objects[1].score (id `mug_1`): must be in [0, 1], got 1.5"),
            "{msg}"
        );
    }

    #[test]
    fn duplicate_ids() {
        let msg = errors(&BASE.replace("\"mug_1\"", "\"sofa_1\""));
        assert!(
            msg.contains("objects[1].id (id `sofa_1`): duplicate id, first used by objects[0]"),
            "{msg}"
        );
    }

    #[test]
    fn objects_outside_bounds() {
        let msg = errors(&BASE.replace("[3, 4, 0.4]", "[11.5, 4, 0.4]"));
        assert!(
            msg.contains("objects[0] (id `sofa_1`): box (centre [11.5, 4, 0.4]"),
            "{msg}"
        );
        assert!(msg.contains("outside the bounds"), "{msg}");
        let msg = errors(&BASE.replace("[12, 0.1, 2.5]", "[12, 0.1, 3.0]"));
        assert!(
            msg.contains("obstacles[0]: box min [0, 0, 0], max [12, 0.1, 3] is outside"),
            "{msg}"
        );
    }

    #[test]
    fn bad_header_values() {
        let msg = errors(&BASE.replace("\"resolution\": 0.05", "\"resolution\": 0"));
        assert!(msg.contains("resolution: must be between"), "{msg}");
        let msg = errors(&BASE.replace("\"resolution\": 0.05", "\"resolution\": 5"));
        assert!(msg.contains("resolution"), "{msg}");
        let msg = errors(&BASE.replace("[12, 10, 2.5]", "[12, 0, 2.5]"));
        assert!(msg.contains("bounds: min must be below max"), "{msg}");
        let msg = errors(&BASE.replace("[12, 10, 2.5]", "[12, 10, 2000]"));
        assert!(msg.contains("bounds: extent"), "{msg}");
        let msg = errors(&BASE.replace("\"name\": \"office\"", "\"name\": \" \""));
        assert!(msg.contains("name: must not be empty"), "{msg}");
        // Fine resolution over large bounds: too many voxels, reported, not allocated.
        let msg = errors(
            &BASE
                .replace("[12, 10, 2.5]", "[900, 900, 100]")
                .replace("\"resolution\": 0.05", "\"resolution\": 0.005"),
        );
        assert!(msg.contains("exceeds the limit"), "{msg}");
        assert!(msg.starts_with("invalid scene: bounds: grid of"), "{msg}");
    }

    #[test]
    fn huge_numbers_are_printed_compactly() {
        let msg = errors(&BASE.replace("\"resolution\": 0.05", "\"resolution\": 1e300"));
        assert!(msg.contains("got 1e300"), "{msg}");
        let msg = errors(&BASE.replace("[12, 10, 2.5]", "[12, 10, 1e300]"));
        assert!(msg.contains("extent [12, 10, 1e300] exceeds"), "{msg}");
    }

    #[test]
    fn long_ids_are_quoted_cut() {
        let long = "s".repeat(1_000_000);
        let msg = errors(&BASE.replace("\"sofa_1\"", &format!("\"{long}\"")));
        assert!(msg.len() < 300, "{} bytes", msg.len());
        assert!(
            msg.contains("(1000000 bytes)`): longer than 256 bytes"),
            "{msg}"
        );
    }

    #[test]
    fn robot_checks() {
        let msg = errors(&BASE.replace("[1.0, 1.0, 0.0]", "[3.0, 4.0, 0.0]"));
        assert!(
            msg.contains("robot.start: the robot starts inside an obstacle"),
            "{msg}"
        );
        assert!(msg.contains("objects[0] `sofa_1`"), "{msg}");
        let msg = errors(&BASE.replace("[1.0, 1.0, 0.0]", "[1.0, 0.3, 0.0]"));
        assert!(
            msg.contains("robot.start: the robot (radius 0.35 m) does not fit"),
            "{msg}"
        );
        let msg = errors(&BASE.replace("[1.0, 1.0, 0.0]", "[13.0, 1.0, 0.0]"));
        assert!(
            msg.contains("robot.start: [13, 1, 0] is outside the bounds"),
            "{msg}"
        );
        let msg = errors(&BASE.replace("\"radius\": 0.35, ", ""));
        assert!(msg.contains("robot.radius: required"), "{msg}");
        let msg = errors(&BASE.replace("\"radius\": 0.35", "\"radius\": 50"));
        assert!(
            msg.contains("robot.radius: must be in (0, 5] m, got 50"),
            "{msg}"
        );
    }

    #[test]
    fn urdf_needs_a_directory() {
        let msg = errors(&BASE.replace("\"radius\": 0.35", "\"urdf\": \"robots/spot.urdf\""));
        assert!(msg.contains("robot.urdf"), "{msg}");
    }

    #[test]
    fn point_like_objects_need_no_size_unless_obstacles() {
        let s = scene(&BASE.replace("\"size\": [0.1, 0.1, 0.12],", "")).unwrap();
        assert_eq!(s.semantic_map().get("mug_1").unwrap().size, None);
        let msg = errors(&BASE.replace("\"size\": [2.0, 0.9, 0.8]", "\"score\": 1"));
        assert!(
            msg.contains("objects[0].size (id `sofa_1`): required for an obstacle object"),
            "{msg}"
        );
    }
}
