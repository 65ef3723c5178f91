//! The solver core: impulsive added mass, the impulsive/memory split, still water, parameter
//! errors, state round trips and offsets sections.
#![allow(clippy::needless_range_loop)]

use accpot::body::{acceleration_neumann, memory_neumann_bandyk};
use accpot::{Config, Dof, ErrorKind, Inputs, MotionMode, SectionShape, Simulation};
use std::f64::consts::PI;

const RHO: f64 = 1025.0;

fn still(shape: SectionShape) -> Config {
    let mut c = Config::default();
    c.section.shape = shape;
    c.motion[1].mode = MotionMode::Fixed;
    c.mesh.wave_frequency = 1.6;
    c
}

#[test]
fn semicircle_impulsive_added_mass_converges() {
    // psi_i = 0 on z = 0 is the infinite-frequency problem: M*33 = rho pi R^2 / 2 and
    // M*22 = 2 rho R^2 / pi.
    let r = 10.0;
    let m33 = RHO * PI * r * r / 2.0;
    let m22 = 2.0 * RHO * r * r / PI;
    let mut last = (f64::INFINITY, f64::INFINITY);
    for (panels, npl, extent) in [(50, 12.0, 4.0), (100, 25.0, 8.0), (200, 50.0, 16.0)] {
        let mut c = still(SectionShape::Circle);
        c.mesh.body_panels = panels;
        c.mesh.fs_nodes_per_wavelength = npl;
        c.mesh.fs_wavelengths = extent;
        let s = Simulation::new(c).unwrap();
        let m = s.outputs().impulsive_added_mass;
        let e = ((m[1][1] / m33 - 1.0).abs(), (m[0][0] / m22 - 1.0).abs());
        println!(
            "{panels} panels, {npl} nodes/wavelength, {extent} wavelengths: M*33 error {:.2e}, M*22 error {:.2e}",
            e.0, e.1
        );
        assert!(
            e.0 < last.0 && e.1 < last.1,
            "not converging: {e:?} after {last:?}"
        );
        last = e;
        // Symmetry: no coupling between sway and heave, none from roll about the centre.
        assert!(m[0][1].abs() < 1e-10 * m33 && m[1][0].abs() < 1e-10 * m33);
        assert!(m[2][2].abs() < 1e-10 * m33 * r * r);
    }
    assert!(last.0 < 1e-3 && last.1 < 1e-3, "{last:?}");
}

#[test]
fn split_reproduces_the_direct_phi_t_solution() {
    // Heave + roll of the box with accelerations: phi_t solved in one piece with the full
    // condition (18) equals phi_t^M + sum_j dU_j/dt psi_j, and F = F* - M* dU/dt.
    let mut c = Config::default();
    c.section.shape = SectionShape::Box;
    c.motion[2].mode = MotionMode::Harmonic;
    c.motion[2].amplitude = 0.05;
    c.motion[2].frequency = 1.1;
    c.ramp_time = 0.0;
    let mut s = Simulation::new(c).unwrap();
    s.step_to(1.0).unwrap();
    let kin = s.kinematics(s.time());
    let geo = s.build_geometry(kin).unwrap();
    let (z, p) = {
        let (z, p) = s.free_surface_state();
        (z.to_vec(), p.to_vec())
    };
    let ev = s.evaluate(&geo, &z, &p).unwrap();
    let mem = memory_neumann_bandyk(&geo.wetted, &kin, &ev.flow);
    let acc = acceleration_neumann(&geo.wetted, &kin);
    let full: Vec<f64> = mem.iter().zip(&acc).map(|(a, b)| a + b).collect();
    let dir: Vec<f64> = z
        .iter()
        .zip(&geo.fs.nu)
        .zip(&p)
        .map(|((z, nu), p)| -9.81 * z - nu * p)
        .collect();
    let direct = geo
        .bvp
        .solve(&[&full], &[Some(&dir)])
        .unwrap()
        .pop()
        .unwrap();
    let scale = ev.phi_t.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (a, b) in direct.body.iter().zip(&ev.phi_t) {
        assert!((a - b).abs() < 1e-11 * scale, "{a} vs {b} (scale {scale})");
    }
    let o = s.outputs();
    for i in 0..3 {
        let mu: f64 = (0..3)
            .map(|j| o.impulsive_added_mass[i][j] * o.acceleration[j])
            .sum();
        let f = o.force_memory[i] - mu;
        assert!(
            (f - o.force_total[i]).abs() < 1e-9 * o.force_total[i].abs().max(1.0),
            "dof {i}"
        );
        let parts = o.force_phi_t[i] + o.force_velocity_squared[i] + o.force_hydrostatic[i];
        assert!((parts - o.force_total[i]).abs() < 1e-9 * o.force_total[i].abs().max(1.0));
    }
    // M* is symmetric up to the discretisation error of the (non-Galerkin) source method.
    let m = o.impulsive_added_mass;
    for i in 0..3 {
        for j in 0..3 {
            let rel = (m[i][j] - m[j][i]).abs() / (m[i][i] * m[j][j]).sqrt();
            println!(
                "M*{i}{j} = {:.6e}, M*{j}{i} = {:.6e}, asymmetry {rel:.2e}",
                m[i][j], m[j][i]
            );
            assert!(rel < 5e-3, "M*{i}{j}");
        }
    }
}

