//! `limp plan --svg`: a top-down picture of a plan a person can check at a glance. Each
//! layer is a group (`<g id="...">`), drawn in this order, later ones on top:
//!
//! 1. `free-space`: the scene's extent;
//! 2. `obstacles`: walls and other obstacle boxes;
//! 3. `goal-regions`: the θ discs around the steps' chosen targets (green);
//! 4. `avoid-zones`: the θ discs around every instance of a referent the formula forbids
//!    being near (`!near[r]` in negation normal form; red);
//! 5. `paths`: each navigation step's path;
//! 6. `objects`: every object; a step's chosen target filled green with a thick outline,
//!    the other candidates (other instances the referents matched) with a dashed outline;
//! 7. `markers`: the robot's start with its heading, and a numbered badge per step;
//! 8. `labels`: `start`, the chosen targets and other candidates by id, then other
//!    objects by label where there is room;
//! 9. `frame`: the axes of the frame the spatial comparators are read in (the viewer
//!    frame at the robot's start, or the map frame);
//! 10. `legend`: the instruction, formula, steps, the frame's directions in words and a
//!     legend entry for each kind of mark the map shows.
//!
//! Every mark carries its kind as its `class` (`start`, `path`, `pick`, `release`,
//! `chosen`, `candidate`, `goal`, `avoid`, `obstacle`, `furniture`, `object`) and each
//! legend entry its kind as `data-kind`, so the picture can be checked by a program too.

use std::fmt::Write as _;

use limp_ltl::{Atom, Formula, UnaryOp};
use limp_pipeline::{FrameChoice, Plan, step_label};
use limp_planner::StepSkill;
use limp_scene_io::Scene;

/// Pixels per metre.
const SCALE: f64 = 60.0;
const MARGIN: f64 = 20.0;
/// Height of one caption line, pixels.
const LINE: f64 = 16.0;
/// Approximate advance of one character of the 10 px label font, pixels.
const LABEL_CHAR: f64 = 6.6;
/// How far labels keep from the map's sides (where walls usually are), pixels.
const EDGE: f64 = 14.0;
/// Approximate advance of one character of the 12 px caption font, pixels.
const CAPTION_CHAR: f64 = 6.9;
/// The frame glyph's box, pixels.
const GLYPH_W: f64 = 112.0;
const GLYPH_H: f64 = 116.0;
/// Length of the frame glyph's axes, pixels.
const AXIS: f64 = 28.0;

const PATH_BLUE: &str = "#1f4e9c";
const GOAL_GREEN: &str = "#2e8b57";
const CHOSEN_OUTLINE: &str = "#0b3d20";
const OTHER_AMBER: &str = "#e08e0b";
const AVOID_RED: &str = "#c0392b";
const PICK_PURPLE: &str = "#8e44ad";
const OBSTACLE_GREY: &str = "#444";
const FURNITURE_TAN: &str = "#b7a98b";
const OBJECT_BLUE: &str = "#6fa8dc";

/// A placed label's box, pixels: `[x0, y0, x1, y1]`.
type LabelBox = [f64; 4];

/// The kinds of mark, in legend order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Start,
    Path,
    Pick,
    Release,
    Chosen,
    Candidate,
    Goal,
    Avoid,
    Obstacle,
    Furniture,
    Object,
}

