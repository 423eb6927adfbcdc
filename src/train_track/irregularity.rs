//! The vertical rail profile (irregularity) under the wheels: `r(x)`, the rail head's elevation
//! above its nominal level, positive **upwards** [m], with its slope `r'(x)` and curvature
//! `r''(x)` along the track (x from the section entry, the same x as the beam's; the profile
//! extends onto the rigid ground before and after the section).
//!
//! The kinds of profile, summed (docs/model.md §2.6):
//! - a random profile from a named PSD ([`PsdProfile`]), a sum of harmonics with random phases;
//! - a sampled profile ([`SampledProfile`]) read from a CSV file of (position, elevation),
//!   interpolated by a natural cubic spline (so `r'` and `r''` exist);
//! - discrete defects: a cosine dip of a given depth and length ([`Dip`]), a dipped rail joint
//!   ([`DippedJoint`], not in the scenario format).
//!
//! How the profile acts: in full contact the wheel follows the deflected rail plus the profile,
//! `z_w = hᵀq − r(x)` (z positive downwards), so the moving wheel's velocity and acceleration gain
//! the convective terms `−v·r'` and `−v²·r''`; with Hertz contact it enters the compression,
//! `δ = δ₀ + z_w − hᵀq + r(x)`.

use std::f64::consts::PI;

/// Elevation, slope and curvature of the profile at one point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ProfilePoint {
    /// `r(x)`, positive upwards [m].
    pub elevation: f64,
    /// `r'(x)` [m/m].
    pub slope: f64,
    /// `r''(x)` [1/m].
    pub curvature: f64,
}

impl std::ops::AddAssign for ProfilePoint {
    fn add_assign(&mut self, o: Self) {
        self.elevation += o.elevation;
        self.slope += o.slope;
        self.curvature += o.curvature;
    }
}

/// A cosine dip: `r(x) = −depth·½·(1 − cos(2π·(x − start)/length))` on `start..start + length`,
/// zero elsewhere (continuous with its slope; a wheel running over it at speed v sees a
/// one-period raised-cosine input, the discrete-defect case of the literature).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dip {
    /// Start of the dip along the track [m].
    pub start: f64,
    /// Length of the dip [m].
    pub length: f64,
    /// Depth at its middle, positive for a dip [m].
    pub depth: f64,
}

impl Dip {
    fn at(&self, x: f64) -> ProfilePoint {
        let s = (x - self.start) / self.length;
        if !(0.0..=1.0).contains(&s) {
            return ProfilePoint::default();
        }
        let k = 2.0 * PI / self.length;
        let (sin, cos) = (k * (x - self.start)).sin_cos();
        ProfilePoint {
            elevation: -0.5 * self.depth * (1.0 - cos),
            slope: -0.5 * self.depth * k * sin,
            curvature: -0.5 * self.depth * k * k * cos,
        }
    }
}

/// A dipped rail joint (Jenkins et al. 1974): the rail ramps down at the angle `angle` over
/// `ramp_length` on either side of the joint at `position`, so the wheel meets a total change of
/// slope `2·angle` at the joint (and `angle` at either ramp end). Its slope jumps, so its
/// curvature is a Dirac impulse that this profile leaves out (`r'' = 0`): it is meant for the
/// Hertz contact, whose compression needs `r` only; in full contact the wheel would need an
/// infinite acceleration at the joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DippedJoint {
    /// Position of the joint [m].
    pub position: f64,
    /// Half of the total joint angle, `α` [rad].
    pub angle: f64,
    /// Length of each ramp [m].
    pub ramp_length: f64,
}

impl DippedJoint {
    fn at(&self, x: f64) -> ProfilePoint {
        let d = x - self.position;
        let l = self.ramp_length;
        if d.abs() >= l {
            return ProfilePoint::default();
        }
        // A V of slopes ∓α, zero at |d| = l.
        ProfilePoint {
            elevation: -self.angle * (l - d.abs()),
            slope: self.angle * d.signum(),
            curvature: 0.0,
        }
    }
}

