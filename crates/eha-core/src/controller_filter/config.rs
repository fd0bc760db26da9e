//! The controller's named parameters (the EhaController FMU's parameter
//! table). Defaults: SSMCF on the thesis nonlinear model (SPEC 5.1),
//! periodic reference, measured velocity, with the gains chosen on the
//! robust objective of SPEC 5.2 by eha-tune (worst case of
//! max |e_pos| over the +-20 % box on the reduced and on the physical plant;
//! docs/robust_tuning.md): q_pos, beta, dsmc_kc (phi_sigma = Kc - 2 eps,
//! the E(26) bound), rounded to two or three digits; the other algorithms'
//! own gains (smc_kc, pid_*, spc_*) with these shared ones fixed. dob_gain
//! and friction_comp have a default per algorithm (their start value -1
//! means "this algorithm's default": `dob_gain_in_use`), re-chosen when
//! the input-delay compensation came in, with both master orders in the
//! objective (the reasons and measurements at the two functions). The seed's values (beta = 1, Kc = 20, Sigma = 16, q_pos = 1e8,
//! no additions) are what the seed's scenarios set explicitly.

use crate::control::pid::PidGains;
use crate::control::spc::Spc;
use crate::models::linear::LinearEha;
use crate::models::nonlinear::ParameterSet;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerConfig {
    pub ts: f64,
    pub algorithm: i32,
    pub lin: [f64; 3],
    pub param_set: i32,
    pub coeffs: [f64; 6],
    pub tanh_lambda: f64,
    pub surface: i32,
    pub c: [f64; 3],
    pub q: [f64; 3],
    pub smc_kc: f64,
    pub smc_psi_c: f64,
    pub beta: f64,
    pub mu: f64,
    pub dsmc_kc: f64,
    pub phi_sigma: f64,
    pub phi_eps: f64,
    pub gain_feedforward: i32,
    pub vsf_y: f64,
    pub vsf_w: [f64; 3],
    pub vsf_v: f64,
    pub vsf_psi: f64,
    pub svsf_gamma: [f64; 3],
    pub svsf_psi: [f64; 3],
    pub svsf_revised: bool,
    pub svsf_acc_scale: f64,
    pub ekf_p0: f64,
    pub ekf_q: [f64; 3],
    pub ekf_r: [f64; 2],
    pub pid: [f64; 4],
    pub spc: [f64; 3],
    pub velocity_source: i32,
    pub reference: i32,
    pub ref_amplitude: f64,
    pub ref_period: f64,
    pub xhat0: [f64; 3],
    pub input_mode: i32,
    pub input_amplitude: f64,
    pub input_hold: f64,
    pub input_seed: i32,
    pub dob_gain: f64,
    pub friction_comp: f64,
    pub friction_comp_samples: i32,
    pub input_delay: i32,
    pub u_max: f64,
    pub u_slew: f64,
    pub screen_gate: f64,
    pub coast_max: f64,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        let lin = LinearEha::SEED;
        ControllerConfig {
            ts: 1e-3,
            algorithm: 2,
            lin: [lin.omega_n2, lin.two_zeta_omega_n, lin.gain],
            param_set: 1,
            coeffs: ParameterSet::Thesis.coefficients(),
            tanh_lambda: 100.0,
            surface: 1,
            c: [35.0, 370.0, 1.0],
            q: [2e7, 1.0, 1.0],
            smc_kc: 2.7,
            smc_psi_c: 10.0,
            beta: 1.06,
            mu: 0.5,
            dsmc_kc: 125.0,
            phi_sigma: 121.0,
            phi_eps: 2.0,
            gain_feedforward: 0,
            vsf_y: 1.9,
            vsf_w: [1e-3; 3],
            vsf_v: 1e-3,
            vsf_psi: 0.0,
            svsf_gamma: [0.1; 3],
            svsf_psi: [2e-7, 2e-4, 0.1],
            svsf_revised: true,
            svsf_acc_scale: 0.3,
            ekf_p0: 1.0,
            ekf_q: [1e-4, 1e-7, 1e-2],
            ekf_r: [1e-9, 1e-9],
            pid: [48000.0, 2e5, 12.0, 2.25],
            spc: [9900.0, 120000.0, Spc::CASE_I.threshold],
            velocity_source: 1,
            reference: 1,
            ref_amplitude: 0.01,
            ref_period: 4.0,
            xhat0: [0.0; 3],
            input_mode: 0,
            input_amplitude: 100.0,
            input_hold: 1e-3,
            input_seed: 7,
            dob_gain: -1.0,
            friction_comp: -1.0,
            friction_comp_samples: 2,
            input_delay: -1,
            u_max: crate::models::plant_config::PUMP_SPEED_LIMIT,
            u_slew: 0.0,
            screen_gate: -1.0,
            coast_max: 1.0,
        }
    }
}

