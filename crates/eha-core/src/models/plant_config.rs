//! The plant's named parameters (the EhaPlant FMU's parameter table) and
//! their validation into a `PlantSpec`.

use crate::prelude::*;

use super::end_stops::EndStops;
use super::linear::LinearEha;
use super::load_profile::LoadProfile;
use super::noise::NoiseKind;
use super::nonlinear::{Friction, NonlinearEha, ParameterSet};
use super::physical::PhysicalEha;
use super::plant::{Integration, PlantKind, PlantSpec};
use super::sensor_faults::SensorFaults;
use crate::params::ConfigError;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlantConfig {
    pub ts: f64,
    pub model: i32,
    pub integration: i32,
    pub substeps: i32,
    pub seed: i32,
    pub lin: [f64; 3],
    pub param_set: i32,
    pub coeffs: [f64; 6],
    pub friction: i32,
    pub tanh_lambda: f64,
    pub phys: [f64; 9],
    pub stiction: bool,
    pub process_noise: i32,
    pub w_max: [f64; 3],
    pub measurement_noise: i32,
    pub v_max: [f64; 2],
    pub quantum: f64,
    pub u_max: f64,
    pub x0: [f64; 3],
    pub fault_dropout: [f64; 2],
    pub fault_dropout_channels: i32,
    pub fault_freeze: [f64; 2],
    pub fault_freeze_channels: i32,
    pub fault_spike: [f64; 3],
    pub fault_bias: [f64; 4],
    pub fault_burst: [f64; 4],
    /// Test load: step force, time; ramp rate, start, duration; sine
    /// amplitude, frequency, start (load_profile.rs).
    pub load: [f64; 8],
    pub end_stops: bool,
    /// x_min, x_max, stiffness, damping (end_stops.rs).
    pub stops: [f64; 4],
}

/// 3000 rpm in rad/s: the default pump-speed limit.
pub const PUMP_SPEED_LIMIT: f64 = 3000.0 * 2.0 * core::f64::consts::PI / 60.0;

impl Default for PlantConfig {
    /// SPEC 5.1 defaults: the most faithful plant, the physical model (3)
    /// of the thesis' EHA with stiction and a pump-speed limit of 3000 rpm,
    /// faithful integration, the realistic "low" noise of SPEC 2.4. The
    /// reduced model the controller carries is `model = 2`.
    fn default() -> Self {
        let p = PhysicalEha::THESIS;
        PlantConfig {
            ts: 1e-3,
            model: 3,
            integration: 1,
            substeps: 4,
            seed: 1,
            lin: [
                LinearEha::SEED.omega_n2,
                LinearEha::SEED.two_zeta_omega_n,
                LinearEha::SEED.gain,
            ],
            param_set: 1,
            coeffs: ParameterSet::Thesis.coefficients(),
            friction: 0,
            tanh_lambda: 100.0,
            phys: [
                p.mass,
                p.area,
                p.displacement,
                p.volume,
                p.bulk_modulus,
                p.leakage,
                p.a1f,
                p.a2f,
                p.a3f,
            ],
            stiction: true,
            process_noise: 1,
            w_max: [1e-8, 1e-6, 1e-3],
            measurement_noise: 1,
            v_max: [1e-7, 1e-4],
            quantum: 5e-8,
            // 3000 rpm, a servo motor's usual rated speed: 0.1 m/s of piston
            // speed (Dp / A), ten times the periodic reference's peak; the
            // seed's estimation runs command pump speeds up to 1000 rpm (C).
            u_max: PUMP_SPEED_LIMIT,
            x0: [0.0; 3],
            fault_dropout: [0.0; 2],
            fault_dropout_channels: 3,
            fault_freeze: [0.0; 2],
            fault_freeze_channels: 3,
            fault_spike: [0.0; 3],
            fault_bias: [0.0; 4],
            fault_burst: [0.0; 4],
            load: [0.0; 8],
            end_stops: false,
            stops: [
                EndStops::OFF.x_min,
                EndStops::OFF.x_max,
                EndStops::OFF.stiffness,
                EndStops::OFF.damping,
            ],
        }
    }
}