/// The random profile's spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spectrum {
    /// The German high-speed spectrum of vertical profile, low-disturbance variant:
    /// `S(Ω) = A_v·Ω_c² / ((Ω² + Ω_r²)·(Ω² + Ω_c²))` [m²/(rad/m)], Ω the spatial angular
    /// frequency [rad/m], A_v = 4.032e-7 m·rad, Ω_c = 0.8246 rad/m, Ω_r = 0.0206 rad/m
    /// (docs/model.md §2.6).
    GermanHighSpeedLow,
}

impl Spectrum {
    /// One-sided PSD `S(Ω)` [m²/(rad/m)]: the profile's variance is `∫₀^∞ S(Ω) dΩ`.
    pub fn psd(&self, omega: f64) -> f64 {
        match self {
            Self::GermanHighSpeedLow => {
                let (av, oc, or) = (4.032e-7, 0.8246, 0.0206);
                av * oc * oc / ((omega * omega + or * or) * (omega * omega + oc * oc))
            }
        }
    }

    /// The name used in scenarios.
    pub fn name(&self) -> &'static str {
        match self {
            Self::GermanHighSpeedLow => "german_high_speed_low",
        }
    }
}

/// A random profile with the one-sided PSD of `spectrum` between the wavelengths
/// `shortest`..`longest`: `r(x) = Σ_k √(2·S(Ω_k)·ΔΩ)·cos(Ω_k·x + φ_k)` over `count` spatial
/// frequencies `Ω_k = k·ΔΩ`, ΔΩ = (Ω_max − Ω_min)/count, each the middle of a sub-band of width
/// ΔΩ, the sub-bands covering the band (to within ΔΩ/2, the grid's rounding), with phases `φ_k`
/// uniform on [0, 2π) from [`SplitMix64`] seeded by `seed` (the spectral-representation method,
/// Shinozuka & Jan 1972). On that frequency grid the profile is periodic, of period
/// `L = 2π/ΔΩ` (2 km for 2000 harmonics over 1–120 m), so it is tabulated once over one period by
/// inverse FFTs (the profile and its first three derivatives at `N` points, at least 32 per
/// shortest wavelength) and evaluated by cubic Hermite interpolation between the table's points
/// (relative error ≤ (2π/32)⁴/384 ≈ 4e-6 at the shortest wavelength). The same seed gives the
/// same profile bit for bit with the same build on the same machine.
#[derive(Debug, Clone, PartialEq)]
pub struct PsdProfile {
    /// The spectrum.
    pub spectrum: Spectrum,
    /// Seed of the phases.
    pub seed: u64,
    /// Shortest wavelength [m].
    pub shortest: f64,
    /// Longest wavelength [m].
    pub longest: f64,
    /// `(Ω_k, amplitude, phase)` of every harmonic.
    harmonics: Vec<(f64, f64, f64)>,
    /// Table spacing [m].
    spacing: f64,
    /// The profile and its first three derivatives at the table's points, one period.
    table: [Vec<f64>; 4],
}

