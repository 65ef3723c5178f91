//! With a free surface the influence matrix is factorised in blocks: the rows and columns of the
//! free-surface nodes far from the body that stay put (and the constant) are factorised once,
//! their rows of the moving sources come from the multipole expansion, and each step factorises
//! only the Schur complement on the body panels and the nearer nodes. Its solutions must be as
//! backward-stable as a partial-pivoting LU of the whole matrix: normwise backward error below
//! 1e-15 and within 4x the whole LU's (measured 5.5e-18..1.1e-17 against 2.7e-17..3.4e-17, F
//! solved by its mirrored blocks, the circle's panels in heave assembled from their mirror
//! images and its Schur complement factorised by its even and odd blocks; 9.5e-18..2.4e-17 with
//! F's LU; 4.0e-18..1.5e-17 for each problem solved alone, whose one-column triangular solves
//! are column axpys); the expanded matrix must agree with the directly assembled one to the direct
//! far-field rules' accuracy (1e-11 of the largest coefficient; measured 3.7e-15 for the box,
//! 1.7e-13 for the circle's arcs), and the solution with the whole LU's of the direct matrix
//! within 1e-8 (measured 1.2e-10..2.0e-10: the condition number times the residual), the
//! potential on the body (the fixed sources' part also from the expansion) with the direct
//! problem's within 1e-8 (measured 1.3e-14..7.1e-12; 1.2e-14..7.7e-12 with F's LU). The plain
//! relative residual |Ax - b| / |b| is 1.1e-14..2.0e-11 (2.1e-14..7.0e-11 with F's LU).
//! Solutions whose fixed strengths and body potential wait (`Bvp::solve_deferred`, the parts of
//! phi_t) complete to the solution bit for bit, their potentials taken several at once agree
//! with each alone within 1e-12 (measured 1.5e-15..1.6e-13), and a combination completed at
//! once agrees with the combination of the solutions within 1e-14 (measured 2.0e-16..2.2e-16).

