//! A logged experiment: a CSV file with named columns, one row per sample
//! at a fixed period. Columns read: `time` (s), `u` (pump-speed command,
//! rad/s, the value actually applied to the pump over the sample), `z_pos`
//! (m) and, when present, `z_vel` (m/s). Other columns are allowed (a rig
//! logs more) and listed in the report as not used.
//!
//! Everything that would bias a fit silently is refused here with the row
//! (1-based, counting the header as row 1) and the column: a cell that is
//! not a number or not finite, a time step that differs from the period
//! (non-uniform sampling) or a gap (a step of more than 1.5 periods), and
//! an input at the pump limit (saturation: the logged command is then not
//! the applied input).

use std::fmt;

/// Relative tolerance on each time step against the period: loggers write
/// times in decimal, so a step may differ from Ts in the last digits.
pub const TIME_TOLERANCE: f64 = 1e-6;

#[derive(Clone, Debug, PartialEq)]
pub struct Log {
    pub ts: f64,
    pub time: Vec<f64>,
    pub u: Vec<f64>,
    pub z_pos: Vec<f64>,
    pub z_vel: Option<Vec<f64>>,
    /// Header names present in the file but not read.
    pub unused_columns: Vec<String>,
}

/// A log that cannot be fitted without bias; says which and where.
#[derive(Clone, Debug, PartialEq)]
pub enum LogError {
    Io(String),
    MissingColumn(String),
    /// row (1-based, the header is row 1), column name, the cell's text.
    NotANumber {
        row: usize,
        column: String,
        text: String,
    },
    NotFinite {
        row: usize,
        column: String,
        value: f64,
    },
    RaggedRow {
        row: usize,
        fields: usize,
        expected: usize,
    },
    TooShort {
        rows: usize,
        needed: usize,
    },
    /// A time step of more than 1.5 periods between `row - 1` and `row`.
    Gap {
        row: usize,
        dt: f64,
        ts: f64,
    },
    /// A time step that differs from the period by more than the tolerance.
    NonUniform {
        row: usize,
        dt: f64,
        ts: f64,
    },
    /// |u| at or beyond the pump limit on `count` rows, the first at `row`.
    Saturated {
        row: usize,
        count: usize,
        u_max: f64,
        value: f64,
    },
}

impl fmt::Display for LogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LogError::Io(e) => write!(f, "{e}"),
            LogError::MissingColumn(c) => write!(
                f,
                "column '{c}' is missing (the header must name time, u, z_pos and optionally z_vel)"
            ),
            LogError::NotANumber { row, column, text } => {
                write!(f, "row {row}, column '{column}': '{text}' is not a number")
            }
            LogError::NotFinite { row, column, value } => {
                write!(f, "row {row}, column '{column}': {value} is not finite (NaN or infinite samples bias the fit; cut the log or repair the sample)")
            }
            LogError::RaggedRow { row, fields, expected } => {
                write!(f, "row {row}: {fields} fields, the header has {expected}")
            }
            LogError::TooShort { rows, needed } => {
                write!(f, "the log has {rows} samples, the identification needs at least {needed}")
            }
            LogError::Gap { row, dt, ts } => write!(
                f,
                "row {row}, column 'time': gap of {dt:e} s after the previous sample (period {ts:e} s): samples are missing; split the log there or fill it"
            ),
            LogError::NonUniform { row, dt, ts } => write!(
                f,
                "row {row}, column 'time': step {dt:e} s differs from the period {ts:e} s: the sample period is not fixed"
            ),
            LogError::Saturated { row, count, u_max, value } => write!(
                f,
                "row {row}, column 'u': |u| = {value:e} reaches the pump limit {u_max:e} ({count} rows in all): the applied input is not the logged one while saturated; rerun the experiment with a smaller amplitude"
            ),
        }
    }
}

impl std::error::Error for LogError {}

/// The scenario a log was recorded under, written beside it by the
/// experiment (`eha excitation --log`, `eha-identify-experiment`):
/// LOG.csv -> LOG.scenario.toml. A rig's log may have one written by hand
/// (a scenario or an excitation design; `[plant] u_max` is what is read).
pub fn scenario_path(log: &std::path::Path) -> std::path::PathBuf {
    log.with_extension("scenario.toml")
}

