//! Quantities derived from valid parameters (what `ctsim check` prints) and the warnings about
//! parameters that are valid but doubtful. Closed forms only: nothing here runs the physics.
//!
//! Formulas (docs/model.md §2 and §5; Frýba, "Vibration of solids and structures under moving loads"):
//! characteristic length `L = (4EI/k)^¼ = 1/λ`, critical speed `v_cr = (4k·EI/m²)^¼`, static
//! deflection under one wheel `w₀ = Pλ/(2k)`, steady deflection under a constant moving force on
//! the undamped infinite beam `w₀/√(1−α²)` with `α = v/v_cr`.

use crate::catenary::{CatenaryStatics, SectionEnds, SectionGeometry};
use crate::simulation::SimulationParams;
use crate::train_track::beam::TrackMesh;
use crate::train_track::vehicle::{SPRUNG_DOFS, WHEELSETS};

/// Largest ratio of the train speed to the contact wire wave speed before `check` warns:
/// EN 50318 practice keeps the running speed below 70 % of the wave speed `√(T/ρ)` (beyond it
/// the Doppler amplification of the wave ahead of the pantograph grows sharply).
pub const MAX_WAVE_SPEED_RATIO: f64 = 0.7;

/// Shortest dropper length before `check` warns [m]: the Norwegian design rules' "shortest
/// dropper ≥ 500 mm" (terminals included; Bane NOR TRV:00693, and the English text of the rules
/// for 160–200 km/h; their System 25 for 250 km/h asks 600 mm: docs/line-parameters.md). A
/// shorter dropper leaves no room for its terminals, and the messenger and the contact wire
/// meet under an uplift of the same order (the built-ins' uplifts reach 0.1 m).
pub const MIN_DROPPER_LENGTH: f64 = 0.5;

/// Largest element length, as a fraction of the smallest characteristic length, before `check`
/// warns. The deflection of a beam on a Winkler foundation oscillates with wavelength `2πL`;
/// docs/model.md §2 states that 0.25 m elements on `L = 0.83 m` (`h/L = 0.30`) keep the moving-load
/// deflection within 0.05 %, and the cubic Hermite error grows like `(h/L)⁴`, so `h ≤ L/3`
/// (≥ 19 elements per wavelength, error ≲ 0.1 %) is the accepted limit.
pub const MAX_ELEMENT_TO_CHARACTERISTIC_LENGTH: f64 = 1.0 / 3.0;

/// DOFs of one 10-DOF unit: body bounce and pitch, two bogies' bounce and pitch (the sprung
/// DOFs), and the four wheelset bounces, which follow the rail (full contact).
pub const VEHICLE_DOFS: usize = SPRUNG_DOFS + WHEELSETS;

/// Derived quantities of one foundation segment.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentInfo {
    /// Start \[m\].
    pub start: f64,
    /// End \[m\].
    pub end: f64,
    /// Foundation stiffness k \[N/m²\].
    pub stiffness: f64,
    /// Foundation damping c \[N·s/m²\].
    pub damping: f64,
    /// Characteristic length (4EI/k)^¼ \[m\].
    pub characteristic_length: f64,
    /// Element length over characteristic length \[-\].
    pub element_ratio: f64,
    /// Critical speed (4k·EI/m²)^¼ \[m/s\].
    pub critical_speed: f64,
    /// Speed over critical speed α \[-\].
    pub alpha: f64,
    /// Static deflection under one wheel load, Pλ/(2k) \[m\].
    pub static_deflection: f64,
    /// Frýba's steady deflection under the wheel load moving at the train speed,
    /// `w₀/√(1−α²)` \[m\]; `None` when α ≥ 1 (no steady state).
    pub moving_deflection: Option<f64>,
}

