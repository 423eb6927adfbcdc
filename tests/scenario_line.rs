//! The scenario format of a line: `[[catenary.section]]` tension sections with overlaps,
//! resolved into `ctsim::catenary::SectionGeometry` (docs/scenario-format.md, "Lines: tension
//! sections and overlaps"; docs/model.md §3.10).
//!
//! What is checked: the supports, the overlaps' shared spans, the contact wire heights of the
//! overlaps' rise (⌊k/2⌋ spans linear to the anchor), the droppers in metres and as fractions,
//! the per-section overrides over the `[catenary]` defaults, the extent of the line (the end of
//! the run, the evaluation window, the track it must fit on), and that every refusal names the
//! file, the line and the key. The expected values are worked out by hand from the rules of
//! docs/scenario-format.md in the comments beside them (exact binary fractions or sums of
//! them; the fractions of a span are compared to 1e-12 m).

use ctsim::catenary::{CatenaryParams, SectionEnds, SectionGeometry, SteadyArm, StitchWire};
use ctsim::error::ScenarioError;
use ctsim::scenario::{self, Source};
use ctsim::simulation::CatenarySetup;

const FILE: &str = "line.toml";

fn parse(text: &str) -> Result<scenario::Scenario, ScenarioError> {
    scenario::parse(text, Source::File(FILE.into()), "line")
}

fn setup(text: &str) -> CatenarySetup {
    match parse(text) {
        Ok(s) => s.params.catenary.expect("the catenary runs"),
        Err(e) => panic!("{e}"),
    }
}

/// A refusal: its key, its line and its message (which names the file and the line).
fn refusal(text: &str) -> (String, usize, String) {
    let e = parse(text).expect_err("must be refused");
    let message = e.to_string();
    match e {
        ScenarioError::OutOfRange {
            file, line, key, ..
        }
        | ScenarioError::Conflict {
            file, line, key, ..
        } => {
            assert_eq!(file, FILE);
            assert!(
                message.starts_with(&format!("{FILE}:{line}: ")),
                "{message}"
            );
            (key, line, message)
        }
        other => panic!("not a refusal of a key: {other:?}"),
    }
}

/// Asserts the refusal of `key` at `line` whose message contains every one of `words`.
fn refused(text: &str, key: &str, line: usize, words: &[&str]) {
    let (k, l, message) = refusal(text);
    assert_eq!(
        (k.as_str(), l),
        (key, line),
        "{message}\n--- in ---\n{text}"
    );
    for w in words {
        assert!(message.contains(w), "`{w}` not in: {message}");
    }
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-12)
}

/// Three sections: 5 spans of 50 m; 7 spans (4 × 50, 55, 2 × 60) overlapping the first by 4;
/// 4 spans of 60 m overlapping the second by 2.
const THREE: &str = r#"[track]
length_m = 1000

[catenary]
method = "fe"
system_height_m = 1.4

[catenary.messenger]
tension_n = 21000

[catenary.droppers]
positions_m = [5.0, 25.0, 45.0]

[[catenary.section]]
name = "TS 1"
spans = 5
span_length_m = 50.0

[[catenary.section]]
span_lengths_m = [50.0, 50.0, 50.0, 50.0, 55.0, 60.0, 60.0]
overlap_spans = 4
overlap_rise_m = 0.6
ends = "fixed"
dropper_fractions = [0.1, 0.5, 0.9]
system_height_m = [1.4, 1.5, 1.6, 1.6, 1.6, 1.7, 1.6, 1.4]
contact_height_m = [0.0, 0.0, 0.0, 0.0, 0.0, -0.1, -0.2, 0.0]
presag_m = [0.0, 0.01, 0.02, 0.0, 0.0, 0.03, 0.0]

[catenary.section.messenger]
axial_stiffness_n = 15e6

[catenary.section.contact_wire]
tension_n = 25000

[catenary.section.steady_arm]
mass_kg = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]

[[catenary.section]]
name = "TS 3"
spans = 4
span_length_m = 60.0
overlap_spans = 2
dropper_positions_m = [[5.0, 30.0, 55.0], [10.0, 30.0, 50.0], [10.0, 30.0, 50.0], [5.0, 30.0, 55.0]]

[catenary.section.messenger]
mass_kg_m = 1.08

[catenary.section.stitch_wire]
length_m = 18.0
tension_n = 3500.0
mass_kg_m = 0.5
"#;

