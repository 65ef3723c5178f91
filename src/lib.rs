//! accpot: a time-domain, body-exact potential-flow solver for a body section moving in waves,
//! built on the acceleration potential (Bandyk & Beck, J Eng Math 70, 2011).
//!
//! See `ARCHITECTURE.md` for the module map and `docs/conventions.md` for axes, signs and units.
#![warn(missing_docs)]

pub mod config;
pub mod error;
pub mod sim;

pub use config::{Config, Dof, Formulation, MotionMode, SectionShape};
pub use error::{Error, ErrorKind, Result};
pub use sim::{Inputs, Outputs, Simulation};