#[test]
fn still_water_stays_still() {
    for shape in [SectionShape::Circle, SectionShape::Box] {
        let mut s = Simulation::new(still(shape)).unwrap();
        let buoyancy = s.outputs().force_hydrostatic;
        for k in 1..=1000 {
            s.step_to(k as f64 * 0.05).unwrap();
        }
        let o = s.outputs();
        let (z, p) = s.free_surface_state();
        assert!(z.iter().chain(p).all(|v| *v == 0.0), "free surface moved");
        for i in 0..3 {
            assert_eq!(o.force_phi_t[i], 0.0);
            assert_eq!(o.force_velocity_squared[i], 0.0);
            assert_eq!(o.force_hydrostatic[i], buoyancy[i]);
            assert_eq!(o.position[i], 0.0);
        }
        assert!(o.probe_elevation.iter().all(|v| *v == 0.0));
        // Buoyancy equals the displaced weight.
        let area = if shape == SectionShape::Box {
            200.0
        } else {
            50.0 * PI
        };
        assert!(
            (buoyancy[1] / (RHO * 9.81 * area) - 1.0).abs() < 1e-12,
            "{}",
            buoyancy[1]
        );
    }
}

#[test]
fn invalid_parameters_are_named() {
    type Case = (Box<dyn Fn(&mut Config)>, &'static str);
    let cases: Vec<Case> = vec![
        (Box::new(|c| c.section.radius = -1.0), "section.radius"),
        (Box::new(|c| c.section.radius = f64::NAN), "section.radius"),
        (Box::new(|c| c.fluid.density = 0.0), "fluid.density"),
        (Box::new(|c| c.mesh.body_panels = 3), "mesh.body_panels"),
        (
            Box::new(|c| c.mesh.body_panels = 1_000_000),
            "mesh.body_panels",
        ),
        (Box::new(|c| c.solver.step = f64::INFINITY), "solver.step"),
        (Box::new(|c| c.solver.step = 1.0), "solver.step"),
        (
            Box::new(|c| c.motion[1].amplitude = -0.1),
            "motion.heave.amplitude",
        ),
        (Box::new(|c| c.probes[0] = 0.0), "probe.1.y"),
        (
            Box::new(|c| {
                c.section.shape = SectionShape::Offsets;
                c.section.offsets_file = Some("/nonexistent/hull.txt".into());
            }),
            "/nonexistent/hull.txt",
        ),
        (Box::new(|c| c.body.mass = -5.0), "body.mass"),
        (Box::new(|c| c.body.cog_z = f64::NAN), "body.cog_z"),
    ];
    for (f, name) in cases {
        let mut c = Config::default();
        f(&mut c);
        let e = Simulation::new(c).unwrap_err();
        println!("{name}: {e}");
        assert!(e.message().contains(name), "{name}: {e}");
    }
    // A body above the water.
    let mut c = Config::default();
    c.section.shape = SectionShape::Box;
    c.motion[1].mode = MotionMode::Fixed;
    c.motion[1].initial_position = 50.0;
    let e = Simulation::new(c).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Numerical, "{e}");
    assert!(e.message().contains("out of the water"), "{e}");
}

