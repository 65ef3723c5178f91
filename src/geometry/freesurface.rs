//! The free-surface grid: collocation nodes on z = 0, desingularised sources above them, and the
//! damping profile of the numerical beach.
//!
//! On each side of the body: uniform spacing `dx` out to `fs_wavelengths` wavelengths, then a
//! beach of `beach_wavelengths` wavelengths whose spacing grows geometrically by `beach_growth`
//! per node and whose damping rate rises smoothly from 0 to `beach_strength * sigma` (the septic
//! smoothstep [`beach_profile`], whose first three derivatives vanish at both ends). Beyond the
//! beach a coarse far field of `far` metres, its spacing growing by [`FAR_GROWTH`] per node and
//! fully damped, carries the non-radiating near field of the body's flow (which decays only
//! algebraically in deep water) far from the body for a few nodes; cut off at the beach
//! instead, the truncation shifts the small radiation damping of a deep box in heave by about
//! 2% of its value. Next to the body the spacing is refined to `near` and grows by
//! 1.2 per node up to `dx`; the first node sits `first` from the waterline at rest (at least
//! [`MIN_CLEARANCE`] times `near`). Each source sits
//! `desingularisation * (local spacing)` above its node (Cao, Schultz & Beck 1991).

use crate::math::Real;

/// Sizes that define a free-surface grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSpec {
    /// Uniform node spacing near the body \[m].
    pub dx: Real,
    /// Length of the uniform part on each side \[m].
    pub inner: Real,
    /// Length of the beach on each side \[m].
    pub beach: Real,
    /// Spacing growth ratio in the beach.
    pub growth: Real,
    /// Length of the damped, coarse far field beyond the beach on each side \[m].
    pub far: Real,
    /// Peak damping rate \[1/s].
    pub nu_max: Real,
    /// Source height over local spacing.
    pub desing: Real,
    /// Node spacing next to the body \[m] (graded by 1.2 per node up to `dx`).
    pub near: Real,
    /// Distance of the first node from the waterline at rest \[m]; at least [`MIN_CLEARANCE`]
    /// times `near` (`Simulation::new` refuses less).
    pub first: Real,
    /// Length over which the nodes follow the moving waterline \[m].
    pub follow: Real,
}

/// Growth ratio of the spacing from the body's fine spacing to the uniform one.
pub const NEAR_GROWTH: Real = 1.2;

/// Smallest distance of the first node from the waterline, over the spacing next to the body.
pub const MIN_CLEARANCE: Real = 0.1;

/// Growth ratio of the spacing in the far field beyond the beach.
pub const FAR_GROWTH: Real = 1.2;

/// Free-surface nodes, sorted by y.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeSurfaceGrid {
    /// Node positions y \[m] (on z = 0), ascending.
    pub y: Vec<Real>,
    /// Source heights above the nodes \[m].
    pub height: Vec<Real>,
    /// Damping rate at the nodes \[1/s].
    pub nu: Vec<Real>,
    /// Index of the first node right of the body (nodes `..split` are left of it).
    pub split: usize,
    /// True when the body pierces the free surface (a gap between the two sides).
    pub gap: bool,
    /// Node positions with the body at rest.
    pub rest: Vec<Real>,
    /// How much of the waterline's displacement each node follows (1 next to the body, 0 far
    /// away, a cosine in between).
    pub weight: Vec<Real>,
    /// Waterline positions (left, right) at rest.
    pub rest_waterline: (Real, Real),
    /// Source heights as laid out (before any lowering next to an overhanging body).
    pub rest_height: Vec<Real>,
}

/// The beach's damping profile over its length, `xi` from 0 at its start to 1 at its end: the
/// septic smoothstep `35 xi^4 - 84 xi^5 + 70 xi^6 - 20 xi^7`, clamped to \[0, 1] outside.
///
/// A wave reflects from where the damping rate's derivatives jump; with the first three of
/// them zero at both ends the reflection is far below that of a cosine profile (whose second
/// derivative jumps): in the forced semicircle's steady state the beach's share of the heave
/// force amplitude fell from 8.5e-4 to 2.6e-5 with the same beach of four wavelengths
/// (`docs/method.md`, "The beach").
pub fn beach_profile(xi: Real) -> Real {
    let x = xi.clamp(0.0, 1.0);
    x * x * x * x * (35.0 + x * (-84.0 + x * (70.0 - 20.0 * x)))
}

