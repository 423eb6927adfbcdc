//! Measures what the time series of a run hold, to choose the rate at which each is recorded
//! (`ctsim::recording::SeriesRates`): runs a scenario (a built-in name or a TOML file) without
//! a recording, keeps every step's value of every series, and prints per series
//!
//! - `f99.9 [Hz]`: the frequency below which 99.9 % of the series' variance lies (one-sided
//!   power spectrum of the mean-removed series, Hann window, zero-padded FFT);
//! - `err/range @n`: the largest deviation of the series drawn through every n-th step with
//!   straight lines (as the viewer draws a series) from the series at every step, relative to
//!   the series' range over the run, for n = 2, 5, 10, 20, 50;
//! - the default rate of `SeriesRates::DEFAULT`, the resulting sample rate and its ratio to
//!   f99.9.
//!
//! ```text
//! cargo run --release --example record_rates -- [SCENARIO] [DURATION_S]
//! ```

use std::sync::atomic::AtomicBool;

use ctsim::recording::{series_of, SeriesRates};
use ctsim::simulation::{self, Simulation};

/// In-place radix-2 FFT of (re, im); the length must be a power of two.
fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let angle = -2.0 * std::f64::consts::PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (s, c) = (angle * k as f64).sin_cos();
                let (a, b) = (start + k, start + k + len / 2);
                let (tr, ti) = (re[b] * c - im[b] * s, re[b] * s + im[b] * c);
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len <<= 1;
    }
}

/// The frequency below which `fraction` of the variance of `x` (sampled every `dt`) lies.
fn frequency_of(x: &[f64], dt: f64, fraction: f64) -> f64 {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let size = n.next_power_of_two() * 2;
    let mut re = vec![0.0; size];
    let mut im = vec![0.0; size];
    for (i, &v) in x.iter().enumerate() {
        let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
        re[i] = (v - mean) * w;
    }
    fft(&mut re, &mut im);
    let power: Vec<f64> = (0..=size / 2)
        .map(|k| re[k] * re[k] + im[k] * im[k])
        .collect();
    let total: f64 = power.iter().sum();
    if total == 0.0 {
        return 0.0;
    }
    let mut acc = 0.0;
    for (k, p) in power.iter().enumerate() {
        acc += p;
        if acc >= fraction * total {
            return k as f64 / (size as f64 * dt);
        }
    }
    0.5 / dt
}

/// Largest deviation of `x` drawn through every `n`-th sample from `x`, relative to its range.
fn interpolation_error(x: &[f64], n: usize) -> f64 {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let range = hi - lo;
    if range == 0.0 {
        return 0.0;
    }
    let last = (x.len() - 1) / n * n;
    let mut worst = 0.0_f64;
    for i in 0..=last {
        let a = i / n * n;
        let b = (a + n).min(last);
        let v = if b == a {
            x[a]
        } else {
            let t = (i - a) as f64 / (b - a) as f64;
            x[a] + t * (x[b] - x[a])
        };
        worst = worst.max((v - x[i]).abs());
    }
    worst / range
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "default".to_owned());
    let mut scenario = ctsim::scenario::load(&name)?;
    if let Some(d) = args.next() {
        scenario = scenario.with_duration(d.parse()?, "DURATION_S")?;
    }
    let mut sim = Simulation::new(&scenario.params)?;
    let scene = sim.scene();
    let uplift_x = scene
        .catenary
        .as_ref()
        .map_or_else(Vec::new, |c| c.uplift_x.clone());
    let mut names: Vec<String> = Vec::new();
    let mut columns: Vec<Vec<f64>> = Vec::new();
    let outcome = simulation::run(&mut sim, &AtomicBool::new(false), |frame| {
        let series = series_of(&frame, &uplift_x);
        if names.is_empty() {
            names = series.iter().map(|(n, _)| n.clone()).collect();
            columns = vec![Vec::new(); names.len()];
        }
        for (column, (_, v)) in columns.iter_mut().zip(series) {
            column.push(v);
        }
        true
    });
    let dt = scene.dt;
    println!(
        "{name}: {:?}, {} steps at dt = {dt} s",
        outcome,
        columns.first().map_or(0, Vec::len)
    );
    let ns = [2, 5, 10, 20, 50];
    print!("{:<52} {:>9}", "series", "f99.9 Hz");
    for n in ns {
        print!(" {:>7}", format!("@{n}"));
    }
    println!(" {:>6} {:>8} {:>7}", "rate", "fs [Hz]", "fs/f");
    for (name, x) in names.iter().zip(&columns) {
        let f = frequency_of(x, dt, 0.999);
        print!("{name:<52} {f:>9.1}");
        for n in ns {
            print!(" {:>6.2}%", 100.0 * interpolation_error(x, n));
        }
        let every = SeriesRates::DEFAULT.of(name).unwrap_or(1);
        let fs = 1.0 / (every as f64 * dt);
        println!(" {every:>6} {fs:>8.0} {:>7.1}", fs / f.max(1e-9));
    }
    Ok(())
}
