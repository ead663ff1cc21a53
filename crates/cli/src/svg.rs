//! `limp plan --svg`: a top-down picture of a plan a person can read at a glance —
//! walls and furniture, the θ discs of the step targets (goal regions, green) and of the
//! formula's other referents (amber, e.g. places to avoid), the robot's start, the path
//! with a numbered badge per step, object labels placed so that none overlap (the plan's
//! targets first), and below the map the instruction, the formula, the steps in words
//! and a legend.

use std::fmt::Write as _;

use limp_pipeline::{Plan, step_label};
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

const PATH_BLUE: &str = "#1f4e9c";
const GOAL_GREEN: &str = "#2e8b57";
const OTHER_AMBER: &str = "#e08e0b";

/// A placed label's box, pixels: `[x0, y0, x1, y1]`.
type LabelBox = [f64; 4];

/// The SVG document of `plan` drawn over `scene`.
pub fn plan_svg(scene: &Scene, plan: &Plan) -> String {
    let b = scene.bounds();
    let map_w = (b.max.x - b.min.x) * SCALE;
    let map_h = (b.max.y - b.min.y) * SCALE;
    let width = map_w + 2.0 * MARGIN;
    let caption = caption_lines(plan, width - 2.0 * MARGIN);
    #[allow(clippy::cast_precision_loss, reason = "a few caption lines")]
    let height = map_h + 2.0 * MARGIN + LINE * (caption.len() as f64 + 3.0);
    // Map frame (y up) to SVG (y down).
    let x = |v: f64| MARGIN + (v - b.min.x) * SCALE;
    let y = |v: f64| MARGIN + (b.max.y - v) * SCALE;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    let _ = writeln!(
        s,
        r##"<rect x="{MARGIN:.1}" y="{MARGIN:.1}" width="{map_w:.1}" height="{map_h:.1}" fill="#f7f7f2" stroke="#999" stroke-width="1"/>"##
    );
    for o in scene.obstacles() {
        let a = o.aabb;
        let _ = writeln!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="#444"/>"##,
            x(a.min.x),
            y(a.max.y),
            (a.max.x - a.min.x) * SCALE,
            (a.max.y - a.min.y) * SCALE
        );
    }
    let targets: Vec<&str> = plan
        .steps
        .iter()
        .filter_map(|st| st.target_id.as_deref())
        .collect();
    let referenced: Vec<&str> = plan
        .referents
        .iter()
        .flat_map(|r| r.resolved.iter().map(|i| i.id.as_str()))
        .collect();
    let theta = plan.near_threshold * SCALE;
    for r in &plan.referents {
        for inst in &r.resolved {
            let colour = if targets.contains(&inst.id.as_str()) {
                GOAL_GREEN
            } else {
                OTHER_AMBER
            };
            let _ = writeln!(
                s,
                r#"<circle cx="{:.1}" cy="{:.1}" r="{theta:.1}" fill="{colour}" fill-opacity="0.13" stroke="{colour}" stroke-dasharray="6 4" stroke-width="1.5"/>"#,
                x(inst.position[0]),
                y(inst.position[1])
            );
        }
    }
    for obj in scene.objects() {
        let (w, h) = obj.size.map_or((0.2, 0.2), |sz| (sz.x, sz.y));
        let fill = if obj.obstacle { "#b7a98b" } else { "#6fa8dc" };
        let _ = writeln!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{fill}" stroke="#555" stroke-width="0.5"><title>{} ({})</title></rect>"##,
            x(obj.center.x - w / 2.0),
            y(obj.center.y + h / 2.0),
            (w * SCALE).max(3.0),
            (h * SCALE).max(3.0),
            escape(&obj.label),
            escape(&obj.id)
        );
    }

    // The path and the start.
    let start = scene.robot().start;
    let _ = writeln!(
        s,
        r##"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="none" stroke="{PATH_BLUE}" stroke-width="2"/>"##,
        x(start.x),
        y(start.y),
        scene.robot_radius() * SCALE,
    );
    let mut last = (start.x, start.y);
    // Badges: (centre in pixels, number, colour), placed after the paths.
    let mut badges: Vec<([f64; 2], usize, &str)> = Vec::new();
    for (k, step) in plan.steps.iter().enumerate() {
        if let Some(path) = &step.path {
            let mut pixels = vec![[x(last.0), y(last.1)]];
            pixels.extend(path.iter().map(|p| [x(p[0]), y(p[1])]));
            if let Some(p) = path.last() {
                last = (p[0], p[1]);
            }
            let points: Vec<String> = pixels
                .iter()
                .map(|p| format!("{:.1},{:.1}", p[0], p[1]))
                .collect();
            let _ = writeln!(
                s,
                r##"<polyline points="{}" fill="none" stroke="{PATH_BLUE}" stroke-width="2.5" stroke-linejoin="round"/>"##,
                points.join(" ")
            );
            badges.push((midpoint(&pixels), k + 1, PATH_BLUE));
        } else {
            let colour = match step.skill {
                StepSkill::Pick => "#8e44ad",
                _ => "#c0392b",
            };
            badges.push(([x(last.0), y(last.1)], k + 1, colour));
        }
    }
    // Badges at one spot (a skill right after the walk to it) fan out sideways.
    let mut placed: Vec<[f64; 2]> = Vec::new();
    for (centre, number, colour) in &badges {
        let mut c = *centre;
        while placed
            .iter()
            .any(|p| (p[0] - c[0]).hypot(p[1] - c[1]) < 18.0)
        {
            c[0] += 20.0;
        }
        placed.push(c);
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="9" fill="{colour}" stroke="#fff" stroke-width="1.5"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle" fill="#fff" font-weight="bold">{number}</text>"##,
            c[0],
            c[1],
            c[0],
            c[1] + 4.0,
        );
    }

    // Labels: the plan's targets, then its other referents, then the rest; a label that
    // would overlap a placed one, a badge or the start is left out (its object keeps its
    // tooltip). A target's label also tries places further out and, failing those, may
    // cover a badge or the start label (never another label): every target is named.
    let mut marks: Vec<LabelBox> = placed
        .iter()
        .map(|c| [c[0] - 10.0, c[1] - 10.0, c[0] + 10.0, c[1] + 10.0])
        .collect();
    let (sx, sy) = (x(start.x), y(start.y));
    let _ = writeln!(
        s,
        r##"<text x="{:.1}" y="{:.1}" font-size="11" fill="{PATH_BLUE}">start</text>"##,
        sx + 8.0,
        sy + 18.0
    );
    marks.push([sx + 8.0, sy + 8.0, sx + 8.0 + 5.0 * LABEL_CHAR, sy + 20.0]);
    let mut taken: Vec<LabelBox> = Vec::new();
    let mut order: Vec<_> = scene.objects().iter().collect();
    order.sort_by_key(|o| {
        (
            !targets.contains(&o.id.as_str()),
            !referenced.contains(&o.id.as_str()),
        )
    });
    for obj in order {
        let important = targets.contains(&obj.id.as_str());
        #[allow(clippy::cast_precision_loss, reason = "short labels")]
        let half = obj.label.chars().count() as f64 * LABEL_CHAR / 2.0;
        let at = |dx: f64| {
            (x(obj.center.x) + dx).clamp(MARGIN + half + EDGE, MARGIN + map_w - half - EDGE)
        };
        let base = y(obj.center.y) - 4.0;
        let mut candidates = vec![
            (at(0.0), base),
            (at(0.0), base + 14.0),
            (at(0.0), base - 12.0),
        ];
        if important {
            for dy in [26.0, -24.0] {
                candidates.push((at(0.0), base + dy));
            }
            for dx in [-(half + 14.0), half + 14.0] {
                for dy in [0.0, 14.0, -12.0] {
                    candidates.push((at(dx), base + dy));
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
        let spot = candidates.iter().find(|c| fits(c, true)).or_else(|| {
            if important {
                candidates.iter().find(|c| fits(c, false))
            } else {
                None
            }
        });
        let Some(&(cx, ty)) = spot else {
            continue;
        };
        taken.push([cx - half, ty - 9.0, cx + half, ty + 2.0]);
        let (weight, fill) = if important {
            ("bold", "#111")
        } else {
            ("normal", "#555")
        };
        let _ = writeln!(
            s,
            r##"<text x="{cx:.1}" y="{ty:.1}" font-size="10" text-anchor="middle" fill="{fill}" font-weight="{weight}">{}</text>"##,
            escape(&obj.label)
        );
    }

    // The caption: instruction, formula, steps, legend.
    let mut ty = MARGIN + map_h + 2.0 * MARGIN;
    for (text, bold) in &caption {
        let weight = if *bold { "bold" } else { "normal" };
        let _ = writeln!(
            s,
            r##"<text x="{MARGIN:.1}" y="{ty:.1}" font-size="12" fill="#222" font-weight="{weight}">{}</text>"##,
            escape(text)
        );
        ty += LINE;
    }
    let legend = [
        (GOAL_GREEN, "goal region: within θ of a step's target"),
        (
            OTHER_AMBER,
            "within θ of the formula's other referents (e.g. to avoid)",
        ),
    ];
    let mut lx = MARGIN;
    for (colour, text) in legend {
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="6" fill="{colour}" fill-opacity="0.2" stroke="{colour}" stroke-dasharray="3 2"/><text x="{:.1}" y="{ty:.1}" font-size="12" fill="#222">{}</text>"##,
            lx + 6.0,
            ty - 4.0,
            lx + 16.0,
            escape(text)
        );
        #[allow(clippy::cast_precision_loss, reason = "short text")]
        let advance = text.chars().count() as f64 * CAPTION_CHAR + 40.0;
        lx += advance;
    }
    s.push_str("</svg>\n");
    s
}

/// The caption below the map, each line with whether it is bold, wrapped to `width`
/// pixels.
fn caption_lines(plan: &Plan, width: f64) -> Vec<(String, bool)> {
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
    use limp_pipeline::{FrameChoice, Options, PlanOutcome};
    use quick_xml::events::Event;
    use std::collections::BTreeMap;
    use std::path::Path;

    fn planned() -> (Scene, Plan) {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenes/lab_lounge.json");
        let scene = limp_pipeline::load_scene(&path).unwrap();
        let formula = limp_ltl::parse(
            "F(near[green_plush_toy] & F(pick[green_plush_toy] & F(near[whiteboard] & \
             F release[green_plush_toy, whiteboard]))) & G !near[red_sofa]",
        )
        .unwrap();
        let options = Options {
            frame: FrameChoice::Map,
            ..Options::default()
        };
        let run = limp_pipeline::plan(
            &scene,
            &formula,
            Some("bring the toy to a whiteboard & avoid the <red> sofa"),
            &options,
        )
        .unwrap();
        let PlanOutcome::Planned(plan) = run.outcome else {
            panic!("no plan")
        };
        (scene, plan)
    }

    /// Every element as (name, attributes, text inside), parsed by a real XML parser.
    fn elements(svg: &str) -> Vec<(String, BTreeMap<String, String>, String)> {
        let mut reader = quick_xml::Reader::from_str(svg);
        let mut out: Vec<(String, BTreeMap<String, String>, String)> = Vec::new();
        // Index of the innermost open element, whose text is being read.
        let mut open: Vec<usize> = Vec::new();
        loop {
            let event = reader.read_event().unwrap();
            match event {
                Event::Start(ref e) | Event::Empty(ref e) => {
                    let attrs = e
                        .attributes()
                        .map(|a| {
                            let a = a.unwrap();
                            (
                                String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                                a.unescape_value().unwrap().into_owned(),
                            )
                        })
                        .collect();
                    let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                    out.push((name, attrs, String::new()));
                    if matches!(event, Event::Start(_)) {
                        open.push(out.len() - 1);
                    }
                }
                Event::End(_) => {
                    open.pop();
                }
                Event::Text(t) => {
                    if let Some(&i) = open.last() {
                        out[i].2.push_str(&t.decode().unwrap());
                    }
                }
                Event::GeneralRef(r) => {
                    if let Some(last) = open.last().map(|&i| &mut out[i]) {
                        let entity = String::from_utf8(r.to_vec()).unwrap();
                        last.2.push_str(match entity.as_str() {
                            "amp" => "&",
                            "lt" => "<",
                            "gt" => ">",
                            "quot" => "\"",
                            other => panic!("unknown entity {other}"),
                        });
                    }
                }
                Event::Eof => break,
                _ => {}
            }
        }
        out
    }

    fn num(attrs: &BTreeMap<String, String>, key: &str) -> f64 {
        attrs[key].parse().unwrap()
    }

    #[test]
    fn the_picture_shows_every_step_and_each_path_where_it_lies() {
        let (scene, plan) = planned();
        let svg = plan_svg(&scene, &plan);
        let els = elements(&svg);
        let b = scene.bounds();
        let polylines: Vec<_> = els.iter().filter(|e| e.0 == "polyline").collect();
        let nav: Vec<_> = plan.steps.iter().filter_map(|s| s.path.as_ref()).collect();
        assert_eq!(polylines.len(), nav.len());
        for (line, path) in polylines.iter().zip(&nav) {
            let points: Vec<[f64; 2]> = line.1["points"]
                .split(' ')
                .map(|p| {
                    let (a, b) = p.split_once(',').unwrap();
                    [a.parse().unwrap(), b.parse().unwrap()]
                })
                .collect();
            // The first point is where the robot was; then the step's path, in pixels.
            assert_eq!(points.len(), path.len() + 1);
            for (px, p) in points[1..].iter().zip(path.iter()) {
                assert!((px[0] - (MARGIN + (p[0] - b.min.x) * SCALE)).abs() < 0.06);
                assert!((px[1] - (MARGIN + (b.max.y - p[1]) * SCALE)).abs() < 0.06);
            }
        }
        // One badge per step, numbered 1..n.
        let badges: Vec<&str> = els
            .iter()
            .filter(|e| e.0 == "text" && e.1.get("font-size").map(String::as_str) == Some("11"))
            .map(|e| e.2.as_str())
            .filter(|t| t.parse::<usize>().is_ok())
            .collect();
        let expected: Vec<String> = (1..=plan.steps.len()).map(|k| k.to_string()).collect();
        assert_eq!(badges, expected);
        // The caption names the verdict, the instruction (escaped and read back), the
        // formula and each step's target.
        let caption: String = els
            .iter()
            .filter(|e| e.1.get("font-size").map(String::as_str) == Some("12"))
            .map(|e| e.2.clone())
            .collect::<Vec<_>>()
            .join(" ");
        assert!(caption.contains("— verified"), "{caption}");
        assert!(caption.contains("avoid the <red> sofa"), "{caption}");
        assert!(caption.contains("G !near[red_sofa]"), "{caption}");
        for step in &plan.steps {
            assert!(
                caption.contains(step.target_id.as_deref().unwrap()),
                "{caption}"
            );
        }
    }

    #[test]
    fn labels_stay_inside_the_map_without_overlapping_and_targets_are_bold() {
        let (scene, plan) = planned();
        let els = elements(&plan_svg(&scene, &plan));
        let b = scene.bounds();
        let (w, h) = ((b.max.x - b.min.x) * SCALE, (b.max.y - b.min.y) * SCALE);
        let labels: Vec<_> = els
            .iter()
            .filter(|e| e.0 == "text" && e.1.get("font-size").map(String::as_str) == Some("10"))
            .collect();
        assert!(labels.len() > 20, "most objects keep a label");
        let boxes: Vec<LabelBox> = labels
            .iter()
            .map(|e| {
                #[allow(clippy::cast_precision_loss)]
                let half = e.2.chars().count() as f64 * LABEL_CHAR / 2.0;
                let (x, y) = (num(&e.1, "x"), num(&e.1, "y"));
                [x - half, y - 9.0, x + half, y + 2.0]
            })
            .collect();
        for (i, a) in boxes.iter().enumerate() {
            assert!(
                a[0] >= MARGIN + EDGE - 1e-9 && a[2] <= MARGIN + w - EDGE + 1e-9,
                "{:?} leaves the map",
                labels[i].2
            );
            assert!(
                a[1] >= MARGIN && a[3] <= MARGIN + h,
                "{:?} leaves the map",
                labels[i].2
            );
            for (j, c) in boxes.iter().enumerate().skip(i + 1) {
                assert!(
                    !overlaps(a, c),
                    "{:?} overlaps {:?}",
                    labels[i].2,
                    labels[j].2
                );
            }
        }
        for step in &plan.steps {
            let id = step.target_id.as_deref().unwrap();
            let label = &scene.objects().iter().find(|o| o.id == id).unwrap().label;
            assert!(
                labels
                    .iter()
                    .any(|e| &e.2 == label && e.1["font-weight"] == "bold"),
                "target {id} ({label}) is not labelled in bold"
            );
        }
    }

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
}
