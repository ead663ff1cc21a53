//! The fixture world (`fixtures/scenes/`) through the scene API: every spec validates,
//! every label of the 150-instruction coverage table resolves in its scene with
//! limp-crd's label matching, every CRD assertion of the table resolves to exactly the
//! expected instances in the viewer frame, and every object is reachable: the robot's
//! disc, moving over the scene's own navigation grid, gets within 1.0 m of its centre
//! (as do the route constraints' targets while avoiding what the instruction avoids).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::collections::{BTreeMap, HashSet, VecDeque};
use std::path::{Path, PathBuf};

use limp_crd::{Frame, Grounder, LabelMatcher, SemanticMap, parse_referent};
use limp_scene_io::Scene;
use limp_tpsm::NavGrid;
use nalgebra::Point2;
use serde_json::Value;

/// Default θ (docs/grounding.md): `near[r]` holds within this planar distance of r's centre.
const NEAR: f64 = 1.0;

fn fixtures_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenes")
}

/// Every `fixtures/scenes/*.json` spec except the coverage table, by file stem.
fn scenes() -> BTreeMap<String, Scene> {
    let mut out = BTreeMap::new();
    for entry in std::fs::read_dir(fixtures_dir()).unwrap() {
        let path = entry.unwrap().path();
        let is_json = path.extension().is_some_and(|e| e == "json");
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        if !is_json || stem == "coverage" {
            continue;
        }
        let scene = Scene::from_spec_file(&path)
            .unwrap_or_else(|e| panic!("{} does not validate: {e}", path.display()));
        out.insert(stem, scene);
    }
    out
}

fn coverage() -> Vec<Value> {
    let text = std::fs::read_to_string(fixtures_dir().join("coverage.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    v["instructions"].as_array().unwrap().clone()
}

/// Ids a referent (label phrase or CRD) resolves to in the scene's viewer frame.
fn resolve_ids(scene: &Scene, map: &SemanticMap, referent: &str) -> Vec<String> {
    let crd = parse_referent(&referent.replace(' ', "_"))
        .unwrap_or_else(|e| panic!("{referent:?} does not parse as a CRD: {e}"));
    Grounder::new(map, Frame::Viewer(scene.robot().start_pose()))
        .ground(&crd)
        .unwrap()
        .ids
}

/// Cells the robot's disc can occupy, reached from the start cell (4-connected).
fn reachable(scene: &Scene, blocked: &dyn Fn(Point2<f64>) -> bool) -> (Vec<bool>, [usize; 2]) {
    let nav: &NavGrid = scene.nav_grid();
    let radius = scene.robot_radius();
    let [nx, ny] = nav.dims();
    let free = |c: [usize; 2]| {
        !nav.is_occupied(c) && nav.clearance(c) >= radius && !blocked(nav.cell_center(c))
    };
    let start = scene.robot().start;
    let s = nav.cell_of(Point2::new(start.x, start.y)).unwrap();
    let mut seen = vec![false; nx * ny];
    if !free(s) {
        return (seen, [nx, ny]);
    }
    seen[nav.index(s)] = true;
    let mut queue = VecDeque::from([s]);
    while let Some([i, j]) = queue.pop_front() {
        let mut next = Vec::with_capacity(4);
        if i > 0 {
            next.push([i - 1, j]);
        }
        if j > 0 {
            next.push([i, j - 1]);
        }
        if i + 1 < nx {
            next.push([i + 1, j]);
        }
        if j + 1 < ny {
            next.push([i, j + 1]);
        }
        for c in next {
            if !seen[nav.index(c)] && free(c) {
                seen[nav.index(c)] = true;
                queue.push_back(c);
            }
        }
    }
    (seen, [nx, ny])
}

/// Whether some reached cell lies within NEAR of `p` (planar).
fn reaches(nav: &NavGrid, seen: &[bool], p: Point2<f64>) -> bool {
    let [nx, ny] = nav.dims();
    let r = nav.resolution();
    let o = nav.origin();
    let span = (NEAR / r).ceil() as i64 + 1;
    let ci = ((p.x - o.x) / r).floor() as i64;
    let cj = ((p.y - o.y) / r).floor() as i64;
    for i in (ci - span).max(0)..=(ci + span).min(nx as i64 - 1) {
        for j in (cj - span).max(0)..=(cj + span).min(ny as i64 - 1) {
            let c = [i as usize, j as usize];
            if seen[nav.index(c)] && (nav.cell_center(c) - p).norm() <= NEAR {
                return true;
            }
        }
    }
    false
}

#[test]
fn five_scenes_validate_and_round_trip_their_objects() {
    let scenes = scenes();
    let names: Vec<&str> = scenes.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "apartment",
            "home",
            "kitchen_lounge",
            "lab_lounge",
            "office_floor"
        ]
    );
    for (stem, scene) in &scenes {
        assert_eq!(scene.name(), stem);
        assert_eq!(scene.frame(), "map");
        assert!(
            scene.objects().len() >= 40,
            "{stem}: only {} objects",
            scene.objects().len()
        );
        let map = scene.semantic_map();
        assert_eq!(map.len(), scene.objects().len());
        let ids: HashSet<&str> = scene.objects().iter().map(|o| o.id.as_str()).collect();
        assert_eq!(ids.len(), scene.objects().len(), "{stem}: duplicate ids");
        for o in scene.objects() {
            assert_eq!(
                map.get(&o.id).map(|i| i.label.as_str()),
                Some(o.label.as_str())
            );
            let size = o.size.unwrap_or_else(|| panic!("{stem}/{}: no size", o.id));
            assert!(
                size.iter().all(|&s| s > 0.0),
                "{stem}/{}: size {size:?}",
                o.id
            );
        }
        // Obstacles occupy the scene's navigation band, so the maps are not empty.
        assert!(
            scene.nav_grid().occupied_fraction() > 0.05,
            "{stem}: nav grid nearly empty"
        );
    }
}