/// The pump limit of the log's scenario (`scenario_path`): its `[plant]
/// u_max`, EhaPlant's default when the scenario leaves it out (the plant
/// it ran on had that limit). Ok(None): no scenario beside the log.
pub fn scenario_pump_limit(
    log: &std::path::Path,
) -> Result<Option<(f64, std::path::PathBuf)>, String> {
    let path = scenario_path(log);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("{}: {e}", path.display())),
    };
    let mut doc: toml::Table = text
        .parse()
        .map_err(|e| format!("{}: not valid TOML: {e}", path.display()))?;
    // An excitation design is a scenario with an [excitation] table.
    doc.remove("excitation");
    let scenario = toml::to_string(&doc)
        .map_err(|e| e.to_string())
        .and_then(|t| crate::simulation::scenario::Scenario::parse(&t))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(Some((scenario.plant.u_max, path)))
}

/// Minimum number of samples a log needs (filter start-up, a held-out part).
pub const MIN_ROWS: usize = 500;

impl Log {
    pub fn load(path: &std::path::Path) -> Result<Log, LogError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| LogError::Io(format!("{}: {e}", path.display())))?;
        Log::parse(&text)
    }

    /// Parse and check the CSV text (see the module documentation).
    pub fn parse(text: &str) -> Result<Log, LogError> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let header: Vec<String> = match lines.next() {
            Some((_, h)) => h.split(',').map(|s| s.trim().to_string()).collect(),
            None => {
                return Err(LogError::TooShort {
                    rows: 0,
                    needed: MIN_ROWS,
                })
            }
        };
        let find = |name: &str| header.iter().position(|h| h == name);
        let col = |name: &str| find(name).ok_or_else(|| LogError::MissingColumn(name.into()));
        let (ct, cu, cp) = (col("time")?, col("u")?, col("z_pos")?);
        let cv = find("z_vel");
        let used = [Some(ct), Some(cu), Some(cp), cv];
        let unused_columns = header
            .iter()
            .enumerate()
            .filter(|(i, _)| !used.contains(&Some(*i)))
            .map(|(_, h)| h.clone())
            .collect();
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
        let mut rows = Vec::new();
        for (n, line) in lines {
            let row = n + 1;
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != header.len() {
                return Err(LogError::RaggedRow {
                    row,
                    fields: fields.len(),
                    expected: header.len(),
                });
            }
            for &c in used.iter().flatten() {
                let v: f64 = fields[c].parse().map_err(|_| LogError::NotANumber {
                    row,
                    column: header[c].clone(),
                    text: fields[c].into(),
                })?;
                if !v.is_finite() {
                    return Err(LogError::NotFinite {
                        row,
                        column: header[c].clone(),
                        value: v,
                    });
                }
                cols[c].push(v);
            }
            rows.push(row);
        }
        let time = std::mem::take(&mut cols[ct]);
        if time.len() < MIN_ROWS {
            return Err(LogError::TooShort {
                rows: time.len(),
                needed: MIN_ROWS,
            });
        }
        // The period: the median step (robust to one bad step, which is
        // then reported against it).
        let mut steps: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
        steps.sort_by(f64::total_cmp);
        // Decimal times carry rounding: keep 12 significant digits.
        let ts: f64 = format!("{:.11e}", steps[steps.len() / 2])
            .parse()
            .unwrap_or(f64::NAN);
        if !(ts > 0.0) {
            return Err(LogError::NonUniform {
                row: rows[1],
                dt: ts,
                ts,
            });
        }
        for (k, w) in time.windows(2).enumerate() {
            let dt = w[1] - w[0];
            if dt > 1.5 * ts {
                return Err(LogError::Gap {
                    row: rows[k + 1],
                    dt,
                    ts,
                });
            }
            // Times as t0 + k Ts: compare the accumulated time, not only the
            // step, so that a slow drift of the clock is caught too.
            let expect = time[0] + (k + 1) as f64 * ts;
            if (dt - ts).abs() > TIME_TOLERANCE * ts.max(w[1].abs())
                || (w[1] - expect).abs() > 1e-3 * ts
            {
                return Err(LogError::NonUniform {
                    row: rows[k + 1],
                    dt,
                    ts,
                });
            }
        }
        Ok(Log {
            ts,
            time,
            u: std::mem::take(&mut cols[cu]),
            z_pos: std::mem::take(&mut cols[cp]),
            z_vel: cv.map(|c| std::mem::take(&mut cols[c])),
            unused_columns,
        })
    }

    pub fn len(&self) -> usize {
        self.time.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Refuse rows where |u| >= u_max (1 - 1e-9): the pump clipped them.
    pub fn check_saturation(&self, u_max: f64) -> Result<(), LogError> {
        let limit = u_max * (1.0 - 1e-9);
        let hits: Vec<usize> = (0..self.len())
            .filter(|&k| self.u[k].abs() >= limit)
            .collect();
        match hits.first() {
            Some(&k) => Err(LogError::Saturated {
                row: k + 2,
                count: hits.len(),
                u_max,
                value: self.u[k].abs(),
            }),
            None => Ok(()),
        }
    }

    /// Write the log in the format `parse` reads (shortest round-trip floats).
    pub fn to_csv(&self) -> String {
        let mut s = String::from(if self.z_vel.is_some() {
            "time,u,z_pos,z_vel\n"
        } else {
            "time,u,z_pos\n"
        });
        for k in 0..self.len() {
            s.push_str(&format!(
                "{:e},{:e},{:e}",
                self.time[k], self.u[k], self.z_pos[k]
            ));
            if let Some(v) = &self.z_vel {
                s.push_str(&format!(",{:e}", v[k]));
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csv(n: usize, f: impl Fn(usize) -> String) -> String {
        let mut s = String::from("time,u,z_pos,z_vel,extra\n");
        for k in 0..n {
            s.push_str(&f(k));
            s.push('\n');
        }
        s
    }

    fn good(k: usize) -> String {
        format!(
            "{},{},{},{},1",
            k as f64 * 1e-3,
            libm::sin(k as f64),
            1e-3 * k as f64,
            1e-3
        )
    }

    #[test]
    fn reads_a_good_log() {
        let log = Log::parse(&csv(600, good)).unwrap();
        assert_eq!(log.len(), 600);
        assert_eq!(log.ts, 1e-3);
        assert!(log.z_vel.is_some());
        assert_eq!(log.unused_columns, vec!["extra".to_string()]);
    }

    #[test]
    fn names_row_and_column_of_bad_cells() {
        let e = Log::parse(&csv(600, |k| {
            if k == 10 {
                "0.01,NaN,0,0,1".into()
            } else {
                good(k)
            }
        }))
        .unwrap_err();
        assert!(matches!(&e, LogError::NotFinite { row: 12, column, .. } if column == "u"));
        assert!(e.to_string().contains("row 12, column 'u'"), "{e}");
        let e = Log::parse(&csv(600, |k| {
            if k == 3 {
                "0.003,1,x,0,1".into()
            } else {
                good(k)
            }
        }))
        .unwrap_err();
        assert!(e.to_string().contains("row 5, column 'z_pos'"), "{e}");
    }

    #[test]
    fn finds_gaps_and_uneven_steps() {
        let skip = csv(600, |k| good(if k >= 100 { k + 3 } else { k }));
        let e = Log::parse(&skip).unwrap_err();
        assert!(matches!(e, LogError::Gap { row: 102, .. }), "{e}");
        let jitter = csv(600, |k| {
            let t = k as f64 * 1e-3 + if k == 200 { 2e-4 } else { 0.0 };
            format!("{t},0,0,0,1")
        });
        let e = Log::parse(&jitter).unwrap_err();
        assert!(matches!(e, LogError::NonUniform { row: 202, .. }), "{e}");
        assert!(e.to_string().contains("not fixed"));
    }

    #[test]
    fn missing_column_and_short_log() {
        let e = Log::parse("time,u\n0,1\n").unwrap_err();
        assert_eq!(e, LogError::MissingColumn("z_pos".into()));
        let e = Log::parse(&csv(20, good)).unwrap_err();
        assert!(matches!(e, LogError::TooShort { rows: 20, .. }));
    }

    #[test]
    fn saturation_names_the_first_row() {
        let log = Log::parse(&csv(600, |k| {
            let u = if (300..310).contains(&k) { 100.0 } else { 1.0 };
            format!("{},{u},0,0,1", k as f64 * 1e-3)
        }))
        .unwrap();
        let e = log.check_saturation(100.0).unwrap_err();
        assert_eq!(
            e,
            LogError::Saturated {
                row: 302,
                count: 10,
                u_max: 100.0,
                value: 100.0
            }
        );
        assert!(log.check_saturation(1000.0).is_ok());
    }
}
