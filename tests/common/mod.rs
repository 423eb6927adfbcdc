//! Synthetic, deterministic scenes and frames for the recording tests and the recording
//! example: smooth sines with the shapes and magnitudes of a train–track run, no physics.

#![allow(dead_code)] // each test binary uses a different part

pub mod decode;

use ctsim::report::{BaseSummary, PantographSummary, StopReason, Summary};
use ctsim::simulation::{BaseMotion, Frame, Scene, ScenePantograph, Snapshot, UnitPose, WheelRail};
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
    }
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
        catenary: None,
    });
    Frame {
        step,
        time: t,
        position: front,
        pantographs,
        wheel_rail,
        contact: vec![],
        uplift: vec![],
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
                contact_force: None,
            })
            .collect(),
        steady_arms: vec![],
    }
}

/// The scenario text of a synthetic run.
pub const SCENARIO_TOML: &str = "name = \"synthetic\"\n[train]\nspeed_kmh = 360\n";
