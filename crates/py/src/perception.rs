//! `limp-perception` for Python: the geometry half of `limp_py.perception` (fusion of
//! masks into instances, the environment voxel cloud, back-projection and the box
//! renderer), with numpy arrays in and out. Python runs only the networks.

use std::borrow::Cow;

use limp_crd::LabelMatcher;
use limp_perception::{
    DepthView, EnvironmentMap, Fusion, FusionConfig, Instance, Intrinsics, PerceptionError,
    RenderBox, View,
};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::PerceptionError as PyPerceptionError;
use crate::scene::{PyScene, evidence_dicts};

fn error(e: &PerceptionError) -> PyErr {
    PyPerceptionError::new_err(e.to_string())
}

fn intrinsics(k: &PyReadonlyArray2<'_, f64>) -> PyResult<Intrinsics> {
    let k = k.as_array();
    if k.shape() != [3, 3] {
        return Err(PyPerceptionError::new_err(format!(
            "K must be 3x3, got {:?}",
            k.shape()
        )));
    }
    Intrinsics::new(k[[0, 0]], k[[1, 1]], k[[0, 2]], k[[1, 2]]).map_err(|e| error(&e))
}

/// A 4x4 rigid transform as an isometry; anything else (a scale, a shear, a projective
/// row) is refused, naming the matrix.
fn pose(t: &PyReadonlyArray2<'_, f64>) -> PyResult<Isometry3<f64>> {
    let t = t.as_array();
    let bad = |why: &str| PyPerceptionError::new_err(format!("T_map_camera {why}"));
    if t.shape() != [4, 4] {
        return Err(bad(&format!("must be 4x4, got {:?}", t.shape())));
    }
    if t.iter().any(|v| !v.is_finite()) {
        return Err(bad("is not finite"));
    }
    let r = Matrix3::from_fn(|i, j| t[[i, j]]);
    let orthonormal = (r.transpose() * r - Matrix3::identity()).abs().max() < 1e-5;
    let last_row = [t[[3, 0]], t[[3, 1]], t[[3, 2]], t[[3, 3]]];
    if !orthonormal || r.determinant() <= 0.0 || last_row != [0.0, 0.0, 0.0, 1.0] {
        return Err(bad("is not a rigid transform (rotation + translation)"));
    }
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(
        Translation3::new(t[[0, 3]], t[[1, 3]], t[[2, 3]]),
        rotation,
    ))
}

/// The depth image's values, row-major (read in place when the array is C-contiguous,
/// as `Frame.validate` makes it), and its width and height.
fn depth_values<'a>(depth: &'a PyReadonlyArray2<'_, f32>) -> (Cow<'a, [f32]>, usize, usize) {
    let d = depth.as_array();
    let (height, width) = (d.nrows(), d.ncols());
    let values = match depth.as_slice() {
        Ok(flat) => Cow::Borrowed(flat),
        Err(_) => Cow::Owned(d.iter().copied().collect()),
    };
    (values, width, height)
}

fn isometry_to_array(iso: &Isometry3<f64>) -> Array2<f64> {
    let m = iso.to_homogeneous();
    Array2::from_shape_fn((4, 4), |(i, j)| m[(i, j)])
}

fn points_array(points: impl ExactSizeIterator<Item = [f64; 3]>) -> Array2<f64> {
    let n = points.len();
    let flat: Vec<f64> = points.flatten().collect();
    Array2::from_shape_vec((n, 3), flat).unwrap_or_else(|_| Array2::zeros((0, 3)))
}

/// Fuses detections (mask + depth + intrinsics + pose) into object instances. Keyword
/// arguments override the defaults of `limp_perception::FusionConfig`.
#[pyclass(module = "limp_py._native", name = "PerceptionFusion")]
pub struct PyFusion {
    inner: Option<Fusion>,
}