#[test]
fn a_line_of_three_sections_resolves_supports_heights_and_droppers() {
    let c = setup(THREE);
    let line = &c.params.line;
    assert_eq!(line.len(), 3);
    let names: Vec<&str> = line.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["TS 1", "section 2", "TS 3"]);

    // Section 1 from 0; section 2 at section 1's support 5 − 4 = 1 (50 m); section 3 at
    // section 2's support 7 − 2 = 5 (50 + 4·50 + 55 = 305 m).
    assert_eq!(line[0].supports, [0.0, 50.0, 100.0, 150.0, 200.0, 250.0]);
    assert_eq!(
        line[1].supports,
        [50.0, 100.0, 150.0, 200.0, 250.0, 305.0, 365.0, 425.0]
    );
    assert_eq!(line[2].supports, [305.0, 365.0, 425.0, 485.0, 545.0]);

    // Overlap 1 (k = 4, r = 0.6 m, m = 2): section 1's last two supports +0.3, +0.6; section
    // 2's first two +0.6, +0.3. Overlap 2 (k = 2, the default r = 0.5 m, m = 1): section 2's
    // anchor +0.5 over its written heights, section 3's first anchor +0.5.
    assert!(close(
        &line[0].contact_height,
        &[0.0, 0.0, 0.0, 0.0, 0.3, 0.6]
    ));
    assert!(close(
        &line[1].contact_height,
        &[0.6, 0.3, 0.0, 0.0, 0.0, -0.1, -0.2, 0.5]
    ));
    assert!(close(&line[2].contact_height, &[0.5, 0.0, 0.0, 0.0, 0.0]));

    // Droppers: the [catenary.droppers] layout in every span of section 1; fractions of each
    // span in section 2; one list per span in section 3.
    assert_eq!(line[0].droppers, vec![vec![5.0, 25.0, 45.0]; 5]);
    let want: [[f64; 3]; 7] = [
        [5.0, 25.0, 45.0],
        [5.0, 25.0, 45.0],
        [5.0, 25.0, 45.0],
        [5.0, 25.0, 45.0],
        [5.5, 27.5, 49.5],
        [6.0, 30.0, 54.0],
        [6.0, 30.0, 54.0],
    ];
    for (got, want) in line[1].droppers.iter().zip(want) {
        assert!(close(got, &want), "{got:?} vs {want:?}");
    }
    assert_eq!(line[2].droppers[1], [10.0, 30.0, 50.0]);
    assert_eq!(line[2].droppers[3], [5.0, 30.0, 55.0]);
    assert_eq!(
        line.iter()
            .map(SectionGeometry::dropper_count)
            .sum::<usize>(),
        15 + 21 + 12
    );
}

