//! The first-harmonic amplitude of one period of a force, shared by the long-run examples.

/// First-harmonic amplitude of one period of equally spaced samples (the samples at the ends
/// of the period's steps, the period's start left out).
pub fn amplitude(f: &[f64]) -> f64 {
    let n = f.len() as f64;
    let (mut a, mut b) = (0.0, 0.0);
    for (j, v) in f.iter().enumerate() {
        let w = 2.0 * std::f64::consts::PI * (j + 1) as f64 / n;
        a += v * w.cos();
        b += v * w.sin();
    }
    2.0 / n * a.hypot(b)
}