#[pymethods]
impl PyFusion {
    #[new]
    #[pyo3(signature = (*, voxel = None, min_overlap = None, max_centroid_distance = None,
        min_points = None, label_similarity = None, min_containment = None))]
    fn new(
        voxel: Option<f64>,
        min_overlap: Option<f64>,
        max_centroid_distance: Option<f64>,
        min_points: Option<usize>,
        label_similarity: Option<f64>,
        min_containment: Option<f64>,
    ) -> PyResult<Self> {
        let d = FusionConfig::default();
        let config = FusionConfig {
            voxel: voxel.unwrap_or(d.voxel),
            min_overlap: min_overlap.unwrap_or(d.min_overlap),
            max_centroid_distance: max_centroid_distance.unwrap_or(d.max_centroid_distance),
            min_points: min_points.unwrap_or(d.min_points),
            label_similarity: label_similarity.unwrap_or(d.label_similarity),
        };
        let mut fusion = Fusion::new(config).map_err(|e| error(&e))?;
        if let Some(c) = min_containment {
            fusion = fusion.with_min_containment(c).map_err(|e| error(&e))?;
        }
        Ok(Self {
            inner: Some(fusion),
        })
    }

    /// Lifts one detection's mask to 3-D (depth outliers rejected) and fuses it. Returns
    /// the index of the instance it joined or created, or `None` when too few points.
    #[allow(clippy::too_many_arguments, reason = "one detection and its frame")]
    #[pyo3(name = "add")]
    fn add_detection(
        &mut self,
        py: Python<'_>,
        frame: String,
        label: String,
        score: f64,
        depth: PyReadonlyArray2<'_, f32>,
        k: PyReadonlyArray2<'_, f64>,
        t_map_camera: PyReadonlyArray2<'_, f64>,
        mask: PyReadonlyArray2<'_, bool>,
    ) -> PyResult<Option<usize>> {
        let k = intrinsics(&k)?;
        let pose = pose(&t_map_camera)?;
        let (values, width, height) = depth_values(&depth);
        let m = mask.as_array();
        if m.dim() != (height, width) {
            return Err(PyPerceptionError::new_err(format!(
                "frame {frame}: mask is {}x{} but depth is {height}x{width} (rows x columns)",
                m.nrows(),
                m.ncols()
            )));
        }
        let bits: Vec<bool> = m.iter().copied().collect();
        let fusion = self
            .inner
            .as_mut()
            .ok_or_else(|| PyPerceptionError::new_err("this fusion was finished"))?;
        py.detach(|| {
            let view = DepthView::new(width, height, &values)?;
            let points = limp_perception::mask_points(&view, &k, &pose, &bits)?;
            Ok(fusion.add(View {
                frame,
                label,
                score,
                points,
            }))
        })
        .map_err(|e: PerceptionError| error(&e))
    }

    /// The instances, after the final merge pass; the fusion cannot be used after.
    /// Each is a dict: `label`, `score`, `center` (of the robust box), `median`, `min`,
    /// `max`, `size`, `points` (`N x 3`, voxel centroids) and `evidence` (dicts `frame`,
    /// `label`, `score`, `points`).
    fn finish<'py>(&mut self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let fusion = self
            .inner
            .take()
            .ok_or_else(|| PyPerceptionError::new_err("this fusion was finished"))?;
        let instances = py.detach(|| fusion.finish());
        instances.iter().map(|i| instance_dict(py, i)).collect()
    }
}

fn instance_dict<'py>(py: Python<'py>, i: &Instance) -> PyResult<Bound<'py, PyDict>> {
    let g = i.geometry();
    let d = PyDict::new(py);
    let centre = nalgebra::center(&g.min, &g.max);
    d.set_item("label", i.label())?;
    d.set_item("score", i.score())?;
    d.set_item("center", [centre.x, centre.y, centre.z])?;
    d.set_item("median", [g.center.x, g.center.y, g.center.z])?;
    d.set_item("min", [g.min.x, g.min.y, g.min.z])?;
    d.set_item("max", [g.max.x, g.max.y, g.max.z])?;
    let s = g.size();
    d.set_item("size", [s.x, s.y, s.z])?;
    let points = i.points();
    d.set_item(
        "points",
        points_array(points.iter().map(|p| [p.x, p.y, p.z])).into_pyarray(py),
    )?;
    let evidence = i
        .evidence()
        .iter()
        .map(|e| (e.frame.as_str(), e.label.as_str(), e.score, e.points));
    d.set_item("evidence", evidence_dicts(py, evidence)?)?;
    Ok(d)
}

/// The voxel-downsampled cloud of every frame's depth: the environment map.
#[pyclass(module = "limp_py._native", name = "EnvironmentMap")]
pub struct PyEnvironmentMap {
    inner: EnvironmentMap,
}

#[pymethods]
impl PyEnvironmentMap {
    #[new]
    fn new(voxel: f64) -> PyResult<Self> {
        Ok(Self {
            inner: EnvironmentMap::new(voxel).map_err(|e| error(&e))?,
        })
    }

    /// Adds every `stride`-th row and column pixel with a reading.
    fn add_frame(
        &mut self,
        py: Python<'_>,
        depth: PyReadonlyArray2<'_, f32>,
        k: PyReadonlyArray2<'_, f64>,
        t_map_camera: PyReadonlyArray2<'_, f64>,
        stride: usize,
    ) -> PyResult<()> {
        let k = intrinsics(&k)?;
        let pose = pose(&t_map_camera)?;
        let (values, width, height) = depth_values(&depth);
        let map = &mut self.inner;
        py.detach(|| {
            let view = DepthView::new(width, height, &values)?;
            map.add_frame(&view, &k, &pose, stride)
        })
        .map_err(|e| error(&e))
    }

    /// One centroid per voxel, `N x 3`.
    fn points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_array(self.inner.points().into_iter()).into_pyarray(py)
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }
}

