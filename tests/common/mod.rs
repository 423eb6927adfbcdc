//! Synthetic, deterministic scenes and frames for the recording tests and the recording
//! example: smooth sines with the shapes and magnitudes of a train–track run, no physics.

#![allow(dead_code)] // each test binary uses a different part

pub mod decode;
pub mod reference;

/// Runs the `ctsim` binary in `dir` with `args`, as a user would (test binaries only: the
/// examples that include this module have no binary to run).
#[cfg(test)]
pub fn ctsim(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_ctsim"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("ctsim runs")
}

use ctsim::catenary::{PointPlace, WireName, WirePoint};
use ctsim::report::statistics::{Evaluation, LossEvent};
use ctsim::report::{
    AccelerationSummary, BandStatistics, BaseSummary, ContactForceStatistics, DropperIteration,
    PantographAcceleration, PantographSummary, PointAcceleration, SteadyArmUplift, StopReason,
    Summary,
};
use ctsim::simulation::{
    BaseMotion, CatenaryAt, CatenarySnapshot, Frame, PantographState, Scene, SceneCatenary,
    ScenePantograph, Snapshot, UnitPose, WheelRail,
};
use ctsim::train_track::params::FoundationSegment;

/// Size of a synthetic run.
#[derive(Debug, Clone, Copy)]
pub struct Size {
    /// Units of the train.
    pub units: usize,
    /// Track section length [m].
    pub track_length: f64,
    /// Rail node spacing [m].
    pub node_spacing: f64,
    /// Steps between snapshots.
    pub snapshot_every: u64,
    /// Number of pantographs (all on unit 0).
    pub pantographs: usize,
}

/// A small run for the tests.
pub const SMALL: Size = Size {
    units: 2,
    track_length: 120.0,
    node_spacing: 1.0,
    snapshot_every: 20,
    pantographs: 2,
};

/// The scene of a synthetic run: a soft segment in the middle of the section.
pub fn scene(name: &str, size: Size) -> Scene {
    let nodes = (size.track_length / size.node_spacing).round() as usize + 1;
    Scene {
        name: name.to_owned(),
        dt: 1e-4,
        speed: 100.0,
        track_length: size.track_length,
        rail_x: (0..nodes).map(|i| i as f64 * size.node_spacing).collect(),
        segments: vec![
            FoundationSegment {
                start: 0.0,
                stiffness: 1.1e8,
                damping: 2.8667e5,
            },
            FoundationSegment {
                start: 0.5 * size.track_length,
                stiffness: 1.1e8 / 50.0,
                damping: 2.8667e5,
            },
        ],
        rail_profile: Vec::new(),
        wheel_rail_hertz: false,
        units: size.units,
        car_length: 25.0,
        bogie_half_spacing: 8.75,
        half_wheelbase: 1.25,
        pantographs: (0..size.pantographs)
            .map(|p| ScenePantograph {
                unit: 0,
                offset_from_body_centre: if p == 0 { 8.75 } else { -8.75 },
            })
            .collect(),
        snapshot_every: size.snapshot_every,
        track_dynamics: true,
        catenary: None,
        end: ctsim::simulation::EndCondition::PantographLeavesSection,
    }
}

/// Span length of the synthetic catenary [m].
pub const SPAN: f64 = 60.0;
/// Droppers per span of the synthetic catenary.
pub const DROPPERS_PER_SPAN: usize = 5;
/// Static height of the synthetic messenger at the supports [m].
/// Synthetic system height (messenger above the contact wire at the supports) [m].
const MESSENGER_SUPPORT: f64 = 1.2;

/// Synthetic static messenger height above the contact wire's registration level [m]: a
/// parabola with 0.8 m sag in each span.
fn messenger_static(x: f64) -> f64 {
    let xi = (x % SPAN) / SPAN;
    MESSENGER_SUPPORT - 0.8 * 4.0 * xi * (1.0 - xi)
}

/// Dropper positions of the synthetic catenary over `length` [m].
fn dropper_x(length: f64) -> Vec<f64> {
    let spans = (length / SPAN).round() as usize;
    (0..spans)
        .flat_map(|s| {
            (0..DROPPERS_PER_SPAN)
                .map(move |d| s as f64 * SPAN + SPAN * (d as f64 + 0.5) / DROPPERS_PER_SPAN as f64)
        })
        .collect()
}

