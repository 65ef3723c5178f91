//! Section contours in body coordinates: circle, box and offsets polygon.
//!
//! A contour is a closed curve traversed counter-clockwise in the (y, z) plane (from +y towards
//! +z), parametrised by arclength `s` in \[0, perimeter). The unit tangent is `t(s)`, the unit
//! normal `n(s) = e_x x t` points into the body (out of the fluid, as in the paper), and the
//! curvature `kappa = d(angle of t)/ds` is positive where the centre of curvature is in the body.

use crate::config::{Config, SectionShape};
use crate::error::{Error, ErrorKind, Result};
use crate::math::{Real, Vec2, cross, rot90};
use std::f64::consts::PI;

/// The geometry of a contour.
#[derive(Debug, Clone, PartialEq)]
pub enum Curve {
    /// Circle of the given radius about the body origin.
    Circle {
        /// Radius \[m].
        radius: Real,
    },
    /// Closed polygon, counter-clockwise, vertices in body coordinates (not repeated at the end).
    Polygon {
        /// Vertices.
        vertices: Vec<Vec2>,
        /// Arclength at each vertex (`cum[0] = 0`), plus the perimeter at the end.
        cum: Vec<Real>,
        /// Smooth curvature estimate at each vertex (0 at corners), for the formulations that need
        /// a radius of curvature.
        vertex_curvature: Vec<Real>,
    },
}

/// A section contour with its corners.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// The curve.
    pub curve: Curve,
    /// Arclength positions of the corners (tangent discontinuities), ascending.
    pub corners: Vec<Real>,
    /// Perimeter \[m].
    pub perimeter: Real,
    /// Where the body origin sits in earth axes at rest, (y, z) \[m].
    pub origin_at_rest: Vec2,
}

/// Turning angle above which an offsets vertex is treated as a corner \[rad].
pub const CORNER_ANGLE: Real = 0.35;

impl Section {
    /// Build the section the configuration describes (reads the offsets file if any).
    pub fn from_config(config: &Config) -> Result<Self> {
        let s = &config.section;
        match s.shape {
            SectionShape::Circle => {
                let depth = if config.fluid.free_surface {
                    s.submergence
                } else {
                    0.0
                };
                Ok(Self::circle(s.radius, depth))
            }
            SectionShape::Box => Ok(Self::rectangle(s.beam, s.draft, s.draft)),
            SectionShape::Offsets => {
                let path = s.offsets_file.as_ref().ok_or_else(|| {
                    Error::new(
                        ErrorKind::InvalidParameter,
                        "section.offsets_file is not set",
                    )
                })?;
                let pts = super::offsets::read_offsets(path)?;
                Self::polygon(pts)
            }
        }
    }

    /// A circle of radius `r` whose centre, the body origin, is `depth` below calm water.
    pub fn circle(r: Real, depth: Real) -> Self {
        Self {
            curve: Curve::Circle { radius: r },
            corners: Vec::new(),
            perimeter: 2.0 * PI * r,
            origin_at_rest: Vec2::new(0.0, -depth),
        }
    }

    /// A rectangle of beam `b`, draft `t` and freeboard `f`; origin on the waterline centreline.
    pub fn rectangle(b: Real, t: Real, f: Real) -> Self {
        let v = vec![
            Vec2::new(-b / 2.0, f),
            Vec2::new(-b / 2.0, -t),
            Vec2::new(b / 2.0, -t),
            Vec2::new(b / 2.0, f),
        ];
        Self::polygon(v).expect("a rectangle is a valid polygon")
    }

    /// A closed polygon (vertices in body coordinates, either orientation, first point not
    /// repeated). Rejects degenerate and self-intersecting contours.
    pub fn polygon(mut v: Vec<Vec2>) -> Result<Self> {
        let bad = |m: String| Error::new(ErrorKind::Offsets, m);
        v.dedup_by(|a, b| (*a - *b).norm() < 1e-12);
        if v.len() > 1 && (v[0] - v[v.len() - 1]).norm() < 1e-12 {
            v.pop();
        }
        if v.len() < 3 {
            return Err(bad(format!(
                "the contour has {} distinct points; at least 3 are needed",
                v.len()
            )));
        }
        let n = v.len();
        let area2: Real = (0..n).map(|i| cross(v[i], v[(i + 1) % n])).sum();
        if area2.abs() < 1e-12 {
            return Err(bad("the contour encloses no area".into()));
        }
        if area2 < 0.0 {
            v.reverse();
        }
        if let Some((i, j)) = first_self_intersection(&v) {
            return Err(bad(format!(
                "the contour intersects itself: segment {} ({:.4}, {:.4})-({:.4}, {:.4}) crosses segment {} ({:.4}, {:.4})-({:.4}, {:.4})",
                i + 1,
                v[i].x,
                v[i].y,
                v[(i + 1) % n].x,
                v[(i + 1) % n].y,
                j + 1,
                v[j].x,
                v[j].y,
                v[(j + 1) % n].x,
                v[(j + 1) % n].y
            )));
        }
        let mut cum = vec![0.0];
        for i in 0..n {
            let l = (v[(i + 1) % n] - v[i]).norm();
            cum.push(cum[i] + l);
        }
        let perimeter = cum[n];
        let mut corners = Vec::new();
        let mut vertex_curvature = vec![0.0; n];
        for i in 0..n {
            let prev = v[(i + n - 1) % n];
            let next = v[(i + 1) % n];
            let t0 = (v[i] - prev).normalize();
            let t1 = (next - v[i]).normalize();
            let turn = cross(t0, t1).atan2(t0.dot(&t1));
            if turn.abs() > CORNER_ANGLE {
                corners.push(cum[i]);
            } else {
                // Curvature of the circle through the three points.
                let a = (v[i] - prev).norm();
                let b = (next - v[i]).norm();
                let c = (next - prev).norm();
                vertex_curvature[i] = 2.0 * cross(v[i] - prev, next - v[i]) / (a * b * c);
            }
        }
        Ok(Self {
            curve: Curve::Polygon {
                vertices: v,
                cum,
                vertex_curvature,
            },
            corners,
            perimeter,
            origin_at_rest: Vec2::zeros(),
        })
    }