impl FreeSurfaceGrid {
    /// A grid with nodes left of `y_left` and right of `y_right` (the waterline points at rest;
    /// equal for a submerged body, where the grid is continuous).
    pub fn new(y_left: Real, y_right: Real, spec: &GridSpec) -> Self {
        // Distances of the nodes from the waterline on one side, with their spacings.
        let mut d = Vec::new();
        let mut h = Vec::new();
        let mut hh = spec.near.min(spec.dx);
        let mut x = spec.first;
        while hh < spec.dx * 0.999 {
            d.push(x);
            h.push(hh);
            hh = (hh * NEAR_GROWTH).min(spec.dx);
            x += hh;
        }
        while x < spec.inner {
            d.push(x);
            h.push(spec.dx);
            x += spec.dx;
        }
        let start = x - 0.5 * spec.dx;
        let mut dx = spec.dx;
        while x < start + spec.beach {
            d.push(x);
            h.push(dx);
            dx *= spec.growth;
            x += dx;
        }
        // The far field: fully damped (the beach's peak rate), coarse.
        let end = x;
        while x < end + spec.far {
            d.push(x);
            h.push(dx);
            dx *= FAR_GROWTH;
            x += dx;
        }
        let nu_of = |dist: Real| {
            if dist <= start {
                0.0
            } else {
                spec.nu_max * beach_profile((dist - start) / spec.beach)
            }
        };
        let n = d.len();
        let w_of = |dist: Real| {
            if y_right <= y_left || dist >= spec.follow {
                0.0
            } else {
                0.5 * (1.0 + (std::f64::consts::PI * dist / spec.follow).cos())
            }
        };
        let mut weight = Vec::with_capacity(2 * n);
        for k in (0..n).rev() {
            weight.push(w_of(d[k]));
        }
        for k in 0..n {
            weight.push(w_of(d[k]));
        }
        let mut y = Vec::with_capacity(2 * n);
        let mut height = Vec::with_capacity(2 * n);
        let mut nu = Vec::with_capacity(2 * n);
        for k in (0..n).rev() {
            y.push(y_left - d[k]);
            height.push(spec.desing * h[k]);
            nu.push(nu_of(d[k]));
        }
        for k in 0..n {
            y.push(y_right + d[k]);
            height.push(spec.desing * h[k]);
            nu.push(nu_of(d[k]));
        }
        Self {
            rest: y.clone(),
            rest_height: height.clone(),
            y,
            height,
            nu,
            split: n,
            gap: y_right > y_left,
            weight,
            rest_waterline: (y_left, y_right),
        }
    }

    /// The grid with its near nodes moved to follow waterline points at `y_left`, `y_right`.
    pub fn follow(&self, y_left: Real, y_right: Real) -> Self {
        let dl = y_left - self.rest_waterline.0;
        let dr = y_right - self.rest_waterline.1;
        let mut g = self.clone();
        for k in 0..self.y.len() {
            let shift = if k < self.split { dl } else { dr };
            g.y[k] = self.rest[k] + self.weight[k] * shift;
        }
        g
    }

    /// True when the node positions or the source heights (lowered next to an overhanging
    /// body) differ from `other`'s: the influences among nodes and sources then change.
    pub fn moved_from(&self, other: &Self) -> bool {
        self.y != other.y || self.height != other.height
    }

