//! Sweeps through the command line (docs/sweeps.md): `ctsim sweep check` on
//! the shipped example and on bad files (exit code 2, the file, the key and what is allowed),
//! a sweep run in shards and merged (the same table as in one process; missing, failed and
//! duplicate cases reported and re-run with the printed command), and the same sweep as a
//! Slurm job array of 3 tasks with the merge as a dependent job, on the Slurm that
//! `.ci/slurm-up` starts. That test skips, saying so, only when Slurm does not answer (`sinfo`
//! fails).

mod common;
use common::{ctsim, SMALL_SWEEP as SMALL};

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ctsim-sweep-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn small_sweep(dir: &Path) -> PathBuf {
    let f = dir.join("small.toml");
    std::fs::write(&f, SMALL).unwrap();
    f
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn the_envelope_example_checks_with_its_case_count_and_cost() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/envelope.toml");
    let s = ctsim::sweep::load(&file).unwrap();
    let grid: usize = s.axes.iter().map(|a| a.values.len()).product();
    assert_eq!(s.case_count(), grid);
    let speeds = s.axes[0].values.len();
    assert_eq!(s.cases.len() - grid, speeds, "one reference per speed");
    let o = ctsim(
        &["sweep", "check", file.to_str().unwrap()],
        &tmp("envelope"),
    );
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    assert!(
        out.contains(&format!(
            "cases        {grid} + {speeds} reference run(s) = {} runs",
            grid + speeds
        )),
        "{out}"
    );
    assert!(out.contains("every case valid"), "{out}");
    assert!(out.contains("core-hours in all"), "{out}");
}

