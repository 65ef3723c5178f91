//! A recorded motion: a time series of positions read from a text file, interpolated by cubic
//! splines, that drives degrees of freedom in input mode (`accpot simulate --motion-file`).
//!
//! The file (format in `docs/motion-files.md`): `#` comments and blank lines anywhere; a header
//! `time` followed by one or more of `sway`, `heave`, `roll`; then one row per sample, the time
//! \[s] and the positions \[m, m, rad] of the body reference point (`docs/conventions.md`),
//! separated by commas or white space. Times increase; at least four samples.
//!
//! Each position is interpolated by the cubic spline through its samples whose second
//! derivatives at the two ends are those of the cubic through the four samples nearest each end
//! (exact for a cubic motion); velocity and acceleration are the spline's derivatives, so the
//! three are always one motion. For a harmonic motion sampled at w h = 0.16 (T/40) the
//! acceleration is within 4.1e-3 of its amplitude, at w h = 0.08 within 7.9e-4.

use crate::config::Dof;
use crate::error::{Error, ErrorKind, Result};
use crate::math::Real;
use crate::motion::DofState;
use std::path::Path;

/// The largest file read \[bytes].
const MAX_BYTES: u64 = 256 << 20;

/// A recorded motion of one or more degrees of freedom.
#[derive(Debug, Clone)]
pub struct MotionRecord {
    dofs: Vec<Dof>,
    splines: Vec<Spline>,
}

/// A cubic spline through `(t_i, x_i)` with the second derivatives `m_i` at the samples.
#[derive(Debug, Clone)]
struct Spline {
    t: Vec<Real>,
    x: Vec<Real>,
    m: Vec<Real>,
}

/// The second derivative at `t[0]` of the cubic through the four points.
fn end_curvature(t: [Real; 4], x: [Real; 4]) -> Real {
    let d1 = |i: usize| (x[i + 1] - x[i]) / (t[i + 1] - t[i]);
    let d2 = |i: usize| (d1(i + 1) - d1(i)) / (t[i + 2] - t[i]);
    let d3 = (d2(1) - d2(0)) / (t[3] - t[0]);
    2.0 * d2(0) + 2.0 * d3 * (2.0 * t[0] - t[1] - t[2])
}

impl Spline {
    fn new(t: Vec<Real>, x: Vec<Real>) -> Self {
        let n = t.len();
        let four = |idx: [usize; 4]| (idx.map(|i| t[i]), idx.map(|i| x[i]));
        let (ta, xa) = four([0, 1, 2, 3]);
        let (tb, xb) = four([n - 1, n - 2, n - 3, n - 4]);
        let mut m = vec![0.0; n];
        m[0] = end_curvature(ta, xa);
        m[n - 1] = end_curvature(tb, xb);
        // h_{i-1} m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_i m_{i+1} = 6 (s_i - s_{i-1}) for the
        // inner samples, by the Thomas algorithm (diagonally dominant).
        let k = n - 2;
        let h = |i: usize| t[i + 1] - t[i];
        let s = |i: usize| (x[i + 1] - x[i]) / h(i);
        let mut diag = vec![0.0; k];
        let mut rhs = vec![0.0; k];
        for j in 0..k {
            let i = j + 1;
            diag[j] = 2.0 * (h(i - 1) + h(i));
            rhs[j] = 6.0 * (s(i) - s(i - 1));
        }
        rhs[0] -= h(0) * m[0];
        rhs[k - 1] -= h(n - 2) * m[n - 1];
        for j in 1..k {
            let w = h(j) / diag[j - 1];
            diag[j] -= w * h(j);
            rhs[j] -= w * rhs[j - 1];
        }
        m[k] = rhs[k - 1] / diag[k - 1];
        for j in (0..k - 1).rev() {
            m[j + 1] = (rhs[j] - h(j + 1) * m[j + 2]) / diag[j];
        }
        Self { t, x, m }
    }

    /// Position, velocity and acceleration at `t` (held at the ends outside the record).
    fn at(&self, t: Real) -> DofState {
        let n = self.t.len();
        let t = t.clamp(self.t[0], self.t[n - 1]);
        let i = self.t.partition_point(|&ti| ti <= t).clamp(1, n - 1) - 1;
        let h = self.t[i + 1] - self.t[i];
        let a = (self.t[i + 1] - t) / h;
        let b = 1.0 - a;
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        DofState {
            x: a * self.x[i]
                + b * self.x[i + 1]
                + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0,
            v: (self.x[i + 1] - self.x[i]) / h - (3.0 * a * a - 1.0) / 6.0 * h * m0
                + (3.0 * b * b - 1.0) / 6.0 * h * m1,
            a: a * m0 + b * m1,
        }
    }
}

