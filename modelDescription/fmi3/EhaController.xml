<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="EhaController" instantiationToken="{74bbee31-4bc0-8468-a3b6-3eec1a8921ca}" description="Sliding-mode controller-filters for an electrohydraulic actuator: SMCF, SSMCF and baselines (EKF, PID, SPC)" generationTool="eha_fmu 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="EhaController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="1/m">
      <BaseUnit m="-1"/>
    </Unit>
    <Unit name="1/m2">
      <BaseUnit m="-2"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="1/s2">
      <BaseUnit s="-2"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000.0"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
      <DisplayUnit name="mm/s2" factor="1000.0"/>
    </Unit>
    <Unit name="m/s3">
      <BaseUnit m="1" s="-3"/>
      <DisplayUnit name="mm/s3" factor="1000.0"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="m2/s2">
      <BaseUnit m="2" s="-2"/>
    </Unit>
    <Unit name="m2/s4">
      <BaseUnit m="2" s="-4"/>
    </Unit>
    <Unit name="rad/(s.m)">
      <BaseUnit m="-1" s="-1" rad="1"/>
    </Unit>
    <Unit name="rad/(s2.m)">
      <BaseUnit m="-1" s="-2" rad="1"/>
    </Unit>
    <Unit name="rad/m">
      <BaseUnit m="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="s/m">
      <BaseUnit m="-1" s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="1/m" unit="1/m"/>
    <Float64Type name="1/m2" unit="1/m2"/>
    <Float64Type name="1/s" unit="1/s"/>
    <Float64Type name="1/s2" unit="1/s2"/>
    <Float64Type name="Hz" unit="Hz"/>
    <Float64Type name="m" unit="m" displayUnit="mm"/>
    <Float64Type name="m/s" unit="m/s" displayUnit="mm/s"/>
    <Float64Type name="m/s2" unit="m/s2" displayUnit="mm/s2"/>
    <Float64Type name="m/s3" unit="m/s3" displayUnit="mm/s3"/>
    <Float64Type name="m2" unit="m2"/>
    <Float64Type name="m2/s2" unit="m2/s2"/>
    <Float64Type name="m2/s4" unit="m2/s4"/>
    <Float64Type name="rad/(s.m)" unit="rad/(s.m)"/>
    <Float64Type name="rad/(s2.m)" unit="rad/(s2.m)"/>
    <Float64Type name="rad/m" unit="rad/m"/>
    <Float64Type name="rad/s" unit="rad/s"/>
    <Float64Type name="rad/s2" unit="rad/s2"/>
    <Float64Type name="s" unit="s"/>
    <Float64Type name="s/m" unit="s/m"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Life cycle: instantiation, initialization, termination, reset, FMU state operations"/>
    <Category name="logStatusWarning" description="Messages with status Warning (on by default)"/>
    <Category name="logStatusDiscard" description="Messages with status Discard, e.g. why a step was discarded (on by default)"/>
    <Category name="logStatusError" description="Messages with status Error (always reported)"/>
    <Category name="logStatusFatal" description="Messages with status Fatal (always reported)"/>
    <Category name="logAll" description="Trace of every FMI function call (verbose)"/>
    <Category name="logFaults" description="Changes of the model&apos;s fault status (output fault): measurements missing or rejected, coasting, safe state, actuator limits"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="8.0" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <!-- index 1 -->
    <Float64 name="z_pos" valueReference="1" declaredType="m" description="Measured position" causality="input" variability="continuous" start="0.0"/>
    <!-- index 2 -->
    <Float64 name="z_vel" valueReference="2" declaredType="m/s" description="Measured velocity (used when velocity_source = 1)" causality="input" variability="continuous" start="0.0"/>
    <!-- index 3 -->
    <Float64 name="xd_pos" valueReference="3" declaredType="m" description="External reference position (reference = 0)" causality="input" variability="continuous" start="0.0"/>
    <!-- index 4 -->
    <Float64 name="xd_vel" valueReference="4" declaredType="m/s" description="External reference velocity (reference = 0)" causality="input" variability="continuous" start="0.0"/>
    <!-- index 5 -->
    <Float64 name="xd_acc" valueReference="5" declaredType="m/s2" description="External reference acceleration (reference = 0)" causality="input" variability="continuous" start="0.0"/>
    <!-- index 6 -->
    <Float64 name="z_acc" valueReference="6" declaredType="m/s2" description="Acceleration feedback (used by algorithm 7, full-state DSMC)" causality="input" variability="continuous" start="0.0"/>
    <!-- index 7 -->
    <Float64 name="u_ext" valueReference="7" declaredType="rad/s" description="Externally applied input (used when input_mode = 2)" causality="input" variability="continuous" start="0.0"/>
    <!-- index 8 -->
    <Boolean name="z_pos_valid" valueReference="8" description="z_pos is a measurement: false (a sensor dropout) makes the controller ignore z_pos, whatever its value (NaN included), and run on its prediction" causality="input" variability="discrete" start="true"/>
    <!-- index 9 -->
    <Boolean name="z_vel_valid" valueReference="9" description="z_vel is a measurement (as z_pos_valid)" causality="input" variability="discrete" start="true"/>
    <!-- index 10 -->
    <Float64 name="u" valueReference="10" declaredType="rad/s" description="Pump-speed command u_k" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 11 -->
    <Float64 name="xhat_pos" valueReference="11" declaredType="m" description="Estimated position x^_{k|k}" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 12 -->
    <Float64 name="xhat_vel" valueReference="12" declaredType="m/s" description="Estimated velocity x^_{k|k}" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 13 -->
    <Float64 name="xhat_acc" valueReference="13" declaredType="m/s2" description="Estimated acceleration x^_{k|k}" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 14 -->
    <Float64 name="ref_pos" valueReference="14" declaredType="m" description="Reference position in use x_{d,k}" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 15 -->
    <Float64 name="ref_vel" valueReference="15" declaredType="m/s" description="Reference velocity in use" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 16 -->
    <Float64 name="ref_acc" valueReference="16" declaredType="m/s2" description="Reference acceleration in use" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 17 -->
    <Float64 name="s" valueReference="17" description="Switching function S_k = C (x_d - x^)" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 18 -->
    <Float64 name="k_pos" valueReference="18" declaredType="m" description="Filter correction K_k, position" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 19 -->
    <Float64 name="k_vel" valueReference="19" declaredType="m/s" description="Filter correction K_k, velocity" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 20 -->
    <Float64 name="k_acc" valueReference="20" declaredType="m/s2" description="Filter correction K_k, acceleration" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 21 -->
    <Float64 name="input_delay_est" valueReference="21" description="Input delay in use, samples between u_k and the plant applying it (input_delay = -1: estimated online; 0 Gauss-Seidel, 1 Jacobi master)" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 22 -->
    <Int32 name="fault" valueReference="22" description="Fault status of the last sample, a bit mask (0: healthy): 1 position missing, 2 velocity missing, 4 position rejected, 8 velocity rejected, 16 coasting on the prediction, 32 frozen sensor, 64 safe state (pump speed ramped to zero), 128 saturated at u_max, 256 slew-rate limited; changes are logged in category logFaults" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 23 -->
    <Int32 name="fault_rejected" valueReference="23" description="Samples so far in which a measurement the algorithm reads was rejected by the screening" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 24 -->
    <Int32 name="fault_missing" valueReference="24" description="Samples so far in which a measurement the algorithm reads was missing (z_*_valid false)" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 25 -->
    <Float64 name="Ts" valueReference="100" declaredType="s" description="Controller sample period" causality="parameter" variability="fixed" initial="exact" start="0.001"/>
    <!-- index 26 -->
    <Int32 name="algorithm" valueReference="101" description="1 SMCF (SMC + VSF, A), 2 SSMCF (Misawa DSMC + SVSF, E), 3 SMC + Kalman filter, 4 DSMC + EKF (B/D), 5 PID, 6 SPC (B Fig. 3), 7 DSMC on the measured full state z_pos, z_vel, z_acc (B&apos;s simulations)" causality="parameter" variability="fixed" initial="exact" start="2"/>
    <!-- index 27 -->
    <Float64 name="lin_omega_n2" valueReference="102" declaredType="1/s2" description="Internal linear model omega_n^2 (algorithms 1, 3), A(47)" causality="parameter" variability="fixed" initial="exact" start="39165.0"/>
    <!-- index 28 -->
    <Float64 name="lin_two_zeta_omega_n" valueReference="103" declaredType="1/s" description="Internal linear model 2 zeta omega_n, A(47)" causality="parameter" variability="fixed" initial="exact" start="39.53"/>
    <!-- index 29 -->
    <Float64 name="lin_gain" valueReference="104" description="Internal linear model input gain, A(47)" causality="parameter" variability="fixed" initial="exact" start="13.1"/>
    <!-- index 30 -->
    <Int32 name="param_set" valueReference="105" description="Internal nonlinear model (algorithms 2, 4): 0 custom (a3..b), 1 thesis, 2 svsf-example, 3 ssmcf-voltage, 4 ssmcf-perturbed" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <!-- index 31 -->
    <Float64 name="a3" valueReference="106" declaredType="1/s" description="Internal nonlinear a3 (param_set = 0)" causality="parameter" variability="fixed" initial="exact" start="-71.0"/>
    <!-- index 32 -->
    <Float64 name="a2" valueReference="107" declaredType="1/s2" description="Internal nonlinear a2 (param_set = 0)" causality="parameter" variability="fixed" initial="exact" start="39000.0"/>
    <!-- index 33 -->
    <Float64 name="a11" valueReference="108" declaredType="1/m" description="Internal nonlinear a11 (param_set = 0)" causality="parameter" variability="fixed" initial="exact" start="2100.0"/>
    <!-- index 34 -->
    <Float64 name="a12" valueReference="109" declaredType="1/m2" description="Internal nonlinear a12 (param_set = 0)" causality="parameter" variability="fixed" initial="exact" start="1610.0"/>
    <!-- index 35 -->
    <Float64 name="a13" valueReference="110" declaredType="m/s3" description="Internal nonlinear a13 (param_set = 0)" causality="parameter" variability="fixed" initial="exact" start="3.5"/>
    <!-- index 36 -->
    <Float64 name="b" valueReference="111" description="Internal nonlinear input gain b (param_set = 0)" causality="parameter" variability="fixed" initial="exact" start="13.1"/>
    <!-- index 37 -->
    <Float64 name="tanh_lambda" valueReference="112" declaredType="s/m" description="Smoothing tanh(lambda x2) of the internal model, C(35)" causality="parameter" variability="fixed" initial="exact" start="100.0"/>
    <!-- index 38 -->
    <Int32 name="surface" valueReference="113" description="Sliding surface: 0 C as given (c_pos, c_vel, c_acc), 1 LQ design from q_pos, q_vel, q_acc by the DARE, B(20)-(35)" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <!-- index 39 -->
    <Float64 name="c_pos" valueReference="114" declaredType="1/s2" description="Switching-function coefficient C1 (surface = 0)" causality="parameter" variability="tunable" initial="exact" start="35.0"/>
    <!-- index 40 -->
    <Float64 name="c_vel" valueReference="115" declaredType="1/s" description="Switching-function coefficient C2 (surface = 0)" causality="parameter" variability="tunable" initial="exact" start="370.0"/>
    <!-- index 41 -->
    <Float64 name="c_acc" valueReference="116" description="Switching-function coefficient C3 (surface = 0)" causality="parameter" variability="tunable" initial="exact" start="1.0"/>
    <!-- index 42 -->
    <Float64 name="q_pos" valueReference="117" description="LQ weight on position error (surface = 1)" causality="parameter" variability="fixed" initial="exact" start="20000000.0"/>
    <!-- index 43 -->
    <Float64 name="q_vel" valueReference="118" description="LQ weight on velocity error (surface = 1)" causality="parameter" variability="fixed" initial="exact" start="1.0"/>
    <!-- index 44 -->
    <Float64 name="q_acc" valueReference="119" description="LQ weight on acceleration error (surface = 1)" causality="parameter" variability="fixed" initial="exact" start="1.0"/>
    <!-- index 45 -->
    <Float64 name="smc_kc" valueReference="120" description="Linear SMC sliding gain Kc, A(23)" causality="parameter" variability="tunable" initial="exact" start="2.7"/>
    <!-- index 46 -->
    <Float64 name="smc_psi_c" valueReference="121" description="Linear SMC boundary layer psi_c, A(23); 1 - Kc/psi_c must lie in (-1, 1)" causality="parameter" variability="tunable" initial="exact" start="10.0"/>
    <!-- index 47 -->
    <Float64 name="beta" valueReference="122" description="DSMC input-gain uncertainty bound beta &gt;= 1, E(3)" causality="parameter" variability="tunable" initial="exact" start="1.06"/>
    <!-- index 48 -->
    <Float64 name="mu" valueReference="123" description="DSMC boundary-layer adjusting gain 0 &lt; mu &lt; 1, E(27)" causality="parameter" variability="tunable" initial="exact" start="0.5"/>
    <!-- index 49 -->
    <Float64 name="dsmc_kc" valueReference="124" declaredType="1/s" description="DSMC sliding gain Kc &gt;= Sigma + 2 eps, E(26)" causality="parameter" variability="tunable" initial="exact" start="125.0"/>
    <!-- index 50 -->
    <Float64 name="phi_sigma" valueReference="125" declaredType="1/s" description="DSMC uncertainty bound Sigma of E(26)-(27)" causality="parameter" variability="tunable" initial="exact" start="121.0"/>
    <!-- index 51 -->
    <Float64 name="phi_eps" valueReference="126" declaredType="1/s" description="DSMC margin epsilon &gt; 0 of E(26)-(27)" causality="parameter" variability="tunable" initial="exact" start="2.0"/>
    <!-- index 52 -->
    <Int32 name="gain_feedforward" valueReference="127" description="K_{k+1} in E(25): 0 none, 1 the latest filter gain K_k" causality="parameter" variability="fixed" initial="exact" start="0"/>
    <!-- index 53 -->
    <Float64 name="vsf_y" valueReference="128" description="VSF Y = y I, y &gt;= 1, A(31)" causality="parameter" variability="fixed" initial="exact" start="1.9"/>
    <!-- index 54 -->
    <Float64 name="vsf_w_pos" valueReference="129" declaredType="m" description="VSF design bound W_max on position, A(31)" causality="parameter" variability="fixed" initial="exact" start="0.001"/>
    <!-- index 55 -->
    <Float64 name="vsf_w_vel" valueReference="130" declaredType="m/s" description="VSF design bound W_max on velocity" causality="parameter" variability="fixed" initial="exact" start="0.001"/>
    <!-- index 56 -->
    <Float64 name="vsf_w_acc" valueReference="131" declaredType="m/s2" description="VSF design bound W_max on acceleration" causality="parameter" variability="fixed" initial="exact" start="0.001"/>
    <!-- index 57 -->
    <Float64 name="vsf_v" valueReference="132" declaredType="m" description="VSF design bound V_max on the position measurement" causality="parameter" variability="fixed" initial="exact" start="0.001"/>
    <!-- index 58 -->
    <Float64 name="vsf_psi" valueReference="133" declaredType="m" description="VSF output boundary layer psi_f (0: the e-independent part of |H Phi| F_k)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 59 -->
    <Float64 name="svsf_gamma_pos" valueReference="134" description="SVSF gamma for position, 0 &lt;= gamma &lt; 1, C(17)" causality="parameter" variability="fixed" initial="exact" start="0.1"/>
    <!-- index 60 -->
    <Float64 name="svsf_gamma_vel" valueReference="135" description="SVSF gamma for velocity" causality="parameter" variability="fixed" initial="exact" start="0.1"/>
    <!-- index 61 -->
    <Float64 name="svsf_gamma_acc" valueReference="136" description="SVSF gamma for acceleration (revised gain), C(29)" causality="parameter" variability="fixed" initial="exact" start="0.1"/>
    <!-- index 62 -->
    <Float64 name="svsf_psi_pos" valueReference="137" declaredType="m" description="SVSF boundary layer psi_z for position, C(32)" causality="parameter" variability="fixed" initial="exact" start="2e-7"/>
    <!-- index 63 -->
    <Float64 name="svsf_psi_vel" valueReference="138" declaredType="m/s" description="SVSF boundary layer psi_z for velocity" causality="parameter" variability="fixed" initial="exact" start="0.0002"/>
    <!-- index 64 -->
    <Float64 name="svsf_psi_acc" valueReference="139" declaredType="m/s2" description="SVSF boundary layer psi_y for acceleration" causality="parameter" variability="fixed" initial="exact" start="0.1"/>
    <!-- index 65 -->
    <Boolean name="svsf_revised" valueReference="140" description="Use the revised SVSF gain for acceleration, C(18)-(33)" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <!-- index 66 -->
    <Float64 name="svsf_acc_scale" valueReference="141" description="Scale of the revised gain C(29) (0: the seed&apos;s Ts; a3 &lt; 0 needs more than Ts a3)" causality="parameter" variability="fixed" initial="exact" start="0.3"/>
    <!-- index 67 -->
    <Float64 name="ekf_p0" valueReference="142" description="EKF initial covariance P0 = p0 I, D section 4" causality="parameter" variability="fixed" initial="exact" start="1.0"/>
    <!-- index 68 -->
    <Float64 name="ekf_q_pos" valueReference="143" declaredType="m2" description="EKF process covariance Q on position" causality="parameter" variability="fixed" initial="exact" start="0.0001"/>
    <!-- index 69 -->
    <Float64 name="ekf_q_vel" valueReference="144" declaredType="m2/s2" description="EKF process covariance Q on velocity" causality="parameter" variability="fixed" initial="exact" start="1e-7"/>
    <!-- index 70 -->
    <Float64 name="ekf_q_acc" valueReference="145" declaredType="m2/s4" description="EKF process covariance Q on acceleration" causality="parameter" variability="fixed" initial="exact" start="0.01"/>
    <!-- index 71 -->
    <Float64 name="ekf_r_pos" valueReference="146" declaredType="m2" description="EKF measurement covariance R on position" causality="parameter" variability="fixed" initial="exact" start="1e-9"/>
    <!-- index 72 -->
    <Float64 name="ekf_r_vel" valueReference="147" declaredType="m2/s2" description="EKF measurement covariance R on velocity (algorithm 4)" causality="parameter" variability="fixed" initial="exact" start="1e-9"/>
    <!-- index 73 -->
    <Float64 name="pid_kp" valueReference="148" declaredType="rad/(s.m)" description="PID proportional gain" causality="parameter" variability="tunable" initial="exact" start="48000.0"/>
    <!-- index 74 -->
    <Float64 name="pid_ki" valueReference="149" declaredType="rad/(s2.m)" description="PID integral gain" causality="parameter" variability="tunable" initial="exact" start="200000.0"/>
    <!-- index 75 -->
    <Float64 name="pid_kd" valueReference="150" declaredType="rad/m" description="PID derivative gain" causality="parameter" variability="tunable" initial="exact" start="12.0"/>
    <!-- index 76 -->
    <Float64 name="pid_filter_hz" valueReference="151" declaredType="Hz" description="PID second-order derivative-filter cut-off (A: 2.25 Hz)" causality="parameter" variability="tunable" initial="exact" start="2.25"/>
    <!-- index 77 -->
    <Float64 name="spc_p_far" valueReference="152" declaredType="rad/(s.m)" description="SPC gain when |e| &gt; threshold (B case I: 6980)" causality="parameter" variability="tunable" initial="exact" start="9900.0"/>
    <!-- index 78 -->
    <Float64 name="spc_p_near" valueReference="153" declaredType="rad/(s.m)" description="SPC gain when |e| &lt;= threshold (B case I: 42800)" causality="parameter" variability="tunable" initial="exact" start="120000.0"/>
    <!-- index 79 -->
    <Float64 name="spc_threshold" valueReference="154" declaredType="m" description="SPC switching threshold (B: 5e-4 m)" causality="parameter" variability="tunable" initial="exact" start="0.0005"/>
    <!-- index 80 -->
    <Int32 name="velocity_source" valueReference="155" description="Velocity fed to SSMCF / EKF: 0 none (position difference), 1 measured (z_vel), 2 model reference (E Fig. 1)" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <!-- index 81 -->
    <Int32 name="reference" valueReference="156" description="Reference: 0 external (xd_* inputs), 1 periodic, 2 sine, 3 quasi-step, 4 constant" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <!-- index 82 -->
    <Float64 name="ref_amplitude" valueReference="157" declaredType="m" description="Reference peak position (constant: its value)" causality="parameter" variability="fixed" initial="exact" start="0.01"/>
    <!-- index 83 -->
    <Float64 name="ref_period" valueReference="158" declaredType="s" description="Reference period (periodic, sine) or rise time (quasi-step)" causality="parameter" variability="fixed" initial="exact" start="4.0"/>
    <!-- index 84 -->
    <Float64 name="xhat0_pos" valueReference="159" declaredType="m" description="Initial estimate of position" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 85 -->
    <Float64 name="xhat0_vel" valueReference="160" declaredType="m/s" description="Initial estimate of velocity" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 86 -->
    <Float64 name="xhat0_acc" valueReference="161" declaredType="m/s2" description="Initial estimate of acceleration" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 87 -->
    <Int32 name="input_mode" valueReference="162" description="Source of u: 0 the control law, 1 random (uniform +-input_amplitude, C and D&apos;s estimation runs), 2 the input u_ext; the filter always runs on the applied u" causality="parameter" variability="fixed" initial="exact" start="0"/>
    <!-- index 88 -->
    <Float64 name="input_amplitude" valueReference="163" declaredType="rad/s" description="Random input amplitude (input_mode = 1)" causality="parameter" variability="fixed" initial="exact" start="100.0"/>
    <!-- index 89 -->
    <Float64 name="input_hold" valueReference="164" declaredType="s" description="Random input: a new value every input_hold seconds (input_mode = 1)" causality="parameter" variability="fixed" initial="exact" start="0.001"/>
    <!-- index 90 -->
    <Int32 name="input_seed" valueReference="165" description="Seed of the random input (input_mode = 1)" causality="parameter" variability="fixed" initial="exact" start="7"/>
    <!-- index 91 -->
    <Float64 name="dob_gain" valueReference="166" description="Integral input-disturbance estimate d^ += g C K / (Ts C b^), u = u_law - d^ (model-based algorithms 1-4, 7; 0: off, the seed), 0 &lt;= g &lt;= 1; -1 (start value): the algorithm&apos;s default, 0.7 for algorithms 2, 4, 0.3 for 7 and 0 for 1, 3" causality="parameter" variability="tunable" initial="exact" start="-1.0"/>
    <!-- index 92 -->
    <Float64 name="friction_comp" valueReference="167" declaredType="m/s2" description="Coulomb-friction feedforward a3f / M at the reference&apos;s velocity reversals (model-based algorithms 1-4, 7; 0: off, the seed; thesis EHA: 46 N / 20 kg = 2.3); -1 (start value): the algorithm&apos;s default, 0.4 for algorithms 2, 4 and 0 for 1, 3, 7" causality="parameter" variability="tunable" initial="exact" start="-1.0"/>
    <!-- index 93 -->
    <Int32 name="friction_comp_samples" valueReference="168" description="Samples the reversal impulse is spread over (&gt;= 1), so that the pump-speed limit can follow it" causality="parameter" variability="fixed" initial="exact" start="2"/>
    <!-- index 94 -->
    <Int32 name="input_delay" valueReference="169" description="Samples between u_k and the plant applying it (model-based algorithms 1-4, 7): -1 estimate online (the default; output input_delay_est), 0 Gauss-Seidel master or a target that applies u at once, 1 Jacobi master (OMSimulator, fmpy SSP), up to 3" causality="parameter" variability="fixed" initial="exact" start="-1"/>
    <!-- index 95 -->
    <Float64 name="u_max" valueReference="170" declaredType="rad/s" description="Actuator limit: the command is clipped to |u| &lt;= u_max, and the filter and the disturbance estimate run on the clipped command (anti-windup; PID: conditional integration); default the plant&apos;s 3000 rpm pump" causality="parameter" variability="tunable" initial="exact" start="314.1592653589793"/>
    <!-- index 96 -->
    <Float64 name="u_slew" valueReference="171" declaredType="rad/s2" description="Slew-rate limit of the command (0: none)" causality="parameter" variability="tunable" initial="exact" start="0.0"/>
    <!-- index 97 -->
    <Float64 name="screen_gate" valueReference="172" description="Measurement screening: a channel whose innovation exceeds screen_gate times the RMS of its accepted innovations is rejected and the estimate coasts on its prediction (0: off; missing values are never used; see output fault); -1 (start value): the algorithm&apos;s default, 20, and 50 for algorithm 7" causality="parameter" variability="fixed" initial="exact" start="-1.0"/>
    <!-- index 98 -->
    <Float64 name="coast_max" valueReference="173" declaredType="s" description="A channel the estimate needs that stays missing or rejected longer than this takes the loop to the safe state: the pump speed is ramped to zero, which holds the load (fault bit 64)" causality="parameter" variability="fixed" initial="exact" start="1.0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="" dependenciesKind=""/>
    <Output valueReference="11" dependencies="" dependenciesKind=""/>
    <Output valueReference="12" dependencies="" dependenciesKind=""/>
    <Output valueReference="13" dependencies="" dependenciesKind=""/>
    <Output valueReference="14" dependencies="" dependenciesKind=""/>
    <Output valueReference="15" dependencies="" dependenciesKind=""/>
    <Output valueReference="16" dependencies="" dependenciesKind=""/>
    <Output valueReference="17" dependencies="" dependenciesKind=""/>
    <Output valueReference="18" dependencies="" dependenciesKind=""/>
    <Output valueReference="19" dependencies="" dependenciesKind=""/>
    <Output valueReference="20" dependencies="" dependenciesKind=""/>
    <Output valueReference="21" dependencies="" dependenciesKind=""/>
    <Output valueReference="22" dependencies="" dependenciesKind=""/>
    <Output valueReference="23" dependencies="" dependenciesKind=""/>
    <Output valueReference="24" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="10" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="11" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="12" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="13" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="14" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="15" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="16" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="17" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="18" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="19" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="20" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="21" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="22" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="23" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="24" dependencies="" dependenciesKind=""/>
  </ModelStructure>
</fmiModelDescription>
