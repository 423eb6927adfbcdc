//! The EN 50318 reference case as the numerical studies of the catenary run it: the built-in
//! scenario through `ctsim::validation`, with a change to study.

/// The EN 50318 reference scenario at `speed_kmh` with its catenary changed by `change`, run
/// until the contact point is 30 m past the evaluation window (the statistics need no more).
pub fn reference(
    speed_kmh: f64,
    change: impl FnOnce(&mut ctsim::simulation::SimulationParams),
) -> ctsim::report::Summary {
    let mut p = ctsim::validation::reference_scenario(speed_kmh)
        .unwrap()
        .params;
    change(&mut p);
    let c = p.catenary.as_ref().unwrap();
    let x0 = p.geometry().pantograph_starts()[0];
    let end = (c.start + c.evaluation.1 + 30.0).min(c.start + c.params.length());
    p.end = ctsim::simulation::EndCondition::Duration((end - x0) / p.train_track.train.speed);
    ctsim::validation::run(&p).unwrap()
}

/// The contact-force statistics and the largest steady-arm uplift [m] of a summary.
pub fn statistics(s: &ctsim::report::Summary) -> (ctsim::report::ContactForceStatistics, f64) {
    let uplift = s
        .steady_arms
        .iter()
        .map(|a| a.max_uplift_mm)
        .fold(f64::MIN, f64::max);
    (
        s.pantographs[0].contact_force.clone().unwrap(),
        uplift * 1e-3,
    )
}
