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

use ctsim::recording::{drawn_error, series_of, SeriesRates};
use ctsim::simulation::{self, Simulation};
use rustfft::{num_complex::Complex, FftPlanner};

/// The frequency below which `fraction` of the variance of `x` (sampled every `dt`) lies.
fn frequency_of(x: &[f64], dt: f64, fraction: f64) -> f64 {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let size = n.next_power_of_two() * 2;
    let mut buffer = vec![Complex::new(0.0, 0.0); size];
    for (i, &v) in x.iter().enumerate() {
        let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
        buffer[i].re = (v - mean) * w;
    }
    FftPlanner::new()
        .plan_fft_forward(size)
        .process(&mut buffer);
    let power: Vec<f64> = buffer[..=size / 2].iter().map(|c| c.norm_sqr()).collect();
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

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "default".to_owned());
    let mut scenario = ctsim::scenario::load(&name)?;
    if let Some(d) = args.next() {
        scenario = scenario.with_duration(d.parse()?, "DURATION_S")?;
    }
    let mut sim = Simulation::new(&scenario.params)?;
    let scene = sim.scene();
    let mut names: Vec<String> = Vec::new();
    let mut columns: Vec<Vec<f64>> = Vec::new();
    let outcome = simulation::run(&mut sim, &AtomicBool::new(false), |frame| {
        let series = series_of(&frame, scene.catenary.as_ref());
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
            print!(" {:>6.2}%", 100.0 * drawn_error(x, n));
        }
        let every = SeriesRates::DEFAULT.of(name).unwrap_or(1);
        let fs = 1.0 / (every as f64 * dt);
        println!(" {every:>6} {fs:>8.0} {:>7.1}", fs / f.max(1e-9));
    }
    Ok(())
}
