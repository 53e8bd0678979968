//! Identification of the plant's parameters from measurements, as in section IV.B of the
//! paper: the hose R, I, C (eqs. 7, 18–19), the servovalve orifice functions K_1, K_0 (eq. 5,
//! Fig. 4) and the piston friction curve (Fig. 5, `plant.md` F_fr).
//!
//! * [`hose`], [`valve`], [`friction`]: the three identifications, on SI data.
//! * [`lsq`]: linear least squares by SVD; [`lm`]: Levenberg–Marquardt; [`diff`]:
//!   Savitzky–Golay smoothing and differentiation.
//! * [`csv`], [`units`]: measurement files with units in the header.
//! * [`output`]: estimates as FMU parameters (the plant's scenario entry in TOML, fmpy JSON).
//! * [`plot`]: the PNG of the fit against the data (the project's figures, `servo-figures`).

pub mod csv;
pub mod diff;
pub mod error;
pub mod hose;
pub mod lsq;
pub mod units;

pub use error::{Error, Result};
pub mod command;
pub mod friction;
pub mod lm;
pub mod output;
pub mod plot;
pub mod valve;