use accpot::bvp::Bvp;
use accpot::config::{Config, Dof, MotionMode, SectionShape};
use accpot::sim::Simulation;
use faer::Mat;

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn check(mut c: Config, what: &str, mirrored: bool) {
    c.mesh.body_panels = 80;
    c.mesh.fs_nodes_per_wavelength = 15.0;
    let mut sim = Simulation::new(c).unwrap();
    let dt = sim.step();
    for k in 1..=12 {
        sim.step_to(k as f64 * dt).unwrap();
    }
    let geo = sim.geometry().expect("a geometry");
    let fixed = geo.block.fixed.as_ref().expect("a fixed part");
    let (nb, nf) = (geo.wetted.len(), geo.fs.len());
    let moved = (0..nf).filter(|&k| geo.fs.y[k] != geo.fs.rest[k]).count();
    assert!(moved > 0, "{what}: no node followed the waterline");
    println!(
        "{what}: {nb} panels, {nf} nodes, {} moving",
        fixed.moving_len()
    );
    assert!(
        fixed.moving_len() >= moved && fixed.moving_len() < nf / 2,
        "{what}: {} moving nodes of {nf}",
        fixed.moving_len()
    );
    // The grid is laid out alike on both sides: F is solved by its even and odd blocks.
    assert!(fixed.is_mirrored(), "{what}: F is not split by the mirror");
    let asm = Bvp::assemble(&geo.wetted, &geo.fs, &geo.block).unwrap();
    assert!(asm.expanded(), "{what}: the far field is not in use");
    // A symmetric section in heave stays symmetric: half the body panels take their integrals
    // from their mirror images.
    assert_eq!(asm.mirrored(), mirrored, "{what}: mirrored assembly");
    // ... and their Schur complement is factorised by its even and odd blocks.
    assert_eq!(
        geo.bvp.schur_is_mirrored(),
        mirrored,
        "{what}: Schur complement split by the mirror"
    );
    let expanded = asm.matrix(&geo.block);
    // The exact matrix: every coefficient evaluated directly.
    let mut whole = (*geo.block).clone();
    whole.fixed = None;
    let a = Bvp::assemble(&geo.wetted, &geo.fs, &whole)
        .unwrap()
        .matrix(&whole);
    let diff = (0..a.ncols())
        .flat_map(|j| (0..a.nrows()).map(move |i| (i, j)))
        .map(|(i, j)| (a[(i, j)] - expanded[(i, j)]).abs())
        .fold(0.0, f64::max);
    let amax = (0..a.ncols())
        .flat_map(|j| {
            a.col_as_slice(j)
                .iter()
                .map(|v| v.abs())
                .collect::<Vec<_>>()
        })
        .fold(0.0, f64::max);
    println!(
        "{what}: expanded matrix differs by {:.1e} of its largest coefficient",
        diff / amax
    );
    // The direct far-field rules are good to about 1e-11 of a coefficient's scale, the expansion
    // to 4e-13 (`multipole`): the two matrices agree to the direct rules' accuracy.
    assert!(
        diff < 1e-11 * amax,
        "{what}: expanded matrix differs by {diff:e}"
    );
    let n = nb + nf + 1;
    assert_eq!(a.nrows(), n);
    // Three right-hand sides: smooth body data, smooth free-surface data, both.
    let neu: Vec<Vec<f64>> = vec![
        (0..nb).map(|i| (0.1 * i as f64).sin()).collect(),
        vec![0.0; nb],
        (0..nb).map(|i| 1.0 + (0.37 * i as f64).cos()).collect(),
    ];
    let dir: Vec<Vec<f64>> = vec![
        vec![0.0; nf],
        (0..nf).map(|k| (0.05 * k as f64).cos()).collect(),
        (0..nf).map(|k| geo.fs.y[k].sin()).collect(),
    ];
    let sols = geo
        .bvp
        .solve(
            &[&neu[0], &neu[1], &neu[2]],
            &[Some(&dir[0]), Some(&dir[1]), Some(&dir[2])],
        )
        .unwrap();
    let lu = expanded.partial_piv_lu();
    let lu_direct = a.partial_piv_lu();
    // The potential on the body (the fixed sources' part from the expansion) against the whole
    // direct problem's.
    let direct = Bvp::new(&geo.wetted, &geo.fs, &whole)
        .unwrap()
        .solve(
            &[&neu[0], &neu[1], &neu[2]],
            &[Some(&dir[0]), Some(&dir[1]), Some(&dir[2])],
        )
        .unwrap();
    for (c, (s, d)) in sols.iter().zip(&direct).enumerate() {
        let diff: Vec<f64> = s.body.iter().zip(&d.body).map(|(a, b)| a - b).collect();
        let rel = norm(&diff) / norm(&d.body);
        println!("{what}, rhs {c}: body potential against the direct problem {rel:.1e}");
        assert!(
            rel < 1e-8,
            "{what}, rhs {c}: body potential differs by {rel:e}"
        );
    }
    // Each problem also solved alone (one right-hand side takes other triangular solves).
    let alone: Vec<_> = (0..3)
        .map(|c| {
            geo.bvp
                .solve(&[&neu[c]], &[Some(&dir[c])])
                .unwrap()
                .pop()
                .unwrap()
        })
        .collect();
    check_deferred(&geo.bvp, &neu, &dir, &alone, &sols, what);
    // Without the fixed part nothing waits: a deferred solution is the solution.
    let direct_bvp = Bvp::new(&geo.wetted, &geo.fs, &whole).unwrap();
    let d = direct_bvp
        .solve_deferred(&[&neu[2]], &[Some(&dir[2])])
        .unwrap()
        .pop()
        .unwrap();
    let s = direct_bvp
        .solve(&[&neu[2]], &[Some(&dir[2])])
        .unwrap()
        .pop()
        .unwrap();
    assert!(!d.pending(), "{what}: a direct system deferred");
    assert_eq!(direct_bvp.complete(&d), s, "{what}: direct system deferred");
    for (c, s) in sols.iter().chain(&alone).enumerate() {
        let (c, what) = if c < 3 {
            (c, what.to_string())
        } else {
            (c - 3, format!("{what} (alone)"))
        };
        let x: Vec<f64> = s
            .sigma
            .iter()
            .chain(&s.sources)
            .chain(std::iter::once(&s.constant))
            .copied()
            .collect();
        let b: Vec<f64> = neu[c]
            .iter()
            .chain(&dir[c])
            .chain(std::iter::once(&0.0))
            .copied()
            .collect();
        let xm = Mat::<f64>::from_fn(n, 1, |i, _| x[i]);
        let ax = &expanded * &xm;
        let r: Vec<f64> = (0..n).map(|i| ax[(i, 0)] - b[i]).collect();
        // Normwise backward error: residual over |A| |x| + |b| (Frobenius and 2-norms).
        let an = (0..n)
            .map(|j| norm(expanded.col_as_slice(j)).powi(2))
            .sum::<f64>()
            .sqrt();
        let rel = norm(&r) / (an * norm(&x) + norm(&b));
        let bm = Mat::<f64>::from_fn(n, 1, |i, _| b[i]);
        let xd = faer::linalg::solvers::Solve::solve(&lu, &bm);
        let xdv: Vec<f64> = (0..n).map(|i| xd[(i, 0)]).collect();
        let xe = faer::linalg::solvers::Solve::solve(&lu_direct, &bm);
        let xev: Vec<f64> = (0..n).map(|i| xe[(i, 0)]).collect();
        let diff: Vec<f64> = (0..n).map(|i| x[i] - xev[i]).collect();
        let rel_x = norm(&diff) / norm(&xev);
        let axd = &expanded * &xd;
        let rd: Vec<f64> = (0..n).map(|i| axd[(i, 0)] - b[i]).collect();
        let rel_d = norm(&rd) / (an * norm(&xdv) + norm(&b));
        println!(
            "{what}, rhs {c}: backward error {rel:.1e} (whole LU {rel_d:.1e}), relative residual {:.1e}, against the whole LU {rel_x:.1e}",
            norm(&r) / norm(&b)
        );
        assert!(rel < 1e-15, "{what}, rhs {c}: backward error {rel:e}");
        assert!(
            rel < 4.0 * rel_d.max(1e-17),
            "{what}, rhs {c}: backward error {rel:e}, whole LU {rel_d:e}"
        );
        // Two backward-stable solutions of the same system differ by about the condition number
        // times their residuals.
        assert!(
            rel_x < 1e-8,
            "{what}, rhs {c}: differs from the whole LU by {rel_x:e}"
        );
    }
}