/// Everything `ctsim check` reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Derived {
    /// Number of beam elements.
    pub elements: usize,
    /// Actual element length (the section divided into equal elements) \[m\].
    pub element_length: f64,
    /// Number of beam nodes.
    pub beam_nodes: usize,
    /// Beam DOFs (deflection and rotation per node) without the four clamped ones.
    pub beam_dofs: usize,
    /// Vehicle DOFs of the whole train (10 per unit).
    pub vehicle_dofs: usize,
    /// Vehicle DOFs that are unknowns: the wheelsets follow the rail (6 per unit).
    pub independent_vehicle_dofs: usize,
    /// Unknowns of the coupled system: beam DOFs plus independent vehicle DOFs.
    pub total_dofs: usize,
    /// Simulated duration \[s\].
    pub duration: f64,
    /// Number of time steps, `ceil(duration / dt)`.
    pub steps: u64,
    /// A spatial snapshot every this many steps.
    pub display_every_steps: u64,
    /// Effective display rate, `1 / (display_every_steps · dt)` \[Hz\].
    pub display_rate: f64,
    /// Spatial snapshots in the recording, including the one at t = 0.
    pub display_frames: u64,
    /// Static load of one wheelset \[N\].
    pub static_wheel_load: f64,
    /// Undamped natural frequencies of one unit on a rigid track, ascending \[Hz\].
    pub rigid_track_frequencies: Vec<f64>,
    /// Position of each pantograph base at t = 0 \[m\] (the leading wheelset at x = 0).
    pub pantograph_start: Vec<f64>,
    /// Per foundation segment.
    pub segments: Vec<SegmentInfo>,
    /// Subsystem (A), when it runs.
    pub catenary: Option<CatenaryInfo>,
    /// Warnings about doubtful but valid values.
    pub warnings: Vec<Warning>,
}

/// Derived quantities of subsystem (A).
#[derive(Debug, Clone, PartialEq)]
pub struct CatenaryInfo {
    /// Whether the pantograph bases move with (B); false: immovable base.
    pub track_dynamics: bool,
    /// Number of spans.
    pub spans: usize,
    /// Section start along the track \[m\].
    pub start: f64,
    /// Section end along the track \[m\].
    pub end: f64,
    /// Ritz coordinates: `spans × (terms_per_span + messenger_terms_per_span)` (0 with the FE
    /// method).
    pub ritz_coordinates: usize,
    /// FE coordinates of both wires (0 with the Ritz method).
    pub fe_coordinates: usize,
    /// Contact wire wave speed `√(T/ρ)` \[m/s\].
    pub contact_wave_speed: f64,
    /// Messenger wave speed `√(T/ρ)` \[m/s\].
    pub messenger_wave_speed: f64,
    /// Train speed over the contact wire wave speed \[-\].
    pub wave_speed_ratio: f64,
    /// Messenger sag at mid-span in the static state \[m\].
    pub messenger_sag: f64,
    /// Number of droppers of the section.
    pub droppers: usize,
    /// Shortest and longest dropper in the static state \[m\].
    pub dropper_length: (f64, f64),
    /// Smallest and largest dropper pre-tension \[N\].
    pub dropper_tension: (f64, f64),
    /// Evaluation window along the track \[m\].
    pub evaluation: (f64, f64),
    /// The steady arms inside the evaluation window, along the track \[m\].
    pub steady_arms_in_window: Vec<f64>,
    /// Position of each pantograph's contact point at t = 0, catenary coordinates \[m\].
    pub pantograph_start: Vec<f64>,
    /// The tension sections of a line, in order (empty for the one section of the `[catenary]`
    /// keys); the quantities above then cover the whole line: the slowest wave speeds, the
    /// largest sag, every dropper and steady arm.
    pub sections: Vec<SectionInfo>,
}

