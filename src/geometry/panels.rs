//! The instantaneous wetted surface of the body and its panels.
//!
//! Panels follow the exact contour: arcs for the circle, straight segments for polygons. Two
//! treatments of the waterline (`mesh.waterline`):
//!
//! - **exact** (the default): the contour is cut exactly at z = 0. The number of panels on each
//!   smooth piece of the wetted contour (between corners and waterline points) is fixed when the
//!   simulation starts, so the panel geometry changes smoothly with the motion and the force
//!   never jumps.
//! - **fixed panels** (the paper's Sect. 4.3): panel nodes fixed to the body, uniform along each
//!   stretch of the contour between corners and the waterline points at rest; a panel is wet,
//!   and part of the problem, when its middle is below z = 0. The wetted surface then ends up to
//!   half a panel above or below the free surface and changes by whole panels.

use super::section::{Curve, Section};
use crate::error::{Error, Result};
use crate::math::{Real, Vec2, rot90, rotate};
use std::f64::consts::PI;

/// Position of the body in earth axes: its origin and its roll angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Earth-fixed position of the body origin (y, z) \[m].
    pub origin: Vec2,
    /// Roll angle \[rad], positive turning +y towards +z.
    pub angle: Real,
}

impl Pose {
    /// A body-coordinate point in earth axes.
    pub fn to_earth(&self, p: Vec2) -> Vec2 {
        self.origin + rotate(p, self.angle)
    }

    /// A body-coordinate direction in earth axes.
    pub fn dir_to_earth(&self, v: Vec2) -> Vec2 {
        rotate(v, self.angle)
    }
}

/// The exact shape of a panel, earth axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PanelShape {
    /// Straight segment from `a` to `b`.
    Straight,
    /// Circular arc about `centre`, polar angles from `phi0` to `phi1` (increasing).
    Arc {
        /// Centre.
        centre: Vec2,
        /// Radius.
        radius: Real,
        /// Start angle.
        phi0: Real,
        /// End angle.
        phi1: Real,
    },
}

/// One body panel in earth axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Panel {
    /// Exact shape.
    pub shape: PanelShape,
    /// Start point.
    pub a: Vec2,
    /// End point.
    pub b: Vec2,
    /// Collocation point: the middle of the panel on the contour.
    pub mid: Vec2,
    /// Unit tangent at `mid` (counter-clockwise direction).
    pub t: Vec2,
    /// Unit normal at `mid`, into the body.
    pub n: Vec2,
    /// Curvature of the contour at `mid` (positive with the centre of curvature in the body).
    pub kappa: Real,
    /// Length along the contour \[m].
    pub length: Real,
    /// Contour arclength of `mid`, increasing along the wetted surface \[m].
    pub s: Real,
    /// Index of the smooth piece of the wetted contour the panel lies on.
    pub piece: usize,
}

impl Panel {
    /// Gauss points of the panel: (point, normal into the body, weight = ds) at the points `gx`
    /// with weights `gw` of a rule on [0, 1].
    pub fn quadrature<'a>(
        &'a self,
        gx: &'a [Real],
        gw: &'a [Real],
    ) -> impl Iterator<Item = (Vec2, Vec2, Real)> + 'a {
        gx.iter().zip(gw).map(|(&x, &w)| match self.shape {
            PanelShape::Straight => (self.a + (self.b - self.a) * x, self.n, w * self.length),
            PanelShape::Arc {
                centre,
                radius,
                phi0,
                phi1,
            } => {
                let phi = phi0 + (phi1 - phi0) * x;
                let e = Vec2::new(phi.cos(), phi.sin());
                (centre + e * radius, -e, w * radius * (phi1 - phi0))
            }
        })
    }
}

/// The wetted surface at one instant.
#[derive(Debug, Clone)]
pub struct WettedSurface {
    /// Panels in contour order.
    pub panels: Vec<Panel>,
    /// True when the whole contour is wetted (no waterline).
    pub closed: bool,
    /// Panel index ranges of the smooth pieces.
    pub pieces: Vec<std::ops::Range<usize>>,
    /// The two waterline points (left = where the contour enters the water, right = where it
    /// leaves), earth axes, when the body pierces the free surface.
    pub waterline: Option<[Vec2; 2]>,
    /// The finite-difference stencils along the contour, computed on first use.
    pub(crate) stencils: std::sync::OnceLock<Vec<crate::body::Stencil>>,
}