/// Solutions whose fixed strengths and body potential wait ([`Bvp::solve_deferred`]):
/// completed alone, each is the solution bit for bit (the same arithmetic), its body strengths
/// already before; the potentials of several at once are those of each alone to round-off (the
/// products of one column or of several; 1.5e-15..1.6e-13 of the potential, whose two parts
/// cancel in part); a linear combination completed at once is the combination of the solutions to
/// round-off; solved with complete problems, the problems solved together to round-off (the
/// products with W of one column or of several).
fn check_deferred(
    bvp: &Bvp,
    neu: &[Vec<f64>],
    dir: &[Vec<f64>],
    alone: &[accpot::bvp::Solution],
    together: &[accpot::bvp::Solution],
    what: &str,
) {
    let d: Vec<_> = (0..3)
        .map(|c| {
            bvp.solve_deferred(&[&neu[c]], &[Some(&dir[c])])
                .unwrap()
                .pop()
                .unwrap()
        })
        .collect();
    for c in 0..3 {
        assert_eq!(d[c].sigma(), &alone[c].sigma[..], "{what}, rhs {c}: sigma");
        let s = bvp.complete(&d[c]);
        assert_eq!(s, alone[c], "{what}, rhs {c}: deferred and completed");
    }
    // The potentials of several at once, as the solve of several problems gives them.
    let bodies = bvp.body_of(&[&d[0], &d[1], &d[2]]);
    for c in 0..3 {
        let diff: Vec<f64> = bodies[c]
            .iter()
            .zip(&alone[c].body)
            .map(|(x, y)| x - y)
            .collect();
        let rel = norm(&diff) / norm(&alone[c].body);
        println!("{what}, rhs {c}: body of three deferred at once {rel:.1e}");
        // The potential is a sum of the changing sources' part and the expansion's, which
        // cancel in part (their round-off shows at up to 1.6e-13 of the sum).
        assert!(
            rel < 1e-12,
            "{what}, rhs {c}: body of three deferred {rel:e}"
        );
    }
    assert!(
        d.iter().all(|d| d.pending()),
        "{what}: the fixed strengths did not wait"
    );
    let a = [1.0, 0.7, -1.3];
    let mut comb = d[0].clone();
    for c in 1..3 {
        comb.add_scaled(a[c], &d[c]);
    }
    let comb = bvp.complete(&comb);
    let mut want = alone[0].clone();
    for c in 1..3 {
        want.add_scaled(a[c], &alone[c]);
    }
    let flat = |s: &accpot::bvp::Solution| -> Vec<f64> {
        s.body
            .iter()
            .chain(&s.sigma)
            .chain(&s.sources)
            .chain(std::iter::once(&s.constant))
            .copied()
            .collect()
    };
    let scale: f64 = (0..3).map(|c| a[c].abs() * norm(&flat(&alone[c]))).sum();
    let diff: Vec<f64> = flat(&comb)
        .iter()
        .zip(flat(&want))
        .map(|(x, y)| x - y)
        .collect();
    let rel = norm(&diff) / scale;
    println!("{what}: a combination of deferred solutions completed at once, {rel:.1e}");
    assert!(
        rel < 1e-14,
        "{what}: deferred combination differs by {rel:e}"
    );
    let (first, rest) = bvp
        .solve_partly_deferred(
            &[&neu[0], &neu[1], &neu[2]],
            &[Some(&dir[0]), Some(&dir[1]), Some(&dir[2])],
            1,
        )
        .unwrap();
    assert_eq!((first.len(), rest.len()), (1, 2));
    for (c, s) in std::iter::once(first[0].clone())
        .chain(rest.iter().map(|d| bvp.complete(d)))
        .enumerate()
    {
        let diff: Vec<f64> = flat(&s)
            .iter()
            .zip(flat(&together[c]))
            .map(|(x, y)| x - y)
            .collect();
        let rel = norm(&diff) / norm(&flat(&together[c]));
        println!("{what}, rhs {c}: partly deferred against the solve together {rel:.1e}");
        assert!(
            rel < 1e-14,
            "{what}, rhs {c}: partly deferred differs by {rel:e}"
        );
    }
}

