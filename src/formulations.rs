//! The phi_t formulations of the paper (Sects. 2.3 and 3): each gives the body condition of the
//! memory part of phi_t from its own original boundary condition.

use crate::body::{BodyFlow, Kinematics, memory_neumann_bandyk};
use crate::config::Formulation;
use crate::error::{Error, Result};
use crate::geometry::WettedSurface;
use crate::math::Real;

/// Neumann data of the memory part of phi_t (everything but the body accelerations) on the
/// panels of `w` under `formulation`.
pub fn memory_neumann(
    formulation: Formulation,
    w: &WettedSurface,
    k: &Kinematics,
    f: &BodyFlow,
) -> Result<Vec<Real>> {
    match formulation {
        Formulation::Bandyk => Ok(memory_neumann_bandyk(w, k, f)),
        other => Err(Error::parameter(
            "solver.formulation",
            other.name(),
            "only bandyk is available in this version",
        )),
    }
}