#[test]
fn each_section_takes_the_catenary_keys_unless_it_overrides_them() {
    let c = setup(THREE);
    let line = &c.params.line;
    let p = &c.params;
    // Heights: [catenary] system_height_m = 1.4 and presag 0 unless written.
    assert_eq!(line[0].system_height, vec![1.4; 6]);
    assert_eq!(line[0].presag, vec![0.0; 5]);
    assert_eq!(
        line[1].system_height,
        [1.4, 1.5, 1.6, 1.6, 1.6, 1.7, 1.6, 1.4]
    );
    assert_eq!(line[1].presag, [0.0, 0.01, 0.02, 0.0, 0.0, 0.03, 0.0]);
    // Wires: the messenger's tension from [catenary.messenger] everywhere, its EA overridden
    // in section 2 (fixed ends), its mass in section 3; the contact wire's tension in section 2.
    for s in line {
        assert_eq!(s.messenger.tension, 21000.0);
        assert_eq!(s.dropper_stiffness, p.droppers.stiffness);
    }
    assert_eq!(line[0].messenger, p.messenger);
    assert_eq!(line[2].messenger.mass_per_length, 1.08);
    assert_eq!(line[1].messenger_axial_stiffness, 15e6);
    assert_eq!(
        line[0].messenger_axial_stiffness,
        p.messenger_axial_stiffness
    );
    assert_eq!(line[1].contact_wire.tension, 25000.0);
    assert_eq!(line[0].contact_wire, p.contact_wire);
    // Steady arms: one per interior support, the masses listed in section 2 with the
    // [catenary.steady_arm] stiffness.
    assert_eq!(line[0].arms, vec![p.steady_arm; 4]);
    let masses: Vec<f64> = line[1].arms.iter().map(|a| a.mass).collect();
    assert_eq!(masses, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    assert!(line[1]
        .arms
        .iter()
        .all(|a| a.stiffness == SteadyArm::default().stiffness));
    // Ends: balance weights in a line unless fixed; the stitch wire of section 3 only.
    assert_eq!(line[0].ends, SectionEnds::BalanceWeight);
    assert_eq!(line[1].ends, SectionEnds::Fixed);
    assert_eq!(line[0].stitch, None);
    assert_eq!(
        line[2].stitch,
        Some(StitchWire {
            length: 18.0,
            tension: 3500.0,
            mass_per_length: 0.5
        })
    );
}

#[test]
fn the_one_section_keys_of_a_line_describe_its_first_span_and_its_extent() {
    let s = parse(THREE).unwrap();
    let c = s.params.catenary.clone().unwrap();
    let p = &c.params;
    // 5 + 7 + 4 spans less the 4 + 2 shared: 10 distinct spans, 545 m.
    assert_eq!(p.spans, 10);
    assert_eq!(p.span_length, 50.0);
    assert_eq!(p.droppers.positions, [5.0, 25.0, 45.0]);
    assert_eq!(p.length(), 545.0);
    // The evaluation window: half the first span to the end less half the last span.
    assert_eq!(c.evaluation, (25.0, 545.0 - 30.0));
    // The run ends when the leading pantograph leaves the line.
    let geometry = s.params.geometry();
    let lead = geometry
        .pantograph_starts()
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max);
    let speed = s.params.train_track.train.speed;
    assert_eq!(
        s.params.duration_with(&geometry),
        (c.start + 545.0 - lead) / speed
    );
}

#[test]
fn a_line_of_one_fixed_section_is_the_section_of_the_catenary_keys() {
    let c =
        setup("[catenary]\nmethod = \"fe\"\n[[catenary.section]]\nspans = 5\nends = \"fixed\"\n");
    let single = setup("[catenary]\nmethod = \"fe\"\n").params;
    assert_eq!(c.params.line, [SectionGeometry::from_params(&single)]);
    assert_eq!(c.params.length(), single.length());
    assert_eq!(c.params.spans, single.spans);
    // Its evaluation window is the line's (half a span in from each end), not the central span.
    assert_eq!(c.evaluation, (30.0, 270.0));
}

#[test]
fn the_single_section_keys_give_an_empty_line_and_unchanged_params() {
    let c = setup("[catenary]\n");
    assert!(c.params.line.is_empty());
    assert_eq!(c.params, CatenaryParams::paper());
    let c = setup(
        "[track]\nlength_m = 700\n[catenary]\nmethod = \"fe\"\nspans = 10\nspan_length_m = 65\n",
    );
    assert!(c.params.line.is_empty());
    assert_eq!(c.params.length(), 650.0);
    assert_eq!(c.evaluation, (260.0, 390.0));
}

/// A two-section line: 4 spans of 60 m, then a section given by `second` in full.
fn line2(first: &str, second: &str) -> String {
    format!(
        "[catenary]\nmethod = \"fe\"\n\n[[catenary.section]]\nspans = 4\n{first}\n\
         [[catenary.section]]\n{second}\n"
    )
}

/// 4 + 5 spans of 60 m overlapping by 3 (which the tests below break): the first section's
/// keys from line 6, the second's from line 10.
fn two(first: &str, second: &str) -> String {
    line2(first, &format!("spans = 5\noverlap_spans = 3\n{second}"))
}

#[test]
fn the_spans_of_the_catenary_table_are_refused_with_sections() {
    let t = "[catenary]\nmethod = \"fe\"\nspans = 4\n[[catenary.section]]\nspans = 4\n";
    refused(
        t,
        "catenary.spans",
        3,
        &["`[[catenary.section]]`", "the sections give"],
    );
    let t = "[catenary]\nmethod = \"fe\"\nspan_length_m = 50\n[[catenary.section]]\nspans = 4\n";
    refused(
        t,
        "catenary.span_length_m",
        3,
        &["the sections give the spans"],
    );
    let t = "[catenary]\nmethod = \"fe\"\npreset = \"en50318\"\n[[catenary.section]]\nspans = 4\n";
    refused(t, "catenary.preset", 3, &["the sections give the spans"]);
}