#[test]
fn schur_solve_satisfies_the_whole_system_for_a_heaving_circle() {
    let mut c = Config::default();
    c.motion[Dof::Heave.index()].amplitude = 0.5;
    c.ramp_time = 1.0;
    check(c, "circle in heave", true);
}

#[test]
fn schur_solve_satisfies_the_whole_system_for_a_swaying_box() {
    let mut c = Config::default();
    c.section.shape = SectionShape::Box;
    c.motion[Dof::Heave.index()].amplitude = 0.0;
    c.motion[Dof::Sway.index()].mode = MotionMode::Harmonic;
    c.motion[Dof::Sway.index()].amplitude = 0.5;
    c.motion[Dof::Sway.index()].frequency = 1.0;
    c.ramp_time = 1.0;
    check(c, "box in sway", false);
}

/// dphi/dz from the sources `split` (by the block's products) against the whole product, to
/// 1e-13 of its largest value.
fn assert_dz_agrees(split: &[f64], whole: &[f64], what: &str) {
    let scale = whole.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for (i, (a, b)) in split.iter().zip(whole).enumerate() {
        assert!(
            (a - b).abs() < 1e-13 * scale,
            "{what}: dphi/dz at node {i}: {a} against {b}"
        );
    }
}

/// The free-surface grid at rest of the circle with 80 panels and 15 nodes per wavelength.
fn grid_at_rest() -> accpot::geometry::freesurface::FreeSurfaceGrid {
    let mut c = Config::default();
    c.mesh.body_panels = 80;
    c.mesh.fs_nodes_per_wavelength = 15.0;
    Simulation::new(c).unwrap().free_surface().clone()
}

