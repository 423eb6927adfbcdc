//! The paper's other assumption checked: **one-way coupling**. The paper lets the
//! train–track subsystem (B) drive the pantograph base and neglects what the pantograph does
//! to the car body. `[run] coupling = "two_way"` feeds the force of each pantograph's lower
//! stage on the roof, `−(k_l(y_f − W) + c_l(ẏ_f − Ẇ))` downward, back into (B) at the base
//! point (bounce and pitch of the car body), from the state of (A) one step earlier (an
//! explicit lag of one step, dt = 1e-4 s, against the 13 Hz head and the ≤ 20 Hz base motion).
//! Such a run steps both subsystems on one thread: (B) cannot run ahead of (A) when it needs
//! (A)'s force.
//!
//! What is checked on the default case (type 1, 100 m/s, primary only; the paper's most
//! telling one): both runs sequential, the same scenario but for the switch. The changes of
//! the base motion (peak displacement, velocity, acceleration) and of the contact force (mean,
//! σ, extremes) and the uplift at 180 m are printed and bounded. The scale of the effect in
//! closed form: a force F at the base point accelerates the free car body there by `F/m_eff`,
//! `1/m_eff = 1/m_b + d²/I_b` (body mass 36 t, pitch inertia, the base 8.75 m from the body
//! centre: m_eff = 14.7 t), 6.8e-5 m/s² per newton. Measured: the roof force reaches 28.5 N
//! (mostly the 90 N·s/m damper), the largest change of the base acceleration at any step is
//! 2.06e-3 m/s², 1.06 times `max|F|/m_eff`; the peaks of the base motion change by ≤ 0.12 %,
//! the contact force's mean, σ and extremes by ≤ 0.008 N, the uplift at 180 m by 2.5e-5.
//! The paper's assumption holds.

use ctsim::report::StopReason;
use ctsim::simulation::{self, Simulation, SimulationParams};

struct Run {
    summary: ctsim::report::Summary,
    /// Base displacement [m] and acceleration [m/s²] of every step.
    base: Vec<(f64, f64)>,
    /// The largest roof force [N] (two-way: the force fed back; one-way: the one neglected).
    roof: f64,
}

fn run(params: &SimulationParams) -> Run {
    let mut sim = Simulation::new(params).expect("valid");
    sim.set_pipelined(false);
    let mut base = Vec::new();
    let mut roof: f64 = 0.0;
    // Stepped by hand (as `simulation::run` does sequentially), to read the roof force of
    // every step from the state of (A).
    while !sim.is_finished() {
        let frame = sim.step().expect("steps");
        let b = frame.pantographs[0];
        base.push((b.displacement, b.acceleration));
        let f = simulation::roof_forces(sim.catenary().unwrap(), &frame.pantographs);
        roof = roof.max(f[0].abs());
    }
    Run {
        summary: sim.summary(StopReason::Completed, 0.0),
        base,
        roof,
    }
}

#[test]
fn two_way_coupling_changes_the_default_case_by_what_the_roof_force_can_do() {
    let one = ctsim::scenario::load("default").expect("built-in").params;
    assert!(
        !one.two_way_coupling,
        "the default couples one way, as the paper"
    );
    let mut two = one.clone();
    two.two_way_coupling = true;
    let (a, b) = (run(&one), run(&two));
    let pa = &a.summary.pantographs[0];
    let pb = &b.summary.pantographs[0];
    let rel = |x: f64, y: f64| (y - x) / x;
    let base = [
        (
            "max |W| mm",
            pa.base.max_abs_displacement_mm,
            pb.base.max_abs_displacement_mm,
        ),
        (
            "max |W'| m/s",
            pa.base.max_abs_velocity_m_s,
            pb.base.max_abs_velocity_m_s,
        ),
        (
            "max |W''| m/s²",
            pa.base.max_abs_acceleration_m_s2,
            pb.base.max_abs_acceleration_m_s2,
        ),
    ];
    let (ca, cb) = (
        pa.contact_force.as_ref().unwrap(),
        pb.contact_force.as_ref().unwrap(),
    );
    let force = [
        ("Fm N", ca.mean_n, cb.mean_n),
        ("σ N", ca.std_n, cb.std_n),
        ("max N", ca.max_n, cb.max_n),
        ("min N", ca.min_n, cb.min_n),
    ];
    let up = |s: &ctsim::report::Summary| {
        s.steady_arms
            .iter()
            .find(|a| (a.x_m - 180.0).abs() < 1.0)
            .unwrap()
            .max_uplift_mm
    };
    for (name, x, y) in
        base.iter()
            .chain(&force)
            .chain(&[("uplift 180 m mm", up(&a.summary), up(&b.summary))])
    {
        println!(
            "{name:<16} one-way {x:>12.6} two-way {y:>12.6} change {:>+10.3e}",
            rel(*x, *y)
        );
    }
    // The largest change of the base motion step by step.
    let (dw, da) = a
        .base
        .iter()
        .zip(&b.base)
        .fold((0.0_f64, 0.0_f64), |(dw, da), (x, y)| {
            (dw.max((x.0 - y.0).abs()), da.max((x.1 - y.1).abs()))
        });
    let v = &one.train_track.train.vehicle;
    let d = one.train_track.train.pantographs[0].offset_from_body_centre;
    let m_eff = 1.0 / (1.0 / v.body_mass + d * d / v.body_pitch_inertia);
    println!(
        "roof force: largest {:.3} N (one-way run: neglected), {:.3} N (two-way: fed back); \
         m_eff {m_eff:.0} kg, F/m_eff {:.3e} m/s²",
        a.roof,
        b.roof,
        b.roof / m_eff
    );
    println!(
        "largest step-by-step change: |ΔW| {:.3e} mm, |ΔW''| {da:.3e} m/s²",
        dw * 1e3
    );
    // The switch does something, and only what a few newtons on a 36 t body can do.
    assert!(da > 0.0 && b.roof > 0.1, "{da} {}", b.roof);
    let scale = da / (b.roof / m_eff);
    assert!(
        (0.5..2.0).contains(&scale),
        "{da} against {}",
        b.roof / m_eff
    );
    for (name, x, y) in &base {
        assert!(rel(*x, *y).abs() < 5e-3, "{name}: {x} → {y}");
    }
    for (name, x, y) in &force {
        assert!((y - x).abs() < 0.05, "{name}: {x} → {y}");
    }
}

/// The scenario switch: `[run] coupling`, `"one_way"` by default; `"two_way"` only with both
/// subsystems, refused otherwise with the key and the reason.
#[test]
fn the_coupling_switch_is_read_and_checked() {
    use ctsim::scenario::{parse, Source};
    let read = |text: &str| parse(text, Source::File("t.toml".into()), "t");
    let p = |text: &str| read(text).expect("valid").params;
    assert!(!p("[catenary]\n").two_way_coupling);
    assert!(!p("[run]\ncoupling = \"one_way\"\n[catenary]\n").two_way_coupling);
    assert!(p("[run]\ncoupling = \"two_way\"\n[catenary]\n").two_way_coupling);
    let e = read("[run]\ncoupling = \"two_way\"\nsubsystems = \"catenary_only\"\n[catenary]\n")
        .expect_err("two-way needs both subsystems")
        .to_string();
    assert!(e.contains("run.coupling") && e.contains("coupled"), "{e}");
    let e = read("[run]\ncoupling = \"both\"\n")
        .expect_err("unknown word")
        .to_string();
    assert!(e.contains("run.coupling") && e.contains("two_way"), "{e}");
}