impl PsdProfile {
    /// Generates the harmonics and tabulates the profile. The band should span at least an
    /// octave (`longest ≥ 2·shortest`, as the scenario's validation requires): the table holds
    /// about `32·count·Ω_max/(Ω_max − Ω_min)` points.
    pub fn new(spectrum: Spectrum, seed: u64, shortest: f64, longest: f64, count: usize) -> Self {
        use rustfft::num_complex::Complex;
        let (lo, hi) = (2.0 * PI / longest, 2.0 * PI / shortest);
        let d = (hi - lo) / count as f64;
        // Each Ω_k stands for the sub-band Ω_k ± ΔΩ/2: the first one starts at the band's lower
        // end (to within ΔΩ/2, the grid's rounding).
        let k0 = ((lo / d + 0.5).round() as usize).max(1);
        let mut rng = SplitMix64::new(seed);
        let harmonics: Vec<(f64, f64, f64)> = (0..count)
            .map(|k| {
                let om = (k0 + k) as f64 * d;
                let amp = (2.0 * spectrum.psd(om) * d).sqrt();
                (om, amp, 2.0 * PI * rng.next_f64())
            })
            .collect();
        let period = 2.0 * PI / d;
        let top = k0 + count;
        let n = (32.0 * period / shortest)
            .max(2.0 * top as f64 + 2.0)
            .ceil() as usize;
        let n = n.next_power_of_two();
        let spacing = period / n as f64;
        let fft = rustfft::FftPlanner::<f64>::new().plan_fft_inverse(n);
        let table = std::array::from_fn(|order| {
            let mut buf = vec![Complex::new(0.0, 0.0); n];
            for (k, &(om, amp, ph)) in harmonics.iter().enumerate() {
                // (iΩ)^order·A·e^{iφ}.
                buf[k0 + k] =
                    Complex::from_polar(amp, ph) * Complex::new(0.0, om).powu(order as u32);
            }
            fft.process(&mut buf);
            buf.iter().map(|c| c.re).collect()
        });
        Self {
            spectrum,
            seed,
            shortest,
            longest,
            harmonics,
            spacing,
            table,
        }
    }

    /// Number of harmonics.
    pub fn harmonics(&self) -> usize {
        self.harmonics.len()
    }

    /// The profile's period [m].
    pub fn period(&self) -> f64 {
        self.spacing * self.table[0].len() as f64
    }

    /// The profile at `x` by summing the harmonics directly (the reference of the table).
    pub fn exact(&self, x: f64) -> ProfilePoint {
        let mut p = ProfilePoint::default();
        for &(om, a, ph) in &self.harmonics {
            let (s, c) = (om * x + ph).sin_cos();
            p.elevation += a * c;
            p.slope -= a * om * s;
            p.curvature -= a * om * om * c;
        }
        p
    }

    fn at(&self, x: f64) -> ProfilePoint {
        let n = self.table[0].len();
        let u = (x / self.spacing).rem_euclid(n as f64);
        let j = (u.floor() as usize).min(n - 1);
        let t = u - j as f64;
        let j1 = (j + 1) % n;
        let h = self.spacing;
        // Cubic Hermite of the values `f` with the slopes `g` between j and j1.
        let (t2, t3) = (t * t, t * t * t);
        let (h00, h10, h01, h11) = (
            2.0 * t3 - 3.0 * t2 + 1.0,
            t3 - 2.0 * t2 + t,
            -2.0 * t3 + 3.0 * t2,
            t3 - t2,
        );
        let herm =
            |f: &[f64], g: &[f64]| h00 * f[j] + h10 * h * g[j] + h01 * f[j1] + h11 * h * g[j1];
        let [r, r1, r2, r3] = &self.table;
        ProfilePoint {
            elevation: herm(r, r1),
            slope: herm(r1, r2),
            curvature: herm(r2, r3),
        }
    }
}

/// A profile sampled at increasing positions, interpolated by a natural cubic spline (zero
/// curvature at its ends), zero outside its range.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledProfile {
    x: Vec<f64>,
    r: Vec<f64>,
    /// Second derivatives of the spline at the samples.
    m: Vec<f64>,
}

impl SampledProfile {
    /// The spline through `(x, r)`; `x` strictly increasing, at least two points (checked by the
    /// scenario's validation, which names the file and line).
    pub fn new(x: Vec<f64>, r: Vec<f64>) -> Self {
        let n = x.len();
        let mut m = vec![0.0; n];
        if n > 2 {
            // Tridiagonal system of the natural spline (Thomas algorithm).
            let mut c = vec![0.0; n];
            let mut d = vec![0.0; n];
            for i in 1..n - 1 {
                let (h0, h1) = (x[i] - x[i - 1], x[i + 1] - x[i]);
                let a = h0 / 6.0;
                let b = (h0 + h1) / 3.0;
                let cc = h1 / 6.0;
                let rhs = (r[i + 1] - r[i]) / h1 - (r[i] - r[i - 1]) / h0;
                let denom = b - a * c[i - 1];
                c[i] = cc / denom;
                d[i] = (rhs - a * d[i - 1]) / denom;
            }
            for i in (1..n - 1).rev() {
                m[i] = d[i] - c[i] * m[i + 1];
            }
        }
        Self { x, r, m }
    }