/// The scene of a synthetic coupled run: [`scene`] with a catenary over the whole section
/// (spans of [`SPAN`], wires sampled every 2 m, the uplift recorded at the inner supports).
pub fn scene_with_catenary(name: &str, size: Size) -> Scene {
    let mut scene = scene(name, size);
    let spans = (size.track_length / SPAN).round() as usize;
    let supports: Vec<f64> = (0..=spans).map(|s| s as f64 * SPAN).collect();
    let samples = (size.track_length / 2.0).round() as usize;
    let sample_x: Vec<f64> = (0..=samples)
        .map(|i| size.track_length * i as f64 / samples as f64)
        .collect();
    let mids: Vec<f64> = (0..spans).map(|s| (s as f64 + 0.5) * SPAN).collect();
    let point = |wire, place, x| WirePoint {
        wire,
        place,
        x,
        section: None,
    };
    let mut acceleration_points: Vec<WirePoint> = supports[1..spans]
        .iter()
        .map(|&x| point(WireName::ContactWire, PointPlace::SteadyArm, x))
        .chain(
            mids.iter()
                .map(|&x| point(WireName::ContactWire, PointPlace::MidSpan, x)),
        )
        .collect();
    acceleration_points.sort_by(|a, b| a.x.total_cmp(&b.x));
    acceleration_points.extend(
        mids.iter()
            .map(|&x| point(WireName::Messenger, PointPlace::MidSpan, x)),
    );
    scene.catenary = Some(SceneCatenary {
        start: 0.0,
        length: size.track_length,
        uplift_x: supports[1..spans].to_vec(),
        evaluation: (0.0, size.track_length),
        acceleration_points,
        supports,
        messenger_static: sample_x.iter().map(|&x| messenger_static(x)).collect(),
        sample_x,
        messenger_support_height: MESSENGER_SUPPORT,
        sections: Vec::new(),
        uplift_sections: Vec::new(),
    });
    scene
}

/// The synthetic contact force of pantograph `p` at time `t` [N]: 100 ± 150 N at 50 Hz, so
/// that it drops below zero twice in every 0.02 s.
pub fn contact_force(p: usize, t: f64) -> f64 {
    100.0 + 150.0 * (2.0 * std::f64::consts::PI * 50.0 * t + p as f64).sin()
}

/// Number of contact-loss transitions (starts and ends) of pantograph `p` in the first `steps`
/// frames of `scene`, as the recorder should log them.
pub fn loss_transitions(scene: &Scene, p: usize, steps: u64) -> usize {
    let mut lost = false;
    let mut n = 0;
    for step in 0..steps {
        let now = contact_force(p, step as f64 * scene.dt) <= 0.0;
        if now != lost {
            n += 1;
            lost = now;
        }
    }
    n
}