/// Derived quantities of one tension section of a line.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionInfo {
    /// Its name.
    pub name: String,
    /// Its start and end (anchors) along the track \[m\].
    pub extent: (f64, f64),
    /// Number of spans.
    pub spans: usize,
    /// Shortest and longest span \[m\].
    pub span_length: (f64, f64),
    /// Spans shared with the previous section (0 for the first).
    pub overlap_spans: usize,
    /// How its wires are held at the ends.
    pub ends: SectionEnds,
    /// Whether it is stitched.
    pub stitched: bool,
    /// Contact wire wave speed `√(T/ρ)` \[m/s\].
    pub contact_wave_speed: f64,
    /// The largest messenger sag of its spans \[m\].
    pub messenger_sag: f64,
    /// Number of droppers.
    pub droppers: usize,
    /// Shortest and longest dropper in the static state \[m\].
    pub dropper_length: (f64, f64),
    /// Smallest and largest dropper pre-tension \[N\].
    pub dropper_tension: (f64, f64),
}

/// A valid but doubtful parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Warning {
    /// The speed is at or above the critical speed of a foundation segment: physically
    /// meaningful, but the beam has no steady state there and the response grows.
    SpeedAtOrAboveCritical {
        /// 1-based segment index.
        segment: usize,
        /// Train speed \[m/s\].
        speed: f64,
        /// Critical speed \[m/s\].
        critical_speed: f64,
    },
    /// Elements longer than [`MAX_ELEMENT_TO_CHARACTERISTIC_LENGTH`] of a characteristic length.
    ElementTooLong {
        /// 1-based segment index.
        segment: usize,
        /// Element length \[m\].
        element_length: f64,
        /// Characteristic length of the segment \[m\].
        characteristic_length: f64,
    },
    /// A foundation segment starts inside an element, not at a node.
    SegmentStartOffNode {
        /// 1-based segment index.
        segment: usize,
        /// Segment start \[m\].
        start: f64,
        /// Element length \[m\].
        element_length: f64,
    },
    /// The train runs faster than [`MAX_WAVE_SPEED_RATIO`] of the contact wire wave speed.
    SpeedNearWaveSpeed {
        /// Train speed \[m/s\].
        speed: f64,
        /// Contact wire wave speed \[m/s\].
        wave_speed: f64,
    },
    /// A dropper is shorter than [`MIN_DROPPER_LENGTH`] (the shortest of its section named).
    ShortDropper {
        /// The section's name on a line (`None`: the one section).
        section: Option<String>,
        /// Where the dropper hangs, along the track \[m\].
        x: f64,
        /// Its length \[m\].
        length: f64,
    },
    /// The display rate is not a whole number of steps; the effective rate is used.
    DisplayRateRounded {
        /// Requested rate \[Hz\].
        requested: f64,
        /// Effective rate \[Hz\].
        effective: f64,
    },
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::SpeedAtOrAboveCritical { segment, speed, critical_speed } => write!(
                f,
                "speed {speed:.1} m/s is at or above the critical speed {critical_speed:.1} m/s of \
                 foundation segment {segment}: the beam has no steady state there"
            ),
            Self::ElementTooLong { segment, element_length, characteristic_length } => write!(
                f,
                "element length {element_length:.4} m exceeds 1/3 of the characteristic length \
                 {characteristic_length:.3} m of foundation segment {segment}; use at most {:.4} m",
                characteristic_length * MAX_ELEMENT_TO_CHARACTERISTIC_LENGTH
            ),
            Self::SegmentStartOffNode { segment, start, element_length } => write!(
                f,
                "foundation segment {segment} starts at {start} m, not on a node (elements of \
                 {element_length:.4} m); the step then lies inside an element"
            ),
            Self::SpeedNearWaveSpeed { speed, wave_speed } => write!(
                f,
                "speed {speed:.1} m/s is {:.2} of the contact wire wave speed {wave_speed:.1} m/s \
                 (EN 50318 practice: at most {MAX_WAVE_SPEED_RATIO}); the contact force grows \
                 sharply there and needs a finer discretisation (the paper's catenary at \
                 100 m/s: 240 Ritz terms per span or FE elements of 0.125 m for σ of the contact \
                 force within 1 %; 120 terms leave it 2 % high, 0.25 m 2.4 % low)",
                speed / wave_speed
            ),
            Self::ShortDropper { section, x, length } => write!(
                f,
                "{}the shortest dropper, at {x:.2} m along the track, is {:.0} mm long: under \
                 the {:.0} mm design rules ask (terminals included; docs/line-parameters.md), \
                 implausibly short; raise the system height or lower the sag",
                section.as_ref().map_or_else(String::new, |n| format!("{n}: ")),
                length * 1e3,
                MIN_DROPPER_LENGTH * 1e3
            ),
            Self::DisplayRateRounded { requested, effective } => write!(
                f,
                "display rate {requested} Hz is not a whole number of steps; using {effective:.4} Hz"
            ),
        }
    }
}

