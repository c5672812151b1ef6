//! Particle image velocimetry (PIV) for powder-spreading frames, and the flow-regime
//! classification shared with the spreading simulation.
//!
//! The pipeline is the standard one of Willert & Gharib (1991, Exp. Fluids 10, 181,
//! doi:10.1007/BF00190388) and Raffel et al., *Particle Image Velocimetry* (3rd ed., Springer
//! 2018, doi:10.1007/978-3-319-68852-7):
//!
//! 1. [`image_io`]: grey frames (8/16-bit PNG, TIFF, BMP, JPEG), numbered sequences, calibration;
//! 2. [`correlate`]: interrogation windows on a regular grid, FFT cross-correlation
//!    R(s) = Σₓ a(x) b(x + s) per window, with optional mean removal and normalisation;
//! 3. [`peak`]: integer peak, sub-pixel fit (3-point Gaussian, parabolic, centroid), signal-to-noise;
//! 4. [`multipass`]: iterative window shifting (predictor–corrector) for large displacements;
//! 5. [`validate`]: signal-to-noise, global range and normalised median test (Westerweel &
//!    Scarano 2005, Exp. Fluids 39, 1096, doi:10.1007/s00348-005-0016-6), outlier replacement
//!    by local mean, masks;
//! 6. [`field`]: the vector field, time averaging, the paper's "fast Lagrangian" modified
//!    displacement (mean x-velocity removed), angle histograms θ = arctan(v_z/v_x);
//! 7. [`regime`]: alignment / rotation / deposition classification of a regular velocity grid —
//!    the one implementation used for PIV fields and for simulated velocity grids alike;
//! 8. [`render`]: synthetic camera frames of simulated particles;
//! 9. [`truth`]: the velocity field rendered frames should give, from the simulator's particles
//!    (pixel-weighted over the visible particles per window), and a PIV field's agreement with it;
//! 10. [`plot`]: quiver, speed map and regime map pictures.
//!
//! Conventions: image coordinates, origin at the top-left corner of the top-left pixel (pixel
//! edges at integers, pixel (row i, col j) centred at (j + ½, i + ½)), x = column
//! (rightward), y = row (downward); displacements u (+x) and v (+y, downward) in px/frame.
//! [`regime`] works in the physical (x, z) plane of the spreading set-up, z upward, in SI units;
//! [`field::VectorField::to_velocity_grid`] converts.

pub mod correlate;
pub mod field;
pub mod image_io;
pub mod multipass;
pub mod peak;
pub mod plot;
pub mod regime;
pub mod render;
pub mod truth;
pub mod validate;

pub use correlate::{piv_pair, Normalisation, PivSettings, WindowGrid};
pub use field::VectorField;
pub use image_io::{read_image, Calibration, Image};
pub use peak::{S2nMethod, SubpixelMethod};
pub use regime::{classify, Regime, RegimeSettings, VelocityGrid};
pub use render::{render_frame, Camera, ParticleSlice};
pub use validate::{ValidationSettings, Validity};

/// Errors of the PIV library: each names the file or parameter and the problem.
#[derive(Debug, thiserror::Error)]
pub enum PivError {
    /// A file could not be read or decoded.
    #[error("{path}: {message}")]
    File { path: String, message: String },
    /// A setting is out of range or inconsistent.
    #[error("{0}")]
    Settings(String),
}

impl PivError {
    pub(crate) fn file(path: &std::path::Path, message: impl Into<String>) -> Self {
        PivError::File {
            path: path.display().to_string(),
            message: message.into(),
        }
    }
}
