//! The value reference of every parameter, fixed once and for all.
//!
//! A reference is how an importer's saved configurations, SSP files and
//! connections name a variable, so a released reference never changes:
//! parameters are not numbered by their position in the core's parameter
//! tables (inserting one there must not renumber the rest). Inputs and
//! outputs have theirs in each adapter's `SIGNALS` rows; parameters have
//! theirs here, by name. Every reference released is listed in
//! modelDescription/value_references.txt, and tests/value_references.rs
//! fails when one of them changes or a variable has none.
//!
//! Adding a parameter: give it the next free reference (the largest one of
//! its model plus one) here, and append the same line to
//! modelDescription/value_references.txt; the test's message names both.
//! Ranges: inputs 1-9, outputs 10-99, parameters from 100.

/// A parameter with no entry in its model's list gets this reference
/// (plus its position), which no released variable uses;
/// tests/value_references.rs refuses it with the line to add.
pub const UNASSIGNED: u32 = 0xffff_0000;

/// The reference of parameter `name` in `list`.
pub fn of(list: &[(&str, u32)], name: &str) -> Option<u32> {
    list.iter().find(|(n, _)| *n == name).map(|&(_, vr)| vr)
}

/// EhaController's parameters.
pub const CONTROLLER: &[(&str, u32)] = &[
    ("Ts", 100),
    ("algorithm", 101),
    ("lin_omega_n2", 102),
    ("lin_two_zeta_omega_n", 103),
    ("lin_gain", 104),
    ("param_set", 105),
    ("a3", 106),
    ("a2", 107),
    ("a11", 108),
    ("a12", 109),
    ("a13", 110),
    ("b", 111),
    ("tanh_lambda", 112),
    ("surface", 113),
    ("c_pos", 114),
    ("c_vel", 115),
    ("c_acc", 116),
    ("q_pos", 117),
    ("q_vel", 118),
    ("q_acc", 119),
    ("smc_kc", 120),
    ("smc_psi_c", 121),
    ("beta", 122),
    ("mu", 123),
    ("dsmc_kc", 124),
    ("phi_sigma", 125),
    ("phi_eps", 126),
    ("gain_feedforward", 127),
    ("vsf_y", 128),
    ("vsf_w_pos", 129),
    ("vsf_w_vel", 130),
    ("vsf_w_acc", 131),
    ("vsf_v", 132),
    ("vsf_psi", 133),
    ("svsf_gamma_pos", 134),
    ("svsf_gamma_vel", 135),
    ("svsf_gamma_acc", 136),
    ("svsf_psi_pos", 137),
    ("svsf_psi_vel", 138),
    ("svsf_psi_acc", 139),
    ("svsf_revised", 140),
    ("svsf_acc_scale", 141),
    ("ekf_p0", 142),
    ("ekf_q_pos", 143),
    ("ekf_q_vel", 144),
    ("ekf_q_acc", 145),
    ("ekf_r_pos", 146),
    ("ekf_r_vel", 147),
    ("pid_kp", 148),
    ("pid_ki", 149),
    ("pid_kd", 150),
    ("pid_filter_hz", 151),
    ("spc_p_far", 152),
    ("spc_p_near", 153),
    ("spc_threshold", 154),
    ("velocity_source", 155),
    ("reference", 156),
    ("ref_amplitude", 157),
    ("ref_period", 158),
    ("xhat0_pos", 159),
    ("xhat0_vel", 160),
    ("xhat0_acc", 161),
    ("input_mode", 162),
    ("input_amplitude", 163),
    ("input_hold", 164),
    ("input_seed", 165),
    ("dob_gain", 166),
    ("friction_comp", 167),
    ("friction_comp_samples", 168),
    ("input_delay", 169),
    ("u_max", 170),
    ("u_slew", 171),
    ("screen_gate", 172),
    ("coast_max", 173),
];

/// EhaPlant's parameters.
pub const PLANT: &[(&str, u32)] = &[
    ("Ts", 100),
    ("model", 101),
    ("integration", 102),
    ("substeps", 103),
    ("seed", 104),
    ("lin_omega_n2", 105),
    ("lin_two_zeta_omega_n", 106),
    ("lin_gain", 107),
    ("param_set", 108),
    ("a3", 109),
    ("a2", 110),
    ("a11", 111),
    ("a12", 112),
    ("a13", 113),
    ("b", 114),
    ("friction", 115),
    ("tanh_lambda", 116),
    ("mass", 117),
    ("area", 118),
    ("displacement", 119),
    ("volume", 120),
    ("bulk_modulus", 121),
    ("leakage", 122),
    ("a1f", 123),
    ("a2f", 124),
    ("a3f", 125),
    ("stiction", 126),
    ("process_noise", 127),
    ("w_pos", 128),
    ("w_vel", 129),
    ("w_acc", 130),
    ("measurement_noise", 131),
    ("v_pos", 132),
    ("v_vel", 133),
    ("quantum", 134),
    ("u_max", 135),
    ("x0_pos", 136),
    ("x0_vel", 137),
    ("x0_acc", 138),
    ("fault_dropout_start", 139),
    ("fault_dropout_duration", 140),
    ("fault_dropout_channels", 141),
    ("fault_freeze_start", 142),
    ("fault_freeze_duration", 143),
    ("fault_freeze_channels", 144),
    ("fault_spike_time", 145),
    ("fault_spike_pos", 146),
    ("fault_spike_vel", 147),
    ("fault_bias_start", 148),
    ("fault_bias_duration", 149),
    ("fault_bias_pos", 150),
    ("fault_bias_vel", 151),
    ("fault_burst_start", 152),
    ("fault_burst_duration", 153),
    ("fault_burst_pos", 154),
    ("fault_burst_vel", 155),
];
