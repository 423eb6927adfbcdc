//! The default blueprint embedded in every recording: the 3D scene large on the left with the
//! summary and the scenario in tabs below it, the time series on the right, `sim_time` selected
//! and the time cursor following the newest data.
//!
//! Views of time series list their entities explicitly because entity-path filters of Rerun
//! 0.36 only support a `/**` suffix, not a wildcard in the middle of a path; hence the blueprint
//! is built from a [`PlotLayout`] that says which series exist.

use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel,
    Spatial3DView, Tabs, TextDocumentView, TimePanel, TimeSeriesView, Vertical,
};

use rerun::external::re_sdk_types::blueprint::archetypes::EyeControls3D;
use rerun::log::LogMsg;
use rerun::{EntityPath, RecordingStream, RecordingStreamBuilder, StoreKind};

use super::paths::{self, BaseQuantity, WheelRailQuantity};
use super::RecordingError;
use crate::simulation::Scene;

/// Axles of one unit (the 10-DOF vehicle has two bogies of two wheelsets).
pub const AXLES_PER_UNIT: usize = 4;

/// Which plot groups exist in a recording, and their members (0-based indices).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlotLayout {
    /// Number of pantographs with base-motion series (`plots/pantograph_base/pantograph_<p>`).
    pub pantographs: usize,
    /// (unit, axle) of every wheel–rail series (`plots/wheel_rail/unit_<u>_axle_<a>`).
    pub wheel_rail: Vec<(usize, usize)>,
    /// Whether `plots/contact_force/**` exists (subsystem (A)).
    pub contact_force: bool,
    /// Whether `plots/uplift/**` exists (subsystem (A)).
    pub uplift: bool,
}

impl PlotLayout {
    /// The layout of a run: base motion of every pantograph; the wheel–rail series of every
    /// axle of the units that carry pantographs (in unit order) when subsystem (B) runs; the
    /// contact force and the steady-arm uplift when subsystem (A) runs.
    pub fn from_scene(scene: &Scene) -> Self {
        let mut units: Vec<usize> = if scene.track_dynamics {
            scene.pantographs.iter().map(|p| p.unit).collect()
        } else {
            Vec::new()
        };
        units.sort_unstable();
        units.dedup();
        Self {
            pantographs: scene.pantographs.len(),
            wheel_rail: units
                .into_iter()
                .flat_map(|u| (0..AXLES_PER_UNIT).map(move |a| (u, a)))
                .collect(),
            contact_force: scene.catenary.is_some() && !scene.pantographs.is_empty(),
            uplift: scene
                .catenary
                .as_ref()
                .is_some_and(|c| !c.uplift_x.is_empty()),
        }
    }
}

fn base_view(layout: &PlotLayout, quantity: BaseQuantity) -> TimeSeriesView {
    let title = match quantity {
        BaseQuantity::Displacement => "Pantograph base displacement",
        BaseQuantity::Velocity => "Pantograph base velocity",
        BaseQuantity::Acceleration => "Pantograph base acceleration",
    };
    TimeSeriesView::new(format!("{title} [{}]", quantity.unit()))
        .with_origin(paths::PLOTS_PANTOGRAPH_BASE)
        .with_contents((0..layout.pantographs).map(|p| paths::pantograph_base(p, quantity)))
}

fn wheel_rail_view(layout: &PlotLayout, quantity: WheelRailQuantity) -> TimeSeriesView {
    let title = match quantity {
        WheelRailQuantity::ContactForce => "Wheel–rail contact force",
        WheelRailQuantity::RailDeflection => "Rail deflection under the axles (down)",
    };
    TimeSeriesView::new(format!("{title} [{}]", quantity.unit()))
        .with_origin(paths::PLOTS_WHEEL_RAIL)
        .with_contents(
            layout
                .wheel_rail
                .iter()
                .map(|&(u, a)| paths::wheel_rail(u, a, quantity)),
        )
}

/// The default blueprint for a recording with the given plot groups.
///
/// Left (60 %): the 3D view of `world` over tabs with the summary and the scenario. Right: the
/// contact force and the uplift when they exist, then the base displacement, the base velocity
/// and acceleration (tabs), and the wheel–rail force and rail deflection (tabs). The time panel
/// shows `sim_time` and follows the newest data; the blueprint and selection panels start
/// collapsed to leave room for the views.
pub fn default_blueprint(layout: &PlotLayout) -> Blueprint {
    build(layout, true).0
}