#[test]
fn a_line_needs_the_fe_method() {
    refused(
        "[catenary]\n\n[[catenary.section]]\nspans = 4\n",
        "catenary.method",
        3,
        &["\"fe\"", "Ritz"],
    );
    refused(
        "[catenary]\nmethod = \"ritz\"\n[[catenary.section]]\nspans = 4\n",
        "catenary.method",
        2,
        &["\"fe\""],
    );
}

#[test]
fn consecutive_sections_must_overlap_over_at_least_two_spans() {
    // Missing: blamed at the section's first key (its `spans`, line 8).
    let t = "[catenary]\nmethod = \"fe\"\n\n[[catenary.section]]\nspans = 4\n\n\
             [[catenary.section]]\nspans = 5\n";
    refused(
        t,
        "catenary.section[2].overlap_spans",
        8,
        &["is missing", "at least 2 spans"],
    );
    refused(
        &line2("", "spans = 5\noverlap_spans = 1"),
        "catenary.section[2].overlap_spans",
        9,
        &["2..=3", "at least 2 spans"],
    );
    // At most either section's spans − 1: the first has 4.
    refused(
        &line2("", "spans = 5\noverlap_spans = 4"),
        "catenary.section[2].overlap_spans",
        9,
        &["2..=3", "section 1: 4, this one: 5"],
    );
    // Not on the first section.
    refused(
        &two("overlap_spans = 2", ""),
        "catenary.section[1].overlap_spans",
        6,
        &["not allowed on the first section"],
    );
    refused(
        &two("overlap_rise_m = 0.3", ""),
        "catenary.section[1].overlap_rise_m",
        6,
        &["not allowed on the first section"],
    );
}

#[test]
fn no_span_runs_under_three_contact_wires() {
    // Section 2 (5 spans) shares 3 with section 1, so section 3 may share at most 2 with it.
    let t = format!(
        "{}[[catenary.section]]\nspans = 4\noverlap_spans = 3\n",
        two("", "")
    );
    refused(
        &t,
        "catenary.section[3].overlap_spans",
        13,
        &["2..=2", "three contact wires"],
    );
    let t = format!(
        "[track]\nlength_m = 700\n{}[[catenary.section]]\nspans = 4\noverlap_spans = 2\n",
        two("", "")
    );
    // It starts at section 2's support 5 − 2 = 3: 60 + 3 × 60 m.
    assert_eq!(setup(&t).params.line[2].start(), 240.0);
}

#[test]
fn the_spans_of_an_overlap_must_agree_in_length() {
    refused(
        &line2(
            "",
            "span_lengths_m = [60.0, 55.0, 60.0, 60.0, 60.0]\noverlap_spans = 3",
        ),
        "catenary.section[2].span_lengths_m[2]",
        8,
        &[
            "55 m",
            "span 3 of section 1",
            "`catenary.section[1].span_length_m`: 60 m",
            "must agree",
        ],
    );
    // `spans` and `span_lengths_m` exclude each other.
    let (key, _, message) = refusal(&two("", "span_lengths_m = [60.0, 60.0, 60.0, 60.0]"));
    assert_eq!(key, "catenary.section[2].spans", "{message}");
}

#[test]
fn a_section_needs_its_spans() {
    let t = "[catenary]\nmethod = \"fe\"\n[[catenary.section]]\nspan_length_m = 50\n";
    refused(
        t,
        "catenary.section[1].spans",
        4,
        &["is missing", "`catenary.section[1].span_lengths_m`"],
    );
    refused(
        "[catenary]\nmethod = \"fe\"\n[[catenary.section]]\nspans = 0\n",
        "catenary.section[1].spans",
        4,
        &["1..=100"],
    );
    refused(
        "[catenary]\nmethod = \"fe\"\n[[catenary.section]]\nspan_lengths_m = [60.0, -1.0]\n",
        "catenary.section[1].span_lengths_m[2]",
        4,
        &["(0, 500]"],
    );
}