#[test]
fn bad_sweeps_exit_2_naming_the_file_the_key_and_what_is_allowed() {
    let dir = tmp("bad");
    let cases = [
        (
            "base = \"default\"\n[[axis]]\nkey = \"train.speed_m_s\"\nfrom = 50\nto = 120\ncount = 1\n",
            "`axis[1].count` = 1",
            "2..=",
        ),
        (
            "base = \"default\"\n[[axis]]\nkey = \"train.sped_m_s\"\nvalues = [50]\n",
            "train.sped_m_s",
            "allowed here: units, speed_m_s",
        ),
        (
            "base = \"default\"\ncombine = \"cross\"\n[[axis]]\nkey = \"train.speed_m_s\"\nvalues = [50]\n",
            "`combine` = \"cross\"",
            "\"zip\"",
        ),
        (
            // A valid format, invalid cases: they are listed with their axis values.
            "base = \"default\"\n[[axis]]\nkey = \"train.speed_m_s\"\nvalues = [50, 2000]\n",
            "case 2 (bad-2): train.speed_m_s = 2000: `train.speed_m_s` = 2000 is out of range",
            "(0, 1000]",
        ),
    ];
    for (i, (sweep, key, allowed)) in cases.iter().enumerate() {
        let f = dir.join("bad.toml");
        std::fs::write(&f, sweep).unwrap();
        for args in [
            vec!["sweep", "check", "bad.toml"],
            vec!["study", "--sweep", "bad.toml", "--no-recording"],
            vec!["sweep", "slurm", "bad.toml", "--shards", "2"],
        ] {
            let o = ctsim(&args, &dir);
            let (out, err) = text(&o);
            assert_eq!(o.status.code(), Some(2), "{i} {args:?}: {out}{err}");
            assert!(
                err.contains("bad.toml") && err.contains(key) && err.contains(allowed),
                "{i} {args:?}: {err}"
            );
            assert!(!err.contains("panicked"), "{err}");
        }
    }
    let o = ctsim(&["study", "--sweep", "nope.toml"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("nope.toml"));
    let f = small_sweep(&dir);
    for shard in ["0/3", "4/3", "x"] {
        let o = ctsim(
            &["study", "--sweep", f.to_str().unwrap(), "--shard", shard],
            &dir,
        );
        assert_eq!(o.status.code(), Some(2), "{shard}");
        assert!(text(&o).1.contains("`--shard`"), "{shard}: {}", text(&o).1);
    }
}

/// Runs the small sweep in one process into `dir/local` and returns its table.
fn local_run(dir: &Path, sweep: &Path) -> (String, String) {
    let o = ctsim(
        &[
            "study",
            "--sweep",
            sweep.to_str().unwrap(),
            "--out",
            "local",
            "--no-recording",
            "--quiet",
        ],
        dir,
    );
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
    (
        read(&dir.join("local/study.csv")),
        read(&dir.join("local/study.json")),
    )
}

#[test]
fn shards_merge_into_the_table_of_one_process() {
    let dir = tmp("shards");
    let f = small_sweep(&dir);
    let sweep = ctsim::sweep::load(&f).unwrap();
    let (csv, json) = local_run(&dir, &f);
    // Every run once, the coupled ones compared with their references.
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + sweep.cases.len(), "{csv}");
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for (line, case) in lines[1..].iter().zip(&sweep.cases) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[col("case")], case.index.to_string());
        assert_eq!(cells[col("status")], "completed", "{line}");
        assert!(!cells[col("cf_std_n")].is_empty(), "{line}");
        let reference = case.reference.map(|j| sweep.cases[j - 1].name.clone());
        assert_eq!(cells[col("reference")], reference.unwrap_or_default());
        assert_eq!(
            cells[col("d_cf_std_n")].is_empty(),
            case.reference.is_none(),
            "{line}"
        );
    }
    // Three shards (the first one recorded: names that cannot collide), then the merge.
    let shards = dir.join("shards");
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let mut args = vec![
            "study",
            "--sweep",
            f.to_str().unwrap(),
            "--shard",
            &shard,
            "--out",
            "shards",
            "--quiet",
        ];
        if k > 1 {
            args.push("--no-recording");
        }
        let o = ctsim(&args, &dir);
        assert_eq!(o.status.code(), Some(0), "{shard}: {:?}", text(&o));
        assert!(shards
            .join(format!("results-shard-{k}-of-3.toml"))
            .is_file());
    }
    let shard1 = ctsim::sweep::shard_cases(&sweep, ctsim::sweep::Shard { k: 1, n: 3 });
    for c in &sweep.cases {
        assert_eq!(
            shards.join(format!("{}.rrd", c.name)).is_file(),
            shard1.contains(&c.index),
            "{}",
            c.name
        );
    }
    let o = ctsim(&["study", "merge", "shards"], &dir);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    assert!(
        out.contains(&format!(
            "completed  {} of {}",
            sweep.cases.len(),
            sweep.cases.len()
        )),
        "{out}"
    );
    assert_eq!(read(&shards.join("study.csv")), csv);
    assert_eq!(read(&shards.join("study.json")), json);

    // A shard lost: its cases are missing, and the printed command runs only them.
    let lost = shards.join("results-shard-2-of-3.toml");
    let lost_cases = ctsim::sweep::shard_cases(&sweep, ctsim::sweep::Shard { k: 2, n: 3 });
    std::fs::remove_file(&lost).unwrap();
    let o = ctsim(&["study", "merge", "shards"], &dir);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let missing = ctsim::sweep::format_cases(&lost_cases);
    assert!(
        err.contains(&format!(
            "missing    {} case(s): {missing}",
            lost_cases.len()
        )),
        "{err}"
    );
    let rerun = err
        .lines()
        .find(|l| l.trim_start().starts_with("ctsim study --sweep"))
        .unwrap_or_else(|| panic!("no re-run command: {err}"));
    assert!(rerun.contains(&format!("--cases {missing}")), "{rerun}");
    let words: Vec<&str> = rerun.split_whitespace().skip(1).collect();
    let o = ctsim(&words, &dir);
    assert_eq!(o.status.code(), Some(0), "{rerun}: {:?}", text(&o));
    let o = ctsim(&["study", "merge", "shards"], &dir);
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
    assert_eq!(read(&shards.join("study.csv")), csv);

    // A case run twice is a duplicate; one whose only record failed is failed.
    let first = shards.join("results-shard-1-of-3.toml");
    std::fs::copy(&first, shards.join("results-shard-1-of-3-again.toml")).unwrap();
    let o = ctsim(&["study", "merge", "shards"], &dir);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("duplicate  {} case(s)", shard1.len())),
        "{err}"
    );
    std::fs::remove_file(shards.join("results-shard-1-of-3-again.toml")).unwrap();
    let t = read(&first);
    let failed = t.replacen("status = \"completed\"", "status = \"failed\"", 1);
    assert_ne!(t, failed);
    std::fs::write(&first, failed).unwrap();
    let o = ctsim(&["study", "merge", "shards"], &dir);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("failed     1 case(s):"), "{err}");
    assert!(err.contains(&format!("--cases {}", shard1[0])), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Whether a Slurm answers here.
fn slurm_answers() -> Result<(), String> {
    match Command::new("sinfo").arg("-h").output() {
        Ok(o) if o.status.success() => Ok(()),
        Ok(o) => Err(format!(
            "sinfo failed: {}",
            String::from_utf8_lossy(&o.stderr).trim()
        )),
        Err(e) => Err(format!("no sinfo: {e}")),
    }
}

fn run(cmd: &str, args: &[&str]) -> String {
    let o = Command::new(cmd).args(args).output().expect(cmd);
    String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr)
}

