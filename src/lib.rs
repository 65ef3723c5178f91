//! accpot: a time-domain, body-exact potential-flow solver for a body section moving in waves,
//! built on the acceleration potential (Bandyk & Beck, J Eng Math 70, 2011).
//!
//! See `ARCHITECTURE.md` for the module map and `docs/conventions.md` for axes, signs and units.
#![warn(missing_docs)]
// Numerical kernels index several arrays with one loop variable, as the equations do.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod bench;
pub mod body;
pub mod bvp;
pub mod config;
pub mod demo;
pub mod error;
pub mod forces;
pub mod formulations;
pub mod geometry;
pub mod green;
pub mod implicit;
pub mod math;
pub mod motion;
pub mod multipole;
pub mod plot;
pub mod record;
pub mod report;
pub mod resources;
pub mod sim;

// The C boundaries (FMI 2.0 / 3.0 and the native accpot_* API) over `sim`.
#[cfg(feature = "capi")]
pub mod capi;
mod ffi;
/// cbindgen:ignore
pub mod fmi;

pub use config::{Config, Dof, Formulation, MotionMode, SectionShape};
pub use error::{Error, ErrorKind, Result};
pub use sim::{Inputs, Outputs, Simulation};