/// The default blueprint and the blueprint path of its 3D view; the time cursor follows the
/// newest data if `live`, otherwise it plays the recording from its start (a saved file: the
/// user sees the train move at once instead of the last frame).
fn build(layout: &PlotLayout, live: bool) -> (Blueprint, EntityPath) {
    let title = if layout.contact_force {
        "Train, track and catenary"
    } else {
        "Train and track"
    };
    let scene: ContainerLike = Spatial3DView::new(title)
        .with_origin(paths::WORLD)
        .with_contents(["$origin/**"])
        .into();
    let scene_view_path = match &scene {
        ContainerLike::View(view) => view.blueprint_path(),
        _ => EntityPath::root(),
    };
    let texts = Tabs::new([
        TextDocumentView::new("Summary")
            .with_origin(paths::SUMMARY)
            .with_contents(["$origin"])
            .into(),
        TextDocumentView::new("Scenario")
            .with_origin(paths::SCENARIO)
            .with_contents(["$origin"])
            .into(),
    ]);
    let left = Vertical::new([scene, texts.into()]).with_row_shares([3.0, 1.0]);

    let mut right: Vec<ContainerLike> = Vec::new();
    if layout.contact_force {
        right.push(
            TimeSeriesView::new("Contact force [N]")
                .with_origin(paths::PLOTS_CONTACT_FORCE)
                .with_contents(["$origin/**"])
                .into(),
        );
    }
    if layout.uplift {
        right.push(
            TimeSeriesView::new("Uplift at the steady arms [mm]")
                .with_origin(paths::PLOTS_UPLIFT)
                .with_contents(["$origin/**"])
                .into(),
        );
    }
    if layout.pantographs > 0 {
        right.push(base_view(layout, BaseQuantity::Displacement).into());
        right.push(
            Tabs::new([
                base_view(layout, BaseQuantity::Velocity).into(),
                base_view(layout, BaseQuantity::Acceleration).into(),
            ])
            .into(),
        );
    }
    if !layout.wheel_rail.is_empty() {
        right.push(
            Tabs::new([
                wheel_rail_view(layout, WheelRailQuantity::ContactForce).into(),
                wheel_rail_view(layout, WheelRailQuantity::RailDeflection).into(),
            ])
            .into(),
        );
    }

    let root: ContainerLike = if right.is_empty() {
        left.into()
    } else {
        Horizontal::new([left.into(), Vertical::new(right).into()])
            .with_column_shares([3.0, 2.0])
            .into()
    };

    let blueprint = Blueprint::new(root)
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
        .with_time_panel(
            TimePanel::new()
                .with_timeline(paths::SIM_TIME)
                .with_play_state(if live {
                    PlayState::Following
                } else {
                    PlayState::Playing
                })
                .with_state(PanelState::Collapsed),
        );
    (blueprint, scene_view_path)
}

/// Offset of the 3D camera from the entity it follows [m]: behind (−x) and to the right (−y)
/// of the leading car, looking down at about 20°, so that the first two cars, their bogies and
/// the rail under them fill the view. (The viewer keeps the initial offset between the eye
/// position and its look target while it tracks the entity.)
pub const CAMERA_OFFSET: [f32; 3] = [-28.0, -36.0, 16.0];

/// Camera offset of a run with the catenary, from the leading car body's centre [m]: closer
/// and more from the side than [`CAMERA_OFFSET`], nearly level with the contact wire, so that
/// the leading car's roof, its pantograph pressing on the contact wire, the messenger and the
/// droppers of the span ahead and behind fill the view. (The viewer looks at the tracked
/// entity's origin; only the eye's offset from it matters.)
pub const CATENARY_CAMERA_OFFSET: [f32; 3] = [-10.0, -17.0, 4.5];