crate::param_table!(PlantConfig {
    real "Ts" ["s"] fixed ts "Sample period: process noise enters and sensors are read once per Ts";
    int "model" [""] fixed model "Plant model: 1 linear (2.1), 2 nonlinear reduced (2.3), 3 physical (SPEC 2.3)";
    int "integration" [""] fixed integration "1 faithful continuous time (exact ZOH / RK4 substeps), 2 the seed's forward-Euler map at Ts";
    int "substeps" [""] fixed substeps "RK4 substeps per Ts (faithful integration; 4 moves the default loop's position by < 4e-8 m from 40, and keeps h = Ts/2 on the substep grid)";
    int "seed" [""] fixed seed "Seed of the noise generator";
    real "lin_omega_n2" ["1/s2"] fixed lin(0) "Linear model omega_n^2, A(47)";
    real "lin_two_zeta_omega_n" ["1/s"] fixed lin(1) "Linear model 2 zeta omega_n, A(47)";
    real "lin_gain" [""] fixed lin(2) "Linear model input gain, A(47)";
    int "param_set" [""] fixed param_set "Nonlinear coefficients: 0 custom (a3..b below), 1 thesis (2.3), 2 svsf-example (C), 3 ssmcf-voltage E(46), 4 ssmcf-perturbed (E, +20 %)";
    real "a3" ["1/s"] fixed coeffs(0) "Nonlinear a3 (param_set = 0)";
    real "a2" ["1/s2"] fixed coeffs(1) "Nonlinear a2 (param_set = 0)";
    real "a11" ["1/m"] fixed coeffs(2) "Nonlinear a11 (param_set = 0)";
    real "a12" ["1/m2"] fixed coeffs(3) "Nonlinear a12 (param_set = 0)";
    real "a13" ["m/s3"] fixed coeffs(4) "Nonlinear a13 (param_set = 0)";
    real "b" [""] fixed coeffs(5) "Nonlinear input gain b (param_set = 0)";
    int "friction" [""] fixed friction "Coulomb term of the reduced model: 0 sign (plant truth), 1 tanh(lambda x2)";
    real "tanh_lambda" ["s/m"] fixed tanh_lambda "lambda of tanh(lambda x2), C(35)";
    real "mass" ["kg"] fixed phys(0) "Physical model: load mass M";
    real "area" ["m2"] fixed phys(1) "Physical model: piston area A";
    real "displacement" ["m3/rad"] fixed phys(2) "Physical model: pump displacement Dp";
    real "volume" ["m3"] fixed phys(3) "Physical model: chamber volume V0";
    real "bulk_modulus" ["Pa"] fixed phys(4) "Physical model: effective bulk modulus beta_e";
    real "leakage" ["m3/(s.Pa)"] fixed phys(5) "Physical model: leakage coefficient xi + L/2";
    real "a1f" ["N.s2/m2"] fixed phys(6) "Physical model: friction fit a1f";
    real "a2f" ["N.s/m"] fixed phys(7) "Physical model: friction fit a2f (negative: Stribeck slope)";
    real "a3f" ["N"] fixed phys(8) "Physical model: Coulomb friction a3f (also the breakaway force)";
    bool "stiction" [""] fixed stiction "Physical model: stick while |v| < 1e-6 m/s and |A dP| <= a3f";
    int "process_noise" [""] fixed process_noise "Process noise: 0 none, 1 uniform, 2 Gaussian (sigma = bound/3, clipped)";
    real "w_pos" ["m"] fixed w_max(0) "Process-noise bound on position per sample";
    real "w_vel" ["m/s"] fixed w_max(1) "Process-noise bound on velocity per sample";
    real "w_acc" ["m/s2"] fixed w_max(2) "Process-noise bound on acceleration per sample";
    int "measurement_noise" [""] fixed measurement_noise "Sensor noise: 0 none, 1 uniform, 2 Gaussian (sigma = bound/3, clipped)";
    real "v_pos" ["m"] fixed v_max(0) "Position-sensor noise bound";
    real "v_vel" ["m/s"] fixed v_max(1) "Velocity-sensor noise bound";
    real "quantum" ["m"] fixed quantum "Encoder resolution (0: none; the seed's rig: 50 nm)";
    real "u_max" ["rad/s"] tunable u_max "Pump-speed saturation |u| <= u_max (default 3000 rpm = 314.16 rad/s)";
    real "x0_pos" ["m"] fixed x0(0) "Initial position";
    real "x0_vel" ["m/s"] fixed x0(1) "Initial velocity";
    real "x0_acc" ["m/s2"] fixed x0(2) "Initial acceleration";
    real "fault_dropout_start" ["s"] fixed fault_dropout(0) "Injected sensor dropout: start (simulation time); the channels output NaN and z_*_valid = false";
    real "fault_dropout_duration" ["s"] fixed fault_dropout(1) "Injected sensor dropout: duration (0: none; e.g. 1e9: for good)";
    int "fault_dropout_channels" [""] fixed fault_dropout_channels "Injected sensor dropout: 1 position, 2 velocity, 3 both";
    real "fault_freeze_start" ["s"] fixed fault_freeze(0) "Injected sensor freeze: start; the channels hold the value output just before it";
    real "fault_freeze_duration" ["s"] fixed fault_freeze(1) "Injected sensor freeze: duration (0: none)";
    int "fault_freeze_channels" [""] fixed fault_freeze_channels "Injected sensor freeze: 1 position, 2 velocity, 3 both";
    real "fault_spike_time" ["s"] fixed fault_spike(0) "Injected spike: at the first sample instant at or after this time, for one sample";
    real "fault_spike_pos" ["m"] fixed fault_spike(1) "Injected spike: added to the position measurement (0: none)";
    real "fault_spike_vel" ["m/s"] fixed fault_spike(2) "Injected spike: added to the velocity measurement (0: none)";
    real "fault_bias_start" ["s"] fixed fault_bias(0) "Injected sensor bias: start";
    real "fault_bias_duration" ["s"] fixed fault_bias(1) "Injected sensor bias: duration (0: none)";
    real "fault_bias_pos" ["m"] fixed fault_bias(2) "Injected sensor bias on the position";
    real "fault_bias_vel" ["m/s"] fixed fault_bias(3) "Injected sensor bias on the velocity";
    real "fault_burst_start" ["s"] fixed fault_burst(0) "Injected noise burst: start";
    real "fault_burst_duration" ["s"] fixed fault_burst(1) "Injected noise burst: duration (0: none)";
    real "fault_burst_pos" ["m"] fixed fault_burst(2) "Injected noise burst: uniform noise bound on the position";
    real "fault_burst_vel" ["m/s"] fixed fault_burst(3) "Injected noise burst: uniform noise bound on the velocity";
    real "load_step_force" ["N"] fixed load(0) "Test load added to f_ext (physical model only): step force, positive in +x (0: none)";
    real "load_step_time" ["s"] fixed load(1) "Test load: time of the step (simulation time)";
    real "load_ramp_rate" ["N/s"] fixed load(2) "Test load: ramp rate, from load_ramp_start for load_ramp_duration, then held (0: none)";
    real "load_ramp_start" ["s"] fixed load(3) "Test load: start of the ramp";
    real "load_ramp_duration" ["s"] fixed load(4) "Test load: duration of the ramp (the force is held after it)";
    real "load_sine_amplitude" ["N"] fixed load(5) "Test load: amplitude of a sinusoidal force (0: none)";
    real "load_sine_freq" ["Hz"] fixed load(6) "Test load: frequency of the sinusoidal force";
    real "load_sine_start" ["s"] fixed load(7) "Test load: start of the sinusoidal force (phase 0 there)";
    bool "end_stops" [""] fixed end_stops "Physical model: stroke end stops at x_min, x_max (stiff spring and damper, never pulling; off by default)";
    real "x_min" ["m"] fixed stops(0) "End stops: lower stroke end";
    real "x_max" ["m"] fixed stops(1) "End stops: upper stroke end";
    real "stop_stiffness" ["N/m"] fixed stops(2) "End stops: contact stiffness k (default 1e8 N/m; RK4 needs sqrt(k/M) Ts/substeps well below 2.8)";
    real "stop_damping" ["N.s/m"] fixed stops(3) "End stops: contact damping c (default 2e4 N.s/m: damping ratio 0.22 with M = 20 kg)";

});