    /// Values `v` given at this grid's nodes, carried to the nodes of `to` (same layout), within
    /// each side of the body: cubic Lagrange interpolation through the two nearest nodes on each
    /// side of the new position; quadratic through the three end nodes in the last interval
    /// of a side; and beyond a side's end node (a node that moved towards the body past the old
    /// first node) the end value continued with the slope of the least-squares straight line
    /// through the four end nodes. Nodes that did not move are copied. Every piece passes
    /// through the nodal values, so the result is continuous in the displacement and exact for
    /// straight lines.
    ///
    /// None of these weights amplifies a node-to-node (sawtooth) oscillation, which one-sided
    /// cubic interpolation or polynomial extrapolation at the body end do (by 1.2 and 3.6 for a
    /// shift of 0.3 spacings): repeated every step as the waterline moves, that amplification
    /// grew a sawtooth next to the body in large-amplitude heave until the run blew up.
    pub fn remap(&self, to: &Self, v: &[Real]) -> Vec<Real> {
        let n = self.y.len();
        let mut out = v.to_vec();
        let sides = [(0, self.split), (self.split, n)];
        for (k, o) in out.iter_mut().enumerate() {
            let yq = to.y[k];
            if yq == self.y[k] {
                continue;
            }
            let (lo, hi) = if k < self.split { sides[0] } else { sides[1] };
            if hi - lo < 4 {
                continue;
            }
            *o = carry(&self.y[lo..hi], &v[lo..hi], yq);
        }
        out
    }

    /// An empty grid (unbounded fluid).
    pub fn empty() -> Self {
        Self {
            y: Vec::new(),
            height: Vec::new(),
            nu: Vec::new(),
            split: 0,
            gap: false,
            rest: Vec::new(),
            rest_height: Vec::new(),
            weight: Vec::new(),
            rest_waterline: (0.0, 0.0),
        }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.y.len()
    }

    /// True without a free surface.
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }

    /// Linear interpolation of nodal values `v` at `y`; `None` outside the grid or in the gap
    /// around the body.
    pub fn interpolate(&self, v: &[Real], yq: Real) -> Option<Real> {
        let n = self.y.len();
        if n < 2 || yq < self.y[0] || yq > self.y[n - 1] {
            return None;
        }
        let k = self.y.partition_point(|&y| y <= yq).clamp(1, n - 1);
        if self.gap && k == self.split {
            // Between the last node left of the body and the first right of it.
            return None;
        }
        let (y0, y1) = (self.y[k - 1], self.y[k]);
        let w = (yq - y0) / (y1 - y0);
        Some((1.0 - w) * v[k - 1] + w * v[k])
    }
}

