//! External references for the native loop: what a user's system model
//! feeds the controller through `xd_pos`, `xd_vel`, `xd_acc` (controller
//! parameter `reference = 0`), for judging the defaults on trajectories
//! they were not tuned on (the tuning used the internal periodic
//! reference). A scenario names one in its `external_reference` table:
//!
//! ```toml
//! external_reference = { kind = "multisine", amplitude = 0.01, f_min = 0.2, f_max = 4.0, lines = 6, seed = 1 }
//! external_reference = { kind = "moves", amplitude = 0.01, move_time = 0.25, dwell = 0.4, seed = 1 }
//! ```
//!
//! * multisine: `lines` sines log-spaced in [f_min, f_max] Hz with equal
//!   velocity amplitude and seeded random phases, scaled so that the peak
//!   position is `amplitude`, faded in over the first FADE s by a raised
//!   cosine (the loop starts at rest at 0); x_d, v_d, a_d analytic (a
//!   user's reference does not satisfy the controller's Euler rows: SPEC
//!   4's floor applies);
//! * moves: point-to-point moves to seeded random targets in
//!   [-amplitude, amplitude], each a bang-bang acceleration profile over
//!   `move_time` (the quasi-step shape of SPEC 4) followed by a dwell of
//!   `dwell` s at rest, where stiction and the Coulomb flip of each start
//!   matter most.

use crate::models::noise::Prng;
use crate::models::State;
use std::f64::consts::PI;

/// The multisine's fade-in, s.
pub const FADE: f64 = 0.5;

#[derive(Clone, Debug, PartialEq)]
pub enum ExternalReference {
    Multisine {
        /// (frequency Hz, amplitude m, phase rad) per line, scaled.
        lines: Vec<(f64, f64, f64)>,
    },
    Moves {
        /// (start time s, from m, to m) per move.
        moves: Vec<(f64, f64, f64)>,
        move_time: f64,
    },
}

fn number(t: &toml::Table, key: &str) -> Result<f64, String> {
    let v = t
        .get(key)
        .ok_or_else(|| format!("external_reference: '{key}' is missing"))?;
    let x = v
        .as_float()
        .or_else(|| v.as_integer().map(|i| i as f64))
        .ok_or_else(|| format!("external_reference: '{key}' must be a number"))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("external_reference: '{key}' = {x} is not finite"))
    }
}

fn positive(t: &toml::Table, key: &str) -> Result<f64, String> {
    let x = number(t, key)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(format!("external_reference: '{key}' = {x} must be > 0"))
    }
}

impl ExternalReference {
    /// From the scenario's table; `stop_time` bounds the moves generated.
    pub fn parse(t: &toml::Table, stop_time: f64) -> Result<ExternalReference, String> {
        let kind = t
            .get("kind")
            .and_then(|v| v.as_str())
            .ok_or("external_reference: 'kind' must be \"multisine\" or \"moves\"")?;
        let allowed: &[&str] = match kind {
            "multisine" => &["kind", "amplitude", "f_min", "f_max", "lines", "seed"],
            "moves" => &["kind", "amplitude", "move_time", "dwell", "seed"],
            k => {
                return Err(format!(
                    "external_reference: kind '{k}' is not \"multisine\" or \"moves\""
                ))
            }
        };
        if let Some(k) = t.keys().find(|k| !allowed.contains(&k.as_str())) {
            return Err(format!(
                "external_reference: unknown key '{k}' for kind '{kind}'"
            ));
        }
        let amplitude = positive(t, "amplitude")?;
        let seed = number(t, "seed")?;
        if seed < 0.0 || seed.fract() != 0.0 {
            return Err(format!(
                "external_reference: 'seed' = {seed} must be an integer >= 0"
            ));
        }
        let mut rng = Prng::new(seed as u64);
        match kind {
            "multisine" => {
                let (f_min, f_max) = (positive(t, "f_min")?, positive(t, "f_max")?);
                let n = number(t, "lines")?;
                if !(f_max >= f_min) || !(1.0..=64.0).contains(&n) || n.fract() != 0.0 {
                    return Err(format!(
                        "external_reference: need 0 < f_min <= f_max and 1 <= lines <= 64 (integer), got {f_min}, {f_max}, {n}"
                    ));
                }
                let n = n as usize;
                let mut lines: Vec<(f64, f64, f64)> = (0..n)
                    .map(|i| {
                        let frac = if n == 1 {
                            0.0
                        } else {
                            i as f64 / (n - 1) as f64
                        };
                        let f = f_min * libm::pow(f_max / f_min, frac);
                        (f, 1.0 / (2.0 * PI * f), 2.0 * PI * rng.uniform())
                    })
                    .collect();
                // Peak position over a period of the slowest line, sampled
                // finely, scaled to the amplitude.
                let r = ExternalReference::Multisine {
                    lines: lines.clone(),
                };
                let span = 1.0 / f_min;
                let peak = (0..20_000)
                    .map(|i| r.at(i as f64 * span / 20_000.0)[0].abs())
                    .fold(0.0, f64::max);
                for l in &mut lines {
                    l.1 *= amplitude / peak;
                }
                Ok(ExternalReference::Multisine { lines })
            }
            _ => {
                let (move_time, dwell) = (positive(t, "move_time")?, number(t, "dwell")?);
                if dwell < 0.0 {
                    return Err(format!(
                        "external_reference: 'dwell' = {dwell} must be >= 0"
                    ));
                }
                let mut moves = Vec::new();
                let (mut t0, mut from) = (dwell, 0.0);
                while t0 < stop_time && moves.len() < 100_000 {
                    let to = amplitude * (2.0 * rng.uniform() - 1.0);
                    moves.push((t0, from, to));
                    from = to;
                    t0 += move_time + dwell;
                }
                Ok(ExternalReference::Moves { moves, move_time })
            }
        }
    }

