//! Impedance spectra of powders and films: readers, equivalent circuits, weighted complex
//! nonlinear least-squares fitting, Lin-KK validation, diagnosis of missing effects and plots.
//!
//! The pipeline is `read` → [`Spectrum`] → [`circuit::Circuit`] → [`fit::fit`] →
//! [`derived`] quantities (τ, apex frequency, the oxide film's R and C) → [`kk`] validation →
//! [`diagnose`] (residual → missing effect → extended circuit) → [`plot`]; [`drt`] gives the
//! distribution of relaxation times.
//!
//! Conventions: SI units inside (Hz, Ω, F, H, s); `Z = Z' + jZ''` with `Z'' < 0` for a
//! capacitive response; ω = 2πf. Circuit strings and parameter names follow impedance.py
//! (`R0-p(R1,C1)`, `CPE1_0`, `CPE1_1`).

pub mod circuit;
pub mod derived;
pub mod diagnose;
pub mod drt;
pub mod fit;
pub mod kk;
mod linalg;
pub mod plot;
pub mod read;
pub mod spectrum;
pub mod synth;

pub use circuit::Circuit;
pub use fit::{fit, FitOptions, FitResult, Weight};
pub use spectrum::Spectrum;

/// Complex double used for every impedance.
pub type C64 = num_complex::Complex64;
