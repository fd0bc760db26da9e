//! Which instants of a sample grid n * period (n = 0, 1, ...) a time lies
//! on or after, decided so that masters that add up their time survive.
//!
//! A co-simulation master that accumulates `t += h` (OMSimulator, the FMU
//! Compliance Checker) hands the FMU communication points that have drifted
//! from k h by rounding: about 1e-12 s at t = 8 s with h = 1 ms, and a
//! master that rounds the same way at every step drifts by up to one ulp of
//! t per step, about 1e-7 s after 10^6 steps of 1 ms (t = 1000 s). A
//! membership test as tight as rounding (1e-9 Ts) then puts a sample on the
//! wrong side of a communication point: two samples in one step and none in
//! the next.
//!
//! The rule (SPEC 5, communication semantics): a time tau is *on* grid
//! instant n when |tau - n period| <= tol, with
//!
//!   tol = min(period / 4, max(1e-9 |t|, 1e-9 period)),
//!
//! where |t| is the magnitude of the absolute times involved (the
//! communication point and the start time, before the origin is
//! subtracted). Why these terms:
//! * 1e-9 |t| is the relative closeness below which the FMI layer already
//!   treats two communication points as the same instant
//!   (`fmi::instance::times_match`); it covers a master that is off by one
//!   ulp of t at each of 4.5 10^6 steps, and any rounding of n period;
//! * 1e-9 period keeps the rule meaningful near t = 0;
//! * period / 4 keeps communication points half a period off the grid
//!   (h = period / 2) distinguishable from grid instants at any |t|.
//!
//! A communication point within tol of a grid instant is that instant: a
//! sample due there executes in the step that starts there, never in the
//! step that ends there. The price: a master that steps deliberately by
//! less than tol around a grid instant sees that sample up to tol late.

/// A time as a grid position: `index` whole periods plus `offset`,
/// 0 <= offset < period; `offset == 0.0` exactly when the time is on
/// grid instant `index` (within the tolerance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridPoint {
    pub index: u64,
    pub offset: f64,
}

/// The tolerance of the rule above, for grid `period` and absolute time
/// magnitude `scale`.
///
/// Plain comparisons rather than `f64::max`/`min` (a chain of dependent
/// operations once per doStep): the same value for every period a model
/// can have (positive, finite) and any scale, NaN included.
#[inline]
pub fn tolerance(period: f64, scale: f64) -> f64 {
    let relative = 1e-9 * scale.abs();
    let tol = if relative > 1e-9 * period {
        relative
    } else {
        1e-9 * period
    };
    if tol < 0.25 * period {
        tol
    } else {
        0.25 * period
    }
}

/// The grid position of `tau` (time since the grid's origin; `scale` as in
/// [`tolerance`]). Times at or before the origin (and NaN) are index 0;
/// an index beyond u64 saturates (callers bound their work before
/// executing that many periods).
pub fn locate(tau: f64, period: f64, scale: f64) -> GridPoint {
    let tol = tolerance(period, scale);
    if !(tau > tol) {
        return GridPoint {
            index: 0,
            offset: 0.0,
        };
    }
    let x = tau / period;
    let nearest = round_nonneg(x);
    if (tau - nearest * period).abs() <= tol {
        return GridPoint {
            index: nearest as u64,
            offset: 0.0,
        };
    }
    // Off the grid by more than tol: the offset after floor is in
    // (tol, period - tol) up to rounding, which the guards repair.
    let mut n = floor_nonneg(x);
    let mut offset = tau - n * period;
    if offset < 0.0 {
        n -= 1.0;
        offset += period;
    } else if offset >= period {
        n += 1.0;
        offset -= period;
    }
    GridPoint {
        index: n as u64,
        offset,
    }
}

/// floor(x) for x >= 0 (NaN stays NaN), exactly, without the library call
/// that x86-64's baseline instruction set (no SSE4.1 `roundsd`) makes for
/// `f64::floor`: below 2^52 truncation through i64 is exact, at and above
/// it every f64 is already an integer. Once per doStep.
#[inline]
fn floor_nonneg(x: f64) -> f64 {
    const EXACT: f64 = 4_503_599_627_370_496.0; // 2^52
    if x < EXACT {
        (x as i64) as f64
    } else {
        x
    }
}