#[test]
fn droppers_must_lie_strictly_inside_their_span_in_ascending_order() {
    let at = |positions: &str| two(&format!("dropper_positions_m = {positions}"), "");
    refused(
        &at("[0.0, 30.0]"),
        "catenary.section[1].dropper_positions_m[1]",
        6,
        &["(0, 60)", "span 1 of section 1"],
    );
    refused(
        &at("[5.0, 60.0]"),
        "catenary.section[1].dropper_positions_m[2]",
        6,
        &["(5, 60)"],
    );
    refused(
        &at("[5.0, 65.0]"),
        "catenary.section[1].dropper_positions_m[2]",
        6,
        &["(5, 60)"],
    );
    refused(
        &at("[5.0, 30.0, 20.0]"),
        "catenary.section[1].dropper_positions_m[3]",
        6,
        &["(30, 60)", "strictly increasing"],
    );
    // One list per span: the third span's second dropper.
    refused(
        &at("[[5.0], [5.0], [5.0, 61.0], [5.0]]"),
        "catenary.section[1].dropper_positions_m[3][2]",
        6,
        &["span 3 of section 1 (60 m)"],
    );
    refused(
        &at("[[5.0], 5.0, [5.0], [5.0]]"),
        "catenary.section[1].dropper_positions_m[2]",
        6,
        &["a list, like `catenary.section[1].dropper_positions_m[1]`"],
    );
    // Fractions: inside (0, 1).
    refused(
        &two("dropper_fractions = [0.1, 1.0]", ""),
        "catenary.section[1].dropper_fractions[2]",
        6,
        &["(0.1, 1)", "fractions of the span"],
    );
    refused(
        &two(
            "dropper_fractions = [0.5]\ndropper_positions_m = [30.0]",
            "",
        ),
        "catenary.section[1].dropper_fractions",
        6,
        &["cannot be given with `catenary.section[1].dropper_positions_m`"],
    );
    // The default layout (the last dropper at 55 m) does not fit a 50 m span.
    refused(
        &two("span_length_m = 50", ""),
        "catenary.section[1].span_length_m",
        6,
        &["the last at 55 m", "dropper_positions_m"],
    );
}

#[test]
fn droppers_closer_than_the_element_length_are_refused() {
    let t =
        "[catenary]\nmethod = \"fe\"\nelement_length_m = 0.5\n[[catenary.section]]\nspans = 4\n\
             dropper_positions_m = [5.0, 5.3, 30.0]\n";
    refused(
        t,
        "catenary.section[1].dropper_positions_m[2]",
        6,
        &[
            "0.3000 m from dropper 1",
            "closer than `catenary.element_length_m` = 0.5 m",
        ],
    );
    // Without an element length, the default follows the shortest bay, down to the shortest
    // element.
    let t = "[catenary]\nmethod = \"fe\"\n[[catenary.section]]\nspans = 4\n\
             dropper_positions_m = [5.0, 5.1, 30.0]\n";
    let c = setup(t);
    assert!((c.params.fe().unwrap().element_length - 0.1).abs() < 1e-12);
    let t = "[catenary]\nmethod = \"fe\"\n[[catenary.section]]\nspans = 4\n\
             dropper_positions_m = [5.0, 5.01, 30.0]\n";
    refused(
        t,
        "catenary.section[1].dropper_positions_m[2]",
        5,
        &[
            "dropper 2 of span 1 of section 1 0.0100 m from dropper 1",
            "the shortest FE element, 0.02 m",
        ],
    );
}

#[test]
fn lists_per_support_span_and_interior_support_must_have_their_count() {
    // 4 spans: 5 supports, 3 interior supports.
    refused(
        &two("system_height_m = [1.2, 1.2, 1.2, 1.2]", ""),
        "catenary.section[1].system_height_m",
        6,
        &["one per support: 5 (found 4)"],
    );
    refused(
        &two("contact_height_m = [0.0, 0.0]", ""),
        "catenary.section[1].contact_height_m",
        6,
        &["one height per support: 5 (found 2)"],
    );
    refused(
        &two("presag_m = [0.0, 0.0, 0.0, 0.0, 0.0]", ""),
        "catenary.section[1].presag_m",
        6,
        &["one per span: 4 (found 5)"],
    );
    refused(
        &two(
            "[catenary.section.steady_arm]\nstiffness_n_m = [200.0, 200.0]",
            "",
        ),
        "catenary.section[1].steady_arm.stiffness_n_m",
        7,
        &["one per interior support: 3 (found 2)"],
    );
    refused(
        &two("dropper_positions_m = [[5.0], [5.0]]", ""),
        "catenary.section[1].dropper_positions_m",
        6,
        &["one layout per span: 4 lists (found 2)"],
    );
    // And each value its range.
    refused(
        &two("system_height_m = [1.2, 1.2, 0.0, 1.2, 1.2]", ""),
        "catenary.section[1].system_height_m[3]",
        6,
        &["(0, 10]"],
    );
    refused(
        &two("contact_height_m = [0.0, 0.0, 3.0, 0.0, 0.0]", ""),
        "catenary.section[1].contact_height_m[3]",
        6,
        &["[-2, 2]"],
    );
    refused(
        &two("", "overlap_rise_m = -0.1"),
        "catenary.section[2].overlap_rise_m",
        10,
        &["[0, 2]"],
    );
}