impl ControllerConfig {
    /// dob_gain's value for this algorithm: as set, or for -1 (the start
    /// value) the algorithm's default. The filtered DSMC pipelines (2, 4)
    /// take 0.7 with friction_comp 0.4, re-chosen with the input-delay
    /// compensation under both master orders. The estimate contracts by
    /// 1 - g r per sample on a plant whose input gain is r times the
    /// model's; the physical box reaches r = 2.7 at a corner, so g < 2 / 2.7
    /// = 0.74 (0.8 lost that corner under Gauss-Seidel: 2.5e-4 m, worse than
    /// PID). Measured on 150 seeded uniform draws of each +-20 % box plus
    /// the nominal plants, SSMCF, Gauss-Seidel / Jacobi: worst 6.4e-6 /
    /// 1.3e-5 m on the reduced box, 6.2e-5 / 7.9e-5 m on the physical box
    /// (1 and 4 draws of 151 above 3e-5 m), against 1.4e-5 / 3.0e-5 and
    /// 4.3e-5 / 1.8e-4 m with the previous 0.65 and 0.82; the linear SMC
    /// pipelines (1, 3) lose accuracy with any gain on every plant model
    /// (measured on the nominal linear, reduced and physical plants under
    /// both master orders: worst 4.1e-4 m at 0, 6.6e-4 m at 0.65, and on
    /// their linear design model 5.2e-6 against 4.9e-5 m), so theirs is 0;
    /// the full-state DSMC (7), whose "correction" is the raw one-step
    /// residual of the measured state, takes 0.3 (with friction_comp 0:
    /// 7.0e-7 / 4.9e-6 m on the reduced plant, Gauss-Seidel / Jacobi,
    /// against 1.1e-5 / 6.2e-5 m at 0.65 and 0.82).
    pub fn dob_gain_in_use(&self) -> f64 {
        match (self.dob_gain, self.algorithm) {
            (g, _) if g != -1.0 => g,
            (_, 1 | 3) => 0.0,
            (_, 7) => 0.3,
            _ => 0.7,
        }
    }

    /// friction_comp's value for this algorithm, as `dob_gain_in_use`: the
    /// filtered DSMC pipelines' 0.4 (chosen with dob_gain 0.7; the
    /// previous 0.82 over-compensates the flip once the disturbance
    /// estimate is faster); 0 for the linear SMC
    /// pipelines, whose law on the viscous linear model already pushes
    /// through the reversal (with 0.82 on their linear design model:
    /// 7.0e-5 m against 5.6e-6 m without), and 0 for the full-state DSMC,
    /// which measures the acceleration the flip produces.
    pub fn friction_comp_in_use(&self) -> f64 {
        match (self.friction_comp, self.algorithm) {
            (f, _) if f != -1.0 => f,
            (_, 1 | 3 | 7) => 0.0,
            _ => 0.4,
        }
    }