/// Equal panels, pieces and waterline (the stencils follow from them).
impl PartialEq for WettedSurface {
    fn eq(&self, o: &Self) -> bool {
        self.panels == o.panels
            && self.closed == o.closed
            && self.pieces == o.pieces
            && self.waterline == o.waterline
    }
}

/// How many panels each smooth piece gets; fixed at the start of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelPlan {
    /// Panels per piece (exact waterline).
    pub counts: Vec<usize>,
    /// With fixed panels: the panel nodes as contour arclengths, fixed to the body, ascending
    /// within one perimeter from the first; `None` for the exact waterline cut.
    pub fixed: Option<Vec<Real>>,
}

/// Clustering of panels towards corners (1 = zero spacing at the corner, 0 = uniform).
const CORNER_CLUSTER: Real = 0.6;
/// Clustering of panels towards the waterline.
const WATERLINE_CLUSTER: Real = 0.9;

/// A smooth piece of the wetted contour: start and end arclength, and what bounds it.
type Piece = (Real, Real, End, End);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum End {
    Corner,
    Waterline,
    Smooth,
}

/// Node distribution on a piece: `u` in \[0, 1] to the fraction of the piece's length, with the
/// spacing at each end reduced by the end's clustering weight (cubic, mirror-symmetric).
fn stretch(u: Real, start: End, end: End) -> Real {
    let w = |e: End| match e {
        End::Corner => CORNER_CLUSTER,
        End::Waterline => WATERLINE_CLUSTER,
        End::Smooth => 0.0,
    };
    let (bs, be) = (w(start), w(end));
    u - bs * u * (1.0 - u) * (1.0 - u) + be * u * u * (1.0 - u)
}

/// Crossings of the contour with z = 0 as (arclength, whether the contour enters the water there
/// going counter-clockwise), in ascending arclength.
fn crossings(section: &Section, pose: &Pose) -> Vec<(Real, bool)> {
    let p = section.perimeter;
    match &section.curve {
        Curve::Circle { radius } => {
            // About the body origin: z(s) = z0 + R sin(phi + angle), phi = pi/2 + s/R, which
            // crosses zero twice when |z0| < R (a tangent circle touches without crossing).
            let q = -pose.origin.y / radius;
            // (A NaN origin gives no crossings; the caller reports the body out of the water.)
            if q.is_nan() || q.abs() >= 1.0 {
                return Vec::new();
            }
            let a = q.asin();
            let at = |psi: Real| section.wrap(radius * (psi - pose.angle - 0.5 * PI));
            // Leaving the water where cos(phi + angle) > 0 (z rising with s), entering where < 0.
            let mut out = vec![(at(a), false), (at(PI - a), true)];
            out.sort_by(|x, y| x.0.total_cmp(&y.0));
            out
        }
        Curve::Polygon { .. } => {
            // z is linear between vertices, so every crossing lies in a segment whose ends have
            // opposite signs.
            let z = |s: Real| pose.to_earth(section.point(s)).y;
            let samples = section.vertices_s();
            let n = samples.len();
            let mut out = Vec::new();
            for k in 0..n {
                let s0 = samples[k];
                let s1 = if k + 1 < n { samples[k + 1] } else { p };
                let (z0, z1) = (z(s0), z(s1));
                if (z0 >= 0.0) != (z1 >= 0.0) {
                    let (mut lo, mut hi) = (s0, s1);
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if (z(mid) >= 0.0) == (z0 >= 0.0) {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                        if hi - lo < 1e-15 * p {
                            break;
                        }
                    }
                    out.push((0.5 * (lo + hi), z0 >= 0.0));
                }
            }
            out
        }
    }
}