#[test]
fn a_stitch_wire_is_refused_when_it_reaches_too_far_or_lacks_a_key() {
    let stitch = |keys: &str| two(&format!("[catenary.section.stitch_wire]\n{keys}"), "");
    refused(
        &stitch("length_m = 18.0\ntension_n = 3500.0"),
        "catenary.section[1].stitch_wire.mass_kg_m",
        7,
        &["is missing", "length_m, tension_n and mass_kg_m"],
    );
    refused(
        &stitch("length_m = 0.0\ntension_n = 3500.0\nmass_kg_m = 0.5"),
        "catenary.section[1].stitch_wire.length_m",
        7,
        &["> 0"],
    );
    refused(
        &stitch("length_m = 60.0\ntension_n = 3500.0\nmass_kg_m = 0.5"),
        "catenary.section[1].stitch_wire.length_m",
        7,
        &["(0, 60)", "the next support or the next stitch wire"],
    );
    refused(
        &stitch("length_m = 18.0\ntension_n = 0.0\nmass_kg_m = 0.5"),
        "catenary.section[1].stitch_wire.tension_n",
        8,
        &["> 0"],
    );
    refused(
        &stitch("length_m = 18.0\ntension_n = 3500.0\nmass_kg_m = -0.5"),
        "catenary.section[1].stitch_wire.mass_kg_m",
        9,
        &["> 0"],
    );
    // A stitch wire of 10 m ends 5 m either side of each interior support: the default
    // layout's last dropper (55 m of 60) hangs exactly at its end.
    refused(
        &stitch("length_m = 10.0\ntension_n = 3500.0\nmass_kg_m = 0.5"),
        "catenary.section[1].stitch_wire.length_m",
        7,
        &["dropper 9 of span 1", "at an end of the stitch wire"],
    );
    // A section of one span has no interior support to stitch.
    let t = "[catenary]\nmethod = \"fe\"\n[[catenary.section]]\nspans = 1\n\
             [catenary.section.stitch_wire]\nlength_m = 18.0\ntension_n = 3500.0\nmass_kg_m = 0.5\n";
    refused(
        t,
        "catenary.section[1].stitch_wire.length_m",
        6,
        &["a section of one span has none"],
    );
}

#[test]
fn a_dropper_at_a_written_stitch_end_names_the_dropper() {
    refused(
        &two(
            "dropper_positions_m = [5.0, 30.0, 51.0]\n[catenary.section.stitch_wire]\n\
             length_m = 18.0\ntension_n = 3500.0\nmass_kg_m = 0.5",
            "",
        ),
        "catenary.section[1].dropper_positions_m[3]",
        6,
        &["dropper 3 of span 1", "between spans 1 and 2"],
    );
}

#[test]
fn the_line_must_fit_on_the_track() {
    // 60 + 5 × 60 = 360 m of line on the default 300 m track.
    refused(
        &two("", ""),
        "catenary.section[2].spans",
        8,
        &["ends the line at 360 m", "`track.length_m` = 300 m"],
    );
    let t = format!("[track]\nlength_m = 400\n{}", two("", ""))
        .replace("method = \"fe\"\n", "method = \"fe\"\nstart_m = 50\n");
    refused(&t, "catenary.start_m", 5, &["[0, 40]"]);
}

