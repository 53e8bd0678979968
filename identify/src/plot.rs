//! The PNG of a fit against its data: the project's panel figures (`servo-figures`), their
//! failures as this crate's [`Error::Plot`].

use std::path::Path;

use crate::error::{Error, Result};
pub use servo_figures::*;

/// [`servo_figures::draw`], a failure naming the file.
pub fn draw(panels: &[Panel], width: u32, panel_height: u32, path: &Path) -> Result<()> {
    servo_figures::draw(panels, width, panel_height, path).map_err(|reason| Error::Plot {
        path: path.display().to_string(),
        reason,
    })
}