    fn at(&self, x: f64) -> ProfilePoint {
        let n = self.x.len();
        if n < 2 || x < self.x[0] || x > self.x[n - 1] {
            return ProfilePoint::default();
        }
        let i = self.x.partition_point(|&xi| xi <= x).clamp(1, n - 1) - 1;
        let h = self.x[i + 1] - self.x[i];
        let (a, b) = ((self.x[i + 1] - x) / h, (x - self.x[i]) / h);
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        let (r0, r1) = (self.r[i], self.r[i + 1]);
        ProfilePoint {
            elevation: a * r0
                + b * r1
                + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0,
            slope: (r1 - r0) / h - (3.0 * a * a - 1.0) * h / 6.0 * m0
                + (3.0 * b * b - 1.0) * h / 6.0 * m1,
            curvature: a * m0 + b * m1,
        }
    }
}

/// What is wrong with a profile file, and where (1-based line; column of the field, 1-based
/// characters, when one field is at fault).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProfileFileError {
    /// 1-based line.
    pub line: usize,
    /// 1-based column of the field at fault.
    pub column: Option<usize>,
    /// What is wrong.
    pub message: String,
}

/// Largest elevation a profile file may hold [m] (a rail defect of 5 cm is far beyond any
/// maintenance limit; larger values are taken for a unit mistake, e.g. millimetres).
pub const MAX_PROFILE_ELEVATION: f64 = 0.05;

impl SampledProfile {
    /// Reads a profile from CSV text: two comma-separated columns, the position along the track
    /// [m] and the rail's elevation [m, up]; empty lines and lines starting with `#` are
    /// skipped, and so is a header on the first other line when its first field is not a
    /// number. At least two rows, positions strictly increasing, elevations within
    /// ±[`MAX_PROFILE_ELEVATION`].
    pub fn from_csv(text: &str) -> Result<Self, ProfileFileError> {
        let (mut x, mut r) = (Vec::new(), Vec::new());
        let mut first = true;
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let trimmed = raw.trim();
            if trimmed.is_empty() || trimmed.starts_with('#') {
                continue;
            }
            let fields: Vec<(usize, &str)> = {
                let mut out = Vec::new();
                let mut start = 0;
                for part in raw.split(',') {
                    let lead = part.len() - part.trim_start().len();
                    out.push((raw[..start + lead].chars().count() + 1, part.trim()));
                    start += part.len() + 1;
                }
                out
            };
            let header = first && fields[0].1.parse::<f64>().is_err();
            first = false;
            if header {
                continue;
            }
            if fields.len() != 2 {
                return Err(ProfileFileError {
                    line,
                    column: None,
                    message: format!(
                        "{} field(s); expected 2: position_m, elevation_m",
                        fields.len()
                    ),
                });
            }
            let value = |k: usize, what: &str| {
                let (column, text) = fields[k];
                match text.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => Err(ProfileFileError {
                        line,
                        column: Some(column),
                        message: format!("{what} `{text}` is not a finite number"),
                    }),
                }
            };
            let xi = value(0, "position")?;
            let ri = value(1, "elevation")?;
            if let Some(&last) = x.last() {
                if xi <= last {
                    return Err(ProfileFileError {
                        line,
                        column: Some(fields[0].0),
                        message: format!(
                            "position {xi} m does not increase (the previous is {last} m)"
                        ),
                    });
                }
            }
            if ri.abs() > MAX_PROFILE_ELEVATION {
                return Err(ProfileFileError {
                    line,
                    column: Some(fields[1].0),
                    message: format!(
                        "elevation {ri} m is outside ±{MAX_PROFILE_ELEVATION} m (metres, not \
                         millimetres)"
                    ),
                });
            }
            x.push(xi);
            r.push(ri);
        }
        if x.len() < 2 {
            return Err(ProfileFileError {
                line: text.lines().count().max(1),
                column: None,
                message: format!("{} row(s); a profile needs at least 2", x.len()),
            });
        }
        Ok(Self::new(x, r))
    }
}

