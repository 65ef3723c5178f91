//! The discretised free surface is neutrally stable: the eigenvalues of its Dirichlet-to-Neumann
//! map are real and non-negative on the default grids and over the stable range of the mesh
//! parameters, the fastest mode matches the estimate the step limit uses, and a grid with growing
//! modes is refused at initialisation with an error naming the parameter.

use accpot::{Config, Dof, ErrorKind, MotionMode, SectionShape, Simulation};

fn heave(shape: SectionShape) -> Config {
    let mut c = Config::default();
    c.section.shape = shape;
    for m in c.motion.iter_mut() {
        m.mode = MotionMode::Fixed;
        m.amplitude = 0.0;
    }
    let m = &mut c.motion[Dof::Heave.index()];
    m.mode = MotionMode::Harmonic;
    m.frequency = 1.6;
    m.amplitude = 0.1;
    c
}

/// (largest eigenvalue, largest |im| / scale, smallest re / scale).
fn spectrum(c: Config) -> (f64, f64, f64) {
    let sim = Simulation::new(c).expect("a stable grid");
    let ev = sim.free_surface_spectrum().unwrap();
    assert_eq!(ev.len(), sim.free_surface().len());
    let scale = ev.iter().map(|z| z.0.hypot(z.1)).fold(0.0, f64::max);
    let im = ev.iter().map(|z| z.1.abs()).fold(0.0, f64::max) / scale;
    let re = ev.iter().map(|z| z.0).fold(f64::INFINITY, f64::min) / scale;
    let max = ev.iter().map(|z| z.0).fold(0.0, f64::max);
    // The step limit's estimate (power iteration, 2% allowance) covers the fastest mode.
    let omega = sim.fastest_free_surface_mode().unwrap();
    let exact = (9.81 * max).sqrt();
    assert!(
        omega >= exact && omega < 1.03 * exact,
        "fastest mode {omega} vs {exact}"
    );
    (max, im, re)
}

#[test]
fn default_grids_have_a_real_positive_spectrum() {
    for shape in [SectionShape::Circle, SectionShape::Box] {
        let (max, im, re) = spectrum(heave(shape));
        println!("{shape:?}: lambda_max {max:.4}, |im|/scale {im:.1e}, min re/scale {re:.1e}");
        assert!(
            im < 1e-6,
            "{shape:?}: complex eigenvalues, |im|/scale = {im}"
        );
        assert!(
            re > -1e-8,
            "{shape:?}: negative eigenvalue, re/scale = {re}"
        );
    }
}

#[test]
fn stable_over_the_mesh_parameters() {
    for refinement in [3.0, 10.0, 30.0] {
        for desing in [1.0, 2.0, 3.0] {
            let mut c = heave(SectionShape::Box);
            c.mesh.fs_refinement = refinement;
            c.mesh.desingularisation = desing;
            c.solver.step = 0.02;
            let (_, im, re) = spectrum(c);
            assert!(
                im < 1e-6 && re > -1e-8,
                "refinement {refinement}, desingularisation {desing}: im {im}, re {re}"
            );
        }
    }
}

#[test]
fn growing_modes_are_refused_at_initialisation() {
    let mut c = heave(SectionShape::Circle);
    c.mesh.desingularisation = 4.0;
    let e = Simulation::new(c).expect_err("desingularisation 4 has growing modes");
    assert_eq!(e.kind(), ErrorKind::InvalidParameter);
    let msg = e.to_string();
    assert!(
        msg.contains("mesh.desingularisation") && msg.contains("growing mode"),
        "{msg}"
    );
}