/// The value at `yq` of nodal values `v` at ascending positions `y` (at least four), as
/// [`FreeSurfaceGrid::remap`] describes.
fn carry(y: &[Real], v: &[Real], yq: Real) -> Real {
    let m = y.len();
    let j = y.partition_point(|&x| x <= yq);
    let lagrange = |idx: std::ops::Range<usize>| {
        let mut acc = 0.0;
        for a in idx.clone() {
            let mut l = 1.0;
            for b in idx.clone() {
                if a != b {
                    l *= (yq - y[b]) / (y[a] - y[b]);
                }
            }
            acc += l * v[a];
        }
        acc
    };
    // The end value `e` continued with the least-squares slope of the four end nodes.
    let line = |idx: std::ops::Range<usize>, e: usize| {
        let c = idx.len() as Real;
        let ym = idx.clone().map(|i| y[i]).sum::<Real>() / c;
        let vm = idx.clone().map(|i| v[i]).sum::<Real>() / c;
        let sxx: Real = idx.clone().map(|i| (y[i] - ym) * (y[i] - ym)).sum();
        let sxv: Real = idx.map(|i| (y[i] - ym) * (v[i] - vm)).sum();
        v[e] + sxv / sxx * (yq - y[e])
    };
    if j == 0 {
        line(0..4, 0)
    } else if j >= m {
        line(m - 4..m, m - 1)
    } else if j == 1 {
        lagrange(0..3)
    } else if j == m - 1 {
        lagrange(m - 3..m)
    } else {
        lagrange(j - 2..j + 2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beach_profile_rises_monotonically_and_flat_at_both_ends() {
        assert_eq!(beach_profile(-1.0), 0.0);
        assert_eq!(beach_profile(0.0), 0.0);
        assert!((beach_profile(0.5) - 0.5).abs() < 1e-15);
        assert!((beach_profile(1.0) - 1.0).abs() < 1e-15);
        assert_eq!(beach_profile(2.0), 1.0);
        let mut last = 0.0;
        for k in 1..=1000 {
            let v = beach_profile(k as Real / 1000.0);
            assert!(v > last, "not rising at {k}");
            last = v;
        }
        // Fourth-order contact at both ends: the first three derivatives vanish.
        for h in [1e-2, 1e-3] {
            assert!((beach_profile(h) / (35.0 * h.powi(4)) - 1.0).abs() < 3.0 * h);
            assert!(((1.0 - beach_profile(1.0 - h)) / (35.0 * h.powi(4)) - 1.0).abs() < 3.0 * h);
        }
    }

    #[test]
    fn layout_is_symmetric_and_graded() {
        let spec = GridSpec {
            dx: 1.0,
            inner: 20.0,
            beach: 20.0,
            far: 0.0,
            growth: 1.1,
            nu_max: 1.0,
            desing: 1.0,
            near: 1.0,
            first: 0.5,
            follow: 5.0,
        };
        let g = FreeSurfaceGrid::new(-5.0, 5.0, &spec);
        let n = g.len();
        assert_eq!(n % 2, 0);
        for k in 0..n / 2 {
            assert!((g.y[k] + g.y[n - 1 - k]).abs() < 1e-12);
        }
        assert!((g.y[g.split] - 5.5).abs() < 1e-12);
        assert_eq!(g.nu[g.split], 0.0);
        assert!(g.nu[n - 1] > 0.9);
        assert!(g.interpolate(&vec![1.0; n], 0.0).is_none());
        assert_eq!(g.interpolate(&vec![1.0; n], 7.0), Some(1.0));
        // Following the waterline and remapping a cubic reproduces it exactly.
        let f = g.follow(-5.3, 5.2);
        assert!(f.y[g.split] > 5.5 + 0.19 && f.y[g.split] < 5.7 + 1e-12);
        assert_eq!(f.y[n - 1], g.y[n - 1]);
        let cubic = |y: Real| 0.1 * y * y * y - y + 2.0;
        let v: Vec<Real> = g.y.iter().map(|&y| cubic(y)).collect();
        let r = g.remap(&f, &v);
        for k in 0..n {
            // Exact where the cubic interpolation is used; the end intervals are quadratic or
            // linear.
            let exact = (r[k] - cubic(f.y[k])).abs() < 1e-9;
            let near_end = [0, g.split - 1, g.split, n - 1]
                .iter()
                .any(|&e| k.abs_diff(e) <= 1);
            assert!(exact || near_end, "{k}");
        }
        // A linear field is carried exactly everywhere, extrapolation included.
        let lin: Vec<Real> = g.y.iter().map(|&y| 0.3 * y - 1.0).collect();
        let r = g.remap(&f, &lin);
        for k in 0..n {
            assert!((r[k] - (0.3 * f.y[k] - 1.0)).abs() < 1e-9, "{k}");
        }
    }

    /// The waterline moving back and forth by a few spacings, step after step, does not grow a
    /// node-to-node oscillation next to the body.
    #[test]
    fn remapping_back_and_forth_does_not_grow_a_sawtooth() {
        let spec = GridSpec {
            dx: 1.0,
            inner: 20.0,
            beach: 20.0,
            far: 0.0,
            growth: 1.1,
            nu_max: 1.0,
            desing: 1.0,
            near: 0.1,
            first: 0.05,
            follow: 12.0,
        };
        let g = FreeSurfaceGrid::new(-5.0, 5.0, &spec);
        let n = g.len();
        let mut v: Vec<Real> = (0..n)
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let mut from = g.clone();
        let mut peak: Real = 0.0;
        for step in 1..=400 {
            // The waterline swings +-0.8 m (8 near spacings) in 50 steps.
            let d = 0.8 * (step as Real * std::f64::consts::PI / 25.0).sin();
            let to = g.follow(-5.0 - d, 5.0 + d);
            v = from.remap(&to, &v);
            from = to;
            // The ten nodes on each side of the body.
            for x in &v[g.split - 10..g.split + 10] {
                peak = peak.max(x.abs());
            }
        }
        // (One-sided cubic interpolation with cubic extrapolation at the body end: 14.7.)
        assert!(peak <= 1.0 + 1e-12, "sawtooth grew to {peak}");
    }
}
