//! Geometry: section contours, the instantaneous wetted surface and its panels, and the
//! free-surface grid.

pub mod freesurface;
pub mod offsets;
pub mod panels;
pub mod section;

pub use freesurface::FreeSurfaceGrid;
pub use panels::{Panel, PanelShape, Pose, WettedSurface};
pub use section::Section;