#[test]
fn slurm_runs_the_sweep_as_a_job_array_and_merges_it() {
    if let Err(why) = slurm_answers() {
        eprintln!(
            "SKIPPED slurm_runs_the_sweep_as_a_job_array_and_merges_it: Slurm cannot be reached \
             ({why}); .ci/slurm-up starts a one-node Slurm (as root)"
        );
        return;
    }
    let started = Instant::now();
    let dir = tmp("slurm");
    let f = small_sweep(&dir);
    let (csv, _) = local_run(&dir, &f);
    let o = ctsim(
        &[
            "sweep",
            "slurm",
            f.to_str().unwrap(),
            "--shards",
            "3",
            "--out",
            "cluster",
            "--time",
            "5",
            "--no-recording",
        ],
        &dir,
    );
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    let cluster = dir.join("cluster");
    let script = read(&cluster.join("small.sbatch"));
    assert!(script.contains("#SBATCH --array=1-3"), "{script}");
    assert!(
        script.contains("--shard \"$SLURM_ARRAY_TASK_ID/$shards\""),
        "{script}"
    );
    let submit = cluster.join("submit.sh");
    assert!(out.contains(&format!("sh {}", submit.display())), "{out}");
    let o = Command::new("sh")
        .arg(&submit)
        .current_dir(&dir)
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}{err}");
    let ids: Vec<&str> = out
        .lines()
        .last()
        .and_then(|l| l.strip_prefix("array "))
        .map(|l| l.split(" merge ").collect())
        .unwrap_or_default();
    assert_eq!(ids.len(), 2, "{out}");
    let (array, merge) = (ids[0], ids[1]);
    // No accounting: squeue until both jobs have left the queue, then scontrol.
    let deadline = Instant::now() + Duration::from_secs(300);
    loop {
        let q = run("squeue", &["-h", "-j", &format!("{array},{merge}")]);
        if q.trim().is_empty() || q.contains("Invalid job id") {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the jobs did not finish in 5 minutes:\n{q}\n{}",
            run("scontrol", &["show", "job", merge])
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    let logs = || {
        std::fs::read_dir(&cluster)
            .unwrap()
            .filter_map(Result::ok)
            .filter(|e| e.file_name().to_string_lossy().starts_with("slurm-"))
            .map(|e| format!("{}:\n{}", e.path().display(), read(&e.path())))
            .collect::<Vec<_>>()
            .join("\n")
    };
    for k in 1..=3 {
        let job = format!("{array}_{k}");
        let s = run("scontrol", &["show", "job", &job]);
        assert!(s.contains("JobState=COMPLETED"), "{job}: {s}\n{}", logs());
        assert!(cluster
            .join(format!("results-shard-{k}-of-3.toml"))
            .is_file());
    }
    let s = run("scontrol", &["show", "job", merge]);
    assert!(s.contains("JobState=COMPLETED"), "merge: {s}\n{}", logs());
    assert_eq!(read(&cluster.join("study.csv")), csv, "{}", logs());
    eprintln!(
        "slurm: 3 array tasks and the merge in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