#[test]
fn state_round_trip_is_bit_identical() {
    let mut a = Simulation::new(Config::default()).unwrap();
    a.step_to(2.0).unwrap();
    let blob = a.save_state();
    a.step_to(3.0).unwrap();
    let after = a.outputs().clone();
    let mut b = Simulation::new(Config::default()).unwrap();
    b.restore_state(&blob).unwrap();
    assert_eq!(b.time(), 2.0);
    b.step_to(3.0).unwrap();
    assert_eq!(b.outputs(), &after);
    // Corrupt, truncated and foreign blobs are rejected and change nothing.
    let mut bad = blob.clone();
    bad[100] ^= 1;
    let t = b.time();
    for (blob, what) in [
        (bad, "checksum"),
        (blob[..blob.len() - 9].to_vec(), "length"),
        (b"not a state".to_vec(), "magic"),
    ] {
        let e = b.restore_state(&blob).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::State);
        assert!(e.message().contains(what), "{e}");
        assert_eq!(b.time(), t);
    }
    let mut other = Config::default();
    other.fluid.density = 1000.0;
    let mut c = Simulation::new(other).unwrap();
    let e = c.restore_state(&a.save_state()).unwrap_err();
    assert!(e.message().contains("different parameters"), "{e}");
}

#[test]
fn offsets_box_matches_the_built_in_box() {
    let dir = std::env::temp_dir().join(format!("accpot-offsets-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("box.txt");
    std::fs::write(
        &file,
        "# box B = 20, T = 10, freeboard 10\nsymmetric\n0 -10\n10 -10\n10 10\n0 10\n",
    )
    .unwrap();
    let mut c = still(SectionShape::Box);
    c.motion[1].mode = MotionMode::Harmonic;
    let mut d = c.clone();
    d.section.shape = SectionShape::Offsets;
    d.section.offsets_file = Some(file);
    let mut a = Simulation::new(c).unwrap();
    let mut b = Simulation::new(d).unwrap();
    a.step_to(3.0).unwrap();
    b.step_to(3.0).unwrap();
    // Round-off relative to the largest force: sway and roll are zero by symmetry and come out
    // at 1e-10..2e-9 N/m (about 1e-14 of the heave force), differently for the two contours.
    let scale = (0..3)
        .map(|i| a.outputs().force_total[i].abs())
        .fold(1.0, f64::max);
    for i in 0..3 {
        let (fa, fb) = (a.outputs().force_total[i], b.outputs().force_total[i]);
        assert!(
            (fa - fb).abs() <= 1e-9 * fa.abs().max(1e-5 * scale),
            "dof {i}: {fa} vs {fb}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn input_mode_follows_the_host() {
    let mut c = Config::default();
    c.motion[1].mode = MotionMode::Input;
    let mut s = Simulation::new(c).unwrap();
    let mut i = Inputs::default();
    i.acceleration[Dof::Heave.index()] = 0.2;
    s.set_inputs(i).unwrap();
    let o = s.outputs();
    // Only the impulsive part responds at once to an acceleration from rest.
    let f = o.force_total[1] - o.force_hydrostatic[1];
    assert!(
        (f + o.impulsive_added_mass[1][1] * 0.2).abs() < 1e-9 * f.abs(),
        "{f}"
    );
    assert_eq!(
        s.force_acceleration_jacobian()[1][1],
        -o.impulsive_added_mass[1][1]
    );
    i.velocity[0] = f64::NAN;
    assert_eq!(s.set_inputs(i).unwrap_err().kind(), ErrorKind::InvalidInput);
}

/// Heave and roll in input mode, driven by `motion(t) -> [[x, v, a]; 2]` (heave, roll) at the
/// communication step `h` for `n` steps and one more; the warnings of every step.
fn driven(motion: impl Fn(f64) -> [[f64; 3]; 2], h: f64, n: usize) -> Vec<String> {
    let mut c = Config::default();
    c.motion[1].mode = MotionMode::Input;
    c.motion[2].mode = MotionMode::Input;
    let mut s = Simulation::new(c).unwrap();
    let mut warnings = Vec::new();
    for k in 0..=n {
        let t = k as f64 * h;
        if k > 0 {
            s.step_to(t).unwrap();
            warnings.extend(s.take_warnings());
        }
        // As a master that sets and reads one input at a time: the position first, the rates
        // after; the inputs the step leaves from are what is judged.
        let mut i = *s.inputs();
        for (m, d) in motion(t).iter().zip([Dof::Heave, Dof::Roll]) {
            i.position[d.index()] = m[0];
        }
        s.set_inputs(i).unwrap();
        for (m, d) in motion(t).iter().zip([Dof::Heave, Dof::Roll]) {
            i.velocity[d.index()] = m[1];
            i.acceleration[d.index()] = m[2];
        }
        s.set_inputs(i).unwrap();
    }
    s.step_to((n + 1) as f64 * h).unwrap();
    warnings.extend(s.take_warnings());
    warnings
}

/// Harmonic heave (0.1 m) and roll (2 degrees) at 1.6 rad/s: position, velocity, acceleration.
fn harmonic(t: f64) -> [[f64; 3]; 2] {
    let w = 1.6;
    let (s, c) = (w * t).sin_cos();
    [0.1, 2f64.to_radians()].map(|a| [a * s, a * w * c, -a * w * w * s])
}

#[test]
fn consistent_kinematic_inputs_give_no_warning() {
    // T/20 and T/5 (the coarsest step a harmonic motion of this frequency is resolved by).
    let period = 2.0 * std::f64::consts::PI / 1.6;
    for nt in [20.0, 5.0] {
        let w = driven(harmonic, period / nt, 2 * nt as usize);
        assert!(w.is_empty(), "T/{nt}: {w:?}");
    }
    // Starting from rest with the acceleration stepping up: still one motion.
    let w = driven(|t| [[0.05 * t * t, 0.1 * t, 0.1], [0.0; 3]], 0.05, 20);
    assert!(w.is_empty(), "{w:?}");
}

#[test]
fn kinematic_inputs_that_are_not_one_motion_are_named_once() {
    let h = 2.0 * std::f64::consts::PI / 1.6 / 20.0;
    // The acceleration input left unconnected (0).
    let w = driven(|t| harmonic(t).map(|[x, v, _]| [x, v, 0.0]), h, 40);
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(w[0].contains("input.heave.velocity changed by"), "{}", w[0]);
    assert!(
        w[0].contains("input.heave.acceleration integrates to"),
        "{}",
        w[0]
    );
    assert!(w[1].contains("input.roll.velocity"), "{}", w[1]);
    assert!(w[1].contains("rad/s"), "{}", w[1]);
    // The heave position left unconnected; roll fine.
    let w = driven(
        |t| {
            let [[_, v, a], roll] = harmonic(t);
            [[0.0, v, a], roll]
        },
        h,
        40,
    );
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("input.heave.position changed by 0.000000e0 m"),
        "{}",
        w[0]
    );
    assert!(w[0].contains("not the motion of one body"), "{}", w[0]);
    // The roll position in degrees, its rates in radians.
    let w = driven(
        |t| {
            let [heave, [x, v, a]] = harmonic(t);
            [heave, [x.to_degrees(), v, a]]
        },
        h,
        40,
    );
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("input.roll.position"), "{}", w[0]);
}