/// The whole vertical profile: the sum of its parts; empty by default (a perfect rail).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RailProfile {
    /// A random profile.
    pub random: Option<PsdProfile>,
    /// A sampled profile.
    pub sampled: Option<SampledProfile>,
    /// Cosine dips.
    pub dips: Vec<Dip>,
    /// Dipped joints.
    pub joints: Vec<DippedJoint>,
}

impl RailProfile {
    /// Whether the rail is perfect (no part).
    pub fn is_empty(&self) -> bool {
        self.random.is_none()
            && self.sampled.is_none()
            && self.dips.is_empty()
            && self.joints.is_empty()
    }

    /// The profile at `x`.
    pub fn at(&self, x: f64) -> ProfilePoint {
        let mut p = ProfilePoint::default();
        if let Some(r) = &self.random {
            p += r.at(x);
        }
        if let Some(s) = &self.sampled {
            p += s.at(x);
        }
        for d in &self.dips {
            p += d.at(x);
        }
        for j in &self.joints {
            p += j.at(x);
        }
        p
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014, "Fast splittable pseudorandom number generators",
/// OOPSLA; the reference code of Vigna): a 64-bit state advanced by the golden-ratio increment
/// and mixed by two xor-shift-multiply rounds. Written out here so a profile depends on no
/// library's choice of algorithm.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniform number on [0, 1) from the top 53 bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_sequence() {
        // The first outputs of the reference implementation for the seed 1234567 (the test
        // vector of Java's SplittableRandom and of Vigna's splitmix64.c).
        let mut g = SplitMix64::new(1_234_567);
        let want = [
            6_457_827_717_110_365_317u64,
            3_203_168_211_198_807_973,
            9_817_491_932_198_370_423,
            4_593_380_528_125_082_431,
            16_408_922_859_458_223_821,
        ];
        for w in want {
            assert_eq!(g.next_u64(), w);
        }
    }

    #[test]
    fn dip_is_continuous_and_its_derivatives_are_consistent() {
        let d = Dip {
            start: 10.0,
            length: 2.0,
            depth: 1e-3,
        };
        assert_eq!(d.at(9.99), ProfilePoint::default());
        assert!((d.at(11.0).elevation + 1e-3).abs() < 1e-15);
        let h = 1e-5;
        for x in [10.3, 10.9, 11.6] {
            let fd = (d.at(x + h).elevation - d.at(x - h).elevation) / (2.0 * h);
            assert!((fd - d.at(x).slope).abs() < 1e-9, "{x}");
            let fd2 = (d.at(x + h).slope - d.at(x - h).slope) / (2.0 * h);
            assert!((fd2 - d.at(x).curvature).abs() < 1e-7, "{x}");
        }
    }

    #[test]
    fn spline_interpolates_and_reproduces_a_cubic_free_profile() {
        // A straight line is reproduced exactly (zero curvature everywhere).
        let x: Vec<f64> = (0..6).map(|i| i as f64 * 0.5).collect();
        let r: Vec<f64> = x.iter().map(|x| 1e-3 * x - 2e-4).collect();
        let s = SampledProfile::new(x.clone(), r.clone());
        for (xi, ri) in x.iter().zip(&r) {
            assert!((s.at(*xi).elevation - ri).abs() < 1e-15);
        }
        let p = s.at(1.3);
        assert!((p.elevation - (1.3e-3 - 2e-4)).abs() < 1e-15);
        assert!((p.slope - 1e-3).abs() < 1e-15 && p.curvature.abs() < 1e-15);
        // A sine through many samples: the spline's slope and curvature follow it.
        let x: Vec<f64> = (0..=200).map(|i| i as f64 * 0.05).collect();
        let r: Vec<f64> = x.iter().map(|x| x.sin()).collect();
        let s = SampledProfile::new(x, r);
        let p = s.at(4.321);
        assert!((p.elevation - 4.321f64.sin()).abs() < 1e-6);
        assert!((p.slope - 4.321f64.cos()).abs() < 1e-4);
        assert!((p.curvature + 4.321f64.sin()).abs() < 1e-2);
    }

