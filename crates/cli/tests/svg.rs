//! `limp plan --svg`, read back with a real XML parser: the layers come in their
//! documented drawing order (avoid zones above the free space), the start marker stands
//! at the robot's start with its heading, the frame glyph shows the viewer frame, a
//! step's chosen target is marked apart from the other candidates of its referent, the
//! legend lists every kind of mark on the map, each path lies where the plan has it and
//! the labels neither overlap nor leave the map.
#![allow(clippy::unwrap_used, missing_docs)]

mod common;
use common::{fixture, plan_fixture, text};

use std::collections::BTreeMap;
use std::f64::consts::FRAC_PI_2;

use quick_xml::events::Event;
use serde_json::Value;

/// The renderer's estimate of the advance of one character of its 10 px label font.
const LABEL_CHAR: f64 = 6.6;

/// The layers, in the documented drawing order.
const LAYERS: [&str; 10] = [
    "free-space",
    "obstacles",
    "goal-regions",
    "avoid-zones",
    "paths",
    "objects",
    "markers",
    "labels",
    "frame",
    "legend",
];

/// The classes that mark a kind of thing on the map, each with a legend entry.
const KINDS: [&str; 11] = [
    "start",
    "path",
    "pick",
    "release",
    "chosen",
    "candidate",
    "goal",
    "avoid",
    "obstacle",
    "furniture",
    "object",
];

/// One element: its name, attributes, the text directly inside and the id of the layer
/// (`<g id>`) it is drawn in.
#[derive(Debug)]
struct Element {
    name: String,
    attrs: BTreeMap<String, String>,
    text: String,
    layer: String,
}

impl Element {
    fn num(&self, key: &str) -> f64 {
        self.attrs[key].parse().unwrap()
    }
    fn class(&self) -> &str {
        self.attrs.get("class").map_or("", String::as_str)
    }
}