/// Sends the default blueprint for `layout` to `rec` and makes it active (and the default for
/// `ctsim`), with the 3D camera following the entity `follow` (e.g. the leading car body); the
/// time cursor follows the newest data if `live` (a viewer fed while the run goes on) and
/// otherwise plays from the start (a saved file).
///
/// The camera is a view property (`EyeControls3D`) that the 0.36 Rust blueprint builder cannot
/// set, so it is added here to the builder's blueprint messages, at the path the viewer and
/// the Python SDK use (`view/<id>/EyeControls3D`). This relies on the blueprint's storage
/// layout, an experimental API of Rerun: re-check it when upgrading.
pub fn send_default_blueprint(
    rec: &RecordingStream,
    layout: &PlotLayout,
    follow: Option<&str>,
    live: bool,
) -> Result<(), RecordingError> {
    let (blueprint, scene_view_path) = build(layout, live);
    let Some(follow) = follow else {
        blueprint.send(rec, BlueprintActivation::default())?;
        return Ok(());
    };

    // Render the builder's blueprint into memory, then append the camera.
    let (memory, storage) = RecordingStreamBuilder::new(paths::APPLICATION_ID)
        .send_properties(false)
        .enabled(true)
        .memory()?;
    blueprint.send(
        &memory,
        BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )?;
    let taken = storage.take();
    // A memory stream and its storage hold each other; dropping the sink breaks the cycle so
    // that the stream's threads end.
    memory.disconnect();
    let mut messages = Vec::new();
    let mut activation = None;
    for msg in taken {
        match msg {
            LogMsg::BlueprintActivationCommand(cmd) => activation = Some(cmd),
            msg if msg.store_id().kind() == StoreKind::Blueprint => messages.push(msg),
            _ => {}
        }
    }
    let Some(activation) = activation else {
        return Err(RecordingError::Blueprint);
    };

    let (camera, camera_storage) = RecordingStreamBuilder::from_store_id(&activation.blueprint_id)
        .send_properties(false)
        .enabled(true)
        .memory()?;
    camera.set_time_sequence("blueprint", 0);
    camera.log(
        scene_view_path.join(&EntityPath::from_single_string("EyeControls3D")),
        &EyeControls3D::new()
            .with_tracking_entity(follow)
            .with_position(if layout.contact_force {
                CATENARY_CAMERA_OFFSET
            } else {
                CAMERA_OFFSET
            })
            .with_look_target([0.0; 3]),
    )?;
    let taken = camera_storage.take();
    camera.disconnect();
    messages.extend(
        taken
            .into_iter()
            .filter(|msg| matches!(msg, LogMsg::ArrowMsg(..))),
    );
    rec.send_blueprint(messages, activation);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulation::ScenePantograph;

    #[test]
    fn layout_lists_the_axles_of_pantograph_units_once() {
        let scene = Scene {
            name: "t".into(),
            dt: 1e-4,
            speed: 100.0,
            track_length: 300.0,
            rail_x: vec![0.0, 300.0],
            segments: vec![],
            units: 8,
            car_length: 25.0,
            bogie_half_spacing: 8.75,
            half_wheelbase: 1.25,
            pantographs: vec![
                ScenePantograph {
                    unit: 2,
                    offset_from_body_centre: 8.75,
                },
                ScenePantograph {
                    unit: 2,
                    offset_from_body_centre: -8.75,
                },
            ],
            snapshot_every: 100,
            track_dynamics: true,
            catenary: None,
        };
        let layout = PlotLayout::from_scene(&scene);
        assert_eq!(layout.pantographs, 2);
        assert_eq!(layout.wheel_rail, vec![(2, 0), (2, 1), (2, 2), (2, 3)]);
        assert!(!layout.contact_force && !layout.uplift);

        let reference = Scene {
            track_dynamics: false,
            catenary: Some(crate::simulation::SceneCatenary {
                start: 0.0,
                length: 300.0,
                supports: vec![0.0, 60.0],
                uplift_x: vec![60.0],
                sample_x: vec![0.0, 60.0],
                messenger_support_height: 1.2,
                messenger_static: vec![1.2, 1.2],
            }),
            ..scene
        };
        let layout = PlotLayout::from_scene(&reference);
        assert!(layout.contact_force && layout.uplift);
        assert!(
            layout.wheel_rail.is_empty(),
            "no wheel–rail views without (B)"
        );
    }
}