/// The map-frame points (`N x 3`) of every `stride`-th pixel with a reading, inside
/// `mask` when given.
#[pyfunction]
#[pyo3(signature = (depth, k, t_map_camera, mask = None, stride = 1))]
pub fn perception_back_project<'py>(
    py: Python<'py>,
    depth: PyReadonlyArray2<'_, f32>,
    k: PyReadonlyArray2<'_, f64>,
    t_map_camera: PyReadonlyArray2<'_, f64>,
    mask: Option<PyReadonlyArray2<'_, bool>>,
    stride: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let k = intrinsics(&k)?;
    let pose = pose(&t_map_camera)?;
    let (values, width, height) = depth_values(&depth);
    let bits: Option<Vec<bool>> = mask.map(|m| m.as_array().iter().copied().collect());
    let points = py
        .detach(|| {
            let view = DepthView::new(width, height, &values)?;
            limp_perception::back_project(&view, &k, &pose, bits.as_deref(), stride)
        })
        .map_err(|e| error(&e))?;
    Ok(points_array(points.iter().map(|p| [p.x, p.y, p.z])).into_pyarray(py))
}

/// Renders the scene's boxes (obstacles grey, objects coloured by label; a floor slab
/// under the bounds when `floor`) from the camera: `(rgb H x W x 3 uint8, depth H x W
/// float32 metres, instance H x W uint32)`, `instance` 0 for background and `i + 1` for
/// `scene.objects()[i]`.
#[pyfunction]
#[allow(clippy::type_complexity, reason = "the three images")]
pub fn perception_render<'py>(
    py: Python<'py>,
    scene: &PyScene,
    k: PyReadonlyArray2<'_, f64>,
    t_map_camera: PyReadonlyArray2<'_, f64>,
    width: usize,
    height: usize,
    floor: bool,
) -> PyResult<(
    Bound<'py, PyArray3<u8>>,
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray2<u32>>,
)> {
    let k = intrinsics(&k)?;
    let pose = pose(&t_map_camera)?;
    let scene = &scene.inner;
    let b = scene.bounds();
    let mut boxes: Vec<RenderBox> = Vec::new();
    if floor {
        boxes.push(RenderBox {
            min: [b.min.x, b.min.y, b.min.z - 0.05],
            max: [b.max.x, b.max.y, b.min.z],
            instance: None,
            rgb: [150, 140, 120],
        });
    }
    for o in scene.obstacles() {
        boxes.push(RenderBox {
            min: o.aabb.min.into(),
            max: o.aabb.max.into(),
            instance: None,
            rgb: [190, 190, 190],
        });
    }
    for (i, o) in scene.objects().iter().enumerate() {
        let (Some(aabb), Ok(index)) = (o.aabb(), u32::try_from(i)) else {
            continue;
        };
        boxes.push(RenderBox {
            min: aabb.min.into(),
            max: aabb.max.into(),
            instance: Some(index),
            rgb: label_colour(&o.label),
        });
    }
    let range = (b.max - b.min).norm() + 1.0;
    let r = py
        .detach(|| limp_perception::render(&boxes, &k, width, height, &pose, range))
        .map_err(|e| error(&e))?;
    let rgb = Array3::from_shape_vec((r.height, r.width, 3), r.rgb)
        .map_err(|e| PyPerceptionError::new_err(e.to_string()))?;
    let depth = Array2::from_shape_vec((r.height, r.width), r.depth)
        .map_err(|e| PyPerceptionError::new_err(e.to_string()))?;
    let instance = Array2::from_shape_vec((r.height, r.width), r.instance)
        .map_err(|e| PyPerceptionError::new_err(e.to_string()))?;
    Ok((
        rgb.into_pyarray(py),
        depth.into_pyarray(py),
        instance.into_pyarray(py),
    ))
}

/// A stable colour per label (FNV-1a of its bytes), so a label looks the same in every
/// frame.
fn label_colour(label: &str) -> [u8; 3] {
    let h = label.bytes().fold(0x811c_9dc5_u32, |h, b| {
        (h ^ u32::from(b)).wrapping_mul(0x0100_0193)
    });
    let [a, b, c, _] = h.to_le_bytes();
    [64 + a / 2, 64 + b / 2, 64 + c / 2]
}

/// `T_map_camera` (4x4) of an optical camera at `eye` looking at `target`.
#[pyfunction]
pub fn perception_look_at<'py>(
    py: Python<'py>,
    eye: [f64; 3],
    target: [f64; 3],
) -> Bound<'py, PyArray2<f64>> {
    isometry_to_array(&limp_perception::look_at(
        Point3::from(eye),
        Point3::from(target),
    ))
    .into_pyarray(py)
}

/// Whether the referent phrase `query` names an object labelled `label`, by grounding's
/// rule (`sofa` names `red sofa`; synonyms count).
#[pyfunction]
pub fn label_matches(query: &str, label: &str) -> bool {
    LabelMatcher::new().matches(query, label).is_some()
}