/// round(x) (halves away from zero) for x >= 0, exactly, like `floor_nonneg`:
/// x - floor(x) is exact, so the half is decided on the true fraction.
#[inline]
fn round_nonneg(x: f64) -> f64 {
    let f = floor_nonneg(x);
    if x - f >= 0.5 {
        f + 1.0
    } else {
        f
    }
}

/// How many grid instants n period (n >= 0) lie before `tau`: the samples
/// a step ending at `tau` must have executed. An instant within the
/// tolerance of `tau` is not before it.
pub fn count_before(tau: f64, period: f64, scale: f64) -> u64 {
    if !(tau > 0.0) {
        return 0;
    }
    let p = locate(tau, period, scale);
    p.index.saturating_add((p.offset > 0.0) as u64)
}

/// `count_before`, answered without a division when `tau` lies on grid
/// instant `near` or `near + 1` (where a step usually ends: `near` is the
/// number of samples already executed). Always equal to `count_before`:
/// on instant c (|tau - c period| <= tol, the test `locate` makes, computed
/// the same way) with tol <= period / 4, tau / period is within 1/4 of c
/// up to the rounding of c period and of the division, so `locate` rounds
/// it to c and answers c. Below c = 2^40 those roundings are under 2^-12
/// (relative to the period); beyond, the general path.
#[inline]
pub fn count_before_near(tau: f64, period: f64, scale: f64, near: u64) -> u64 {
    const EXACT: u64 = 1 << 40;
    let tol = tolerance(period, scale);
    for c in [near.saturating_add(1), near] {
        if c < EXACT && (tau - c as f64 * period).abs() <= tol {
            return c;
        }
    }
    count_before(tau, period, scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TS: f64 = 1e-3;

    #[test]
    fn floor_and_round_equal_the_library_ones() {
        let mut cases = vec![
            0.0,
            0.25,
            0.5,
            0.49999999999999994,
            1.5,
            2.5,
            7999.5,
            7999.999999999999,
            4503599627370495.5,
            4503599627370496.0,
            9007199254740993.0,
            1e300,
            f64::INFINITY,
        ];
        let mut s = 0x9E37_79B9_7F4A_7C15_u64;
        for _ in 0..100_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            // Positive finite doubles of every magnitude from 2^-64 to 2^64.
            let e = 959 + (s >> 52) % 128;
            cases.push(f64::from_bits((e << 52) | (s & ((1 << 52) - 1))));
        }
        for x in cases {
            assert_eq!(
                floor_nonneg(x).to_bits(),
                x.floor().to_bits(),
                "floor {x:e}"
            );
            assert_eq!(
                round_nonneg(x).to_bits(),
                x.round().to_bits(),
                "round {x:e}"
            );
        }
        assert!(floor_nonneg(f64::NAN).is_nan() && round_nonneg(f64::NAN).is_nan());
    }

    #[test]
    fn tolerance_equals_the_nan_aware_form() {
        let nan_aware =
            |period: f64, scale: f64| (1e-9 * scale.abs()).max(1e-9 * period).min(0.25 * period);
        let mut s = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        for _ in 0..100_000 {
            let period = f64::from_bits(next() >> 2).abs();
            let scale = f64::from_bits(next());
            if period.is_finite() && period > 0.0 {
                assert_eq!(
                    tolerance(period, scale).to_bits(),
                    nan_aware(period, scale).to_bits()
                );
            }
        }
        for scale in [0.0, -0.0, 8.0, -1e300, f64::INFINITY, f64::NAN] {
            for period in [1e-300, 1e-3, 1.0, 1e300] {
                assert_eq!(
                    tolerance(period, scale).to_bits(),
                    nan_aware(period, scale).to_bits()
                );
            }
        }
    }

    #[test]
    fn tolerance_scales_with_time_and_period_and_is_capped() {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b;
        assert!(close(tolerance(TS, 0.0), 1e-12));
        assert!(close(tolerance(TS, -8.0), 8e-9));
        assert!(close(tolerance(TS, 1e9), 0.25e-3));
        assert!(close(tolerance(2.0, 1.0), 2e-9));
    }

    #[test]
    fn hand_computed_positions() {
        // On the grid, within the tolerance either side.
        for tau in [8.0, 8.0 - 1e-12, 8.0 + 1e-12, 8.0 - 7e-9, 8.0 + 7e-9] {
            assert_eq!(
                locate(tau, TS, tau),
                GridPoint {
                    index: 8000,
                    offset: 0.0
                },
                "{tau:e}"
            );
            assert_eq!(count_before(tau, TS, tau), 8000, "{tau:e}");
        }
        // Off it by more than the tolerance (8e-9 at t = 8).
        let p = locate(8.0 + 9e-9, TS, 8.0);
        assert_eq!(p.index, 8000);
        assert!((p.offset - 9e-9).abs() < 1e-15, "{p:?}");
        assert_eq!(count_before(8.0 + 9e-9, TS, 8.0), 8001);
        let p = locate(8.0 - 9e-9, TS, 8.0);
        assert_eq!(p.index, 7999);
        assert!((p.offset - (TS - 9e-9)).abs() < 1e-15, "{p:?}");
        assert_eq!(count_before(8.0 - 9e-9, TS, 8.0), 8000);
        // Half a period off: never snapped.
        let p = locate(0.0105, TS, 0.0105);
        assert_eq!(p.index, 10);
        assert!((p.offset - 0.5e-3).abs() < 1e-15);
        assert_eq!(count_before(0.0105, TS, 0.0105), 11);
        // The origin and before it.
        assert_eq!(count_before(0.0, TS, 0.0), 0);
        assert_eq!(count_before(-1.0, TS, 1.0), 0);
        assert_eq!(count_before(f64::NAN, TS, 0.0), 0);
        assert_eq!(count_before(1e-13, TS, 0.0), 0);
        assert_eq!(count_before(2e-12, TS, 0.0), 1);
    }

    #[test]
    fn the_near_grid_answer_is_count_before() {
        let mut s = 0x5DEE_CE66_D1CE_4E5B_u64;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let mut checked = 0u64;
        for period in [1e-3, 2e-4, 0.1, 1.0 / 3.0, 7.0] {
            for _ in 0..60_000 {
                let k = next() % 2_000_000;
                // On an instant, within a few tolerances of it, or anywhere
                // in the period; clocks as exact, drifted and offset as masters make.
                let tau = match next() % 4 {
                    0 => k as f64 * period,
                    1 => {
                        let at = k as f64 * period;
                        let unit = 1e-10 * at.max(period);
                        at + ((next() % 41) as f64 - 20.0) * unit
                    }
                    2 => (k as f64 + (next() % 1000) as f64 / 1000.0) * period,
                    _ => f64::from_bits(f64::to_bits(k as f64 * period) ^ (next() % 4)),
                };
                let scale = if next() % 2 == 0 {
                    tau.abs()
                } else {
                    tau.abs() + 5.0
                };
                let truth = count_before(tau, period, scale);
                for near in [
                    truth.saturating_sub(2),
                    truth.saturating_sub(1),
                    truth,
                    truth + 1,
                    k,
                    next() % 3_000_000,
                ] {
                    assert_eq!(
                        count_before_near(tau, period, scale, near),
                        truth,
                        "tau {tau:e} period {period:e} near {near}"
                    );
                    checked += 1;
                }
            }
        }
        for (tau, near) in [
            (0.0, 0),
            (-1.0, 0),
            (f64::NAN, 0),
            (1e-13, 0),
            (8.0, 7999),
            (8.0, u64::MAX),
            (1e300, 5),
        ] {
            assert_eq!(
                count_before_near(tau, TS, tau.abs(), near),
                count_before(tau, TS, tau.abs())
            );
        }
        assert!(checked > 1_000_000);
    }

    #[test]
    fn positions_are_monotonic_and_consistent() {
        // Walk across grid instants in steps finer than the tolerance.
        let mut last = (0u64, 0.0f64);
        let mut tau = 0.999e-3;
        while tau < 1.001e-3 {
            let p = locate(tau, TS, tau);
            assert!(p.offset >= 0.0 && p.offset < TS);
            let pos = (p.index, p.offset);
            assert!(pos >= last, "{tau:e}: {pos:?} after {last:?}");
            last = pos;
            tau += 1e-13;
        }
    }
}
