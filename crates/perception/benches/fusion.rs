//! Back-projection and fusion of one 640x480 RGB-D frame with 10 instance masks, from
//! the renderer's view of a synthetic room with 10 boxes (1 cm depth noise); the
//! stride-2 variant and the two halves (back-projection alone, fusion alone) beside it;
//! and the renderer on 40 boxes at 320x240.
#![allow(clippy::unwrap_used, clippy::print_stdout, missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use limp_perception::{
    Fusion, FusionConfig, Instance, Intrinsics, RenderBox, Rendering, View, look_at,
    mask_points_strided, render,
};
use nalgebra::{Isometry3, Point3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const LABELS: [&str; 10] = [
    "chair", "chair", "table", "sofa", "lamp", "box", "box", "plant", "tv stand", "cabinet",
];

struct Frame {
    image: Rendering,
    masks: Vec<Vec<bool>>,
    k: Intrinsics,
    pose: Isometry3<f64>,
}

fn setup() -> Frame {
    let background = |min: [f64; 3], max: [f64; 3]| RenderBox {
        min,
        max,
        instance: None,
        rgb: [180, 180, 170],
    };
    let mut boxes = vec![
        background([-1.0, -4.0, -0.1], [8.0, 4.0, 0.0]), // floor
        background([6.0, -4.0, 0.0], [6.2, 4.0, 2.6]),   // back wall
        background([-1.0, 3.8, 0.0], [8.0, 4.0, 2.6]),   // side wall
    ];
    // Five small objects 3 m ahead, 0.8 m apart, and five large ones 4.7 m ahead,
    // 1.1 m apart (x, y, size).
    let objects: [(f64, f64, [f64; 3]); 10] = [
        (2.5, -1.6, [0.45, 0.45, 0.9]), // chair
        (2.5, -0.8, [0.45, 0.45, 0.9]), // chair
        (4.2, -2.2, [1.2, 0.7, 0.75]),  // table
        (4.2, -1.1, [0.9, 1.0, 0.8]),   // sofa
        (2.5, 0.0, [0.3, 0.3, 1.5]),    // lamp
        (2.5, 0.8, [0.3, 0.3, 0.3]),    // box
        (2.5, 1.6, [0.4, 0.4, 0.35]),   // box
        (4.2, 0.4, [0.35, 0.35, 0.7]),  // plant
        (4.2, 1.1, [0.8, 0.45, 0.5]),   // tv stand
        (4.2, 2.2, [0.6, 0.5, 1.8]),    // cabinet
    ];
    for (i, (x, y, s)) in objects.into_iter().enumerate() {
        boxes.push(RenderBox {
            min: [x - s[0] / 2.0, y - s[1] / 2.0, 0.0],
            max: [x + s[0] / 2.0, y + s[1] / 2.0, s[2]],
            instance: Some(i as u32),
            rgb: [40 + 20 * i as u8, 90, 200 - 15 * i as u8],
        });
    }
    let k = Intrinsics::new(525.0, 525.0, 319.5, 239.5).unwrap();
    let pose = look_at(Point3::new(-0.5, 0.0, 1.4), Point3::new(3.0, 0.0, 0.4));
    let mut image = render(&boxes, &k, 640, 480, &pose, 10.0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for d in &mut image.depth {
        let (u1, u2): (f64, f64) = (rng.random(), rng.random());
        let n = (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        if *d > 0.0 {
            *d = (f64::from(*d) + 0.01 * n) as f32;
        }
    }
    let masks = (0..10).map(|i| image.mask(i)).collect();
    Frame {
        image,
        masks,
        k,
        pose,
    }
}

fn views(f: &Frame, stride: usize) -> Vec<View> {
    f.masks
        .iter()
        .zip(LABELS)
        .map(|(m, label)| View {
            frame: "00000".into(),
            label: label.into(),
            score: 0.8,
            points: mask_points_strided(&f.image.depth_view(), &f.k, &f.pose, m, stride).unwrap(),
        })
        .collect()
}

fn fuse(views: Vec<View>) -> Vec<Instance> {
    let mut fusion = Fusion::new(FusionConfig::default()).unwrap();
    for v in views {
        fusion.add(v);
    }
    fusion.finish()
}

fn bench(c: &mut Criterion) {
    let frame = setup();
    for stride in [1, 2] {
        let v = views(&frame, stride);
        let points: Vec<usize> = v.iter().map(|v| v.points.len()).collect();
        let instances = fuse(v);
        println!(
            "stride {stride}: {} points per mask ({points:?}), {} instances",
            points.iter().sum::<usize>() / points.len(),
            instances.len()
        );
        assert_eq!(instances.len(), 10);
    }
    let mut g = c.benchmark_group("perception");
    g.sample_size(30);
    g.bench_function("640x480, 10 masks: back-project + fuse", |b| {
        b.iter(|| black_box(fuse(views(&frame, 1))));
    });
    g.bench_function("640x480, 10 masks: back-project + fuse, stride 2", |b| {
        b.iter(|| black_box(fuse(views(&frame, 2))));
    });
    g.bench_function("640x480, 10 masks: back-project only", |b| {
        b.iter(|| black_box(views(&frame, 1)));
    });
    let v = views(&frame, 1);
    g.bench_function("640x480, 10 masks: fuse only", |b| {
        b.iter_batched(|| v.clone(), fuse, criterion::BatchSize::LargeInput);
    });
    let boxes = grid_of_boxes(40);
    let small = Intrinsics::new(262.5, 262.5, 159.5, 119.5).unwrap();
    g.bench_function("render 320x240, 40 boxes", |b| {
        b.iter(|| black_box(render(&boxes, &small, 320, 240, &frame.pose, 10.0).unwrap()));
    });
    g.finish();
}

/// A floor and `n - 1` boxes on a grid in front of the bench camera.
fn grid_of_boxes(n: usize) -> Vec<RenderBox> {
    let mut boxes = vec![RenderBox {
        min: [-1.0, -4.0, -0.1],
        max: [8.0, 4.0, 0.0],
        instance: None,
        rgb: [180, 180, 170],
    }];
    for i in 0..n - 1 {
        let (x, y) = (1.5 + 0.6 * (i / 8) as f64, -2.1 + 0.6 * (i % 8) as f64);
        let h = 0.3 + 0.1 * (i % 5) as f64;
        boxes.push(RenderBox {
            min: [x, y, 0.0],
            max: [x + 0.35, y + 0.35, h],
            instance: Some(i as u32),
            rgb: [200, 100, 50],
        });
    }
    boxes
}

criterion_group!(benches, bench);
criterion_main!(benches);