/// Frame `step` of the synthetic run of `scene`: the train starts with its leading pantograph
/// at x = -5 m and moves at the scene's speed.
pub fn frame(scene: &Scene, step: u64) -> Frame {
    let t = step as f64 * scene.dt;
    let front = -5.0 + scene.speed * t;
    let s = |f: f64, phase: f64| (2.0 * std::f64::consts::PI * f * t + phase).sin();
    let pantographs = (0..scene.pantographs.len())
        .map(|p| BaseMotion {
            displacement: 1e-3 * s(2.0, p as f64),
            velocity: 1e-2 * s(2.0, p as f64 + 1.0),
            acceleration: 0.5 * s(15.0, p as f64),
        })
        .collect();
    let first_pantograph_offset = scene
        .pantographs
        .first()
        .map_or(0.0, |p| p.offset_from_body_centre);
    let body_x = |u: usize| front - first_pantograph_offset - u as f64 * scene.car_length;
    let wheel_rail = (0..4)
        .map(|a| {
            let bogie = if a < 2 { 1.0 } else { -1.0 };
            let wheel = if a % 2 == 0 { 1.0 } else { -1.0 };
            WheelRail {
                unit: 0,
                axle: a,
                x: body_x(0) + bogie * scene.bogie_half_spacing + wheel * scene.half_wheelbase,
                contact_force: 140e3 + 10e3 * s(20.0, a as f64),
                rail_deflection: 1e-3 + 2e-4 * s(20.0, a as f64),
            }
        })
        .collect();
    let snapshot = step.is_multiple_of(scene.snapshot_every).then(|| Snapshot {
        rail_deflection: scene
            .rail_x
            .iter()
            .map(|&x| 1e-3 * (-(x - front).powi(2) / 20.0).exp())
            .collect(),
        units: (0..scene.units)
            .map(|u| UnitPose {
                x: body_x(u),
                body_bounce: 2e-3 * s(1.0, u as f64),
                body_pitch: 1e-4 * s(1.5, u as f64),
                bogie_bounce: [1e-3 * s(5.0, 0.0), 1e-3 * s(5.0, 1.0)],
                bogie_pitch: [2e-4 * s(7.0, 0.0), 2e-4 * s(7.0, 1.0)],
                wheelset_bounce: [-1e-3; 4],
            })
            .collect(),
        catenary: scene.catenary.as_ref().map(|c| {
            let uplift: Vec<f64> = c
                .sample_x
                .iter()
                .map(|&x| 0.05 * (-(x - front).powi(2) / 50.0).exp())
                .collect();
            let droppers = dropper_x(c.length);
            CatenaryAt::Shape(CatenarySnapshot {
                contact_wire: uplift.clone(),
                messenger: c
                    .sample_x
                    .iter()
                    .zip(&uplift)
                    .map(|(&x, u)| messenger_static(x) + 0.5 * u)
                    .collect(),
                contact_wire_uplift: uplift,
                slack: (0..droppers.len())
                    .map(|i| (i as u64 + step / scene.snapshot_every).is_multiple_of(4))
                    .collect(),
                droppers: droppers
                    .iter()
                    .map(|&x| (x, messenger_static(x), 0.0))
                    .collect(),
                sections: Vec::new(),
            })
        }),
    });
    let (wire_acceleration, pantograph_acceleration) = match &scene.catenary {
        None => (vec![], vec![]),
        Some(c) => (
            (0..c.acceleration_points.len())
                .map(|i| 5.0 * s(40.0, i as f64))
                .collect(),
            (0..scene.pantographs.len())
                .map(|p| [3.0 * s(13.0, p as f64), 0.5 * s(2.0, p as f64)])
                .collect(),
        ),
    };
    let (contact, uplift) = match &scene.catenary {
        None => (vec![], vec![]),
        Some(c) => (
            scene
                .pantographs
                .iter()
                .enumerate()
                .map(|(p, pan)| PantographState {
                    position: front - (first_pantograph_offset - pan.offset_from_body_centre),
                    contact_force: contact_force(p, t),
                    head: 0.02 * s(3.0, p as f64),
                    frame: 0.01 * s(3.0, p as f64),
                    masses: [0.02 * s(3.0, p as f64), 0.01 * s(3.0, p as f64), 0.0],
                    n_masses: 2,
                    wire: 0.02 * s(3.0, p as f64),
                    wire_static: 0.0,
                    on_wire: true,
                    wires: [None; 2],
                })
                .collect(),
            c.uplift_x
                .iter()
                .enumerate()
                .map(|(i, _)| 0.03 * s(4.0, i as f64))
                .collect(),
        ),
    };
    Frame {
        step,
        time: t,
        position: front,
        pantographs,
        wheel_rail,
        contact,
        uplift,
        wire_acceleration,
        pantograph_acceleration,
        sections_stepped: Vec::new(),
        snapshot,
    }
}