impl WettedSurface {
    /// The smooth pieces of the wetted contour, as (start, end, start kind, end kind) arclengths.
    fn pieces_of(section: &Section, pose: &Pose, free_surface: bool) -> Result<(Vec<Piece>, bool)> {
        let corners = &section.corners;
        let p = section.perimeter;
        let cuts = if free_surface {
            crossings(section, pose)
        } else {
            Vec::new()
        };
        if cuts.is_empty() {
            let wet = !free_surface || pose.to_earth(section.point(0.0)).y < 0.0;
            if !wet {
                return Err(Error::numerical(
                    "the section is entirely out of the water: no wetted surface is left (reduce the motion amplitude or check section.submergence)",
                ));
            }
            if corners.is_empty() {
                return Ok((vec![(0.0, p, End::Smooth, End::Smooth)], true));
            }
            let n = corners.len();
            let v = (0..n)
                .map(|k| {
                    let a = corners[k];
                    let b = if k + 1 < n {
                        corners[k + 1]
                    } else {
                        corners[0] + p
                    };
                    (a, b, End::Corner, End::Corner)
                })
                .collect();
            return Ok((v, true));
        }
        if cuts.len() != 2 {
            return Err(Error::numerical(format!(
                "the section crosses the free surface {} times; only sections with one wetted part (two waterline points) are supported",
                cuts.len()
            )));
        }
        let (sa, sb) = if cuts[0].1 {
            (cuts[0].0, cuts[1].0)
        } else {
            (cuts[1].0, cuts[0].0 + p)
        };
        let mut inner: Vec<Real> = corners
            .iter()
            .flat_map(|&c| [c, c + p])
            .filter(|&c| c > sa + 1e-9 * p && c < sb - 1e-9 * p)
            .collect();
        inner.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let mut bounds = vec![(sa, End::Waterline)];
        bounds.extend(inner.into_iter().map(|c| (c, End::Corner)));
        bounds.push((sb, End::Waterline));
        let v = bounds
            .windows(2)
            .map(|w| (w[0].0, w[1].0, w[0].1, w[1].1))
            .collect();
        Ok((v, false))
    }

    /// Decide how many panels each piece gets, from `total` panels on the whole contour.
    pub fn plan(
        section: &Section,
        pose: &Pose,
        free_surface: bool,
        total: usize,
    ) -> Result<PanelPlan> {
        let (pieces, _) = Self::pieces_of(section, pose, free_surface)?;
        let density = total as Real / section.perimeter;
        let counts = pieces
            .iter()
            .map(|(a, b, _, _)| (((b - a) * density).round() as usize).max(3))
            .collect();
        Ok(PanelPlan {
            counts,
            fixed: None,
        })
    }

    /// The fixed-panel plan: `total` panel nodes on the whole contour, fixed to the body, with a
    /// node at every corner and at the waterline points of `pose` (the rest position), uniform
    /// between them.
    pub fn plan_fixed(
        section: &Section,
        pose: &Pose,
        free_surface: bool,
        total: usize,
    ) -> Result<PanelPlan> {
        let p = section.perimeter;
        let mut breaks: Vec<Real> = section.corners.iter().map(|&c| section.wrap(c)).collect();
        if free_surface {
            breaks.extend(crossings(section, pose).iter().map(|c| section.wrap(c.0)));
        }
        if breaks.is_empty() {
            breaks.push(0.0);
        }
        breaks.sort_by(|a, b| a.total_cmp(b));
        breaks.dedup_by(|a, b| (*a - *b).abs() < 1e-9 * p);
        let density = total as Real / p;
        let mut nodes = Vec::with_capacity(total + breaks.len());
        for k in 0..breaks.len() {
            let a = breaks[k];
            let b = if k + 1 < breaks.len() {
                breaks[k + 1]
            } else {
                breaks[0] + p
            };
            let n = (((b - a) * density).round() as usize).max(1);
            nodes.extend((0..n).map(|i| a + (b - a) * i as Real / n as Real));
        }
        Ok(PanelPlan {
            counts: Vec::new(),
            fixed: Some(nodes),
        })
    }

