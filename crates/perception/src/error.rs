//! The one error type of limp-perception.

/// What can go wrong turning RGB-D data into instances.
///
/// # When this occurs
/// Every error is an input error: images whose sizes disagree, a depth value that is
/// not a reading or "no reading", unusable intrinsics or pose, a zero stride, or a
/// configuration value out of range. The message names the field and the values.
///
/// # How to handle
/// Report it with the frame's name (which the caller knows); nothing here is transient,
/// so retrying with the same input fails the same way.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PerceptionError {
    /// The depth buffer does not hold `width * height` values.
    #[error("depth has {len} values but {width}x{height} needs {expected}")]
    DepthSize {
        /// Values in the buffer.
        len: usize,
        /// Image width (columns).
        width: usize,
        /// Image height (rows).
        height: usize,
        /// `width * height`, saturating.
        expected: usize,
    },
    /// A mask whose pixel count differs from the depth image's.
    #[error("mask has {len} pixels but depth has {expected} ({width}x{height})")]
    MaskSize {
        /// Pixels in the mask.
        len: usize,
        /// Pixels in the depth image.
        expected: usize,
        /// Image width (columns).
        width: usize,
        /// Image height (rows).
        height: usize,
    },
    /// A depth value that is negative or infinite (NaN and 0 mean "no reading").
    #[error(
        "depth at pixel (u={u}, v={v}) is {value}; depth must be non-negative metres (NaN or 0 for no reading)"
    )]
    InvalidDepth {
        /// Column.
        u: usize,
        /// Row.
        v: usize,
        /// The offending value.
        value: f32,
    },
    /// A numeric parameter out of its range (intrinsics, stride, voxel size, a fusion
    /// threshold, the render range).
    #[error("{name} must be {expected}, got {value}")]
    InvalidParameter {
        /// The parameter, as the caller spells it (`intrinsics fx`, `fusion voxel`).
        name: &'static str,
        /// What it must be (`finite and positive`).
        expected: &'static str,
        /// The value given.
        value: f64,
    },
    /// A camera pose with a non-finite translation or rotation.
    #[error("camera pose t_map_camera is not finite: {pose}")]
    InvalidPose {
        /// The pose as nalgebra prints it.
        pose: String,
    },
    /// An image too large to address (`width * height * 3` overflows).
    #[error("image {width}x{height} is too large")]
    ImageTooLarge {
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
    },
    /// A render box with non-finite or inverted bounds, or an unusable instance id.
    #[error("render box {index}: {reason}")]
    InvalidBox {
        /// Its index in the list given to `render`.
        index: usize,
        /// What is wrong with it.
        reason: String,
    },
}

/// `Result` with [`PerceptionError`].
pub type Result<T, E = PerceptionError> = std::result::Result<T, E>;