/// Every element in document order, parsed by quick-xml.
fn elements(svg: &str) -> Vec<Element> {
    let mut reader = quick_xml::Reader::from_str(svg);
    let mut out: Vec<Element> = Vec::new();
    // Index of each open element, innermost last.
    let mut open: Vec<usize> = Vec::new();
    loop {
        let event = reader.read_event().unwrap();
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let attrs: BTreeMap<String, String> = e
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
                let layer = open
                    .iter()
                    .rev()
                    .map(|&i| &out[i])
                    .find(|p| p.name == "g" && p.attrs.contains_key("id"))
                    .map(|p| p.attrs["id"].clone())
                    .or_else(|| (name == "g").then(|| attrs.get("id").cloned()).flatten())
                    .unwrap_or_default();
                out.push(Element {
                    name,
                    attrs,
                    text: String::new(),
                    layer,
                });
                if matches!(event, Event::Start(_)) {
                    open.push(out.len() - 1);
                }
            }
            Event::End(_) => {
                open.pop();
            }
            Event::Text(t) => {
                if let Some(&i) = open.last() {
                    out[i].text.push_str(&t.decode().unwrap());
                }
            }
            Event::GeneralRef(r) => {
                if let Some(&i) = open.last() {
                    let entity = String::from_utf8(r.to_vec()).unwrap();
                    out[i].text.push_str(match entity.as_str() {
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

/// Plans `formula` in `scene` (with the `extra` arguments) and returns the SVG's
/// elements, the plan JSON and the scene spec.
fn plan_svg(scene: &str, formula: &str, extra: &[&str]) -> (Vec<Element>, Value, Value) {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("plan.svg");
    let json = dir.path().join("plan.json");
    let mut args = vec![
        "--output",
        json.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = plan_fixture(scene, formula, &args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let plan = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let spec = serde_json::from_str(&std::fs::read_to_string(fixture(scene)).unwrap()).unwrap();
    (
        elements(&std::fs::read_to_string(&svg).unwrap()),
        plan,
        spec,
    )
}

/// Map metres to SVG pixels, from the free-space rectangle and the scene's bounds.
struct Pixels {
    x0: f64,
    y0: f64,
    scale: f64,
    min_x: f64,
    max_y: f64,
    width: f64,
    height: f64,
}

impl Pixels {
    fn of(els: &[Element], spec: &Value) -> Self {
        let free = els.iter().find(|e| e.class() == "free-space").unwrap();
        let min_x = spec["bounds"]["min"][0].as_f64().unwrap();
        let max_x = spec["bounds"]["max"][0].as_f64().unwrap();
        let width = free.num("width");
        Self {
            x0: free.num("x"),
            y0: free.num("y"),
            scale: width / (max_x - min_x),
            min_x,
            max_y: spec["bounds"]["max"][1].as_f64().unwrap(),
            width,
            height: free.num("height"),
        }
    }
    fn at(&self, x: f64, y: f64) -> [f64; 2] {
        [
            self.x0 + (x - self.min_x) * self.scale,
            self.y0 + (self.max_y - y) * self.scale,
        ]
    }
}

/// The map angle (anticlockwise from +x) of the pixel vector `from -> to`.
fn angle(from: [f64; 2], to: [f64; 2]) -> f64 {
    (-(to[1] - from[1])).atan2(to[0] - from[0])
}

fn same_angle(a: f64, b: f64) -> bool {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d) < 0.05
}

/// The layers come in the documented order, and the legend has an entry for exactly the
/// kinds of mark drawn on the map.
fn check_layers_and_legend(els: &[Element]) {
    let layers: Vec<&str> = els
        .iter()
        .filter(|e| e.name == "g" && e.attrs.contains_key("id"))
        .map(|e| e.attrs["id"].as_str())
        .collect();
    assert_eq!(layers, LAYERS);
    let drawn: Vec<&str> = KINDS
        .into_iter()
        .filter(|k| els.iter().any(|e| e.layer != "legend" && e.class() == *k))
        .collect();
    let legend: Vec<&str> = els
        .iter()
        .filter(|e| e.class() == "legend-item")
        .map(|e| e.attrs["data-kind"].as_str())
        .collect();
    assert_eq!(
        legend, drawn,
        "the legend lists the kinds on the map, in order"
    );
    // Each entry has its words.
    let texts = els
        .iter()
        .filter(|e| e.layer == "legend" && e.name == "text" && !e.text.is_empty())
        .count();
    assert!(texts >= legend.len());
}

/// Four of home's chairs are candidates and its two sinks are to be avoided.
const HOME_TASK: &str = "F near[chair] & G !near[sink]";

/// The frame glyph is titled `title`, its x axis at map angle `x_angle` and its y axis
/// a quarter turn anticlockwise from it; the caption says how directions read.
fn check_frame(els: &[Element], title: &str, x_angle: f64) {
    let caption: String = els
        .iter()
        .filter(|e| e.layer == "frame" || e.layer == "legend")
        .map(|e| e.text.as_str())
        .collect::<Vec<_>>()
        .join(" ");
    assert!(caption.contains(title), "{caption}");
    assert!(caption.contains("left of = larger y"), "{caption}");
    for (axis, expected) in [("x", x_angle), ("y", x_angle + FRAC_PI_2)] {
        let g = els
            .iter()
            .position(|e| e.attrs.get("data-axis").map(String::as_str) == Some(axis))
            .unwrap();
        let line = &els[g + 1];
        assert_eq!(line.name, "line");
        let a = angle(
            [line.num("x1"), line.num("y1")],
            [line.num("x2"), line.num("y2")],
        );
        assert!(same_angle(a, expected), "axis {axis}: {a}");
    }
}

#[test]
fn under_frame_map_the_glyph_shows_the_map_axes() {
    let (els, _, _) = plan_svg("home", HOME_TASK, &["--frame", "map"]);
    check_layers_and_legend(&els);
    check_frame(&els, "map frame", 0.0);
}

#[test]
fn chosen_targets_candidates_avoid_zones_start_and_viewer_frame_are_drawn_checkably() {
    // Home: four chairs labelled "chair" (the "sofa chair" is outranked by them), two
    // sinks; the robot starts at
    // (3, 1.2) facing +y (yaw π/2).
    let (els, plan, spec) = plan_svg("home", HOME_TASK, &[]);
    check_layers_and_legend(&els);
    let px = Pixels::of(&els, &spec);

    // Avoid zones: one disc per sink, drawn after (above) the free space and the obstacles.
    let index = |pred: &dyn Fn(&Element) -> bool| -> Vec<usize> {
        els.iter()
            .enumerate()
            .filter(|(_, e)| pred(e))
            .map(|(i, _)| i)
            .collect()
    };
    let avoid = index(&|e| e.class() == "avoid");
    let fills = index(&|e| e.layer == "free-space" || e.layer == "obstacles");
    assert!(!fills.is_empty());
    assert!(avoid.iter().all(|a| fills.iter().all(|f| f < a)));
    let mut avoided: Vec<&str> = avoid
        .iter()
        .map(|&i| els[i].attrs["data-id"].as_str())
        .collect();
    avoided.sort_unstable();
    assert_eq!(avoided, ["sink_bathroom", "sink_kitchen"]);
    let theta = plan["near_threshold"].as_f64().unwrap();
    for &i in &avoid {
        assert!((els[i].num("r") - theta * px.scale).abs() < 0.06);
    }

    // The start marker: the footprint at the start, the heading's tip along the yaw.
    let start = &spec["robot"]["start"];
    let yaw = spec["robot"]["yaw"].as_f64().unwrap();
    assert!((yaw - FRAC_PI_2).abs() < 1e-9);
    let at = px.at(start[0].as_f64().unwrap(), start[1].as_f64().unwrap());
    let circle = els
        .iter()
        .find(|e| e.class() == "start" && e.name == "circle")
        .unwrap();
    assert!((circle.num("cx") - at[0]).abs() < 0.06 && (circle.num("cy") - at[1]).abs() < 0.06);
    let arrow = els
        .iter()
        .find(|e| e.class() == "start" && e.name == "polygon")
        .unwrap();
    let tip: Vec<f64> = arrow.attrs["points"]
        .split([' ', ','])
        .take(2)
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(same_angle(angle(at, [tip[0], tip[1]]), yaw), "{tip:?}");

    // The viewer frame: x along the start heading, y a quarter turn anticlockwise.
    check_frame(&els, "viewer frame", yaw);

    // The chosen chair: filled, thick outline; the other three: dashed outlines; all
    // labelled by id, the chosen one in bold.
    let chosen = plan["steps"][0]["target_id"].as_str().unwrap();
    let chairs: Vec<&str> = plan["referents"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["crd"] == "chair")
        .unwrap()["resolved"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["id"].as_str().unwrap())
        .collect();
    assert_eq!(chairs.len(), 4);
    assert!(!chairs.contains(&"sofa_chair_1"));
    assert!(chairs.contains(&chosen));
    let chosen_fill = els.iter().find(|e| e.class() == "chosen").unwrap().attrs["fill"].clone();
    for id in &chairs {
        let rect = els
            .iter()
            .find(|e| e.name == "rect" && e.layer == "objects" && e.attrs["data-id"] == *id)
            .unwrap();
        let label = els
            .iter()
            .find(|e| e.class() == "label" && e.attrs["data-id"] == *id)
            .unwrap_or_else(|| panic!("{id} has no label"));
        assert_eq!(label.text, *id);
        if *id == chosen {
            assert_eq!(rect.class(), "chosen");
            assert!(rect.num("stroke-width") >= 3.0);
            assert!(!rect.attrs.contains_key("stroke-dasharray"));
            assert_eq!(label.attrs["font-weight"], "bold");
        } else {
            assert_eq!(rect.class(), "candidate", "{id}");
            assert!(rect.attrs.contains_key("stroke-dasharray"), "{id}");
            assert_ne!(rect.attrs["fill"], chosen_fill, "{id}");
            assert_eq!(label.attrs["font-weight"], "normal");
        }
    }
    assert_eq!(els.iter().filter(|e| e.class() == "chosen").count(), 1);
    // The goal region is around the chosen chair only.
    let goals: Vec<&str> = els
        .iter()
        .filter(|e| e.class() == "goal")
        .map(|e| e.attrs["data-id"].as_str())
        .collect();
    assert_eq!(goals, [chosen]);
}

#[test]
fn every_step_path_and_skill_is_drawn_where_it_lies_with_labels_apart() {
    let formula = "F(near[green_plush_toy] & F(pick[green_plush_toy] & F(near[whiteboard] & \
                   F release[green_plush_toy, whiteboard]))) & G !near[red_sofa]";
    let (els, plan, spec) = plan_svg(
        "lab_lounge",
        formula,
        &[
            "--instruction",
            "bring the toy to a whiteboard & avoid the <red> sofa",
        ],
    );
    check_layers_and_legend(&els);
    let px = Pixels::of(&els, &spec);
    let steps = plan["steps"].as_array().unwrap();

    // Each navigation step's path, from where the robot was, in pixels.
    let polylines: Vec<&Element> = els
        .iter()
        .filter(|e| e.class() == "path" && e.name == "polyline")
        .collect();
    let paths: Vec<&Vec<Value>> = steps.iter().filter_map(|s| s["path"].as_array()).collect();
    assert_eq!(polylines.len(), paths.len());
    for (line, path) in polylines.iter().zip(&paths) {
        let points: Vec<[f64; 2]> = line.attrs["points"]
            .split(' ')
            .map(|p| {
                let (a, b) = p.split_once(',').unwrap();
                [a.parse().unwrap(), b.parse().unwrap()]
            })
            .collect();
        assert_eq!(points.len(), path.len() + 1);
        for (pixel, p) in points[1..].iter().zip(path.iter()) {
            let want = px.at(p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
            assert!((pixel[0] - want[0]).abs() < 0.06 && (pixel[1] - want[1]).abs() < 0.06);
        }
    }
    // One badge per step, numbered 1..n, of the step's kind.
    let badges: Vec<(&str, &str)> = els
        .iter()
        .enumerate()
        .filter(|(_, e)| e.class() == "badge")
        .map(|(i, _)| (els[i + 1].class(), els[i + 2].text.as_str()))
        .collect();
    let expected: Vec<(String, String)> = steps
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let kind = match s["skill"].as_str().unwrap() {
                "near" | "move" => "path",
                other => other,
            };
            (kind.to_owned(), (k + 1).to_string())
        })
        .collect();
    let badges: Vec<(String, String)> = badges
        .into_iter()
        .map(|(a, b)| (a.to_owned(), b.to_owned()))
        .collect();
    assert_eq!(badges, expected);
    let legend: Vec<&str> = els
        .iter()
        .filter(|e| e.class() == "legend-item")
        .map(|e| e.attrs["data-kind"].as_str())
        .collect();
    for kind in ["pick", "release", "avoid", "goal", "chosen"] {
        assert!(legend.contains(&kind), "{kind}: {legend:?}");
    }

    // The caption names the verdict, the instruction (escaped and read back), the
    // formula and each step's target.
    let caption: String = els
        .iter()
        .filter(|e| e.layer == "legend")
        .map(|e| e.text.clone())
        .collect::<Vec<_>>()
        .join(" ");
    assert!(caption.contains("— verified"), "{caption}");
    assert!(caption.contains("avoid the <red> sofa"), "{caption}");
    assert!(caption.contains("G !near[red_sofa]"), "{caption}");
    for step in steps {
        assert!(
            caption.contains(step["target_id"].as_str().unwrap()),
            "{caption}"
        );
    }

    // Labels stay inside the map, clear of each other and of the frame glyph.
    let labels: Vec<&Element> = els.iter().filter(|e| e.class() == "label").collect();
    assert!(labels.len() > 20, "most objects keep a label");
    let glyph = els
        .iter()
        .find(|e| e.layer == "frame" && e.name == "rect")
        .unwrap();
    let glyph = [
        glyph.num("x"),
        glyph.num("y"),
        glyph.num("x") + glyph.num("width"),
        glyph.num("y") + glyph.num("height"),
    ];
    let boxes: Vec<[f64; 4]> = labels
        .iter()
        .map(|e| {
            #[allow(clippy::cast_precision_loss)]
            let half = e.text.chars().count() as f64 * LABEL_CHAR / 2.0;
            let (x, y) = (e.num("x"), e.num("y"));
            [x - half, y - 9.0, x + half, y + 2.0]
        })
        .collect();
    let overlaps =
        |a: &[f64; 4], b: &[f64; 4]| a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
    for (i, a) in boxes.iter().enumerate() {
        let name = &labels[i].text;
        assert!(
            a[0] >= px.x0 && a[2] <= px.x0 + px.width,
            "{name} leaves the map"
        );
        assert!(
            a[1] >= px.y0 && a[3] <= px.y0 + px.height,
            "{name} leaves the map"
        );
        assert!(!overlaps(a, &glyph), "{name} covers the frame glyph");
        for (j, c) in boxes.iter().enumerate().skip(i + 1) {
            assert!(!overlaps(a, c), "{name} overlaps {}", labels[j].text);
        }
    }
    // Every step's target is labelled by its id, in bold.
    for step in steps {
        let id = step["target_id"].as_str().unwrap();
        assert!(
            labels
                .iter()
                .any(|e| e.text == id && e.attrs["font-weight"] == "bold"),
            "target {id} is not labelled in bold"
        );
    }
}