#[test]
fn coverage_lists_the_150_instructions_in_listing_order() {
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for e in coverage() {
        let id = e["id"].as_str().unwrap();
        let (set, number) = id.split_once('-').unwrap();
        let n = counts.entry(set.to_owned()).or_default();
        *n += 1;
        assert_eq!(number.parse::<usize>().unwrap(), *n, "{id} out of order");
        assert!(
            !e["instruction"].as_str().unwrap().trim().is_empty(),
            "{id}: no text"
        );
    }
    let want = [
        ("CST", 39),
        ("CT", 37),
        ("NLMC", 25),
        ("NLMD", 24),
        ("OKRB", 25),
    ];
    for (set, n) in want {
        assert_eq!(counts.get(set), Some(&n), "{set}");
    }
    assert_eq!(want.iter().map(|(_, n)| n).sum::<usize>(), 150);
}

#[test]
fn every_coverage_label_resolves_in_its_scene() {
    let scenes = scenes();
    let matcher = LabelMatcher::new();
    let mut checked = 0;
    for e in coverage() {
        let id = e["id"].as_str().unwrap();
        let name = e["scene"].as_str().unwrap();
        let scene = scenes
            .get(name)
            .unwrap_or_else(|| panic!("{id}: no scene {name}"));
        for label in e["labels"].as_array().unwrap() {
            let label = label.as_str().unwrap();
            let hits = scene
                .objects()
                .iter()
                .filter(|o| matcher.matches(label, &o.label).is_some())
                .count();
            assert!(hits >= 1, "{id}: {label:?} matches no object of {name}");
            checked += 1;
        }
        if let Some(need) = e.get("need").and_then(Value::as_object) {
            for (label, n) in need {
                let hits = scene
                    .objects()
                    .iter()
                    .filter(|o| matcher.matches(label, &o.label).is_some())
                    .count();
                assert!(
                    hits as u64 >= n.as_u64().unwrap(),
                    "{id}: {hits} × {label:?}"
                );
            }
        }
    }
    assert!(checked > 400, "only {checked} labels checked");
}

