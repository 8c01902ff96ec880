//! TOML scene files (placeholder).
use std::path::Path;
use crate::error::Result;
/// Load.
pub fn load(_p: &Path) -> Result<super::Scene> { todo!() }