    #[test]
    fn csv_profile_is_read_and_bad_files_are_refused_with_line_and_column() {
        let s = SampledProfile::from_csv(
            "# measured\nposition_m,elevation_m\n0.0, 0.001\n\n1.0,0.002\n2.0 ,-0.001\n",
        )
        .unwrap();
        assert_eq!(s.x, vec![0.0, 1.0, 2.0]);
        assert_eq!(s.r, vec![0.001, 0.002, -0.001]);
        let err = |t: &str| SampledProfile::from_csv(t).unwrap_err();
        let e = err("0,0\n1,abc\n");
        assert_eq!((e.line, e.column), (2, Some(3)), "{e:?}");
        let e = err("0,0\n1,0\n 1 ,0\n");
        assert_eq!((e.line, e.column), (3, Some(2)), "{e:?}");
        let e = err("0,0\n1,0,5\n");
        assert_eq!((e.line, e.column), (2, None), "{e:?}");
        let e = err("0,0\n1,3.0\n");
        assert!(e.message.contains("millimetres"), "{e:?}");
        let e = err("x,r\n0,0\n");
        assert!(e.message.contains("at least 2"), "{e:?}");
        let e = err("0,0\n1,inf\n");
        assert_eq!(e.column, Some(3), "{e:?}");
    }

    #[test]
    fn psd_profile_is_reproducible_and_has_the_band_variance() {
        let a = PsdProfile::new(Spectrum::GermanHighSpeedLow, 7, 1.0, 120.0, 2000);
        let b = PsdProfile::new(Spectrum::GermanHighSpeedLow, 7, 1.0, 120.0, 2000);
        assert_eq!(
            a.at(123.4).elevation.to_bits(),
            b.at(123.4).elevation.to_bits()
        );
        let c = PsdProfile::new(Spectrum::GermanHighSpeedLow, 8, 1.0, 120.0, 2000);
        assert_ne!(a.at(123.4).elevation, c.at(123.4).elevation);
        // The sum of the harmonics' variances is the midpoint rule for ∫ S dΩ over the band
        // the sub-bands cover; against a 20 000-point midpoint rule of the same integral.
        let var: f64 = a.harmonics.iter().map(|h| h.1 * h.1 / 2.0).sum();
        let (lo, hi) = (2.0 * PI / 120.0, 2.0 * PI);
        let d = (hi - lo) / 2000.0;
        assert!((a.harmonics[0].0 - d / 2.0 - lo).abs() <= d / 2.0);
        let (lo, hi) = (a.harmonics[0].0 - d / 2.0, a.harmonics[1999].0 + d / 2.0);
        // The table against the direct sum, and the period.
        let scale = var.sqrt();
        for x in [0.0, 0.37, 123.4, -55.5, 1999.9] {
            let (t, e) = (a.at(x), a.exact(x));
            assert!((t.elevation - e.elevation).abs() < 1e-5 * scale, "{x}");
            assert!((t.slope - e.slope).abs() < 1e-4 * scale * hi, "{x}");
            assert!(
                (t.curvature - e.curvature).abs() < 1e-3 * scale * hi * hi,
                "{x}"
            );
            let p = a.at(x + a.period());
            assert!((p.elevation - t.elevation).abs() < 1e-9 * scale, "{x}");
        }
        let n = 20_000;
        let d = (hi - lo) / n as f64;
        let exact: f64 = (0..n)
            .map(|k| Spectrum::GermanHighSpeedLow.psd(lo + (k as f64 + 0.5) * d) * d)
            .sum();
        assert!((var / exact - 1.0).abs() < 1e-3, "{var} vs {exact}");
    }
}