    /// The wetted surface with fixed panels: the panels of `nodes` whose middle is below z = 0.
    fn build_fixed(
        section: &Section,
        pose: &Pose,
        free_surface: bool,
        nodes: &[Real],
    ) -> Result<Self> {
        let p = section.perimeter;
        let n = nodes.len();
        let end = |k: usize| {
            if k + 1 < n {
                nodes[k + 1]
            } else {
                nodes[0] + p
            }
        };
        let wet: Vec<bool> = (0..n)
            .map(|k| {
                !free_surface || pose.to_earth(section.point(0.5 * (nodes[k] + end(k)))).y < 0.0
            })
            .collect();
        let count = wet.iter().filter(|&&w| w).count();
        if count == 0 {
            return Err(Error::numerical(
                "the section is entirely out of the water: no wetted panel is left (reduce the motion amplitude or check section.submergence)",
            ));
        }
        let closed = count == n;
        let first = if closed {
            0
        } else {
            let starts: Vec<usize> = (0..n)
                .filter(|&k| wet[k] && !wet[(k + n - 1) % n])
                .collect();
            if starts.len() != 1 {
                return Err(Error::numerical(format!(
                    "the wetted panels form {} separate parts; only sections with one wetted part (two waterline points) are supported",
                    starts.len()
                )));
            }
            starts[0]
        };
        let is_corner = |s: Real| {
            let s = section.wrap(s);
            section.corners.iter().any(|&c| {
                (section.wrap(c) - s).abs() < 1e-9 * p
                    || (section.wrap(c) - s).abs() > p * (1.0 - 1e-9)
            })
        };
        let mut panels = Vec::with_capacity(count);
        let mut ranges = Vec::new();
        let mut start = 0;
        for j in 0..count {
            let k = (first + j) % n;
            // Arclength increasing along the wetted run, across the end of the contour.
            let shift = if k < first { p } else { 0.0 };
            let (s0, s1) = (nodes[k] + shift, end(k) + shift);
            if j > 0 && is_corner(s0) {
                ranges.push(start..j);
                start = j;
            }
            panels.push(make_panel(section, pose, s0, s1, ranges.len()));
        }
        ranges.push(start..count);
        check_panels(&panels)?;
        let waterline = if closed {
            None
        } else {
            // The free surface meets the contour at its exact crossings; the run of wet panels
            // ends within half a panel of them.
            let cuts = crossings(section, pose);
            if cuts.len() == 2 {
                let (sa, sb) = if cuts[0].1 {
                    (cuts[0].0, cuts[1].0)
                } else {
                    (cuts[1].0, cuts[0].0)
                };
                Some([
                    pose.to_earth(section.point(sa)),
                    pose.to_earth(section.point(sb)),
                ])
            } else {
                Some([panels[0].a, panels[count - 1].b])
            }
        };
        Ok(Self {
            panels,
            closed,
            pieces: ranges,
            waterline,
            stencils: Default::default(),
        })
    }

    /// Build the wetted surface at `pose` with the panel counts of `plan` (re-planned with the
    /// same density if the number of pieces changed).
    pub fn build(
        section: &Section,
        pose: &Pose,
        free_surface: bool,
        plan: &PanelPlan,
        total: usize,
    ) -> Result<Self> {
        if let Some(nodes) = &plan.fixed {
            return Self::build_fixed(section, pose, free_surface, nodes);
        }
        let (pieces, closed) = Self::pieces_of(section, pose, free_surface)?;
        let counts = if pieces.len() == plan.counts.len() {
            plan.counts.clone()
        } else {
            Self::plan(section, pose, free_surface, total)?.counts
        };
        let mut panels = Vec::new();
        let mut ranges = Vec::new();
        for (k, (&(sa, sb, ea, eb), &n)) in pieces.iter().zip(&counts).enumerate() {
            let start = panels.len();
            let nodes: Vec<Real> = (0..=n)
                .map(|i| sa + (sb - sa) * stretch(i as Real / n as Real, ea, eb))
                .collect();
            for w in nodes.windows(2) {
                panels.push(make_panel(section, pose, w[0], w[1], k));
            }
            ranges.push(start..panels.len());
        }
        check_panels(&panels)?;
        let waterline = if closed {
            None
        } else {
            Some([panels[0].a, panels[panels.len() - 1].b])
        };
        Ok(Self {
            panels,
            closed,
            pieces: ranges,
            waterline,
            stencils: Default::default(),
        })
    }

    /// Number of panels.
    pub fn len(&self) -> usize {
        self.panels.len()
    }

    /// True when there are no panels.
    pub fn is_empty(&self) -> bool {
        self.panels.is_empty()
    }