#[test]
fn every_crd_assertion_resolves_to_the_intended_instances() {
    let scenes = scenes();
    let mut checked = 0;
    for e in coverage() {
        let id = e["id"].as_str().unwrap();
        let scene = &scenes[e["scene"].as_str().unwrap()];
        let map = scene.semantic_map();
        for c in e
            .get("crds")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            let crd = c["crd"].as_str().unwrap();
            let mut want: Vec<String> = c["expect"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap().to_owned())
                .collect();
            want.sort();
            let mut got = resolve_ids(scene, &map, crd);
            got.sort();
            assert_eq!(got, want, "{id}: {crd}");
            checked += 1;
        }
    }
    assert!(checked >= 40, "only {checked} CRDs checked");
}

#[test]
fn every_object_is_reachable_from_the_start() {
    for (stem, scene) in scenes() {
        let nav = scene.nav_grid();
        let (seen, _) = reachable(&scene, &|_| false);
        let start = scene.robot().start;
        assert!(
            nav.is_free(Point2::new(start.x, start.y), scene.robot_radius()),
            "{stem}: the start is not free"
        );
        for o in scene.objects() {
            let p = Point2::new(o.center.x, o.center.y);
            assert!(
                reaches(nav, &seen, p),
                "{stem}: {} ({}) is not reachable within {NEAR} m",
                o.id,
                o.label
            );
        }
    }
}