    /// Wrap an arclength into \[0, perimeter).
    pub fn wrap(&self, s: Real) -> Real {
        s.rem_euclid(self.perimeter)
    }

    fn segment(&self, s: Real) -> (usize, Real) {
        match &self.curve {
            Curve::Circle { .. } => (0, s),
            Curve::Polygon { cum, .. } => {
                let s = self.wrap(s);
                let n = cum.len() - 1;
                let i = match cum.binary_search_by(|c| c.partial_cmp(&s).unwrap()) {
                    Ok(i) => i.min(n - 1),
                    Err(i) => i - 1,
                };
                (i, s - cum[i])
            }
        }
    }

    /// The point at arclength `s`, body coordinates.
    pub fn point(&self, s: Real) -> Vec2 {
        match &self.curve {
            Curve::Circle { radius } => {
                let phi = PI / 2.0 + s / radius;
                Vec2::new(radius * phi.cos(), radius * phi.sin())
            }
            Curve::Polygon { vertices, .. } => {
                let (i, ds) = self.segment(s);
                let n = vertices.len();
                let a = vertices[i];
                let b = vertices[(i + 1) % n];
                a + (b - a).normalize() * ds
            }
        }
    }

    /// The unit tangent at arclength `s` (the following segment's at a vertex).
    pub fn tangent(&self, s: Real) -> Vec2 {
        match &self.curve {
            Curve::Circle { radius } => {
                let phi = PI / 2.0 + s / radius;
                Vec2::new(-phi.sin(), phi.cos())
            }
            Curve::Polygon { vertices, .. } => {
                let (i, _) = self.segment(s);
                let n = vertices.len();
                (vertices[(i + 1) % n] - vertices[i]).normalize()
            }
        }
    }

    /// The unit normal into the body at `s`.
    pub fn normal(&self, s: Real) -> Vec2 {
        rot90(self.tangent(s))
    }

    /// Curvature at `s`: exact for the circle, zero on the box, a smooth estimate interpolated
    /// between vertices for offsets.
    pub fn curvature(&self, s: Real) -> Real {
        match &self.curve {
            Curve::Circle { radius } => 1.0 / radius,
            Curve::Polygon {
                vertices,
                cum,
                vertex_curvature,
            } => {
                let (i, ds) = self.segment(s);
                let n = vertices.len();
                let l = cum[i + 1] - cum[i];
                let w = ds / l;
                (1.0 - w) * vertex_curvature[i] + w * vertex_curvature[(i + 1) % n]
            }
        }
    }

    /// True when the contour between `s0` and `s1` (s0 < s1, unwrapped) is a straight segment.
    pub fn is_straight(&self, s0: Real, s1: Real) -> bool {
        match &self.curve {
            Curve::Circle { .. } => false,
            Curve::Polygon { .. } => {
                let (i0, _) = self.segment(s0 + 1e-12 * self.perimeter);
                let (i1, _) = self.segment(s1 - 1e-12 * self.perimeter);
                i0 == i1
            }
        }
    }

