//! The paper's figures from the run's tables.

use std::error::Error;
use std::path::Path;

use crate::io::table::Table;
use crate::scene::Scene;

pub fn figures(
    _out: &Path,
    _scene: &Scene,
    _summary: &Table,
    _phic: &Table,
    _infl: &Table,
    _quiet: bool,
) -> Result<(), Box<dyn Error>> {
    Ok(())
}