#[test]
fn avoidance_constraints_of_the_instructions_can_be_met() {
    let scenes = scenes();
    let mut checked = 0;
    for e in coverage() {
        let id = e["id"].as_str().unwrap();
        let scene = &scenes[e["scene"].as_str().unwrap()];
        let map = scene.semantic_map();
        let centres = |referent: &str| -> Vec<Point2<f64>> {
            resolve_ids(scene, &map, referent)
                .iter()
                .map(|i| {
                    let c = map.get(i).unwrap().center;
                    Point2::new(c.x, c.y)
                })
                .collect()
        };
        for route in e
            .get("routes")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            let strs = |k: &str| -> Vec<String> {
                route
                    .get(k)
                    .and_then(Value::as_array)
                    .into_iter()
                    .flatten()
                    .map(|v| v.as_str().unwrap().to_owned())
                    .collect()
            };
            let avoid: Vec<Point2<f64>> = strs("avoid").iter().flat_map(|a| centres(a)).collect();
            assert!(!avoid.is_empty(), "{id}: nothing to avoid in {route}");
            let blocked = |p: Point2<f64>| avoid.iter().any(|a| (p - a).norm() < NEAR);
            let nav = scene.nav_grid();
            let seen = match route.get("from").and_then(Value::as_str) {
                // Avoidance starts at the start pose.
                None => reachable(scene, &blocked).0,
                // Avoidance starts once `from` is reached: flood from the cells near it.
                Some(from) => {
                    let all = reachable(scene, &|_| false).0;
                    let sources: Vec<Point2<f64>> = centres(from);
                    let [nx, ny] = nav.dims();
                    let mut seen = vec![false; nx * ny];
                    let mut queue = VecDeque::new();
                    for i in 0..nx {
                        for j in 0..ny {
                            let c = [i, j];
                            let p = nav.cell_center(c);
                            if all[nav.index(c)]
                                && !blocked(p)
                                && sources.iter().any(|s| (p - s).norm() <= NEAR)
                            {
                                seen[nav.index(c)] = true;
                                queue.push_back(c);
                            }
                        }
                    }
                    assert!(
                        !queue.is_empty(),
                        "{id}: no cell near {from} clear of the avoided"
                    );
                    while let Some([i, j]) = queue.pop_front() {
                        let around = [
                            [i.wrapping_sub(1), j],
                            [i + 1, j],
                            [i, j.wrapping_sub(1)],
                            [i, j + 1],
                        ];
                        for c in around {
                            if c[0] < nx
                                && c[1] < ny
                                && all[nav.index(c)]
                                && !seen[nav.index(c)]
                                && !blocked(nav.cell_center(c))
                            {
                                seen[nav.index(c)] = true;
                                queue.push_back(c);
                            }
                        }
                    }
                    seen
                }
            };
            for target in strs("visit") {
                let ok = centres(&target).iter().any(|p| reaches(nav, &seen, *p));
                assert!(
                    ok,
                    "{id}: {target:?} unreachable while avoiding {:?}",
                    strs("avoid")
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 50, "only {checked} route targets checked");
}

#[test]
fn every_fixture_survives_the_scene_mcap_round_trip() {
    for (stem, scene) in scenes() {
        let bytes = limp_scene_io::scene_to_mcap_bytes(&scene).unwrap();
        let back = limp_scene_io::scene_from_mcap_bytes(&bytes)
            .unwrap_or_else(|e| panic!("{stem}: the scene MCAP does not read back: {e}"));
        assert_eq!(back.name(), scene.name());
        assert_eq!(back.objects().len(), scene.objects().len(), "{stem}");
        for (a, b) in scene.objects().iter().zip(back.objects()) {
            assert_eq!(
                (&a.id, &a.label, a.obstacle),
                (&b.id, &b.label, b.obstacle),
                "{stem}"
            );
            assert!(
                (a.center - b.center).norm() < 1e-6,
                "{stem}/{}: centre moved",
                a.id
            );
            let (sa, sb) = (a.size.unwrap(), b.size.unwrap());
            assert!((sa - sb).norm() < 1e-6, "{stem}/{}: size changed", a.id);
        }
        let (ra, rb) = (scene.robot(), back.robot());
        assert!((ra.start - rb.start).norm() < 1e-9 && (ra.yaw - rb.yaw).abs() < 1e-9);
        assert_eq!(back.nav_grid().dims(), scene.nav_grid().dims(), "{stem}");
        assert_eq!(
            back.nav_grid().occupied_count(),
            scene.nav_grid().occupied_count(),
            "{stem}: the navigation grid changed"
        );
    }
}

/// The CRD arguments of every `near[..]`, `pick[..]`, `release[.., ..]` atom of a formula.
fn atom_referents(formula: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = formula;
    while let Some(pos) = ["near[", "pick[", "release["]
        .iter()
        .filter_map(|p| rest.find(p).map(|i| i + p.len()))
        .min()
    {
        let body = &rest[pos..];
        let (mut depth, mut paren, mut cur) = (1, 0, String::new());
        let mut end = body.len();
        for (i, ch) in body.char_indices() {
            match ch {
                '[' => depth += 1,
                ']' => depth -= 1,
                '(' => paren += 1,
                ')' => paren -= 1,
                _ => {}
            }
            if depth == 0 {
                end = i;
                break;
            }
            if ch == ',' && paren == 0 {
                out.push(cur.trim().to_owned());
                cur.clear();
            } else {
                cur.push(ch);
            }
        }
        out.push(cur.trim().to_owned());
        rest = &body[end..];
    }
    out
}

#[test]
fn every_gold_referent_of_the_development_set_grounds_in_its_scene() {
    let path = fixtures_dir().join("../instructions/dev150.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return; // the gold set is optional for this test
    };
    let dev: Value = serde_json::from_str(&text).unwrap();
    let scene_of: BTreeMap<String, String> = coverage()
        .iter()
        .map(|e| {
            let id = e["id"].as_str().unwrap();
            let (set, n) = id.split_once('-').unwrap();
            let key = format!("{set}-{}", n.parse::<usize>().unwrap());
            (key, e["scene"].as_str().unwrap().to_owned())
        })
        .collect();
    let scenes = scenes();
    let mut checked = 0;
    for d in dev["instructions"].as_array().unwrap() {
        let id = d["id"].as_str().unwrap();
        let (set, n) = id.split_once('-').unwrap();
        let key = format!("{set}-{}", n.parse::<usize>().unwrap());
        let scene = &scenes[&scene_of[&key]];
        let map = scene.semantic_map();
        for referent in atom_referents(d["gold"].as_str().unwrap()) {
            let ids = resolve_ids(scene, &map, &referent);
            assert!(
                !ids.is_empty(),
                "{id}: {referent} grounds to nothing in {}",
                scene.name()
            );
            checked += 1;
        }
    }
    assert!(checked > 300, "only {checked} gold referents checked");
}
