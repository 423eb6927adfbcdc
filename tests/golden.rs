//! Golden numbers: the results of three built-ins at a reduced but fixed duration, pinned so that
//! a change of structure cannot change a number unnoticed. The catenary cases run a copy of
//! their built-in on a level contact wire (`static_profile = false`, the kinematics they were
//! first pinned with); the default also runs as built in, on the static profile.
//!
//! Reference: the program itself at the commit that introduced this test (no physics reference;
//! the physics is verified by the other test files). What is checked, through the command line
//! only (so that the test does not depend on the library's API, which moves):
//! - every number of the summary JSON (but the wall time and the real-time factor) to 1e-12
//!   relative, every string exactly, the length of every array;
//! - a checksum (FNV-1a of the step and the bits of each value, in step order) and the row count
//!   of every recorded time series (`plots/...` with `Scalars`).
//!
//! A key or a series added later is not a failure; one that disappears or changes is. A change
//! that alters the arithmetic on purpose updates the pinned values in a commit that says why:
//! `CTSIM_GOLDEN_PRINT=1 cargo test --release --test golden -- --nocapture` prints them.

use std::collections::BTreeMap;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::process::Command;

use rerun::external::re_log_encoding::rrd::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use rerun::StoreKind;

/// Relative tolerance of the summary numbers.
const RTOL: f64 = 1e-12;

fn tmpdir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("ctsim-golden-{name}"));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// How a case's contact meets the contact wire (`[catenary] static_profile`).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Contact {
    /// As the built-in says (the static profile, the default).
    AsBuiltIn,
    /// Against a level wire (`static_profile = false`): the kinematics these numbers were
    /// pinned with before the static profile became the default, kept bit for bit.
    LevelWire,
}

/// The scenario argument of a case: the built-in's name, or for [`Contact::LevelWire`] a copy
/// of the built-in's file with `static_profile = false`.
fn scenario_arg(scenario: &str, contact: Contact, dir: &Path) -> String {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{scenario}.toml")),
    )
    .expect("the built-in's file");
    const ON: &str = "static_profile = true";
    match contact {
        Contact::LevelWire if text.contains(ON) => {
            let path = dir.join(format!("{scenario}_level_wire.toml"));
            std::fs::write(&path, text.replace(ON, "static_profile = false")).unwrap();
            path.to_string_lossy().into_owned()
        }
        _ => scenario.to_owned(),
    }
}

/// Runs `ctsim run SCENARIO --duration-s D` and returns the summary JSON and the recording path.
fn run(scenario: &str, contact: Contact, duration_s: &str) -> (serde_json::Value, PathBuf) {
    let dir = tmpdir(&format!("{scenario}-{contact:?}"));
    let rrd = dir.join("run.rrd");
    let json = dir.join("summary.json");
    let arg = scenario_arg(scenario, contact, &dir);
    let out = Command::new(env!("CARGO_BIN_EXE_ctsim"))
        .args(["run", &arg, "--quiet", "--duration-s", duration_s])
        .arg("--save")
        .arg(&rrd)
        .arg("--summary-json")
        .arg(&json)
        .output()
        .expect("ctsim runs");
    assert!(
        out.status.success(),
        "ctsim run {scenario} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&json).expect("summary JSON written");
    (
        serde_json::from_str(&text).expect("summary JSON parses"),
        rrd,
    )
}

/// What a summary holds, flattened: `path = number`, `path = "string"`, `path.len = n`.
#[derive(Debug, Clone, PartialEq)]
enum Leaf {
    Number(f64),
    Text(String),
    Len(usize),
}

fn flatten(v: &serde_json::Value, path: &str, out: &mut BTreeMap<String, Leaf>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, v) in m {
                if k == "wall_time_s" || k == "real_time_factor" {
                    continue;
                }
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                flatten(v, &p, out);
            }
        }
        serde_json::Value::Array(a) => {
            out.insert(format!("{path}.len"), Leaf::Len(a.len()));
            for (i, v) in a.iter().enumerate() {
                flatten(v, &format!("{path}[{i}]"), out);
            }
        }
        serde_json::Value::Number(n) => {
            out.insert(path.to_owned(), Leaf::Number(n.as_f64().expect("finite")));
        }
        serde_json::Value::String(s) => {
            out.insert(path.to_owned(), Leaf::Text(s.clone()));
        }
        serde_json::Value::Bool(b) => {
            out.insert(path.to_owned(), Leaf::Text(b.to_string()));
        }
        serde_json::Value::Null => {
            out.insert(path.to_owned(), Leaf::Text("null".into()));
        }
    }
}