#[test]
fn updated_free_surface_block_is_the_new_block_bit_for_bit() {
    use accpot::bvp::FreeSurfaceBlock;
    let rest = grid_at_rest();
    let (l, r) = rest.rest_waterline;
    // The waterline points moved alike (heave: the moved nodes of one side take their rows and
    // columns from their mirror images) and differently (sway: all computed).
    for (dl, dr, mirrored) in [(-0.03, 0.03, true), (0.02, 0.05, false)] {
        let fs = rest.follow(l + dl, r + dr);
        let n = fs.len();
        let alike =
            (0..n).all(|k| fs.y[k] == -fs.y[n - 1 - k] && fs.height[k] == fs.height[n - 1 - k]);
        assert_eq!(alike, mirrored);
        assert!(fs.moved_from(&rest));
        let mut b = FreeSurfaceBlock::new(&rest);
        assert!(b.is_gz_mirrored(), "the grid at rest is laid out alike");
        b.update(&fs);
        let fresh = FreeSurfaceBlock::new(&fs);
        // dphi/dz from the sources by the even and odd blocks of dG/dz (kept with its updated
        // rows and columns) or by dG/dz itself, as the whole product; also after a block that
        // was not split is updated back to one laid out alike.
        assert_eq!(b.is_gz_mirrored(), mirrored);
        let q: Vec<f64> = (0..n).map(|k| (0.37 * k as f64).sin() + 0.2).collect();
        let dz_whole = |blk: &FreeSurfaceBlock| -> Vec<f64> {
            (0..n)
                .map(|i| (0..n).map(|m| blk.gz(i, m) * q[m]).sum())
                .collect()
        };
        let agree = |blk: &FreeSurfaceBlock, what: &str| {
            assert_dz_agrees(&blk.dz_of_sources(&q), &dz_whole(blk), what);
        };
        agree(&b, "updated block");
        let mut back = b.clone();
        back.update(&rest);
        assert!(back.is_gz_mirrored());
        agree(&back, "block updated back to rest");
        for k in 0..n {
            for i in 0..n {
                assert_eq!(b.g(i, k).to_bits(), fresh.g(i, k).to_bits(), "G ({i}, {k})");
                assert_eq!(
                    b.gz(i, k).to_bits(),
                    fresh.gz(i, k).to_bits(),
                    "dG/dz ({i}, {k})"
                );
            }
        }
    }
}

/// The rows of the nodes that may move are kept apart from the block's matrices, and written back
/// when that set changes: through a sequence of updates whose moved and kept sets
/// change (both sides, one side, the other side, a pair of lowered sources, both alike again),
/// the block equals the fresh one bit for bit, dphi/dz from the sources (by the blocks or whole,
/// with the rows kept apart) equals the whole product, and equals a fresh block's bit for bit.
#[test]
fn free_surface_block_through_changing_moved_sets() {
    use accpot::bvp::FreeSurfaceBlock;
    let rest = grid_at_rest();
    let (l, r) = rest.rest_waterline;
    let mut b = FreeSurfaceBlock::new(&rest);
    // (waterline shifts, the sources of a pair of far nodes lowered, laid out alike): the
    // second moves another set of nodes than the first, which it does not contain (the rows of
    // the first set go back into the matrices and into the blocks of dG/dz).
    let steps = [
        (-0.03, 0.03, false, true),
        (-0.03, 0.03, true, true),
        (-0.05, 0.03, true, false),
        (-0.05, 0.06, false, false),
        (-0.02, 0.02, false, true),
        (-0.03, 0.03, false, true),
        (0.0, 0.0, false, true),
    ];
    for (s, &(dl, dr, lowered, alike)) in steps.iter().enumerate() {
        let mut fs = rest.follow(l + dl, r + dr);
        let n = fs.len();
        if lowered {
            fs.height[5] -= 0.01;
            fs.height[n - 6] -= 0.01;
        }
        b.update(&fs);
        assert_eq!(b.is_gz_mirrored(), alike, "step {s}: the split of dG/dz");
        let fresh = FreeSurfaceBlock::new(&fs);
        for k in 0..n {
            for i in 0..n {
                assert_eq!(
                    b.g(i, k).to_bits(),
                    fresh.g(i, k).to_bits(),
                    "step {s}: G({i}, {k})"
                );
                assert_eq!(
                    b.gz(i, k).to_bits(),
                    fresh.gz(i, k).to_bits(),
                    "step {s}: dG/dz({i}, {k})"
                );
            }
        }
        let q: Vec<f64> = (0..n).map(|k| (0.37 * k as f64).sin() + 0.2).collect();
        let whole: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|m| fresh.gz(i, m) * q[m]).sum())
            .collect();
        let by_block = b.dz_of_sources(&q);
        // Which rows are kept apart depends on the grid alone: the same rounding as a fresh
        // block's (a restored run repeats an uninterrupted one bit for bit).
        let by_fresh = fresh.dz_of_sources(&q);
        for i in 0..n {
            assert_eq!(
                by_block[i].to_bits(),
                by_fresh[i].to_bits(),
                "step {s}: dphi/dz at node {i} against a fresh block's"
            );
        }
        assert_dz_agrees(&by_block, &whole, &format!("step {s}"));
    }
}
