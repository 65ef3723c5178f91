//! Robustness of the inputs a user or host controls: random corruptions of serialized states
//! and random offsets files never panic, never hang, and are rejected with a message unless
//! they are valid.

use accpot::geometry::offsets::parse_offsets;
use accpot::{Config, ErrorKind, Simulation};
use std::time::Instant;

/// A small deterministic generator (xorshift64*), so failures reproduce.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545F4914F6CDD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// An error message with its numbers blanked: one rejection path of the code under test.
fn path_of(message: &str) -> String {
    let mut out = String::new();
    let mut quoted = false;
    for c in message.chars() {
        if c == '`' {
            quoted = !quoted;
            out.push_str(if quoted { "`" } else { "...`" });
        } else if quoted {
            continue;
        } else if c.is_ascii_digit() || c == '.' || c == '-' {
            if !out.ends_with('#') {
                out.push('#');
            }
        } else {
            out.push(c);
        }
    }
    out
}

#[test]
fn corrupted_states_are_rejected_without_panics() {
    let mut a = Simulation::new(Config::default()).unwrap();
    a.step_to(0.5).unwrap();
    let blob = a.save_state();
    let before = a.outputs().clone();
    let mut rng = Rng(0x9E3779B97F4A7C15);
    let runs = 5000;
    let mut accepted = 0;
    let mut unchanged = 0;
    let mut paths = std::collections::BTreeSet::new();
    for k in 0..runs {
        let mut b = blob.clone();
        // The first four reach each check of the header and the checksum for certain (the
        // magic, the version, the announced length, a payload byte); random ones follow.
        let targeted = [0, 8, 20, blob.len() - 9];
        if k < targeted.len() {
            b[targeted[k]] ^= 1;
        } else {
            match k % 4 {
                0 => {
                    let i = rng.below(b.len());
                    b[i] ^= 1 << rng.below(8);
                }
                1 => b.truncate(rng.below(b.len())),
                2 => {
                    for _ in 0..1 + rng.below(16) {
                        let i = rng.below(b.len());
                        b[i] = rng.next() as u8;
                    }
                }
                _ => b = (0..rng.below(4096)).map(|_| rng.next() as u8).collect(),
            }
        }
        if b == blob {
            // A random byte equal to the one it replaces: not a corruption.
            unchanged += 1;
            continue;
        }
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| a.restore_state(&b)));
        match r.expect("restore_state must not panic") {
            Ok(()) => accepted += 1,
            Err(e) => {
                assert_eq!(e.kind(), ErrorKind::State, "{e}");
                assert!(!e.message().is_empty());
                paths.insert(path_of(e.message()));
            }
        }
        // A rejected blob changes nothing.
        assert_eq!(a.outputs(), &before);
    }
    println!(
        "{} corrupted state blobs ({unchanged} of {runs} mutations left the blob unchanged): {accepted} accepted, {} rejected, by {} distinct checks:",
        runs - unchanged,
        runs - unchanged - accepted,
        paths.len()
    );
    for p in &paths {
        println!("  {p}");
    }
    // The corruptions reach the magic, the version, the size and the checksum checks at least.
    assert!(paths.len() >= 4, "{paths:?}");
    assert_eq!(accepted, 0, "a corrupted blob got through the checksum");
    a.restore_state(&blob).unwrap();
}

#[test]
fn random_offsets_text_never_panics_or_hangs() {
    let mut rng = Rng(0xD1B54A32D192ED03);
    let pieces = [
        "0",
        "1",
        "-1",
        "2.5",
        "1e3",
        "1e400",
        "nan",
        "inf",
        "-0",
        " ",
        "\t",
        ",",
        "\n",
        "#",
        "x",
        "symmetric",
        "10 -10\n",
        "0 0\n",
        "\r\n",
        "1,2\n",
        "0.0001 0.0002\n",
    ];
    let runs = 20_000;
    let mut valid = 0;
    let mut paths = std::collections::BTreeSet::new();
    let start = Instant::now();
    for _ in 0..runs {
        let text: String = if rng.below(2) == 0 {
            let n = rng.below(60);
            (0..n).map(|_| pieces[rng.below(pieces.len())]).collect()
        } else {
            // Well-formed lines of coordinates, often degenerate: repeated points, crossings,
            // collinear runs, points above the water, a `symmetric` header.
            let coords = ["0", "1", "-1", "2", "-2", "10", "-10", "0.5", "1e-9", "-5"];
            let mut t = String::new();
            if rng.below(4) == 0 {
                t.push_str("symmetric\n");
            }
            for _ in 0..rng.below(12) {
                let y = coords[rng.below(coords.len())];
                let z = coords[rng.below(coords.len())];
                t.push_str(&format!("{y} {z}\n"));
            }
            t
        };
        let r = std::panic::catch_unwind(|| parse_offsets(&text));
        match r.expect("the parser must not panic") {
            Ok(pts) => {
                valid += 1;
                assert!(pts.len() >= 3);
                // Whatever parses is either a usable section or a clear error.
                if let Err(e) = accpot::geometry::Section::polygon(pts) {
                    assert_eq!(e.kind(), ErrorKind::Offsets);
                    paths.insert(path_of(e.message()));
                }
            }
            Err(e) => {
                assert_eq!(e.kind(), ErrorKind::Offsets);
                paths.insert(path_of(e.message()));
            }
        }
    }
    let t = start.elapsed();
    println!(
        "{runs} random offsets texts in {t:?}: {valid} parsed; {} distinct rejections:",
        paths.len()
    );
    for p in &paths {
        println!("  {p}");
    }
    assert!(paths.len() >= 6, "{paths:?}");
    assert!(t.as_secs() < 30, "the parser is too slow: {t:?}");
    // A large valid contour parses in bounded time, one over the limit is refused.
    let big: String = (0..20_000)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 20_000.0;
            format!("{} {}\n", a.cos(), a.sin())
        })
        .collect::<String>()
        + "1 0\n";
    assert!(
        parse_offsets(&big)
            .unwrap_err()
            .message()
            .contains("more than")
    );
}
