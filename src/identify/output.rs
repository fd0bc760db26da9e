//! Files written from an identification and a design: a scenario in the
//! project's format (read by the native runner and the fmpy master, both
//! FMUs' parameters by their variable names), a machine-readable report
//! (TOML) with every estimate, interval and fit figure.

use super::design::ControllerDesign;
use super::fit::Identification;

fn coefficient_lines(id: &Identification) -> String {
    let mut s = String::new();
    for c in &id.coefficients {
        let interval = if c.identifiable {
            format!("95 % [{:.6e}, {:.6e}]", c.ci95_low, c.ci95_high)
        } else {
            "not identifiable".into()
        };
        s.push_str(&format!(
            "#   {:<9} {:>14.6e} {:<9} {interval}\n",
            c.name, c.estimate, c.unit
        ));
    }
    s
}

/// The identified model as a scenario: the controller's internal model and
/// the plant (reduced model, sign friction) both set to it.
pub fn identified_scenario(id: &Identification, source: &str) -> String {
    let m = id.model();
    let r = |v: f64| format!("{v:?}");
    let mut s = format!(
        "# Identified by `eha identify` from {source}: {} samples at Ts = {} s,\n# {} estimation and {} held-out rows, condition number {:.3e}.\n# Estimates (report: the .report.toml beside this file):\n",
        id.samples, id.ts, id.estimation_rows, id.holdout_rows, id.condition_number
    );
    s.push_str(&coefficient_lines(id));
    s.push_str(&format!(
        "# Held-out fit: one-step NRMSE {:.4}, free run ({} windows of {} s) position fit {:.1} %, velocity fit {:.1} %.\n",
        id.fit.one_step_nrmse_holdout,
        id.fit.free_run_windows,
        id.fit.free_run_window_s,
        id.fit.free_run_pos_fit_percent,
        id.fit.free_run_vel_fit_percent
    ));
    s.push_str("name = \"identified\"\n");
    s.push_str("description = \"Identified reduced model (2.3) as the controller's internal model and as the plant\"\n");
    s.push_str("stop_time = 8.0\n\n[controller]\n");
    s.push_str(&format!("Ts = {}\nparam_set = 0\n", r(id.ts)));
    let coeffs = [
        ("a3", m.a3),
        ("a2", m.a2),
        ("a11", m.a11),
        ("a12", m.a12),
        ("a13", m.a13),
        ("b", m.b),
    ];
    for (k, v) in coeffs {
        s.push_str(&format!("{k} = {}\n", r(v)));
    }
    let lin_ok =
        id.linear.omega_n2 > 0.0 && id.linear.two_zeta_omega_n > 0.0 && id.linear.gain > 0.0;
    let lin = format!(
        "lin_omega_n2 = {}\nlin_two_zeta_omega_n = {}\nlin_gain = {}\n",
        r(id.linear.omega_n2),
        r(id.linear.two_zeta_omega_n),
        r(id.linear.gain)
    );
    let lin_note = format!(
        "# Linearised at |x2| = {:.4e} m/s: omega_n = {:.4} rad/s, zeta = {:.4}\n",
        id.linear.at_speed, id.linear.omega_n, id.linear.zeta
    );
    s.push_str(&lin_note);
    if lin_ok {
        s.push_str(&lin);
    } else {
        s.push_str("# (not written: the linearisation is not a stable second-order model)\n");
    }
    s.push_str("\n[plant]\n");
    s.push_str(&format!(
        "Ts = {}\nmodel = 2\nparam_set = 0\nfriction = 0\n",
        r(id.ts)
    ));
    for (k, v) in coeffs {
        s.push_str(&format!("{k} = {}\n", r(v)));
    }
    if lin_ok {
        s.push_str(&lin);
    }
    s
}

pub fn report_toml<T: serde::Serialize>(value: &T) -> Result<String, String> {
    toml::to_string(value).map_err(|e| e.to_string())
}

/// The designed controller as a scenario `[controller]` section (the
/// plant left at its defaults: run it against the actuator it was
/// identified on by adding that plant's `[plant]`).
pub fn designed_scenario(d: &ControllerDesign, source: &str) -> String {
    let mut s = format!(
        "# Designed by `eha design` from {source}.\n# Surface by the DARE with Q = diag({:e}, {:e}, {:e}); sliding poles {} (|z| = {}), {} Hz.\n",
        d.q[0],
        d.q[1],
        d.q[2],
        d.sliding_poles
            .iter()
            .map(|p| format!("{:.6}{:+.6}i", p[0], p[1]))
            .collect::<Vec<_>>()
            .join(", "),
        d.sliding_pole_modulus
            .iter()
            .map(|m| format!("{m:.6}"))
            .collect::<Vec<_>>()
            .join(", "),
        d.sliding_hz
            .iter()
            .map(|m| format!("{m:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s.push_str(&format!(
        "# beta = {:.4}, Sigma = {:.4e}, eps = {:.4e}, Kc = {:.4e}: E(26) Kc >= Sigma + 2 eps {}; layer factor in [{:.4}, {:.4}] {}.\n",
        d.beta,
        d.sigma,
        d.eps,
        d.kc,
        if d.e26_ok { "holds" } else { "FAILS" },
        d.layer_factor_min,
        d.layer_factor_max,
        if d.layer_stable { "(stable)" } else { "(UNSTABLE)" }
    ));
    s.push_str(&format!(
        "# Envelope |x2| <= {:.4e} m/s, |x3| <= {:.4e} m/s2: |u| ~ {:.4e} rad/s of {:.4e} (pump limit from {}); reversal jump 2 c = {:.4e} m/s2 (not in Sigma).\n# friction_comp: {}.\n",
        d.envelope_vel, d.envelope_acc, d.u_needed, d.u_max, d.u_max_source, d.reversal_jump, d.friction_comp_source
    ));
    for w in &d.warnings {
        s.push_str(&format!("# warning: {w}\n"));
    }
    s.push_str("name = \"designed\"\ndescription = \"SSMCF designed from an identified model\"\nstop_time = 8.0\n\n[controller]\n");
    s.push_str(&format!(
        "# Sigma = {:.4e} chosen by simulation (analytic bound {:.4e}); predicted worst max |e_pos| {:.3e} m.\n",
        d.sigma, d.sigma_model, d.predicted_max_error
    ));
    for (k, v) in d.controller_params() {
        let v = match v {
            crate::params::ParamValue::Real(x) => format!("{x:?}"),
            crate::params::ParamValue::Integer(i) => i.to_string(),
            crate::params::ParamValue::Boolean(b) => b.to_string(),
        };
        s.push_str(&format!("{k} = {v}\n"));
    }
    s
}