/// Smallest and largest of `v`.
fn range(v: impl IntoIterator<Item = f64>) -> (f64, f64) {
    v.into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        })
}

/// Wave speed `√(T/ρ)` of a wire \[m/s\].
fn wave(w: &crate::catenary::Wire) -> f64 {
    (w.tension / w.mass_per_length).sqrt()
}

/// The derived quantities of each section of a line (`start`: the line's start along the
/// track \[m\]) and their statics.
fn sections_info(line: &[SectionGeometry], start: f64) -> (Vec<SectionInfo>, Vec<CatenaryStatics>) {
    let statics: Vec<CatenaryStatics> = line.iter().map(CatenaryStatics::from_section).collect();
    let info = line
        .iter()
        .zip(&statics)
        .enumerate()
        .map(|(i, (s, st))| SectionInfo {
            name: s.name.clone(),
            extent: (start + s.start(), start + s.end()),
            spans: s.spans(),
            span_length: range((0..s.spans()).map(|j| s.span_length(j))),
            // The previous section's supports from this one's start on are the shared ones.
            overlap_spans: i.checked_sub(1).map_or(0, |p| {
                line[p].supports.iter().filter(|&&x| x >= s.start()).count() - 1
            }),
            ends: s.ends,
            stitched: s.stitch.is_some(),
            contact_wave_speed: wave(&s.contact_wire),
            messenger_sag: st.span_sag.iter().copied().fold(0.0, f64::max),
            droppers: st.dropper_x.len(),
            dropper_length: range(st.dropper_lengths()),
            dropper_tension: range(st.dropper_tension.iter().copied()),
        })
        .collect();
    (info, statics)
}