    /// True when panel `nb - 1 - i` is the mirror image of panel `i` under y -> -y for every
    /// `i` (ends swapped, normal mirrored, same shape, length and curvature), to
    /// [`MIRROR_TOLERANCE`] of the largest coordinate: a symmetric section upright in symmetric
    /// motion (heave), whose panels are laid out alike from both waterline points.
    pub fn is_mirror_symmetric(&self) -> bool {
        let p = &self.panels;
        let nb = p.len();
        let scale = p
            .iter()
            .flat_map(|q| [q.a.x, q.a.y, q.b.x, q.b.y])
            .fold(0.0, |m: Real, v| m.max(v.abs()));
        let tol = MIRROR_TOLERANCE * scale;
        let close =
            |u: Vec2, v: Vec2, tol: Real| (u.x + v.x).abs() <= tol && (u.y - v.y).abs() <= tol;
        nb > 0
            && (0..nb).all(|i| {
                let (q, r) = (&p[i], &p[nb - 1 - i]);
                let shape = match (q.shape, r.shape) {
                    (PanelShape::Straight, PanelShape::Straight) => true,
                    (
                        PanelShape::Arc {
                            centre: c,
                            radius: a,
                            ..
                        },
                        PanelShape::Arc {
                            centre: d,
                            radius: b,
                            ..
                        },
                    ) => close(c, d, tol) && (a - b).abs() <= tol,
                    _ => false,
                };
                shape
                    && close(q.a, r.b, tol)
                    && close(q.b, r.a, tol)
                    && close(q.mid, r.mid, tol)
                    && close(q.n, r.n, MIRROR_TOLERANCE)
                    && (q.length - r.length).abs() <= tol
                    && (q.kappa - r.kappa).abs()
                        <= MIRROR_TOLERANCE * q.kappa.abs().max(1.0 / scale)
            })
    }
}

/// Relative asymmetry up to which [`WettedSurface::is_mirror_symmetric`] holds: positions
/// computed along the two halves of a symmetric contour differ by a few units in the last
/// place (2e-15 of the radius for the paper's semicircle in heave).
pub const MIRROR_TOLERANCE: Real = 1e-13;

/// Every panel has a positive length and a finite position.
fn check_panels(panels: &[Panel]) -> Result<()> {
    for p in panels {
        if p.length.is_nan() || p.length <= 0.0 || !p.mid.x.is_finite() || !p.mid.y.is_finite() {
            return Err(Error::numerical(
                "a body panel degenerated (zero length or non-finite position)",
            ));
        }
    }
    Ok(())
}