    /// screen_gate's value for this algorithm: as set, or for -1 (the
    /// start value) 20 RMS, and 50 for the full-state DSMC (7), whose
    /// "innovation" is the raw one-step residual of the measured state,
    /// heavy-tailed at the plant's stick-slip: counted on the nominal and
    /// ten +-20 % corners of the reduced and physical plants (8 s, both
    /// orders), fault-free samples rejected with 20: 8 (of 176000) for
    /// algorithm 7, none for 1-6; with 30: 2; with 50: none. (The gate
    /// only has to separate faults: a 1 mm spike is 1e4 RMS.)
    pub fn screen_gate_in_use(&self) -> f64 {
        match (self.screen_gate, self.algorithm) {
            (g, _) if g != -1.0 => g,
            (_, 7) => 50.0,
            _ => 20.0,
        }
    }

    pub fn pid_gains(&self) -> PidGains {
        PidGains {
            kp: self.pid[0],
            ki: self.pid[1],
            kd: self.pid[2],
            filter_hz: self.pid[3],
        }
    }

    pub fn spc_law(&self) -> Spc {
        Spc {
            p_far: self.spc[0],
            p_near: self.spc[1],
            threshold: self.spc[2],
        }
    }
}

crate::param_table!(ControllerConfig {
    real "Ts" ["s"] fixed ts "Controller sample period";
    int "algorithm" [""] fixed algorithm "1 SMCF (SMC + VSF, A), 2 SSMCF (Misawa DSMC + SVSF, E), 3 SMC + Kalman filter, 4 DSMC + EKF (B/D), 5 PID, 6 SPC (B Fig. 3), 7 DSMC on the measured full state z_pos, z_vel, z_acc (B's simulations)";
    real "lin_omega_n2" ["1/s2"] fixed lin(0) "Internal linear model omega_n^2 (algorithms 1, 3), A(47)";
    real "lin_two_zeta_omega_n" ["1/s"] fixed lin(1) "Internal linear model 2 zeta omega_n, A(47)";
    real "lin_gain" [""] fixed lin(2) "Internal linear model input gain, A(47)";
    int "param_set" [""] fixed param_set "Internal nonlinear model (algorithms 2, 4): 0 custom (a3..b), 1 thesis, 2 svsf-example, 3 ssmcf-voltage, 4 ssmcf-perturbed";
    real "a3" ["1/s"] fixed coeffs(0) "Internal nonlinear a3 (param_set = 0)";
    real "a2" ["1/s2"] fixed coeffs(1) "Internal nonlinear a2 (param_set = 0)";
    real "a11" ["1/m"] fixed coeffs(2) "Internal nonlinear a11 (param_set = 0)";
    real "a12" ["1/m2"] fixed coeffs(3) "Internal nonlinear a12 (param_set = 0)";
    real "a13" ["m/s3"] fixed coeffs(4) "Internal nonlinear a13 (param_set = 0)";
    real "b" [""] fixed coeffs(5) "Internal nonlinear input gain b (param_set = 0)";
    real "tanh_lambda" ["s/m"] fixed tanh_lambda "Smoothing tanh(lambda x2) of the internal model, C(35)";
    int "surface" [""] fixed surface "Sliding surface: 0 C as given (c_pos, c_vel, c_acc), 1 LQ design from q_pos, q_vel, q_acc by the DARE, B(20)-(35)";
    real "c_pos" ["1/s2"] tunable c(0) "Switching-function coefficient C1 (surface = 0)";
    real "c_vel" ["1/s"] tunable c(1) "Switching-function coefficient C2 (surface = 0)";
    real "c_acc" [""] tunable c(2) "Switching-function coefficient C3 (surface = 0)";
    real "q_pos" [""] fixed q(0) "LQ weight on position error (surface = 1)";
    real "q_vel" [""] fixed q(1) "LQ weight on velocity error (surface = 1)";
    real "q_acc" [""] fixed q(2) "LQ weight on acceleration error (surface = 1)";
    real "smc_kc" [""] tunable smc_kc "Linear SMC sliding gain Kc, A(23)";
    real "smc_psi_c" [""] tunable smc_psi_c "Linear SMC boundary layer psi_c, A(23); 1 - Kc/psi_c must lie in (-1, 1)";
    real "beta" [""] tunable beta "DSMC input-gain uncertainty bound beta >= 1, E(3)";
    real "mu" [""] tunable mu "DSMC boundary-layer adjusting gain 0 < mu < 1, E(27)";
    real "dsmc_kc" ["1/s"] tunable dsmc_kc "DSMC sliding gain Kc >= Sigma + 2 eps, E(26)";
    real "phi_sigma" ["1/s"] tunable phi_sigma "DSMC uncertainty bound Sigma of E(26)-(27)";
    real "phi_eps" ["1/s"] tunable phi_eps "DSMC margin epsilon > 0 of E(26)-(27)";
    int "gain_feedforward" [""] fixed gain_feedforward "K_{k+1} in E(25): 0 none, 1 the latest filter gain K_k";
    real "vsf_y" [""] fixed vsf_y "VSF Y = y I, y >= 1, A(31)";
    real "vsf_w_pos" ["m"] fixed vsf_w(0) "VSF design bound W_max on position, A(31)";
    real "vsf_w_vel" ["m/s"] fixed vsf_w(1) "VSF design bound W_max on velocity";
    real "vsf_w_acc" ["m/s2"] fixed vsf_w(2) "VSF design bound W_max on acceleration";
    real "vsf_v" ["m"] fixed vsf_v "VSF design bound V_max on the position measurement";
    real "vsf_psi" ["m"] fixed vsf_psi "VSF output boundary layer psi_f (0: the e-independent part of |H Phi| F_k)";
    real "svsf_gamma_pos" [""] fixed svsf_gamma(0) "SVSF gamma for position, 0 <= gamma < 1, C(17)";
    real "svsf_gamma_vel" [""] fixed svsf_gamma(1) "SVSF gamma for velocity";
    real "svsf_gamma_acc" [""] fixed svsf_gamma(2) "SVSF gamma for acceleration (revised gain), C(29)";
    real "svsf_psi_pos" ["m"] fixed svsf_psi(0) "SVSF boundary layer psi_z for position, C(32)";
    real "svsf_psi_vel" ["m/s"] fixed svsf_psi(1) "SVSF boundary layer psi_z for velocity";
    real "svsf_psi_acc" ["m/s2"] fixed svsf_psi(2) "SVSF boundary layer psi_y for acceleration";
    bool "svsf_revised" [""] fixed svsf_revised "Use the revised SVSF gain for acceleration, C(18)-(33)";
    real "svsf_acc_scale" [""] fixed svsf_acc_scale "Scale of the revised gain C(29) (0: the seed's Ts; a3 < 0 needs more than Ts a3)";
    real "ekf_p0" [""] fixed ekf_p0 "EKF initial covariance P0 = p0 I, D section 4";
    real "ekf_q_pos" ["m2"] fixed ekf_q(0) "EKF process covariance Q on position";
    real "ekf_q_vel" ["m2/s2"] fixed ekf_q(1) "EKF process covariance Q on velocity";
    real "ekf_q_acc" ["m2/s4"] fixed ekf_q(2) "EKF process covariance Q on acceleration";
    real "ekf_r_pos" ["m2"] fixed ekf_r(0) "EKF measurement covariance R on position";
    real "ekf_r_vel" ["m2/s2"] fixed ekf_r(1) "EKF measurement covariance R on velocity (algorithm 4)";
    real "pid_kp" ["rad/(s.m)"] tunable pid(0) "PID proportional gain";
    real "pid_ki" ["rad/(s2.m)"] tunable pid(1) "PID integral gain";
    real "pid_kd" ["rad/m"] tunable pid(2) "PID derivative gain";
    real "pid_filter_hz" ["Hz"] tunable pid(3) "PID second-order derivative-filter cut-off (A: 2.25 Hz)";
    real "spc_p_far" ["rad/(s.m)"] tunable spc(0) "SPC gain when |e| > threshold (B case I: 6980)";
    real "spc_p_near" ["rad/(s.m)"] tunable spc(1) "SPC gain when |e| <= threshold (B case I: 42800)";
    real "spc_threshold" ["m"] tunable spc(2) "SPC switching threshold (B: 5e-4 m)";
    int "velocity_source" [""] fixed velocity_source "Velocity fed to SSMCF / EKF: 0 none (position difference), 1 measured (z_vel), 2 model reference (E Fig. 1)";
    int "reference" [""] fixed reference "Reference: 0 external (xd_* inputs), 1 periodic, 2 sine, 3 quasi-step, 4 constant";
    real "ref_amplitude" ["m"] fixed ref_amplitude "Reference peak position (constant: its value)";
    real "ref_period" ["s"] fixed ref_period "Reference period (periodic, sine) or rise time (quasi-step)";
    real "xhat0_pos" ["m"] fixed xhat0(0) "Initial estimate of position";
    real "xhat0_vel" ["m/s"] fixed xhat0(1) "Initial estimate of velocity";
    real "xhat0_acc" ["m/s2"] fixed xhat0(2) "Initial estimate of acceleration";
    int "input_mode" [""] fixed input_mode "Source of u: 0 the control law, 1 random (uniform +-input_amplitude, C and D's estimation runs), 2 the input u_ext; the filter always runs on the applied u";
    real "input_amplitude" ["rad/s"] fixed input_amplitude "Random input amplitude (input_mode = 1)";
    real "input_hold" ["s"] fixed input_hold "Random input: a new value every input_hold seconds (input_mode = 1)";
    int "input_seed" [""] fixed input_seed "Seed of the random input (input_mode = 1)";
    real "dob_gain" [""] tunable dob_gain "Integral input-disturbance estimate d^ += g C K / (Ts C b^), u = u_law - d^ (model-based algorithms 1-4, 7; 0: off, the seed), 0 <= g <= 1; -1 (start value): the algorithm's default, 0.7 for algorithms 2, 4, 0.3 for 7 and 0 for 1, 3";
    real "friction_comp" ["m/s2"] tunable friction_comp "Coulomb-friction feedforward a3f / M at the reference's velocity reversals (model-based algorithms 1-4, 7; 0: off, the seed; thesis EHA: 46 N / 20 kg = 2.3); -1 (start value): the algorithm's default, 0.4 for algorithms 2, 4 and 0 for 1, 3, 7";
    int "friction_comp_samples" [""] fixed friction_comp_samples "Samples the reversal impulse is spread over (>= 1), so that the pump-speed limit can follow it";
    int "input_delay" [""] fixed input_delay "Samples between u_k and the plant applying it (model-based algorithms 1-4, 7): -1 estimate online (the default; output input_delay_est), 0 Gauss-Seidel master or a target that applies u at once, 1 Jacobi master (OMSimulator, fmpy SSP), up to 3";
    real "u_max" ["rad/s"] tunable u_max "Actuator limit: the command is clipped to |u| <= u_max, and the filter and the disturbance estimate run on the clipped command (anti-windup; PID: conditional integration); default the plant's 3000 rpm pump";
    real "u_slew" ["rad/s2"] tunable u_slew "Slew-rate limit of the command (0: none)";
    real "screen_gate" [""] fixed screen_gate "Measurement screening: a channel whose innovation exceeds screen_gate times the RMS of its accepted innovations is rejected and the estimate coasts on its prediction (0: off; missing values are never used; see output fault); -1 (start value): the algorithm's default, 20, and 50 for algorithm 7";
    real "coast_max" ["s"] fixed coast_max "A channel the estimate needs that stays missing or rejected longer than this takes the loop to the safe state: the pump speed is ramped to zero, which holds the load (fault bit 64)";
});