impl Kind {
    /// The `class` of its marks and the `data-kind` of its legend entry.
    fn class(self) -> &'static str {
        match self {
            Kind::Start => "start",
            Kind::Path => "path",
            Kind::Pick => "pick",
            Kind::Release => "release",
            Kind::Chosen => "chosen",
            Kind::Candidate => "candidate",
            Kind::Goal => "goal",
            Kind::Avoid => "avoid",
            Kind::Obstacle => "obstacle",
            Kind::Furniture => "furniture",
            Kind::Object => "object",
        }
    }

    /// What its legend entry says.
    fn meaning(self, theta: f64) -> String {
        match self {
            Kind::Start => "robot start, arrow = heading".to_owned(),
            Kind::Path => "path of a navigation step (badge = step number)".to_owned(),
            Kind::Pick => "pick (step number)".to_owned(),
            Kind::Release => "release (step number)".to_owned(),
            Kind::Chosen => "chosen target of a step (labelled by id)".to_owned(),
            Kind::Candidate => "other candidate a referent matched (labelled by id)".to_owned(),
            Kind::Goal => format!("goal region: within θ = {theta:.2} m of a chosen target"),
            Kind::Avoid => "avoid zone: within θ of what the task forbids being near".to_owned(),
            Kind::Obstacle => "wall or obstacle".to_owned(),
            Kind::Furniture => "object that blocks the robot".to_owned(),
            Kind::Object => "object that does not block the robot".to_owned(),
        }
    }

    /// Its legend swatch, centred at `(cx, cy)`.
    fn swatch(self, cx: f64, cy: f64) -> String {
        let rect = |fill: &str, stroke: &str, extra: &str| {
            format!(
                r#"<rect x="{:.1}" y="{:.1}" width="14" height="10" fill="{fill}" stroke="{stroke}"{extra}/>"#,
                cx - 7.0,
                cy - 5.0
            )
        };
        let disc = |colour: &str, opacity: &str, dash: &str| {
            format!(
                r#"<circle cx="{cx:.1}" cy="{cy:.1}" r="6" fill="{colour}" fill-opacity="{opacity}" stroke="{colour}"{dash}/>"#
            )
        };
        match self {
            Kind::Start => format!(
                r#"<circle cx="{cx:.1}" cy="{cy:.1}" r="5" fill="none" stroke="{PATH_BLUE}" stroke-width="2"/><polygon points="{},{cy:.1} {},{} {},{}" fill="{PATH_BLUE}"/>"#,
                cx + 9.0,
                cx + 3.0,
                cy - 4.0,
                cx + 3.0,
                cy + 4.0
            ),
            Kind::Path => format!(
                r#"<line x1="{:.1}" y1="{cy:.1}" x2="{:.1}" y2="{cy:.1}" stroke="{PATH_BLUE}" stroke-width="2.5"/>"#,
                cx - 8.0,
                cx + 8.0
            ),
            Kind::Pick => disc(PICK_PURPLE, "1", ""),
            Kind::Release => disc(AVOID_RED, "1", ""),
            Kind::Chosen => rect(GOAL_GREEN, CHOSEN_OUTLINE, r#" stroke-width="3""#),
            Kind::Candidate => rect(
                OBJECT_BLUE,
                OTHER_AMBER,
                r#" stroke-width="2" stroke-dasharray="3 2""#,
            ),
            Kind::Goal => disc(GOAL_GREEN, "0.2", r#" stroke-dasharray="3 2""#),
            Kind::Avoid => disc(AVOID_RED, "0.25", ""),
            Kind::Obstacle => rect(OBSTACLE_GREY, OBSTACLE_GREY, ""),
            Kind::Furniture => rect(FURNITURE_TAN, "#555", r#" stroke-width="0.5""#),
            Kind::Object => rect(OBJECT_BLUE, "#555", r#" stroke-width="0.5""#),
        }
    }
}

/// What the plan and its formula make of the scene's objects.
struct Roles<'p> {
    /// The steps' targets.
    chosen: Vec<&'p str>,
    /// The other instances of the referents the formula seeks.
    candidates: Vec<&'p str>,
    /// Every instance of a referent the formula forbids being near, with its centre.
    avoided: Vec<(&'p str, [f64; 3])>,
}

impl<'p> Roles<'p> {
    fn of(plan: &'p Plan, formula: &Formula<Atom>) -> Self {
        let nnf = limp_ltl::to_nnf(formula);
        let mut literals = Vec::new();
        collect_literals(&nnf, true, &mut literals);
        let mut sought: Vec<String> = Vec::new();
        let mut forbidden: Vec<String> = Vec::new();
        for (positive, atom) in literals {
            match (positive, atom) {
                (true, Atom::Prop(p)) => sought.push(p.clone()),
                (true, Atom::Skill(s)) => sought.extend(s.args.iter().map(ToString::to_string)),
                (false, Atom::Prop(p)) => forbidden.push(p.clone()),
                (false, Atom::Skill(s)) if s.skill == limp_ltl::Skill::Near => {
                    forbidden.extend(s.args.iter().map(ToString::to_string));
                }
                (false, Atom::Skill(_)) => {}
            }
        }
        let chosen: Vec<&str> = plan
            .steps
            .iter()
            .filter_map(|st| st.target_id.as_deref())
            .collect();
        let mut candidates = Vec::new();
        let mut avoided = Vec::new();
        for r in &plan.referents {
            for inst in &r.resolved {
                let id = inst.id.as_str();
                if sought.contains(&r.crd) && !chosen.contains(&id) && !candidates.contains(&id) {
                    candidates.push(id);
                }
                if forbidden.contains(&r.crd) && !avoided.iter().any(|(a, _)| *a == id) {
                    avoided.push((id, inst.position));
                }
            }
        }
        Self {
            chosen,
            candidates,
            avoided,
        }
    }
}

/// The literals of a formula in negation normal form, each with whether it is positive.
fn collect_literals<'f>(f: &'f Formula<Atom>, positive: bool, out: &mut Vec<(bool, &'f Atom)>) {
    match f {
        Formula::Bool(_) => {}
        Formula::Atom(a) => out.push((positive, a)),
        Formula::Unary(UnaryOp::Not, g) => collect_literals(g, !positive, out),
        Formula::Unary(_, g) => collect_literals(g, positive, out),
        Formula::Binary(_, l, r) => {
            collect_literals(l, positive, out);
            collect_literals(r, positive, out);
        }
    }
}

/// A badge: its centre in pixels, its step number (1-based) and the step's kind.
type Badge = ([f64; 2], usize, Kind);

/// The SVG document of `plan` (for `formula`, its directions read in `frame`) drawn over
/// `scene`.
pub fn plan_svg(scene: &Scene, plan: &Plan, formula: &Formula<Atom>, frame: FrameChoice) -> String {
    let roles = Roles::of(plan, formula);
    let mut c = Canvas::new(scene);
    let width = c.map_w + 2.0 * MARGIN;
    c.open("free-space");
    let _ = writeln!(
        c.svg,
        r##"<rect class="free-space" x="{MARGIN:.1}" y="{MARGIN:.1}" width="{:.1}" height="{:.1}" fill="#f7f7f2" stroke="#999" stroke-width="1"/>"##,
        c.map_w, c.map_h
    );
    c.open("obstacles");
    c.obstacles(scene);
    c.zones(scene, plan.near_threshold, &roles);
    c.open("paths");
    let badges = c.paths(scene, plan);
    c.open("objects");
    c.objects(scene, &roles);
    c.open("markers");
    let placed = c.markers(scene, &badges);
    c.open("labels");
    let glyph = [
        MARGIN + c.map_w - GLYPH_W - 4.0,
        MARGIN + 4.0,
        MARGIN + c.map_w - 4.0,
        MARGIN + 4.0 + GLYPH_H,
    ];
    c.labels(scene, &roles, &placed, glyph);
    c.open("frame");
    frame_glyph(&mut c.svg, glyph, frame, scene.robot().yaw);
    c.open("legend");
    let caption = caption_lines(plan, frame, width - 2.0 * MARGIN);
    let height = c.legend(&caption, plan.near_threshold, width);
    c.svg.push_str("</g>\n");

    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif">"#
    );
    let _ = writeln!(
        out,
        r##"<rect width="100%" height="100%" fill="#ffffff"/>"##
    );
    out.push_str(&c.svg);
    out.push_str("</svg>\n");
    out
}

/// The drawing under way: where the map lies on the page, the layers drawn so far and
/// the kinds of mark they show.
struct Canvas {
    /// The map's left edge and top, metres (map frame).
    min_x: f64,
    max_y: f64,
    /// The map's size, pixels.
    map_w: f64,
    map_h: f64,
    /// The layers so far, each a `<g id>`, the last one open.
    svg: String,
    /// The kinds of mark drawn, in drawing order.
    kinds: Vec<Kind>,
}

impl Canvas {
    fn new(scene: &Scene) -> Self {
        let b = scene.bounds();
        Self {
            min_x: b.min.x,
            max_y: b.max.y,
            map_w: (b.max.x - b.min.x) * SCALE,
            map_h: (b.max.y - b.min.y) * SCALE,
            svg: String::new(),
            kinds: Vec::new(),
        }
    }

    /// Pixel column of map x.
    fn x(&self, v: f64) -> f64 {
        MARGIN + (v - self.min_x) * SCALE
    }

    /// Pixel row of map y (the map's y points up, SVG's down).
    fn y(&self, v: f64) -> f64 {
        MARGIN + (self.max_y - v) * SCALE
    }

    /// Records that a mark of `kind` is drawn.
    fn note(&mut self, kind: Kind) {
        if !self.kinds.contains(&kind) {
            self.kinds.push(kind);
        }
    }

    /// Closes the open layer, if any, and opens the layer `id`.
    fn open(&mut self, id: &str) {
        if !self.svg.is_empty() {
            self.svg.push_str("</g>\n");
        }
        let _ = writeln!(self.svg, r#"<g id="{id}">"#);
    }

    fn obstacles(&mut self, scene: &Scene) {
        for o in scene.obstacles() {
            let a = o.aabb;
            let (x, y) = (self.x(a.min.x), self.y(a.max.y));
            self.note(Kind::Obstacle);
            let _ = writeln!(
                self.svg,
                r#"<rect class="obstacle" x="{x:.1}" y="{y:.1}" width="{:.1}" height="{:.1}" fill="{OBSTACLE_GREY}"/>"#,
                (a.max.x - a.min.x) * SCALE,
                (a.max.y - a.min.y) * SCALE
            );
        }
    }

    /// The goal regions, then the avoid zones: θ discs (θ = `near` metres).
    fn zones(&mut self, scene: &Scene, near: f64, roles: &Roles<'_>) {
        let r = near * SCALE;
        self.open("goal-regions");
        for id in &roles.chosen {
            let Some(obj) = scene.objects().iter().find(|o| o.id == *id) else {
                continue;
            };
            let (x, y) = (self.x(obj.center.x), self.y(obj.center.y));
            self.note(Kind::Goal);
            let _ = writeln!(
                self.svg,
                r#"<circle class="goal" data-id="{}" cx="{x:.1}" cy="{y:.1}" r="{r:.1}" fill="{GOAL_GREEN}" fill-opacity="0.13" stroke="{GOAL_GREEN}" stroke-dasharray="6 4" stroke-width="1.5"/>"#,
                escape(id)
            );
        }
        self.open("avoid-zones");
        for (id, p) in &roles.avoided {
            let (x, y) = (self.x(p[0]), self.y(p[1]));
            self.note(Kind::Avoid);
            let _ = writeln!(
                self.svg,
                r#"<circle class="avoid" data-id="{}" cx="{x:.1}" cy="{y:.1}" r="{r:.1}" fill="{AVOID_RED}" fill-opacity="0.18" stroke="{AVOID_RED}" stroke-width="1.5"/>"#,
                escape(id)
            );
        }
    }

    /// Each navigation step's path from where the robot was; returns every step's badge
    /// (a path's at its middle, a skill's where the robot stands).
    fn paths(&mut self, scene: &Scene, plan: &Plan) -> Vec<Badge> {
        let start = scene.robot().start;
        let mut last = [self.x(start.x), self.y(start.y)];
        let mut badges = Vec::new();
        for (k, step) in plan.steps.iter().enumerate() {
            if let Some(path) = &step.path {
                let mut pixels = vec![last];
                pixels.extend(path.iter().map(|p| [self.x(p[0]), self.y(p[1])]));
                if let Some(&p) = pixels.last() {
                    last = p;
                }
                let points: Vec<String> = pixels
                    .iter()
                    .map(|p| format!("{:.1},{:.1}", p[0], p[1]))
                    .collect();
                self.note(Kind::Path);
                let _ = writeln!(
                    self.svg,
                    r#"<polyline class="path" points="{}" fill="none" stroke="{PATH_BLUE}" stroke-width="2.5" stroke-linejoin="round"/>"#,
                    points.join(" ")
                );
                badges.push((midpoint(&pixels), k + 1, Kind::Path));
            } else {
                let kind = match step.skill {
                    StepSkill::Pick => Kind::Pick,
                    _ => Kind::Release,
                };
                badges.push((last, k + 1, kind));
            }
        }
        badges
    }

    /// Every object's box, styled by its role.
    fn objects(&mut self, scene: &Scene, roles: &Roles<'_>) {
        for obj in scene.objects() {
            let (w, h) = obj.size.map_or((0.2, 0.2), |sz| (sz.x, sz.y));
            let id = obj.id.as_str();
            let kind = if roles.chosen.contains(&id) {
                Kind::Chosen
            } else if roles.candidates.contains(&id) {
                Kind::Candidate
            } else if obj.obstacle {
                Kind::Furniture
            } else {
                Kind::Object
            };
            let base = if obj.obstacle {
                FURNITURE_TAN
            } else {
                OBJECT_BLUE
            };
            let style = match kind {
                Kind::Chosen => {
                    format!(r#"fill="{GOAL_GREEN}" stroke="{CHOSEN_OUTLINE}" stroke-width="3""#)
                }
                Kind::Candidate => format!(
                    r#"fill="{base}" stroke="{OTHER_AMBER}" stroke-width="2" stroke-dasharray="4 3""#
                ),
                _ => format!(r##"fill="{base}" stroke="#555" stroke-width="0.5""##),
            };
            let (x, y) = (
                self.x(obj.center.x - w / 2.0),
                self.y(obj.center.y + h / 2.0),
            );
            self.note(kind);
            let _ = writeln!(
                self.svg,
                r#"<rect class="{}" data-id="{}" x="{x:.1}" y="{y:.1}" width="{:.1}" height="{:.1}" {style}><title>{} ({})</title></rect>"#,
                kind.class(),
                escape(id),
                (w * SCALE).max(3.0),
                (h * SCALE).max(3.0),
                escape(&obj.label),
                escape(id)
            );
        }
    }

    /// The start with its heading, then the badges; badges at one spot (a skill right
    /// after the walk to it) fan out sideways. Returns where the badges went.
    fn markers(&mut self, scene: &Scene, badges: &[Badge]) -> Vec<[f64; 2]> {
        let robot = scene.robot();
        let (sx, sy) = (self.x(robot.start.x), self.y(robot.start.y));
        let r = robot.radius * SCALE;
        let (hx, hy) = (robot.yaw.cos(), -robot.yaw.sin());
        let at = |d: f64, side: f64| (sx + d * hx - side * hy, sy + d * hy + side * hx);
        let (tip, left, right) = (at(r + 9.0, 0.0), at(r - 3.0, 6.0), at(r - 3.0, -6.0));
        self.note(Kind::Start);
        let _ = writeln!(
            self.svg,
            r#"<circle class="start" cx="{sx:.1}" cy="{sy:.1}" r="{r:.1}" fill="none" stroke="{PATH_BLUE}" stroke-width="2"/>"#
        );
        let _ = writeln!(
            self.svg,
            r#"<polygon class="start" points="{:.1},{:.1} {:.1},{:.1} {:.1},{:.1}" fill="{PATH_BLUE}"><title>start heading {:.3} rad</title></polygon>"#,
            tip.0, tip.1, left.0, left.1, right.0, right.1, robot.yaw
        );
        let mut placed: Vec<[f64; 2]> = Vec::new();
        for (centre, number, kind) in badges {
            let mut c = *centre;
            while placed
                .iter()
                .any(|p| (p[0] - c[0]).hypot(p[1] - c[1]) < 18.0)
            {
                c[0] += 20.0;
            }
            placed.push(c);
            let colour = match kind {
                Kind::Path => PATH_BLUE,
                Kind::Pick => PICK_PURPLE,
                _ => AVOID_RED,
            };
            self.note(*kind);
            let _ = writeln!(
                self.svg,
                r##"<g class="badge"><circle class="{}" cx="{:.1}" cy="{:.1}" r="9" fill="{colour}" stroke="#fff" stroke-width="1.5"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle" fill="#fff" font-weight="bold">{number}</text></g>"##,
                kind.class(),
                c[0],
                c[1],
                c[0],
                c[1] + 4.0,
            );
        }
        placed
    }

    /// Labels: `start`, the chosen targets, the other candidates, the avoided instances,
    /// then the rest; a label that would overlap a placed one, a badge (at `placed`), the
    /// start or the frame glyph's box `glyph` is left out (its object keeps its tooltip).
    /// A chosen target's or candidate's label (its id) also tries places further out and,
    /// failing those, may cover a badge or the start label (never another label or the
    /// glyph): every one is named.
    fn labels(&mut self, scene: &Scene, roles: &Roles<'_>, placed: &[[f64; 2]], glyph: LabelBox) {
        let mut marks: Vec<LabelBox> = placed
            .iter()
            .map(|c| [c[0] - 10.0, c[1] - 10.0, c[0] + 10.0, c[1] + 10.0])
            .collect();
        let start = scene.robot().start;
        let (sx, sy) = (self.x(start.x), self.y(start.y));
        let _ = writeln!(
            self.svg,
            r#"<text x="{:.1}" y="{:.1}" font-size="11" fill="{PATH_BLUE}">start</text>"#,
            sx + 8.0,
            sy + 18.0
        );
        marks.push([sx + 8.0, sy + 8.0, sx + 8.0 + 5.0 * LABEL_CHAR, sy + 20.0]);
        let mut taken: Vec<LabelBox> = vec![glyph];
        let tier = |id: &str| {
            if roles.chosen.contains(&id) {
                0
            } else if roles.candidates.contains(&id) {
                1
            } else if roles.avoided.iter().any(|(a, _)| *a == id) {
                2
            } else {
                3
            }
        };
        let mut order: Vec<_> = scene.objects().iter().collect();
        order.sort_by_key(|o| tier(&o.id));
        let (map_w, map_h) = (self.map_w, self.map_h);
        for obj in order {
            let tier = tier(&obj.id);
            let named = tier <= 1;
            let text = if named { &obj.id } else { &obj.label };
            #[allow(clippy::cast_precision_loss, reason = "short labels")]
            let half = text.chars().count() as f64 * LABEL_CHAR / 2.0;
            let x = self.x(obj.center.x);
            let at = |dx: f64| (x + dx).clamp(MARGIN + half + EDGE, MARGIN + map_w - half - EDGE);
            let base = self.y(obj.center.y) - 4.0;
            let mut spots = vec![
                (at(0.0), base),
                (at(0.0), base + 14.0),
                (at(0.0), base - 12.0),
            ];
            if named {
                for dy in [26.0, -24.0] {
                    spots.push((at(0.0), base + dy));
                }
                for dx in [-(half + 14.0), half + 14.0] {
                    for dy in [0.0, 14.0, -12.0] {
                        spots.push((at(dx), base + dy));
                    }
                }
            }
            let fits = |&(cx, ty): &(f64, f64), avoid_marks: bool| {
                let bx = [cx - half, ty - 9.0, cx + half, ty + 2.0];
                bx[1] >= MARGIN
                    && bx[3] <= MARGIN + map_h
                    && !taken.iter().any(|t| overlaps(t, &bx))
                    && !(avoid_marks && marks.iter().any(|t| overlaps(t, &bx)))
            };
            let spot = spots.iter().find(|c| fits(c, true)).or_else(|| {
                if named {
                    spots.iter().find(|c| fits(c, false))
                } else {
                    None
                }
            });
            let Some(&(cx, ty)) = spot else {
                continue;
            };
            taken.push([cx - half, ty - 9.0, cx + half, ty + 2.0]);
            let (weight, fill) = match tier {
                0 => ("bold", "#111"),
                1 => ("normal", "#7a4a00"),
                _ => ("normal", "#555"),
            };
            let _ = writeln!(
                self.svg,
                r#"<text class="label" data-id="{}" x="{cx:.1}" y="{ty:.1}" font-size="10" text-anchor="middle" fill="{fill}" font-weight="{weight}">{}</text>"#,
                escape(&obj.id),
                escape(text)
            );
        }
    }

    /// The caption lines, then a legend entry per kind of mark drawn, in rows no wider
    /// than the page's `width`; returns the page height they need.
    fn legend(&mut self, caption: &[(String, bool)], near: f64, width: f64) -> f64 {
        let mut ty = MARGIN + self.map_h + 2.0 * MARGIN;
        for (text, bold) in caption {
            let weight = if *bold { "bold" } else { "normal" };
            let _ = writeln!(
                self.svg,
                r##"<text x="{MARGIN:.1}" y="{ty:.1}" font-size="12" fill="#222" font-weight="{weight}">{}</text>"##,
                escape(text)
            );
            ty += LINE;
        }
        self.kinds.sort();
        let mut lx = MARGIN;
        for kind in &self.kinds {
            let text = kind.meaning(near);
            #[allow(clippy::cast_precision_loss, reason = "short text")]
            let advance = text.chars().count() as f64 * CAPTION_CHAR + 40.0;
            if lx > MARGIN && lx + advance > width - MARGIN {
                lx = MARGIN;
                ty += LINE;
            }
            let _ = writeln!(
                self.svg,
                r##"<g class="legend-item" data-kind="{}">{}<text x="{:.1}" y="{ty:.1}" font-size="12" fill="#222">{}</text></g>"##,
                kind.class(),
                kind.swatch(lx + 7.0, ty - 4.0),
                lx + 20.0,
                escape(&text)
            );
            lx += advance;
        }
        ty + LINE
    }
}

/// Draws into `s` the axes of the comparators' frame in the box `glyph`: the viewer
/// frame turned by the robot's start heading `yaw` (x forward, y left), or the map's.
fn frame_glyph(s: &mut String, glyph: LabelBox, frame: FrameChoice, yaw: f64) {
    let (title, sub, angle) = match frame {
        FrameChoice::Viewer => ("viewer frame", "x forward, y left", yaw),
        FrameChoice::Map => ("map frame", "x and y of the map", 0.0),
    };
    let _ = writeln!(
        s,
        r##"<rect x="{:.1}" y="{:.1}" width="{GLYPH_W:.1}" height="{GLYPH_H:.1}" fill="#ffffff" fill-opacity="0.85" stroke="#999" stroke-width="0.5"/>"##,
        glyph[0], glyph[1]
    );
    let cx = (glyph[0] + glyph[2]) / 2.0;
    for (k, text) in [title, sub].iter().enumerate() {
        #[allow(clippy::cast_precision_loss, reason = "two lines")]
        let ty = glyph[1] + 12.0 + 11.0 * k as f64;
        let _ = writeln!(
            s,
            r##"<text x="{cx:.1}" y="{ty:.1}" font-size="10" text-anchor="middle" fill="#222">{text}</text>"##
        );
    }
    let origin = (cx, glyph[1] + 28.0 + (GLYPH_H - 28.0) / 2.0);
    for (name, a) in [("x", angle), ("y", angle + std::f64::consts::FRAC_PI_2)] {
        // Map angles turn anticlockwise; SVG's y points down.
        let (dx, dy) = (a.cos(), -a.sin());
        let end = (origin.0 + AXIS * dx, origin.1 + AXIS * dy);
        let head = |side: f64| {
            (
                end.0 - 7.0 * dx - side * 4.0 * dy,
                end.1 - 7.0 * dy + side * 4.0 * dx,
            )
        };
        let (l, r) = (head(1.0), head(-1.0));
        let _ = writeln!(
            s,
            r##"<g class="axis" data-axis="{name}"><line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#222" stroke-width="1.5"/><polygon points="{:.1},{:.1} {:.1},{:.1} {:.1},{:.1}" fill="#222"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle" fill="#222" font-weight="bold">{name}</text></g>"##,
            origin.0,
            origin.1,
            end.0,
            end.1,
            end.0,
            end.1,
            l.0,
            l.1,
            r.0,
            r.1,
            origin.0 + (AXIS + 9.0) * dx,
            origin.1 + (AXIS + 9.0) * dy + 4.0
        );
    }
}

/// The caption below the map, each line with whether it is bold, wrapped to `width`
/// pixels; the last lines say how the directions are read in `frame`.
fn caption_lines(plan: &Plan, frame: FrameChoice, width: f64) -> Vec<(String, bool)> {
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a positive pixel width"
    )]
    let columns = ((width / CAPTION_CHAR) as usize).max(20);
    let verdict = if plan.verified {
        "verified"
    } else {
        "NOT verified"
    };
    let mut lines = vec![(
        format!(
            "{} — {} steps, {:.2} m — {verdict}",
            plan.scene,
            plan.steps.len(),
            plan.total_length_m
        ),
        true,
    )];
    if let Some(instruction) = &plan.instruction {
        lines.extend(
            wrap(&format!("“{instruction}”"), columns)
                .into_iter()
                .map(|l| (l, false)),
        );
    }
    lines.extend(wrap(&plan.formula, columns).into_iter().map(|l| (l, false)));
    for (k, step) in plan.steps.iter().enumerate() {
        lines.push((format!("{}. {}", k + 1, step_label(step)), false));
    }
    let directions = match frame {
        FrameChoice::Viewer => {
            "Directions are read in the viewer frame (the robot's start pose, top right):"
        }
        FrameChoice::Map => "Directions are read in the map frame (top right):",
    };
    let rule = format!(
        "{directions} in front of = smaller x, behind = larger x, left of = larger y, \
         right of = smaller y."
    );
    lines.extend(wrap(&rule, columns).into_iter().map(|l| (l, false)));
    lines
}

/// Splits `text` into lines of at most `columns` characters, at spaces where possible.
fn wrap(text: &str, columns: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let mut word = word.to_string();
        while word.chars().count() > columns {
            let head: String = word.chars().take(columns).collect();
            word = word.chars().skip(columns).collect();
            if !line.is_empty() {
                lines.push(std::mem::take(&mut line));
            }
            lines.push(head);
        }
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > columns {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(&word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// The point halfway along a polyline (by length).
fn midpoint(points: &[[f64; 2]]) -> [f64; 2] {
    let length = |a: &[f64; 2], b: &[f64; 2]| (b[0] - a[0]).hypot(b[1] - a[1]);
    let total: f64 = points.windows(2).map(|w| length(&w[0], &w[1])).sum();
    let mut left = total / 2.0;
    for w in points.windows(2) {
        let l = length(&w[0], &w[1]);
        if l >= left && l > 0.0 {
            let t = left / l;
            return [
                w[0][0] + t * (w[1][0] - w[0][0]),
                w[0][1] + t * (w[1][1] - w[0][1]),
            ];
        }
        left -= l;
    }
    points.last().copied().unwrap_or([0.0, 0.0])
}

fn overlaps(a: &LabelBox, b: &LabelBox) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Escapes text for XML.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_breaks_at_spaces_and_splits_overlong_words() {
        assert_eq!(wrap("a bb ccc dddd", 6), vec!["a bb", "ccc", "dddd"]);
        assert_eq!(wrap("abcdefghij k", 4), vec!["abcd", "efgh", "ij k"]);
        assert_eq!(wrap("", 4), Vec::<String>::new());
    }

    #[test]
    fn midpoint_is_halfway_by_length() {
        // An L: 3 right then 1 up; total 4, halfway is 2 along the first leg.
        assert_eq!(midpoint(&[[0.0, 0.0], [3.0, 0.0], [3.0, 1.0]]), [2.0, 0.0]);
        assert_eq!(midpoint(&[[1.0, 1.0]]), [1.0, 1.0]);
    }

    #[test]
    fn literals_keep_their_sign_through_negation_normal_form() {
        let f = limp_ltl::parse("F near[a] & G !near[b] & !(pick[c] U p)").unwrap();
        let nnf = limp_ltl::to_nnf(&f);
        let mut literals = Vec::new();
        collect_literals(&nnf, true, &mut literals);
        let signs: Vec<(bool, String)> = literals
            .iter()
            .map(|(positive, atom)| (*positive, atom.to_string()))
            .collect();
        assert_eq!(
            signs,
            vec![
                (true, "near[a]".to_owned()),
                (false, "near[b]".to_owned()),
                (false, "pick[c]".to_owned()),
                (false, "p".to_owned()),
            ]
        );
    }
}