fn positive(name: &'static str, v: f64) -> Result<f64, ConfigError> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(ConfigError::new(name, format!("{v} must be > 0")))
    }
}

fn non_negative(name: &'static str, v: f64) -> Result<f64, ConfigError> {
    if v >= 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(ConfigError::new(name, format!("{v} must be >= 0")))
    }
}

impl PlantConfig {
    pub fn nonlinear(&self, friction: Friction) -> Result<NonlinearEha, ConfigError> {
        NonlinearEha::from_params(self.param_set, self.coeffs, friction)
    }

    pub fn build(&self) -> Result<PlantSpec, ConfigError> {
        let ts = positive("Ts", self.ts)?;
        if ts > 1.0 {
            return Err(ConfigError::new(
                "Ts",
                format!("{ts} s is not a sample period of this actuator (> 1 s)"),
            ));
        }
        let kind = match self.model {
            1 => PlantKind::Linear,
            2 => PlantKind::NonlinearReduced,
            3 => PlantKind::Physical,
            m => return Err(ConfigError::new("model", format!("{m} is not 1, 2 or 3"))),
        };
        let integration = match self.integration {
            1 => Integration::Faithful,
            2 => Integration::SeedEuler,
            m => {
                return Err(ConfigError::new(
                    "integration",
                    format!("{m} is not 1 or 2"),
                ))
            }
        };
        // The faithful linear plant steps by the exact ZOH map, nalgebra's
        // matrix exponential, which nalgebra builds only with std
        // (models/plant.rs, zoh_map): a no_std core refuses that one plant.
        #[cfg(not(feature = "std"))]
        if kind == PlantKind::Linear && integration == Integration::Faithful {
            return Err(ConfigError::new(
                "model",
                "1 (linear, exact zero-order hold) needs eha-core's std feature (nalgebra's \
                 matrix exponential); without it use model 2 or 3, or integration = 2",
            ));
        }
        if !(1..=1000).contains(&self.substeps) {
            return Err(ConfigError::new(
                "substeps",
                format!("{} is not in 1..1000", self.substeps),
            ));
        }
        let friction = match self.friction {
            0 => Friction::Sign,
            1 => Friction::Tanh {
                lambda: positive("tanh_lambda", self.tanh_lambda)?,
            },
            f => return Err(ConfigError::new("friction", format!("{f} is not 0 or 1"))),
        };
        let [wn2, tzw, gain] = self.lin;
        positive("lin_omega_n2", wn2)?;
        non_negative("lin_two_zeta_omega_n", tzw)?;
        if gain == 0.0 {
            return Err(ConfigError::new(
                "lin_gain",
                "input gain 0: the plant cannot be controlled",
            ));
        }
        // The plant discretises the linear model by exp() over one substep
        // (LinearEha::zoh, built for every model kind). nalgebra's scaling
        // and squaring never returns for an exponent whose entries overflow
        // (omega_n^2 = 1e300 hung fmi2ExitInitializationMode: found by the
        // fuzz driver), so the exponent's 1-norm is bounded: 1e6 is 1e5
        // times the seed's default (9.8) and e^1e6 per substep is no actuator.
        let dt = match integration {
            Integration::Faithful => ts / self.substeps as f64,
            Integration::SeedEuler => ts,
        };
        let zoh_norm = dt * (1.0 + wn2).max(1.0 + tzw.abs()).max(gain.abs());
        if !(zoh_norm <= 1e6) {
            return Err(ConfigError::new(
                if wn2 >= tzw.abs().max(gain.abs()) {
                    "lin_omega_n2"
                } else if tzw.abs() >= gain.abs() {
                    "lin_two_zeta_omega_n"
                } else {
                    "lin_gain"
                },
                format!(
                    "the linear model moves by exp({zoh_norm:e}) per integration substep of {dt:e} s \
                     (lin_omega_n2 = {wn2:e}, lin_two_zeta_omega_n = {tzw:e}, lin_gain = {gain:e}); \
                     at most 1e6 per substep"
                ),
            ));
        }
        let names = ["mass", "area", "displacement", "volume", "bulk_modulus"];
        for (i, n) in names.iter().enumerate() {
            positive(n, self.phys[i])?;
        }
        non_negative("leakage", self.phys[5])?;
        non_negative("a3f", self.phys[8])?;
        let noise = |name: &'static str, code: i32| {
            NoiseKind::from_code(code)
                .ok_or_else(|| ConfigError::new(name, format!("{code} is not 0, 1 or 2")))
        };
        let w_names = ["w_pos", "w_vel", "w_acc"];
        for (i, n) in w_names.iter().enumerate() {
            non_negative(n, self.w_max[i])?;
        }
        non_negative("v_pos", self.v_max[0])?;
        non_negative("v_vel", self.v_max[1])?;
        non_negative("quantum", self.quantum)?;
        positive("u_max", self.u_max)?;
        if self.seed < 0 {
            return Err(ConfigError::new("seed", "must be >= 0"));
        }
        let faults = SensorFaults::build(
            (self.fault_dropout, self.fault_dropout_channels),
            (self.fault_freeze, self.fault_freeze_channels),
            self.fault_spike,
            self.fault_bias,
            self.fault_burst,
        )?;
        let [step_force, step_time, ramp_rate, ramp_start, ramp_duration, sine_amp, sine_freq, sine_start] =
            self.load;
        let load = LoadProfile::build(
            [step_force, step_time],
            [ramp_rate, ramp_start, ramp_duration],
            [sine_amp, sine_freq, sine_start],
        )?;
        let [x_min, x_max, k_stop, c_stop] = self.stops;
        let stops = EndStops::build(self.end_stops, x_min, x_max, k_stop, c_stop)?;
        // The reduced (2.3) and linear (2.1) models have no mass and no
        // piston area (SPEC 2.1, 2.3: their state is (x, v, a) with
        // coefficients per unit input), so a force in N has no place in
        // their state: a load or stops on them are refused, not ignored.
        if kind != PlantKind::Physical {
            let model = if kind == PlantKind::Linear {
                "the linear model (model = 1)"
            } else {
                "the nonlinear reduced model (model = 2)"
            };
            if let Some(name) = load.active_parameter() {
                return Err(ConfigError::new(
                    name,
                    format!("{model} has no mass or piston area to take a force in N; the load port needs model = 3"),
                ));
            }
            if stops.enabled {
                return Err(ConfigError::new(
                    "end_stops",
                    format!("{model} has no force balance for a stop's contact force; end stops need model = 3"),
                ));
            }
        }
        let [m, a, dp, v0, be, l, a1f, a2f, a3f] = self.phys;
        Ok(PlantSpec {
            load,
            faults,
            kind,
            integration,
            ts,
            substeps: self.substeps as u32,
            linear: LinearEha {
                omega_n2: wn2,
                two_zeta_omega_n: tzw,
                gain,
            },
            nonlinear: self.nonlinear(friction)?,
            physical: PhysicalEha {
                mass: m,
                area: a,
                displacement: dp,
                volume: v0,
                bulk_modulus: be,
                leakage: l,
                a1f,
                a2f,
                a3f,
                stiction: self.stiction,
                stick_velocity: 1e-6,
                stops,
            },
            process_noise: noise("process_noise", self.process_noise)?,
            w_max: self.w_max,
            measurement_noise: noise("measurement_noise", self.measurement_noise)?,
            v_max: self.v_max,
            quantum: self.quantum,
            u_max: self.u_max,
            x0: self.x0,
            seed: self.seed as u64,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ParamTable, ParamValue};

    #[test]
    fn defaults_build_and_names_are_unique() {
        PlantConfig::default().build().unwrap();
        let specs = PlantConfig::specs();
        for (i, a) in specs.iter().enumerate() {
            assert!(
                specs[i + 1..].iter().all(|b| b.name != a.name),
                "{}",
                a.name
            );
            assert!(PlantConfig::default().get(i).is_some());
        }
    }

    #[test]
    fn bad_values_name_the_parameter() {
        let mut c = PlantConfig::default();
        assert_eq!(
            c.set_by_name("Ts", ParamValue::Real(f64::NAN)).unwrap_err(),
            "parameter 'Ts': NaN is not a finite number"
        );
        c.set_by_name("Ts", ParamValue::Real(-1.0)).unwrap();
        assert_eq!(c.build().unwrap_err().param, "Ts");
        let mut c = PlantConfig::default();
        c.set_by_name("model", ParamValue::Integer(7)).unwrap();
        assert_eq!(c.build().unwrap_err().param, "model");
        let mut c = PlantConfig::default();
        assert!(c.set_by_name("model", ParamValue::Real(1.0)).is_err());
        c.param_set = 0;
        c.coeffs[5] = 0.0;
        assert_eq!(c.build().unwrap_err().param, "b");
        // A linear model too stiff to discretise is refused, naming the
        // dominant coefficient (1e6 per substep of Ts / 4 = 2.5e-4 s).
        for (name, i) in [
            ("lin_omega_n2", 0),
            ("lin_two_zeta_omega_n", 1),
            ("lin_gain", 2),
        ] {
            let mut c = PlantConfig::default();
            c.lin[i] = 4.1e9;
            let e = c.build().unwrap_err();
            assert_eq!(e.param, name, "{e}");
            assert!(e.reason.contains("at most 1e6"), "{e}");
            c.lin[i] = 3.9e9;
            c.build().unwrap();
        }
    }
}