fn bad(source: &str, line: usize, what: impl std::fmt::Display) -> Error {
    Error::new(
        ErrorKind::InvalidInput,
        format!("motion file `{source}`, line {line}: {what}"),
    )
}

impl MotionRecord {
    /// Read a motion file.
    pub fn read(path: &Path) -> Result<Self> {
        let shown = path.display().to_string();
        let cannot = |e: std::io::Error| {
            Error::new(
                ErrorKind::InvalidInput,
                format!("cannot read motion file `{shown}`: {e}"),
            )
        };
        let size = std::fs::metadata(path).map_err(cannot)?.len();
        if size > MAX_BYTES {
            return Err(Error::new(
                ErrorKind::InvalidInput,
                format!("motion file `{shown}` has {size} bytes, more than the {MAX_BYTES} read"),
            ));
        }
        let text = std::fs::read_to_string(path).map_err(cannot)?;
        Self::parse(&text, &shown)
    }

    /// Parse the text of a motion file; `source` names it in errors.
    pub fn parse(text: &str, source: &str) -> Result<Self> {
        let mut dofs: Vec<Dof> = Vec::new();
        let mut header = None;
        let mut times: Vec<Real> = Vec::new();
        let mut columns: Vec<Vec<Real>> = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            let l = raw.split('#').next().unwrap_or("").trim();
            if l.is_empty() {
                continue;
            }
            let fields: Vec<&str> = l
                .split(|c: char| c == ',' || c.is_whitespace())
                .filter(|f| !f.is_empty())
                .collect();
            if header.is_none() {
                if fields.first().map(|f| f.to_ascii_lowercase()) != Some("time".into()) {
                    return Err(bad(
                        source,
                        line,
                        format!(
                            "the header must start with `time`, then one or more of sway, heave, roll (found `{l}`)"
                        ),
                    ));
                }
                for f in &fields[1..] {
                    let d = Dof::ALL
                        .into_iter()
                        .find(|d| d.name().eq_ignore_ascii_case(f))
                        .ok_or_else(|| {
                            bad(
                                source,
                                line,
                                format!("`{f}` is not one of sway, heave, roll"),
                            )
                        })?;
                    if dofs.contains(&d) {
                        return Err(bad(source, line, format!("`{f}` is given twice")));
                    }
                    dofs.push(d);
                }
                if dofs.is_empty() {
                    return Err(bad(
                        source,
                        line,
                        "the header names no degree of freedom (sway, heave, roll)",
                    ));
                }
                header = Some(line);
                columns = vec![Vec::new(); dofs.len()];
                continue;
            }
            if fields.len() != dofs.len() + 1 {
                return Err(bad(
                    source,
                    line,
                    format!(
                        "{} values, but the header has {} columns",
                        fields.len(),
                        dofs.len() + 1
                    ),
                ));
            }
            let mut values = Vec::with_capacity(fields.len());
            for f in &fields {
                match f.parse::<Real>() {
                    Ok(v) if v.is_finite() && v.abs() < 1e9 => values.push(v),
                    _ => {
                        return Err(bad(
                            source,
                            line,
                            format!("`{f}` is not a finite number below 1e9 in size"),
                        ));
                    }
                }
            }
            let t = values[0];
            match times.last() {
                Some(&prev) if t <= prev => {
                    return Err(bad(
                        source,
                        line,
                        format!("time {t} s does not increase (the previous one is {prev} s)"),
                    ));
                }
                _ => {}
            }
            times.push(t);
            for (c, v) in columns.iter_mut().zip(&values[1..]) {
                c.push(*v);
            }
        }
        if header.is_none() {
            return Err(Error::new(
                ErrorKind::InvalidInput,
                format!(
                    "motion file `{source}` has no header line (time, then sway, heave or roll)"
                ),
            ));
        }
        if times.len() < 4 {
            return Err(Error::new(
                ErrorKind::InvalidInput,
                format!(
                    "motion file `{source}` has {} samples: at least 4 are needed",
                    times.len()
                ),
            ));
        }
        let splines = columns
            .into_iter()
            .map(|x| Spline::new(times.clone(), x))
            .collect();
        Ok(Self { dofs, splines })
    }

    /// The degrees of freedom the record drives, in the order of its columns.
    pub fn dofs(&self) -> &[Dof] {
        &self.dofs
    }

    /// The time of the first sample \[s].
    pub fn start(&self) -> Real {
        self.splines[0].t[0]
    }

    /// The time from the first sample to the last \[s].
    pub fn duration(&self) -> Real {
        self.splines[0].t.last().expect("at least four samples") - self.start()
    }

    /// Position, velocity and acceleration of degree of freedom `d` at the record's time `t`, if
    /// the record has it.
    pub fn state(&self, d: Dof, t: Real) -> Option<DofState> {
        let k = self.dofs.iter().position(|&e| e == d)?;
        Some(self.splines[k].at(t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cubic motion is reproduced exactly (to round-off), derivatives included, at samples of
    /// uneven spacing.
    #[test]
    fn a_cubic_motion_is_exact() {
        let f = |t: Real| 0.3 - 0.2 * t + 0.05 * t * t - 0.01 * t * t * t;
        let times = [0.0, 0.3, 0.7, 1.0, 1.6, 2.0, 2.1, 3.0];
        let text: String = std::iter::once("time heave\n".to_string())
            .chain(times.iter().map(|&t| format!("{t} {}\n", f(t))))
            .collect();
        let r = MotionRecord::parse(&text, "cubic").unwrap();
        for t in [0.0, 0.15, 0.7, 1.33, 2.05, 2.999, 3.0] {
            let s = r.state(Dof::Heave, t).unwrap();
            assert!((s.x - f(t)).abs() < 1e-14, "{t}");
            assert!((s.v - (-0.2 + 0.1 * t - 0.03 * t * t)).abs() < 1e-13, "{t}");
            assert!((s.a - (0.1 - 0.06 * t)).abs() < 1e-12, "{t}");
        }
        assert!(r.state(Dof::Sway, 1.0).is_none());
        assert_eq!((r.start(), r.duration()), (0.0, 3.0));
    }

    /// A sampled harmonic motion (w h = 0.16 and 0.08): the largest error of the acceleration,
    /// relative to its amplitude, falls at least as the square of the spacing.
    #[test]
    fn a_harmonic_motion_converges() {
        let w = 1.6;
        let err = |n: usize| {
            let h = 10.0 / n as Real;
            let text: String = std::iter::once("time,roll\n".to_string())
                .chain((0..=n).map(|k| {
                    let t = k as Real * h;
                    format!("{t},{}\n", (w * t).sin())
                }))
                .collect();
            let r = MotionRecord::parse(&text, "harmonic").unwrap();
            (0..1000)
                .map(|j| {
                    let t = 10.0 * j as Real / 1000.0;
                    let s = r.state(Dof::Roll, t).unwrap();
                    let a = -w * w * (w * t).sin();
                    (s.a - a).abs() / (w * w)
                })
                .fold(0.0, Real::max)
        };
        // Measured: 4.1e-3, 7.9e-4 (and 1.4e-4 at 400 samples).
        let (e1, e2) = (err(100), err(200));
        assert!(e1 < 5e-3, "{e1}");
        assert!(e2 < 0.25 * e1, "{e1} {e2}");
    }

    #[test]
    fn bad_files_are_named_with_their_line() {
        let cases = [
            ("", "no header"),
            ("t heave\n0 0\n", "must start with `time`"),
            ("time pitch\n", "`pitch` is not one of"),
            ("time heave heave\n", "given twice"),
            ("time\n", "names no degree of freedom"),
            ("time heave\n0 0\n1 0 3\n", "line 3: 3 values"),
            (
                "time heave\n0 0\n1 0\n1 0\n",
                "line 4: time 1 s does not increase",
            ),
            ("time heave\n0 0\n1 nan\n", "`nan` is not a finite number"),
            ("time heave\n0 0\n1 0\n2 0\n", "3 samples: at least 4"),
        ];
        for (text, want) in cases {
            let e = MotionRecord::parse(text, "m.csv").unwrap_err();
            assert!(e.message().contains(want), "{text:?}: {e}");
            assert!(e.message().contains("m.csv"), "{e}");
        }
        let e = MotionRecord::read(Path::new("/nonexistent/motion.csv")).unwrap_err();
        assert!(e.message().contains("/nonexistent/motion.csv"), "{e}");
        // Comments, blank lines, commas and white space mixed.
        let r = MotionRecord::parse(
            "# a record\ntime, sway, roll\n\n0, 0, 0 # start\n1 0.1 0.01\n2,0.2,0.02\n3 0.3 0.03\n",
            "m.csv",
        )
        .unwrap();
        assert_eq!(r.dofs(), &[Dof::Sway, Dof::Roll]);
        assert!((r.state(Dof::Sway, 1.5).unwrap().v - 0.1).abs() < 1e-12);
        // A record need not start at 0.
        let r = MotionRecord::parse("time heave\n100 0\n101 1\n102 2\n103 3\n", "m.csv").unwrap();
        assert_eq!((r.start(), r.duration()), (100.0, 3.0));
        assert!((r.state(Dof::Heave, 101.5).unwrap().x - 1.5).abs() < 1e-12);
    }
}