/// FNV-1a, 64 bit.
fn fnv(hash: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *hash ^= u64::from(b);
        *hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

/// Per `plots/...` entity: (rows, checksum) of its `Scalars` values in step order.
fn series_checksums(path: &Path) -> BTreeMap<String, (usize, u64)> {
    let file = std::fs::File::open(path).expect("the recording exists");
    let mut rows: BTreeMap<String, Vec<(i64, u64)>> = BTreeMap::new();
    for msg in DecoderApp::decode_lazy(BufReader::new(file)) {
        let LogMsg::ArrowMsg(store, arrow) = msg.expect("every message decodes") else {
            continue;
        };
        if store.kind() == StoreKind::Blueprint {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).expect("chunk decodes");
        let entity = chunk.entity_path().to_string();
        let entity = entity.trim_start_matches('/').to_owned();
        if chunk.is_static() || !entity.starts_with("plots/") {
            continue;
        }
        let Some(steps) = chunk.timelines().get(&"step".into()) else {
            continue;
        };
        let steps = steps.times_raw().to_vec();
        for descriptor in chunk.component_descriptors() {
            if descriptor.component.as_str() != "Scalars:scalars" {
                continue;
            }
            let values = rows.entry(entity.clone()).or_default();
            for (s, batch) in steps
                .iter()
                .zip(chunk.iter_slices::<f64>(descriptor.component))
            {
                for v in batch.iter() {
                    values.push((*s, v.to_bits()));
                }
            }
        }
    }
    rows.into_iter()
        .map(|(e, mut v)| {
            v.sort_unstable();
            let mut h = 0xcbf2_9ce4_8422_2325_u64;
            for (s, bits) in &v {
                fnv(&mut h, &s.to_le_bytes());
                fnv(&mut h, &bits.to_le_bytes());
            }
            (e, (v.len(), h))
        })
        .collect()
}

/// Prints the pinned values of a case as Rust source.
fn print_golden(
    name: &str,
    summary: &BTreeMap<String, Leaf>,
    series: &BTreeMap<String, (usize, u64)>,
) {
    println!("// ---- {name}: summary");
    for (k, v) in summary {
        match v {
            Leaf::Number(x) => println!("    (\"{k}\", N({x:e})),"),
            Leaf::Text(s) => println!("    (\"{k}\", T(\"{s}\")),"),
            Leaf::Len(n) => println!("    (\"{k}\", L({n})),"),
        }
    }
    println!("// ---- {name}: series");
    for (k, (n, h)) in series {
        println!("    (\"{k}\", {n}, 0x{h:016x}),");
    }
}

/// A pinned summary value.
enum Pinned {
    N(f64),
    T(&'static str),
    L(usize),
}
use Pinned::{L, N, T};

fn check(
    scenario: &str,
    contact: Contact,
    duration_s: &str,
    pinned: &[(&str, Pinned)],
    series: &[(&str, usize, u64)],
) {
    let (json, rrd) = run(scenario, contact, duration_s);
    let mut summary = BTreeMap::new();
    flatten(&json, "", &mut summary);
    let checksums = series_checksums(&rrd);
    if std::env::var_os("CTSIM_GOLDEN_PRINT").is_some() {
        print_golden(&format!("{scenario} {contact:?}"), &summary, &checksums);
        return;
    }
    let mut failures = Vec::new();
    for (key, want) in pinned {
        let got = summary.get(*key);
        let ok = match (want, got) {
            (N(w), Some(Leaf::Number(g))) => {
                (g - w).abs() <= RTOL * w.abs().max(g.abs()) || (w == g)
            }
            (T(w), Some(Leaf::Text(g))) => g == w,
            (L(w), Some(Leaf::Len(g))) => g == w,
            _ => false,
        };
        if !ok {
            let w = match want {
                N(x) => format!("{x:e}"),
                T(s) => (*s).to_owned(),
                L(n) => format!("length {n}"),
            };
            failures.push(format!("summary {key}: pinned {w}, now {got:?}"));
        }
    }
    for (entity, rows, hash) in series {
        match checksums.get(*entity) {
            Some(&(n, h)) if n == *rows && h == *hash => {}
            other => failures.push(format!(
                "series {entity}: pinned {rows} rows, checksum 0x{hash:016x}; now {other:x?}"
            )),
        }
    }
    assert!(
        !pinned.is_empty() && !series.is_empty(),
        "nothing pinned for {scenario}"
    );
    assert!(
        failures.is_empty(),
        "{scenario} --duration-s {duration_s} moved from its golden numbers:\n{}",
        failures.join("\n")
    );
}

/// The coupled default on a level contact wire: 0.8 s takes the contact point to 78.75 m,
/// across the first steady arm and 48.75 m into the evaluation window (30–270 m).
#[test]
fn golden_default_coupled() {
    check(
        "default",
        Contact::LevelWire,
        "0.8",
        DEFAULT_SUMMARY,
        DEFAULT_SERIES,
    );
}

/// The coupled default as built in, on the contact wire's static profile.
#[test]
fn golden_default_coupled_static_profile() {
    check(
        "default",
        Contact::AsBuiltIn,
        "0.8",
        PROFILE_SUMMARY,
        PROFILE_SERIES,
    );
}

/// The EN 50318 reference at 300 km/h on a level contact wire: 3.5 s takes the contact point about 51 m into the
/// evaluation window (240–360 m), past the steady arm at 240 m.
#[test]
fn golden_en50318_300kmh() {
    check(
        "en50318_300kmh",
        Contact::LevelWire,
        "3.5",
        EN50318_SUMMARY,
        EN50318_SERIES,
    );
}

/// Train–track only, soft to stiff at 60 m/s: 3 s takes the train across the step at 150 m.
#[test]
fn golden_paper_b_type2_v60_two_stage() {
    check(
        "paper_b_type2_v60_two_stage",
        Contact::AsBuiltIn,
        "3.0",
        TRACK_SUMMARY,
        TRACK_SERIES,
    );
}

const DEFAULT_SUMMARY: &[(&str, Pinned)] = &[
    ("dropper_iteration.limit", N(5e1)),
    ("dropper_iteration.max_iterations", N(2e0)),
    ("dropper_iteration.unconverged_steps", N(0e0)),
    ("dt_s", N(1e-4)),
    ("pantographs.len", L(1)),
    (
        "pantographs[0].base.max_abs_acceleration_m_s2",
        N(2.695458096057316e-1),
    ),
    (
        "pantographs[0].base.max_abs_displacement_mm",
        N(1.2667498238934511e0),
    ),
    (
        "pantographs[0].base.max_abs_velocity_m_s",
        N(1.0105932373583494e-2),
    ),
    ("pantographs[0].contact_force.contact_loss_percent", N(0e0)),
    ("pantographs[0].contact_force.evaluation.filter_hz", N(2e1)),
    ("pantographs[0].contact_force.evaluation.from_m", N(3e1)),
    ("pantographs[0].contact_force.evaluation.to_m", N(2.7e2)),
    ("pantographs[0].contact_force.loss_events.len", L(0)),
    (
        "pantographs[0].contact_force.max_n",
        N(1.9697959787305825e2),
    ),
    (
        "pantographs[0].contact_force.mean_n",
        N(1.191637915731792e2),
    ),
    ("pantographs[0].contact_force.min_n", N(2.397576793301467e1)),
    (
        "pantographs[0].contact_force.stat_max_n",
        N(2.23919941375855e2),
    ),
    (
        "pantographs[0].contact_force.stat_min_n",
        N(1.4407641770503432e1),
    ),
    (
        "pantographs[0].contact_force.std_n",
        N(3.4918716600891926e1),
    ),
    ("pantographs[0].id", N(1e0)),
    ("pantographs[0].unit", N(1e0)),
    ("scenario", T("default")),
    ("simulated_time_s", N(8e-1)),
    ("steady_arms.len", L(4)),
    ("steady_arms[0].max_uplift_mm", N(8.944001232883913e1)),
    ("steady_arms[0].x_m", N(6e1)),
    ("steady_arms[1].max_uplift_mm", N(9.99247155226442e-4)),
    ("steady_arms[1].x_m", N(1.2e2)),
    ("steady_arms[2].max_uplift_mm", N(5.258940574941212e-4)),
    ("steady_arms[2].x_m", N(1.8e2)),
    ("steady_arms[3].max_uplift_mm", N(2.3424800096396065e-4)),
    ("steady_arms[3].x_m", N(2.4e2)),
    ("steps", N(8e3)),
    ("stop_reason", T("completed")),
];
const DEFAULT_SERIES: &[(&str, usize, u64)] = &[
    ("plots/contact_force/pantograph_1", 8001, 0x0dcbca140c6e48cd),
    (
        "plots/pantograph_base/pantograph_1/acceleration",
        1601,
        0xbf8313713dcc645f,
    ),
    (
        "plots/pantograph_base/pantograph_1/displacement",
        161,
        0x5e670493e90ff8c8,
    ),
    (
        "plots/pantograph_base/pantograph_1/velocity",
        401,
        0xdbae99d0655af1f6,
    ),
    ("plots/uplift/steady_arm_120m", 401, 0x367db15b96be63bb),
    ("plots/uplift/steady_arm_180m", 401, 0x5eeec0426d8c8b0e),
    ("plots/uplift/steady_arm_240m", 401, 0xfb9bd08e9b2e6512),
    ("plots/uplift/steady_arm_60m", 401, 0xf8878fef966b3d60),
    (
        "plots/wheel_rail/unit_1_axle_1/contact_force",
        8001,
        0x643b5e76418545b8,
    ),
    (
        "plots/wheel_rail/unit_1_axle_1/rail_deflection",
        1601,
        0x4f98a99d9aa06ed6,
    ),
    (
        "plots/wheel_rail/unit_1_axle_2/contact_force",
        8001,
        0xb789aca4aef464fc,
    ),
    (
        "plots/wheel_rail/unit_1_axle_2/rail_deflection",
        1601,
        0xc5516c1470ba2a4f,
    ),
    (
        "plots/wheel_rail/unit_1_axle_3/contact_force",
        8001,
        0x4e5f1578258400d5,
    ),
    (
        "plots/wheel_rail/unit_1_axle_3/rail_deflection",
        1601,
        0x396d49bfea28ceff,
    ),
    (
        "plots/wheel_rail/unit_1_axle_4/contact_force",
        8001,
        0x40a4a9d32a6f8e32,
    ),
    (
        "plots/wheel_rail/unit_1_axle_4/rail_deflection",
        1601,
        0xeeddc06b75d45036,
    ),
];
const EN50318_SUMMARY: &[(&str, Pinned)] = &[
    ("dropper_iteration.limit", N(5e1)),
    ("dropper_iteration.max_iterations", N(2e0)),
    ("dropper_iteration.unconverged_steps", N(0e0)),
    ("dt_s", N(1e-4)),
    ("pantographs.len", L(1)),
    ("pantographs[0].base.max_abs_acceleration_m_s2", N(0e0)),
    ("pantographs[0].base.max_abs_displacement_mm", N(0e0)),
    ("pantographs[0].base.max_abs_velocity_m_s", N(0e0)),
    ("pantographs[0].contact_force.contact_loss_percent", N(0e0)),
    ("pantographs[0].contact_force.evaluation.filter_hz", N(2e1)),
    ("pantographs[0].contact_force.evaluation.from_m", N(2.4e2)),
    ("pantographs[0].contact_force.evaluation.to_m", N(3.6e2)),
    ("pantographs[0].contact_force.loss_events.len", L(0)),
    ("pantographs[0].contact_force.max_n", N(2.141771270838192e2)),
    (
        "pantographs[0].contact_force.mean_n",
        N(1.1242902034477706e2),
    ),
    ("pantographs[0].contact_force.min_n", N(3.820168371390013e1)),
    (
        "pantographs[0].contact_force.stat_max_n",
        N(2.2065032283359935e2),
    ),
    (
        "pantographs[0].contact_force.stat_min_n",
        N(4.207717855954741e0),
    ),
    ("pantographs[0].contact_force.std_n", N(3.607376749627411e1)),
    ("pantographs[0].id", N(1e0)),
    ("pantographs[0].unit", N(1e0)),
    ("scenario", T("en50318_300kmh")),
    ("simulated_time_s", N(3.5e0)),
    ("steady_arms.len", L(3)),
    ("steady_arms[0].max_uplift_mm", N(5.660831062714558e1)),
    ("steady_arms[0].x_m", N(2.4e2)),
    ("steady_arms[1].max_uplift_mm", N(2.966090141053228e1)),
    ("steady_arms[1].x_m", N(3e2)),
    ("steady_arms[2].max_uplift_mm", N(1.040984248985786e1)),
    ("steady_arms[2].x_m", N(3.6e2)),
    ("steps", N(3.5e4)),
    ("stop_reason", T("completed")),
];
const EN50318_SERIES: &[(&str, usize, u64)] = &[
    (
        "plots/contact_force/pantograph_1",
        35001,
        0x8895a80de590ef71,
    ),
    (
        "plots/contact_force/pantograph_1/loss",
        2,
        0xf4f8a281723e602e,
    ),
    (
        "plots/pantograph_base/pantograph_1/acceleration",
        7001,
        0xde8a4501ab350d81,
    ),
    (
        "plots/pantograph_base/pantograph_1/displacement",
        701,
        0xb0450761fe40dae1,
    ),
    (
        "plots/pantograph_base/pantograph_1/velocity",
        1751,
        0xa43c80d00e2c89c0,
    ),
    ("plots/uplift/steady_arm_240m", 1751, 0x16723f10336a9233),
    ("plots/uplift/steady_arm_300m", 1751, 0xa88c2e0ab698a9ba),
    ("plots/uplift/steady_arm_360m", 1751, 0xf0a45fb467ffc739),
];
const TRACK_SUMMARY: &[(&str, Pinned)] = &[
    ("dt_s", N(1e-4)),
    ("pantographs.len", L(1)),
    (
        "pantographs[0].base.max_abs_acceleration_m_s2",
        N(5.958473532264025e-1),
    ),
    (
        "pantographs[0].base.max_abs_displacement_mm",
        N(1.161658070318269e1),
    ),
    (
        "pantographs[0].base.max_abs_velocity_m_s",
        N(5.155503312673046e-2),
    ),
    ("pantographs[0].id", N(1e0)),
    ("pantographs[0].unit", N(1e0)),
    ("scenario", T("paper_b_type2_v60_two_stage")),
    ("simulated_time_s", N(3e0)),
    ("steady_arms.len", L(0)),
    ("steps", N(3e4)),
    ("stop_reason", T("completed")),
];
const TRACK_SERIES: &[(&str, usize, u64)] = &[
    (
        "plots/pantograph_base/pantograph_1/acceleration",
        6001,
        0xc9cf52e1f8fd49e2,
    ),
    (
        "plots/pantograph_base/pantograph_1/displacement",
        601,
        0x88536b02ccd60c78,
    ),
    (
        "plots/pantograph_base/pantograph_1/velocity",
        1501,
        0x0788e5b1a8ae18dc,
    ),
    (
        "plots/wheel_rail/unit_1_axle_1/contact_force",
        30001,
        0x62d29ccd8b5407fb,
    ),
    (
        "plots/wheel_rail/unit_1_axle_1/rail_deflection",
        6001,
        0x2b27470db5bd6a08,
    ),
    (
        "plots/wheel_rail/unit_1_axle_2/contact_force",
        30001,
        0xd2bdbf2374caec3b,
    ),
    (
        "plots/wheel_rail/unit_1_axle_2/rail_deflection",
        6001,
        0x946bd5e80c7fd6ff,
    ),
    (
        "plots/wheel_rail/unit_1_axle_3/contact_force",
        30001,
        0xcef349b7dbcef7f3,
    ),
    (
        "plots/wheel_rail/unit_1_axle_3/rail_deflection",
        6001,
        0xc31e59d8a139b3d6,
    ),
    (
        "plots/wheel_rail/unit_1_axle_4/contact_force",
        30001,
        0x20cf2025bc24cffe,
    ),
    (
        "plots/wheel_rail/unit_1_axle_4/rail_deflection",
        6001,
        0x2854bca65611583b,
    ),
];

/// `default`, 0.8 s, on the static profile.
const PROFILE_SUMMARY: &[(&str, Pinned)] = &[
    ("dropper_iteration.limit", N(5e1)),
    ("dropper_iteration.max_iterations", N(2e0)),
    ("dropper_iteration.unconverged_steps", N(0e0)),
    ("dt_s", N(1e-4)),
    ("pantographs.len", L(1)),
    (
        "pantographs[0].base.max_abs_acceleration_m_s2",
        N(2.695458096057316e-1),
    ),
    (
        "pantographs[0].base.max_abs_displacement_mm",
        N(1.2667498238934511e0),
    ),
    (
        "pantographs[0].base.max_abs_velocity_m_s",
        N(1.0105932373583494e-2),
    ),
    ("pantographs[0].contact_force.contact_loss_percent", N(0e0)),
    ("pantographs[0].contact_force.evaluation.filter_hz", N(2e1)),
    ("pantographs[0].contact_force.evaluation.from_m", N(3e1)),
    ("pantographs[0].contact_force.evaluation.to_m", N(2.7e2)),
    ("pantographs[0].contact_force.loss_events.len", L(0)),
    (
        "pantographs[0].contact_force.max_n",
        N(1.7324516216464195e2),
    ),
    (
        "pantographs[0].contact_force.mean_n",
        N(1.2033841384694276e2),
    ),
    ("pantographs[0].contact_force.min_n", N(6.832561962226961e1)),
    (
        "pantographs[0].contact_force.stat_max_n",
        N(2.061681385286523e2),
    ),
    (
        "pantographs[0].contact_force.stat_min_n",
        N(3.450868916523322e1),
    ),
    ("pantographs[0].contact_force.std_n", N(2.860990822723651e1)),
    ("pantographs[0].id", N(1e0)),
    ("pantographs[0].unit", N(1e0)),
    ("scenario", T("default")),
    ("simulated_time_s", N(8e-1)),
    ("steady_arms.len", L(4)),
    ("steady_arms[0].max_uplift_mm", N(8.851344975037323e1)),
    ("steady_arms[0].x_m", N(6e1)),
    ("steady_arms[1].max_uplift_mm", N(1.1514279747600585e-3)),
    ("steady_arms[1].x_m", N(1.2e2)),
    ("steady_arms[2].max_uplift_mm", N(6.060482640328872e-4)),
    ("steady_arms[2].x_m", N(1.8e2)),
    ("steady_arms[3].max_uplift_mm", N(2.7002914069067e-4)),
    ("steady_arms[3].x_m", N(2.4e2)),
    ("steps", N(8e3)),
    ("stop_reason", T("completed")),
];

/// `default`, 0.8 s, on the static profile: (series, rows, checksum).
const PROFILE_SERIES: &[(&str, usize, u64)] = &[
    ("plots/contact_force/pantograph_1", 8001, 0x012dab142d049a79),
    (
        "plots/pantograph_base/pantograph_1/acceleration",
        1601,
        0xbf8313713dcc645f,
    ),
    (
        "plots/pantograph_base/pantograph_1/displacement",
        161,
        0x5e670493e90ff8c8,
    ),
    (
        "plots/pantograph_base/pantograph_1/velocity",
        401,
        0xdbae99d0655af1f6,
    ),
    ("plots/uplift/steady_arm_120m", 401, 0xdeea56749ed0bfd4),
    ("plots/uplift/steady_arm_180m", 401, 0x6a8d2ff9f69c3333),
    ("plots/uplift/steady_arm_240m", 401, 0x2193798c5ca8fb7c),
    ("plots/uplift/steady_arm_60m", 401, 0x2639126dc312916a),
    (
        "plots/wheel_rail/unit_1_axle_1/contact_force",
        8001,
        0x643b5e76418545b8,
    ),
    (
        "plots/wheel_rail/unit_1_axle_1/rail_deflection",
        1601,
        0x4f98a99d9aa06ed6,
    ),
    (
        "plots/wheel_rail/unit_1_axle_2/contact_force",
        8001,
        0xb789aca4aef464fc,
    ),
    (
        "plots/wheel_rail/unit_1_axle_2/rail_deflection",
        1601,
        0xc5516c1470ba2a4f,
    ),
    (
        "plots/wheel_rail/unit_1_axle_3/contact_force",
        8001,
        0x4e5f1578258400d5,
    ),
    (
        "plots/wheel_rail/unit_1_axle_3/rail_deflection",
        1601,
        0x396d49bfea28ceff,
    ),
    (
        "plots/wheel_rail/unit_1_axle_4/contact_force",
        8001,
        0x40a4a9d32a6f8e32,
    ),
    (
        "plots/wheel_rail/unit_1_axle_4/rail_deflection",
        1601,
        0xeeddc06b75d45036,
    ),
];