#[test]
fn other_refusals_name_their_key() {
    refused(
        &two("ends = \"anchored\"", ""),
        "catenary.section[1].ends",
        6,
        &["\"balance_weight\", \"fixed\""],
    );
    refused(
        &two("name = \"TS\"", "name = \"TS\""),
        "catenary.section[2].name",
        10,
        &["section 1 (\"TS\")"],
    );
    refused(
        &two("name = \"section 2\"", ""),
        "catenary.section[1].name",
        6,
        &["the default name of section 2"],
    );
    // EA acts only between fixed anchors.
    refused(
        &two("[catenary.section.messenger]\naxial_stiffness_n = 1e7", ""),
        "catenary.section[1].messenger.axial_stiffness_n",
        7,
        &["no effect with `catenary.section[1].ends = \"balance_weight\"`"],
    );
    refused(
        &two("[catenary.section.messenger]\ntension_n = 0", ""),
        "catenary.section[1].messenger.tension_n",
        7,
        &["> 0"],
    );
    refused(
        "[catenary]\nmethod = \"fe\"\nsection = []\n",
        "catenary.section",
        3,
        &["at least one"],
    );
}

#[test]
fn heights_that_make_a_dropper_negative_name_the_section_span_dropper_and_key() {
    // A system height of 0.4 m under a messenger sagging about 0.6 m in a 60 m span
    // (`ctsim check`: 0.637 m for the default section): the droppers with 4ξ(1 − ξ) above
    // 0.4/0.6, from the third (17 m, 4ξ(1 − ξ) = 0.81) on, would be negative; the second
    // (10.5 m, 0.58) is not.
    let t = format!(
        "[track]\nlength_m = 400\n{}",
        two("system_height_m = 0.4", "")
    );
    refused(
        &t,
        "catenary.section[1].system_height_m",
        8,
        &[
            "dropper 3 of span 1 of section 1",
            "`catenary.droppers.positions_m`: 17 m",
            "long in the static state (it must be > 0)",
        ],
    );
    // The [catenary] default, blamed when the section writes no height.
    let t = format!("[track]\nlength_m = 400\n{}", two("", "")).replace(
        "method = \"fe\"\n",
        "method = \"fe\"\nsystem_height_m = 0.4\n",
    );
    refused(
        &t,
        "catenary.system_height_m",
        5,
        &["dropper 3 of span 1 of section 1"],
    );
    // A lowered contact wire keeps its droppers: the messenger follows it at the supports.
    let t = format!(
        "[track]\nlength_m = 400\n{}",
        two("contact_height_m = [0.0, 0.0, -0.3, 0.0, 0.0]", "")
    );
    let c = setup(&t);
    assert_eq!(c.params.line[0].contact_height[2], -0.3);
}

/// A dropper under `MIN_DROPPER_LENGTH` (0.5 m, the Norwegian design rules' shortest dropper,
/// docs/line-parameters.md) is warned about with its section and place; the default system
/// height (1.2 m over a sag of about 0.64 m) gives none. At 0.9 m the shortest dropper, the one
/// nearest the middle of a span, is 0.9 m less about the whole sag: under 0.5 m, above 0.
#[test]
fn an_implausibly_short_dropper_is_warned_about_with_its_section() {
    use ctsim::scenario::{Warning, MIN_DROPPER_LENGTH};
    let short = |s: &scenario::Scenario| -> Vec<(Option<String>, f64, f64)> {
        s.warnings
            .iter()
            .filter_map(|w| match w {
                Warning::ShortDropper { section, x, length } => {
                    Some((section.clone(), *x, *length))
                }
                _ => None,
            })
            .collect()
    };
    let t = format!("[track]\nlength_m = 400\n{}", two("", ""));
    assert!(short(&parse(&t).unwrap()).is_empty());
    let t = format!(
        "[track]\nlength_m = 400\n{}",
        two("system_height_m = 0.9", "")
    );
    let s = parse(&t).unwrap();
    let warned = short(&s);
    assert_eq!(warned.len(), 1, "{:?}", s.warnings);
    let (section, x, length) = warned[0].clone();
    assert_eq!(section.as_deref(), Some("section 1"));
    // The shortest of the section's droppers, from its statics.
    let c = s.params.catenary.as_ref().unwrap();
    let st = ctsim::catenary::CatenaryStatics::from_section(&c.params.line[0]);
    let lengths = st.dropper_lengths();
    let (i, min) = lengths
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    assert_eq!(length, *min);
    assert_eq!(x, st.dropper_x[i] + c.start);
    assert!(length > 0.0 && length < MIN_DROPPER_LENGTH, "{length}");
    let text = s.warnings.iter().map(|w| w.to_string()).collect::<String>();
    assert!(text.contains("section 1: the shortest dropper"), "{text}");
    assert!(text.contains("500 mm"), "{text}");
}