    /// (x_d, v_d, a_d) at time t.
    pub fn at(&self, t: f64) -> State {
        match self {
            ExternalReference::Multisine { lines } => {
                let mut m = State::zeros();
                for &(f, a, ph) in lines {
                    let w = 2.0 * PI * f;
                    let (s, c) = libm::sincos(w * t + ph);
                    m[0] += a * s;
                    m[1] += a * w * c;
                    m[2] -= a * w * w * s;
                }
                if t >= FADE {
                    return m;
                }
                // x = g m with g = (1 - cos(pi t / FADE)) / 2: the product
                // rule for v and a.
                let q = PI / FADE;
                let (s, c) = libm::sincos(q * t);
                let g = [0.5 * (1.0 - c), 0.5 * q * s, 0.5 * q * q * c];
                State::new(
                    g[0] * m[0],
                    g[1] * m[0] + g[0] * m[1],
                    g[2] * m[0] + 2.0 * g[1] * m[1] + g[0] * m[2],
                )
            }
            ExternalReference::Moves { moves, move_time } => {
                let move_time = *move_time;
                // The move in progress or the last one begun.
                let i = moves.partition_point(|m| m.0 <= t);
                if i == 0 {
                    return State::zeros();
                }
                let (t0, from, to) = moves[i - 1];
                let tau = t - t0;
                let d = to - from;
                let half = 0.5 * move_time;
                let a = 4.0 * d / (move_time * move_time);
                if tau >= move_time {
                    State::new(to, 0.0, 0.0)
                } else if tau < half {
                    State::new(from + 0.5 * a * tau * tau, a * tau, a)
                } else {
                    let r = move_time - tau;
                    State::new(to - 0.5 * a * r * r, a * r, -a)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        text.parse().unwrap()
    }

    #[test]
    fn multisine_peaks_at_its_amplitude_and_derivatives_agree() {
        let r = ExternalReference::parse(
            &table("kind = \"multisine\"\namplitude = 0.01\nf_min = 0.2\nf_max = 4.0\nlines = 6\nseed = 1"),
            8.0,
        )
        .unwrap();
        let peak = (0..50_000)
            .map(|i| r.at(i as f64 * 1e-4)[0].abs())
            .fold(0.0, f64::max);
        assert!((peak - 0.01).abs() < 2e-5, "{peak}");
        assert_eq!(r.at(0.0)[0], 0.0);
        let (t, h) = (1.234, 1e-6);
        let d = (r.at(t + h)[0] - r.at(t - h)[0]) / (2.0 * h);
        assert!((d - r.at(t)[1]).abs() < 1e-6, "{d} vs {}", r.at(t)[1]);
    }

    #[test]
    fn moves_reach_their_targets_and_rest_between() {
        let r = ExternalReference::parse(
            &table("kind = \"moves\"\namplitude = 0.01\nmove_time = 0.25\ndwell = 0.4\nseed = 3"),
            4.0,
        )
        .unwrap();
        let ExternalReference::Moves { moves, .. } = &r else {
            panic!()
        };
        assert_eq!(r.at(0.1), State::zeros());
        for &(t0, from, to) in moves {
            assert!(to.abs() <= 0.01);
            assert!((r.at(t0)[0] - from).abs() < 1e-15);
            let end = r.at(t0 + 0.3);
            assert_eq!((end[0], end[1]), (to, 0.0));
            // continuous velocity at the half
            let (a, b) = (r.at(t0 + 0.125 - 1e-9), r.at(t0 + 0.125 + 1e-9));
            assert!((a[1] - b[1]).abs() < 1e-6);
        }
    }

    #[test]
    fn bad_tables_are_named() {
        for (text, named) in [
            ("kind = \"steps\"", "steps"),
            ("kind = \"moves\"\namplitude = 0.01\nmove_time = 0\ndwell = 0.1\nseed = 1", "move_time"),
            ("kind = \"multisine\"\namplitude = 0.01\nf_min = 1\nf_max = 2\nlines = 3\nseed = 1\nx = 1", "'x'"),
        ] {
            let e = ExternalReference::parse(&table(text), 1.0).unwrap_err();
            assert!(e.contains(named), "{e}");
        }
    }
}