/// The derived quantities of (A), if it runs, and its warning.
fn catenary_info(p: &SimulationParams, warnings: &mut Vec<Warning>) -> Option<CatenaryInfo> {
    let c = p.catenary.as_ref()?;
    let cp = &c.params;
    let (sections, statics) = if cp.line.is_empty() {
        (Vec::new(), vec![CatenaryStatics::new(cp)])
    } else {
        sections_info(&cp.line, c.start)
    };
    // A line: the slowest wires (the warning holds where the train is fastest relative to
    // the wave).
    let (contact_wave_speed, messenger_wave_speed) = if cp.line.is_empty() {
        (wave(&cp.contact_wire), wave(&cp.messenger))
    } else {
        (
            range(cp.line.iter().map(|s| wave(&s.contact_wire))).0,
            range(cp.line.iter().map(|s| wave(&s.messenger))).0,
        )
    };
    for (i, st) in statics.iter().enumerate() {
        let shortest = st
            .dropper_x
            .iter()
            .zip(st.dropper_lengths())
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((&x, length)) = shortest.filter(|(_, l)| *l < MIN_DROPPER_LENGTH) {
            warnings.push(Warning::ShortDropper {
                section: cp.line.get(i).map(|s| s.name.clone()),
                x: x + c.start,
                length,
            });
        }
    }
    let speed = p.train_track.train.speed;
    let wave_speed_ratio = speed / contact_wave_speed;
    if wave_speed_ratio > MAX_WAVE_SPEED_RATIO {
        warnings.push(Warning::SpeedNearWaveSpeed {
            speed,
            wave_speed: contact_wave_speed,
        });
    }
    let (from, to) = c.evaluation;
    // The steady arms in the window: an overlap's shared supports carry one per wire, listed
    // once.
    let mut steady_arms_in_window: Vec<f64> = statics
        .iter()
        .flat_map(|st| st.steady_arm_x.iter().copied())
        .filter(|&x| x >= from - 1e-9 && x <= to + 1e-9)
        .map(|x| x + c.start)
        .collect();
    steady_arms_in_window.sort_by(f64::total_cmp);
    steady_arms_in_window.dedup_by(|a, b| (*a - *b).abs() <= 1e-9);
    Some(CatenaryInfo {
        track_dynamics: p.track_dynamics,
        spans: cp.spans,
        start: c.start,
        end: c.start + cp.length(),
        ritz_coordinates: if cp.fe().is_some() {
            0
        } else {
            cp.coordinates()
        },
        fe_coordinates: if cp.fe().is_some() {
            cp.coordinates()
        } else {
            0
        },
        contact_wave_speed,
        messenger_wave_speed,
        wave_speed_ratio,
        messenger_sag: match sections.is_empty() {
            true => statics[0].messenger_sag,
            false => sections.iter().map(|s| s.messenger_sag).fold(0.0, f64::max),
        },
        droppers: statics.iter().map(|st| st.dropper_x.len()).sum(),
        dropper_length: range(statics.iter().flat_map(CatenaryStatics::dropper_lengths)),
        dropper_tension: range(
            statics
                .iter()
                .flat_map(|st| st.dropper_tension.iter().copied()),
        ),
        evaluation: (c.start + from, c.start + to),
        steady_arms_in_window,
        pantograph_start: p
            .pantograph_placements(&p.geometry())
            .iter()
            .map(|pl| pl.start)
            .collect(),
        sections,
    })
}