/// The example of docs/scenario-format.md ("Lines: tension sections and overlaps") is the line
/// the tests above check.
#[test]
fn the_example_of_the_format_docs_is_the_tested_line() {
    let docs = include_str!("../docs/scenario-format.md");
    let section = &docs[docs
        .find("## Lines: tension sections and overlaps")
        .expect("the docs section")..];
    let start = section.find("```toml\n").expect("an example") + "```toml\n".len();
    let example = &section[start..start + section[start..].find("```").unwrap()];
    assert_eq!(setup(example), setup(THREE));
}

#[test]
fn the_derived_quantities_of_a_line_cover_every_section() {
    let p = parse(THREE).unwrap().params;
    let info = scenario::derive(&p).catenary.unwrap();
    let s = &info.sections;
    assert_eq!(s.len(), 3);
    assert_eq!(
        s.iter().map(|s| s.overlap_spans).collect::<Vec<_>>(),
        [0, 4, 2]
    );
    assert_eq!(s[1].extent, (50.0, 425.0));
    assert_eq!(s[1].span_length, (50.0, 60.0));
    assert_eq!(s[1].ends, SectionEnds::Fixed);
    assert!(s[2].stitched && !s[0].stitched);
    assert_eq!(info.droppers, 15 + 21 + 12);
    // Section 2's contact wire (25 kN) is faster than the others' (20 kN, 1.35 kg/m): the
    // line's wave speed is the slowest, √(20000/1.35).
    assert!((s[1].contact_wave_speed - (25000f64 / 1.35).sqrt()).abs() < 1e-12);
    assert!((info.contact_wave_speed - (20000f64 / 1.35).sqrt()).abs() < 1e-12);
    // The steady arms in the window (25 to 515 m): every interior support of the line once,
    // an overlap's shared supports carrying one arm per wire.
    assert_eq!(
        info.steady_arms_in_window,
        [50.0, 100.0, 150.0, 200.0, 250.0, 305.0, 365.0, 425.0, 485.0]
    );
}

/// One tension section written as a `[[catenary.section]]` is the section of the `[catenary]`
/// keys: `default_20spans_fe` (20 spans of 60 m, FE, coupled) with its spans moved into one
/// section (`ends = "fixed"`, the `[catenary]` section's ends) resolves to the same catenary
/// and runs to the same summary, bit for bit (0.6 s: the pantograph into the evaluation window and
/// the train over the track; every number of the summary JSON but the wall time).
#[test]
fn one_section_in_the_line_format_is_the_catenary_keys_bit_for_bit() {
    let original = ctsim::scenario::builtin::find("default_20spans_fe")
        .unwrap()
        .text;
    let moved = original
        .replace("preset = \"paper\"", "")
        .replace("spans = 20\n", "")
        .replace("span_length_m = 60.0\n", "")
        + "\n[[catenary.section]]\nspans = 20\nspan_length_m = 60.0\nends = \"fixed\"\n";
    let load = |text: &str| {
        scenario::parse(text, Source::File(FILE.into()), "default_20spans_fe")
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let (a, b) = (load(original), load(&moved));
    let (ca, cb) = (
        a.params.catenary.as_ref().unwrap(),
        b.params.catenary.as_ref().unwrap(),
    );
    assert!(ca.params.line.is_empty());
    assert_eq!(cb.params.line.len(), 1);
    assert_eq!(SectionGeometry::from_params(&ca.params), cb.params.line[0]);
    let summary = |s: &scenario::Scenario| {
        let mut p = s.params.clone();
        p.end = ctsim::simulation::EndCondition::Duration(0.6);
        let mut sim = ctsim::simulation::Simulation::new(&p).unwrap();
        while !sim.is_finished() {
            sim.step().unwrap();
        }
        let mut json =
            serde_json::to_value(sim.summary(ctsim::report::StopReason::Completed, 0.0)).unwrap();
        json["scenario"] = serde_json::Value::Null;
        json
    };
    let (sa, sb) = (summary(&a), summary(&b));
    assert!(sa["pantographs"][0]["contact_force"].is_object(), "{sa}");
    assert_eq!(sa, sb);
}