/// The summary of a synthetic run of `steps` steps.
pub fn summary(scene: &Scene, steps: u64) -> Summary {
    Summary {
        scenario: scene.name.clone(),
        stop_reason: StopReason::Completed,
        simulated_time_s: steps as f64 * scene.dt,
        steps,
        dt_s: scene.dt,
        wall_time_s: 0.5,
        real_time_factor: steps as f64 * scene.dt / 0.5,
        pantographs: (0..scene.pantographs.len())
            .map(|p| PantographSummary {
                id: p + 1,
                unit: 1,
                base: BaseSummary {
                    max_abs_displacement_mm: 1.0,
                    max_abs_velocity_m_s: 0.01,
                    max_abs_acceleration_m_s2: 0.5,
                },
                contact_force: scene.catenary.as_ref().map(|_| ContactForceStatistics {
                    mean_n: 100.0,
                    std_n: 106.1,
                    stat_max_n: 418.2,
                    stat_min_n: -218.2,
                    max_n: 250.0,
                    min_n: -50.0,
                    contact_loss_percent: 27.5,
                    loss_events: vec![LossEvent {
                        from_m: 12.5,
                        to_m: 13.25,
                    }],
                    evaluation: Evaluation {
                        from_m: 0.0,
                        to_m: 120.0,
                        filter_hz: 20.0,
                    },
                }),
            })
            .collect(),
        steady_arms: scene.catenary.as_ref().map_or_else(Vec::new, |c| {
            c.uplift_x
                .iter()
                .map(|&x_m| SteadyArmUplift {
                    x_m,
                    max_uplift_mm: 30.0,
                })
                .collect()
        }),
        dropper_iteration: scene.catenary.as_ref().map(|_| DropperIteration {
            unconverged_steps: 0,
            max_iterations: 3,
            limit: 50,
        }),
        accelerations: scene.catenary.as_ref().map(|c| {
            let band = |peak_m_s2, rms_m_s2| {
                vec![BandStatistics {
                    band_hz: 20.0,
                    peak_m_s2,
                    rms_m_s2,
                }]
            };
            AccelerationSummary {
                bands_hz: vec![20.0],
                from_m: 0.0,
                to_m: 120.0,
                points: c
                    .acceleration_points
                    .iter()
                    .map(|p| PointAcceleration {
                        wire: p.wire.name(),
                        place: p.place.name(),
                        x_m: p.x,
                        section: p.section.map(|s| s + 1),
                        bands: band(12.5, 2.5),
                    })
                    .collect(),
                pantographs: (0..scene.pantographs.len())
                    .map(|p| PantographAcceleration {
                        id: p + 1,
                        head: band(8.0, 3.0),
                        frame: band(2.0, 1.0),
                    })
                    .collect(),
            }
        }),
        wheel_rail: None,
        viewer_stream: None,
    }
}

/// The scenario text of a synthetic run.
pub const SCENARIO_TOML: &str = "name = \"synthetic\"\n[train]\nspeed_kmh = 360\n";

/// The wires of the paper's catenary alone (docs/model.md §5.3): 3 spans = 180 m, no droppers,
/// no steady arms, no residual-flexibility correction (it would add the series' missing tail
/// in closed form), `terms_per_span` contact wire terms per span (and 4 of the messenger, which
/// nothing then couples to it): a taut string of Table 2's contact wire.
pub fn bare_wires(terms_per_span: usize) -> ctsim::catenary::CatenaryParams {
    use ctsim::catenary::{CatenaryParams, Droppers, SteadyArm};
    CatenaryParams {
        spans: 3,
        terms_per_span,
        messenger_terms_per_span: 4,
        droppers: Droppers {
            positions: vec![],
            ..Droppers::default()
        },
        steady_arm: SteadyArm {
            mass: 0.0,
            stiffness: 0.0,
        },
        residual_flexibility: false,
        ..CatenaryParams::default()
    }
}

/// A sweep of 4 coupled cases (2 speeds × 2 suspensions) and their 2 references, each a tenth
/// of a second on a small catenary, the contact force evaluated over the first metres
/// (`tests/sweep.rs`, `tests/study_recording.rs`).
pub const SMALL_SWEEP: &str = r#"
name = "small"
base = "default"
reference = true
unset = ["train.primary_only_stiffness_factor"]

[set]
"run.end" = "duration"
"run.duration_s" = 0.1
"train.units" = 1
"catenary.terms_per_span" = 20
"catenary.evaluation_from_m" = 0
"catenary.evaluation_to_m" = 4

[[axis]]
key = "train.speed_m_s"
values = [60, 100]

[[axis]]
key = "train.suspension"
values = ["two_stage", "primary_only"]
"#;