/// Computes the derived quantities and the warnings.
pub fn derive(p: &SimulationParams) -> Derived {
    let tt = &p.train_track;
    let track = &tt.track;
    let train = &tt.train;
    let ei = track.rail.bending_stiffness;
    let m = track.rail.mass_per_length;

    // The mesh's sizes without building it (a scenario too large to build is still checked).
    let elements = TrackMesh::element_count(track.length, track.element_length);
    let h = track.length / elements as f64;
    let beam_nodes = elements + 1;
    let beam_dofs = TrackMesh::dof_count(elements, track.ends);
    let vehicle_dofs = VEHICLE_DOFS * train.units;
    let independent_vehicle_dofs = SPRUNG_DOFS * train.units;

    let duration = p.duration();
    let steps = p.steps_for(duration);
    let display_every_steps = p.snapshot_every();
    let display_rate = 1.0 / (display_every_steps as f64 * tt.dt);
    let display_frames = steps / display_every_steps + 1;
    let static_wheel_load = train.vehicle.static_wheel_load();

    let mut warnings = Vec::new();
    let mut segments = Vec::new();
    for (i, s) in track.segments.iter().enumerate() {
        let end = track.segments.get(i + 1).map_or(track.length, |n| n.start);
        let characteristic_length = (4.0 * ei / s.stiffness).powf(0.25);
        let critical_speed = (4.0 * s.stiffness * ei / (m * m)).powf(0.25);
        let alpha = train.speed / critical_speed;
        let static_deflection = static_wheel_load / (2.0 * s.stiffness * characteristic_length);
        let moving_deflection =
            (alpha < 1.0).then(|| static_deflection / (1.0 - alpha * alpha).sqrt());
        let seg = i + 1;
        // With (B) switched off the track is only drawn: its warnings do not apply.
        let b_on = p.track_dynamics;
        if b_on && alpha >= 1.0 {
            warnings.push(Warning::SpeedAtOrAboveCritical {
                segment: seg,
                speed: train.speed,
                critical_speed,
            });
        }
        if b_on && h > MAX_ELEMENT_TO_CHARACTERISTIC_LENGTH * characteristic_length {
            warnings.push(Warning::ElementTooLong {
                segment: seg,
                element_length: h,
                characteristic_length,
            });
        }
        let nodes_in = s.start / h;
        if b_on && (nodes_in - nodes_in.round()).abs() > 1e-6 {
            warnings.push(Warning::SegmentStartOffNode {
                segment: seg,
                start: s.start,
                element_length: h,
            });
        }
        segments.push(SegmentInfo {
            start: s.start,
            end,
            stiffness: s.stiffness,
            damping: s.damping,
            characteristic_length,
            element_ratio: h / characteristic_length,
            critical_speed,
            alpha,
            static_deflection,
            moving_deflection,
        });
    }
    let catenary = catenary_info(p, &mut warnings);
    if (display_rate - p.display_rate).abs() > 1e-9 * p.display_rate {
        warnings.push(Warning::DisplayRateRounded {
            requested: p.display_rate,
            effective: display_rate,
        });
    }

    Derived {
        elements,
        element_length: h,
        beam_nodes,
        beam_dofs,
        vehicle_dofs,
        independent_vehicle_dofs,
        total_dofs: beam_dofs + independent_vehicle_dofs,
        duration,
        steps,
        display_every_steps,
        display_rate,
        display_frames,
        static_wheel_load,
        rigid_track_frequencies: crate::train_track::vehicle::UnitModel::ten_dof(
            &p.train_track.train.vehicle,
            p.train_track.train.suspension,
        )
        .rigid_track_frequencies(),
        pantograph_start: p.geometry().pantograph_starts(),
        segments,
        catenary,
        warnings,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::scenario::test_params as params;

    #[test]
    fn pantograph_on_the_second_unit_starts_one_car_length_further_back() {
        let p = params("[[pantograph]]\nunit = 1\n[[pantograph]]\nunit = 2\n");
        let x = p.geometry().pantograph_starts();
        assert!((x[0] + 1.25).abs() < 1e-12);
        assert!((x[1] - (x[0] - 25.0)).abs() < 1e-12);
        // The leading pantograph decides the end of the run.
        assert!((p.duration() - 301.25 / 100.0).abs() < 1e-12);
    }

    #[test]
    fn fixed_duration_sets_the_step_count() {
        let d = derive(&params("[run]\nduration_s = 0.5\ndt_s = 2e-4\n"));
        assert_eq!(d.steps, 2500);
        assert_eq!(d.display_every_steps, 50);
        assert_eq!(d.display_frames, 51);
    }

    #[test]
    fn element_count_rounds_up_to_equal_elements() {
        let d = derive(&params(
            "[track]\nlength_m = 10\nelement_length_m = 0.3\ndiscontinuity = \"none\"\n",
        ));
        assert_eq!(d.elements, 34);
        assert!((d.element_length - 10.0 / 34.0).abs() < 1e-15);
        assert_eq!(d.beam_dofs, 2 * 35 - 4);
    }

    #[test]
    fn moving_deflection_follows_fryba_below_the_critical_speed() {
        let d = derive(&params(
            "[track]\ndiscontinuity = \"none\"\n[train]\nspeed_m_s = 394.0\n",
        ));
        let s = &d.segments[0];
        let expected = s.static_deflection / (1.0 - s.alpha * s.alpha).sqrt();
        assert!((s.moving_deflection.unwrap() - expected).abs() < 1e-15);
        assert!((s.alpha - 0.5).abs() < 1e-3);
    }

    #[test]
    fn no_steady_deflection_at_the_critical_speed() {
        let d = derive(&params(
            "[track]\ndiscontinuity = \"none\"\n[train]\nspeed_m_s = 800.0\n",
        ));
        assert_eq!(d.segments[0].moving_deflection, None);
        assert!(matches!(
            d.warnings[0],
            Warning::SpeedAtOrAboveCritical { segment: 1, .. }
        ));
    }
}
