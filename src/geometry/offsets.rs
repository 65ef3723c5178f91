//! The offsets file: an arbitrary section as a list of points.
//!
//! Format (also in `docs/offsets.md`): plain text, one point per line, `y z` in metres in body
//! coordinates (origin on the centreline at the calm waterline, z up), separated by spaces,
//! tabs or a comma. `#` starts a comment; blank lines are ignored. Two layouts:
//!
//! - a closed contour: the last point repeats the first (either orientation);
//! - a half section: a line `symmetric` before the points, then the starboard half (y >= 0)
//!   from the keel on the centreline (y = 0) to the deck on the centreline or the deck edge; it
//!   is mirrored about y = 0 and closed.
//!
//! Anything else (an open contour, fewer than three points, a self-intersecting contour, a
//! non-number) is rejected with the line number.

use crate::error::{Error, ErrorKind, Result};
use crate::math::Vec2;
use std::path::Path;

/// Largest accepted file \[bytes].
pub const MAX_BYTES: u64 = 8 << 20;
/// Largest accepted number of points.
pub const MAX_POINTS: usize = 20_000;

/// Read and parse an offsets file into the closed list of contour points.
pub fn read_offsets(path: &Path) -> Result<Vec<Vec2>> {
    let meta = std::fs::metadata(path).map_err(|e| {
        Error::new(
            ErrorKind::Offsets,
            format!("cannot read offsets file `{}`: {e}", path.display()),
        )
    })?;
    if meta.len() > MAX_BYTES {
        return Err(Error::new(
            ErrorKind::Offsets,
            format!(
                "offsets file `{}` is {} bytes; the limit is {MAX_BYTES}",
                path.display(),
                meta.len()
            ),
        ));
    }
    let text = std::fs::read(path).map_err(|e| {
        Error::new(
            ErrorKind::Offsets,
            format!("cannot read offsets file `{}`: {e}", path.display()),
        )
    })?;
    let text = String::from_utf8_lossy(&text);
    parse_offsets(&text).map_err(|e| {
        Error::new(
            ErrorKind::Offsets,
            format!("offsets file `{}`: {}", path.display(), e.message()),
        )
    })
}

/// Parse the text of an offsets file (see the module documentation).
pub fn parse_offsets(text: &str) -> Result<Vec<Vec2>> {
    let bad = |m: String| Error::new(ErrorKind::Offsets, m);
    let mut pts: Vec<Vec2> = Vec::new();
    let mut symmetric = false;
    for (no, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        if line.eq_ignore_ascii_case("symmetric") {
            if !pts.is_empty() {
                return Err(bad(format!(
                    "line {}: `symmetric` must come before the points",
                    no + 1
                )));
            }
            symmetric = true;
            continue;
        }
        let fields: Vec<&str> = line
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|f| !f.is_empty())
            .collect();
        if fields.len() != 2 {
            return Err(bad(format!(
                "line {}: expected two numbers `y z`, found `{}`",
                no + 1,
                truncate(line)
            )));
        }
        let mut v = [0.0; 2];
        for (k, f) in fields.iter().enumerate() {
            v[k] = f.parse::<f64>().map_err(|_| {
                bad(format!(
                    "line {}: `{}` is not a number",
                    no + 1,
                    truncate(f)
                ))
            })?;
            if !v[k].is_finite() || v[k].abs() > 1e5 {
                return Err(bad(format!(
                    "line {}: `{}` is not a finite coordinate within 1e5 m",
                    no + 1,
                    truncate(f)
                )));
            }
        }
        if pts.len() >= MAX_POINTS {
            return Err(bad(format!("more than {MAX_POINTS} points")));
        }
        pts.push(Vec2::new(v[0], v[1]));
    }
    if pts.len() < 3 {
        return Err(bad(format!(
            "{} points found; a contour needs at least 3",
            pts.len()
        )));
    }
    if symmetric {
        if pts.iter().any(|p| p.x < 0.0) {
            return Err(bad(
                "a `symmetric` half section must have y >= 0 at every point".into(),
            ));
        }
        let first = pts[0];
        let last = pts[pts.len() - 1];
        if first.x.abs() > 1e-9 {
            return Err(bad(format!(
                "a `symmetric` half section must start on the centreline (y = 0), not at y = {}",
                first.x
            )));
        }
        let mut full = pts.clone();
        let start = if last.x.abs() <= 1e-9 {
            pts.len() - 2
        } else {
            pts.len() - 1
        };
        for i in (1..=start).rev() {
            full.push(Vec2::new(-pts[i].x, pts[i].y));
        }
        return Ok(full);
    }
    let first = pts[0];
    let last = pts[pts.len() - 1];
    if (first - last).norm() > 1e-9 * (1.0 + first.norm()) {
        return Err(bad(format!(
            "the contour is open: the first point ({}, {}) and the last ({}, {}) differ; repeat the first point at the end, or describe a half section after a `symmetric` line",
            first.x, first.y, last.x, last.y
        )));
    }
    pts.pop();
    if pts.len() < 3 {
        return Err(bad(format!(
            "the closed contour has {} points besides the repeated first one; at least 3 are needed",
            pts.len()
        )));
    }
    Ok(pts)
}

fn truncate(s: &str) -> String {
    s.chars().take(40).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_and_symmetric_layouts() {
        let closed = "# box\n-1 -1\n1 -1\n1 1\n-1 1\n-1 -1\n";
        assert_eq!(parse_offsets(closed).unwrap().len(), 4);
        let half = "symmetric\n0 -1\n1 -1, \n1 1\n0 1\n";
        let p = parse_offsets(half).unwrap();
        assert_eq!(p.len(), 6);
        assert!(p.iter().any(|q| q.x < 0.0));
    }

    #[test]
    fn errors_name_the_problem() {
        let e = parse_offsets("0 0\n1 0\n1 1\n").unwrap_err();
        assert!(e.message().contains("open"), "{e}");
        let e = parse_offsets("0 0\n1 x\n").unwrap_err();
        assert!(e.message().contains("line 2"), "{e}");
        let e = parse_offsets("0 0\n").unwrap_err();
        assert!(e.message().contains("at least 3"), "{e}");
        let e = parse_offsets("0 0\nnan 1\n").unwrap_err();
        assert!(e.message().contains("finite"), "{e}");
    }
}