fn make_panel(section: &Section, pose: &Pose, s0: Real, s1: Real, piece: usize) -> Panel {
    let sm = 0.5 * (s0 + s1);
    match &section.curve {
        Curve::Circle { radius } => {
            let centre = pose.origin;
            let phi0 = PI / 2.0 + s0 / radius + pose.angle;
            let phi1 = PI / 2.0 + s1 / radius + pose.angle;
            let phim = 0.5 * (phi0 + phi1);
            let e = Vec2::new(phim.cos(), phim.sin());
            let t = Vec2::new(-phim.sin(), phim.cos());
            Panel {
                shape: PanelShape::Arc {
                    centre,
                    radius: *radius,
                    phi0,
                    phi1,
                },
                a: centre + Vec2::new(phi0.cos(), phi0.sin()) * *radius,
                b: centre + Vec2::new(phi1.cos(), phi1.sin()) * *radius,
                mid: centre + e * *radius,
                t,
                n: -e,
                kappa: 1.0 / radius,
                length: radius * (phi1 - phi0),
                s: sm,
                piece,
            }
        }
        Curve::Polygon { .. } => {
            let a = pose.to_earth(section.point(s0));
            let b = pose.to_earth(section.point(s1));
            let t = (b - a).normalize();
            Panel {
                shape: PanelShape::Straight,
                a,
                b,
                mid: 0.5 * (a + b),
                t,
                n: rot90(t),
                kappa: section.curvature(sm),
                length: (b - a).norm(),
                s: sm,
                piece,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn semicircle_wetted_half() {
        let c = Section::circle(10.0, 0.0);
        let pose = Pose {
            origin: Vec2::zeros(),
            angle: 0.0,
        };
        let plan = WettedSurface::plan(&c, &pose, true, 150).unwrap();
        let w = WettedSurface::build(&c, &pose, true, &plan, 150).unwrap();
        assert_eq!(w.len(), 75);
        let [l, r] = w.waterline.unwrap();
        assert!((l - Vec2::new(-10.0, 0.0)).norm() < 1e-9, "{l}");
        assert!((r - Vec2::new(10.0, 0.0)).norm() < 1e-9, "{r}");
        let len: Real = w.panels.iter().map(|p| p.length).sum();
        assert!((len - PI * 10.0).abs() < 1e-9);
    }

    #[test]
    fn box_has_three_wetted_pieces() {
        let b = Section::rectangle(20.0, 10.0, 10.0);
        let pose = Pose {
            origin: Vec2::zeros(),
            angle: 0.0,
        };
        let plan = WettedSurface::plan(&b, &pose, true, 150).unwrap();
        let w = WettedSurface::build(&b, &pose, true, &plan, 150).unwrap();
        assert_eq!(w.pieces.len(), 3);
        let len: Real = w.panels.iter().map(|p| p.length).sum();
        assert!((len - 40.0).abs() < 1e-9);
        // Bottom panels point into the body (+z).
        let mid = &w.panels[w.pieces[1].start + 2];
        assert!((mid.n - Vec2::new(0.0, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn mirror_symmetry_of_the_wetted_surface() {
        let c = Section::circle(10.0, 0.0);
        let b = Section::rectangle(20.0, 10.0, 5.0);
        let heaved = Pose {
            origin: Vec2::new(0.0, 0.37),
            angle: 0.0,
        };
        let swayed = Pose {
            origin: Vec2::new(1e-9, 0.0),
            angle: 0.0,
        };
        let rolled = Pose {
            origin: Vec2::new(0.0, 0.0),
            angle: 1e-9,
        };
        // A circle rolled about its centre is the same circle; a rolled box is not.
        for (s, roll_breaks_it) in [(&c, false), (&b, true)] {
            let wet = |pose: &Pose| {
                let plan = WettedSurface::plan(s, pose, true, 150).unwrap();
                WettedSurface::build(s, pose, true, &plan, 150).unwrap()
            };
            assert!(wet(&heaved).is_mirror_symmetric());
            assert!(!wet(&swayed).is_mirror_symmetric());
            assert_eq!(wet(&rolled).is_mirror_symmetric(), !roll_breaks_it);
        }
    }

    #[test]
    fn fixed_panels_switch_by_whole_panels() {
        let c = Section::circle(10.0, 0.0);
        let rest = Pose {
            origin: Vec2::zeros(),
            angle: 0.0,
        };
        let plan = WettedSurface::plan_fixed(&c, &rest, true, 150).unwrap();
        let w = WettedSurface::build(&c, &rest, true, &plan, 150).unwrap();
        // At rest the same half circle as the exact cut, uniform panels.
        assert_eq!(w.len(), 75);
        let len: Real = w.panels.iter().map(|p| p.length).sum();
        assert!((len - PI * 10.0).abs() < 1e-9);
        assert!((w.panels[0].a - Vec2::new(-10.0, 0.0)).norm() < 1e-9);
        // Raised by 1 m: whole panels of the same length, the ends within half a panel of the
        // exact waterline; the waterline points are the exact crossings.
        let up = Pose {
            origin: Vec2::new(0.0, 1.0),
            angle: 0.0,
        };
        let w = WettedSurface::build(&c, &up, true, &plan, 150).unwrap();
        let h = 2.0 * PI * 10.0 / 150.0;
        assert!(w.panels.iter().all(|p| (p.length - h).abs() < 1e-9));
        let exact = 2.0 * 10.0 * 0.1f64.acos();
        assert!((w.len() as Real * h - exact).abs() <= h + 1e-9);
        let [l, r] = w.waterline.unwrap();
        assert!(l.y.abs() < 1e-9 && r.y.abs() < 1e-9);
        assert!((r.x - (99.0f64).sqrt()).abs() < 1e-9);
        assert!(w.panels.iter().all(|p| p.mid.y < 0.0));
        // Arclength increases along the wetted run (it wraps past the contour's start).
        assert!(w.panels.windows(2).all(|q| q[1].s > q[0].s));
    }

    #[test]
    fn fixed_panels_of_the_box_have_nodes_at_the_corners() {
        let b = Section::rectangle(20.0, 10.0, 10.0);
        let rest = Pose {
            origin: Vec2::zeros(),
            angle: 0.0,
        };
        let plan = WettedSurface::plan_fixed(&b, &rest, true, 160).unwrap();
        let nodes = plan.fixed.as_ref().unwrap();
        assert_eq!(nodes.len(), 160);
        for &c in &b.corners {
            assert!(
                nodes.iter().any(|&s| (b.wrap(s) - b.wrap(c)).abs() < 1e-9),
                "{c}"
            );
        }
        let w = WettedSurface::build(&b, &rest, true, &plan, 160).unwrap();
        assert_eq!(w.pieces.len(), 3);
        let len: Real = w.panels.iter().map(|p| p.length).sum();
        assert!((len - 40.0).abs() < 1e-9);
    }

    #[test]
    fn out_of_water_is_an_error() {
        let c = Section::circle(1.0, 0.0);
        let pose = Pose {
            origin: Vec2::new(0.0, 5.0),
            angle: 0.0,
        };
        assert!(WettedSurface::plan(&c, &pose, true, 50).is_err());
    }
}