    /// The lowest and the highest z of the contour at rest, in earth axes \[m].
    pub fn vertical_extent_at_rest(&self) -> (Real, Real) {
        let z0 = self.origin_at_rest.y;
        match &self.curve {
            Curve::Circle { radius } => (z0 - radius, z0 + radius),
            Curve::Polygon { vertices, .. } => vertices
                .iter()
                .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(z0 + v.y), hi.max(z0 + v.y))
                }),
        }
    }

    /// Arclength positions of the polygon's vertices (empty for the circle).
    pub fn vertices_s(&self) -> Vec<Real> {
        match &self.curve {
            Curve::Circle { .. } => Vec::new(),
            Curve::Polygon { cum, .. } => cum[..cum.len() - 1].to_vec(),
        }
    }

    /// Squared radius of gyration of the whole contour's area as a uniform lamina about its
    /// centroid \[m2] (the default roll inertia per unit mass).
    pub fn radius_of_gyration_squared(&self) -> Real {
        match &self.curve {
            Curve::Circle { radius } => 0.5 * radius * radius,
            Curve::Polygon { vertices, .. } => {
                let n = vertices.len();
                let (mut a, mut cx, mut cy, mut ixx, mut iyy) = (0.0, 0.0, 0.0, 0.0, 0.0);
                for i in 0..n {
                    let p = vertices[i];
                    let q = vertices[(i + 1) % n];
                    let c = cross(p, q);
                    a += 0.5 * c;
                    cx += (p.x + q.x) * c / 6.0;
                    cy += (p.y + q.y) * c / 6.0;
                    ixx += (p.y * p.y + p.y * q.y + q.y * q.y) * c / 12.0;
                    iyy += (p.x * p.x + p.x * q.x + q.x * q.x) * c / 12.0;
                }
                let (gx, gy) = (cx / a, cy / a);
                (ixx + iyy) / a - gx * gx - gy * gy
            }
        }
    }

    /// Distance from `p` (body coordinates) to the contour, negative inside the section.
    pub fn signed_distance(&self, p: Vec2) -> Real {
        match &self.curve {
            Curve::Circle { radius } => p.norm() - radius,
            Curve::Polygon { vertices, .. } => {
                let n = vertices.len();
                let mut d = Real::INFINITY;
                let mut inside = false;
                for i in 0..n {
                    let a = vertices[i];
                    let b = vertices[(i + 1) % n];
                    let ab = b - a;
                    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
                    d = d.min((p - (a + ab * t)).norm());
                    if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * ab.x {
                        inside = !inside;
                    }
                }
                if inside { -d } else { d }
            }
        }
    }

    /// Area enclosed by the whole contour \[m2].
    pub fn area(&self) -> Real {
        match &self.curve {
            Curve::Circle { radius } => PI * radius * radius,
            Curve::Polygon { vertices, .. } => {
                let n = vertices.len();
                0.5 * (0..n)
                    .map(|i| cross(vertices[i], vertices[(i + 1) % n]))
                    .sum::<Real>()
            }
        }
    }
}

fn segments_cross(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let d1 = cross(b - a, c - a);
    let d2 = cross(b - a, d - a);
    let d3 = cross(d - c, a - c);
    let d4 = cross(d - c, b - c);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: Vec2, q: Vec2, r: Vec2, d: Real| {
        d == 0.0
            && r.x >= p.x.min(q.x)
            && r.x <= p.x.max(q.x)
            && r.y >= p.y.min(q.y)
            && r.y <= p.y.max(q.y)
    };
    on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4)
}

fn first_self_intersection(v: &[Vec2]) -> Option<(usize, usize)> {
    let n = v.len();
    for i in 0..n {
        for j in (i + 1)..n {
            if j == i + 1 || (i == 0 && j == n - 1) {
                continue;
            }
            if segments_cross(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n]) {
                return Some((i, j));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertical_extent_at_rest_of_a_circle_and_a_box() {
        // A circle whose centre sits 3 m below the waterline, a box of draft 4 and freeboard 1.
        assert_eq!(
            Section::circle(2.0, 3.0).vertical_extent_at_rest(),
            (-5.0, -1.0)
        );
        assert_eq!(
            Section::rectangle(6.0, 4.0, 1.0).vertical_extent_at_rest(),
            (-4.0, 1.0)
        );
    }

    #[test]
    fn circle_frame() {
        let c = Section::circle(2.0, 0.0);
        let p = c.point(0.0);
        assert!((p - Vec2::new(0.0, 2.0)).norm() < 1e-15);
        // A quarter turn on: the leftmost point, normal pointing into the body (+y).
        let s = c.perimeter / 4.0;
        assert!((c.point(s) - Vec2::new(-2.0, 0.0)).norm() < 1e-14);
        assert!((c.normal(s) - Vec2::new(1.0, 0.0)).norm() < 1e-14);
    }

    #[test]
    fn rectangle_is_ccw_with_four_corners() {
        let r = Section::rectangle(20.0, 10.0, 10.0);
        assert_eq!(r.corners.len(), 4);
        assert!((r.area() - 400.0).abs() < 1e-12);
        assert!((r.perimeter - 80.0).abs() < 1e-12);
        assert!((r.radius_of_gyration_squared() - (400.0 + 400.0) / 12.0).abs() < 1e-9);
        // Bottom side: normal into the body is +z.
        let s = 10.0 + 20.0 + 5.0;
        assert!((r.normal(s) - Vec2::new(0.0, 1.0)).norm() < 1e-14);
    }

    #[test]
    fn self_intersection_is_rejected() {
        let v = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(4.0, 0.0),
            Vec2::new(4.0, 3.0),
            Vec2::new(2.0, -1.0),
            Vec2::new(0.0, 3.0),
        ];
        let e = Section::polygon(v).unwrap_err();
        assert!(e.message().contains("intersects itself"), "{e}");
    }
}
