<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="EhaController" guid="{74bbee31-4bc0-8468-a3b6-3eec1a8921ca}" description="Sliding-mode controller-filters for an electrohydraulic actuator: SMCF, SSMCF and baselines (EKF, PID, SPC)" generationTool="eha_fmu 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="EhaController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="m/s3">
      <BaseUnit m="1" s="-3"/>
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
    <!-- index 1 -->
    <ScalarVariable name="z_pos" valueReference="1" description="Measured position" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="z_vel" valueReference="2" description="Measured velocity (used when velocity_source = 1)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="xd_pos" valueReference="3" description="External reference position (reference = 0)" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="xd_vel" valueReference="4" description="External reference velocity (reference = 0)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="xd_acc" valueReference="5" description="External reference acceleration (reference = 0)" causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="z_acc" valueReference="6" description="Acceleration feedback (used by algorithm 7, full-state DSMC)" causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="u_ext" valueReference="7" description="Externally applied input (used when input_mode = 2)" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="z_pos_valid" valueReference="8" description="z_pos is a measurement: false (a sensor dropout) makes the controller ignore z_pos, whatever its value (NaN included), and run on its prediction" causality="input" variability="discrete">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="z_vel_valid" valueReference="9" description="z_vel is a measurement (as z_pos_valid)" causality="input" variability="discrete">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="u" valueReference="10" description="Pump-speed command u_k" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="xhat_pos" valueReference="11" description="Estimated position x^_{k|k}" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="xhat_vel" valueReference="12" description="Estimated velocity x^_{k|k}" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="xhat_acc" valueReference="13" description="Estimated acceleration x^_{k|k}" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="ref_pos" valueReference="14" description="Reference position in use x_{d,k}" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="ref_vel" valueReference="15" description="Reference velocity in use" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="ref_acc" valueReference="16" description="Reference acceleration in use" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="s" valueReference="17" description="Switching function S_k = C (x_d - x^)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="k_pos" valueReference="18" description="Filter correction K_k, position" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="k_vel" valueReference="19" description="Filter correction K_k, velocity" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="k_acc" valueReference="20" description="Filter correction K_k, acceleration" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="input_delay_est" valueReference="21" description="Input delay in use, samples between u_k and the plant applying it (input_delay = -1: estimated online; 0 Gauss-Seidel, 1 Jacobi master)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="fault" valueReference="22" description="Fault status of the last sample, a bit mask (0: healthy): 1 position missing, 2 velocity missing, 4 position rejected, 8 velocity rejected, 16 coasting on the prediction, 32 frozen sensor, 64 safe state (pump speed ramped to zero), 128 saturated at u_max, 256 slew-rate limited; changes are logged in category logFaults" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="fault_rejected" valueReference="23" description="Samples so far in which a measurement the algorithm reads was rejected by the screening" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="fault_missing" valueReference="24" description="Samples so far in which a measurement the algorithm reads was missing (z_*_valid false)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="Ts" valueReference="100" description="Controller sample period" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.001"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="algorithm" valueReference="101" description="1 SMCF (SMC + VSF, A), 2 SSMCF (Misawa DSMC + SVSF, E), 3 SMC + Kalman filter, 4 DSMC + EKF (B/D), 5 PID, 6 SPC (B Fig. 3), 7 DSMC on the measured full state z_pos, z_vel, z_acc (B&apos;s simulations)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="2"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="lin_omega_n2" valueReference="102" description="Internal linear model omega_n^2 (algorithms 1, 3), A(47)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" start="39165.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="lin_two_zeta_omega_n" valueReference="103" description="Internal linear model 2 zeta omega_n, A(47)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="39.53"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="lin_gain" valueReference="104" description="Internal linear model input gain, A(47)" causality="parameter" variability="fixed" initial="exact">
      <Real start="13.1"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="param_set" valueReference="105" description="Internal nonlinear model (algorithms 2, 4): 0 custom (a3..b), 1 thesis, 2 svsf-example, 3 ssmcf-voltage, 4 ssmcf-perturbed" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="a3" valueReference="106" description="Internal nonlinear a3 (param_set = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="-71.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="a2" valueReference="107" description="Internal nonlinear a2 (param_set = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" start="39000.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="a11" valueReference="108" description="Internal nonlinear a11 (param_set = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/m" start="2100.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="a12" valueReference="109" description="Internal nonlinear a12 (param_set = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/m2" start="1610.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="a13" valueReference="110" description="Internal nonlinear a13 (param_set = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s3" start="3.5"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="b" valueReference="111" description="Internal nonlinear input gain b (param_set = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real start="13.1"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="tanh_lambda" valueReference="112" description="Smoothing tanh(lambda x2) of the internal model, C(35)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s/m" start="100.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="surface" valueReference="113" description="Sliding surface: 0 C as given (c_pos, c_vel, c_acc), 1 LQ design from q_pos, q_vel, q_acc by the DARE, B(20)-(35)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="c_pos" valueReference="114" description="Switching-function coefficient C1 (surface = 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s2" start="35.0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="c_vel" valueReference="115" description="Switching-function coefficient C2 (surface = 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" start="370.0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="c_acc" valueReference="116" description="Switching-function coefficient C3 (surface = 0)" causality="parameter" variability="tunable" initial="exact">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="q_pos" valueReference="117" description="LQ weight on position error (surface = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="20000000.0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="q_vel" valueReference="118" description="LQ weight on velocity error (surface = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="q_acc" valueReference="119" description="LQ weight on acceleration error (surface = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="smc_kc" valueReference="120" description="Linear SMC sliding gain Kc, A(23)" causality="parameter" variability="tunable" initial="exact">
      <Real start="2.7"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="smc_psi_c" valueReference="121" description="Linear SMC boundary layer psi_c, A(23); 1 - Kc/psi_c must lie in (-1, 1)" causality="parameter" variability="tunable" initial="exact">
      <Real start="10.0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="beta" valueReference="122" description="DSMC input-gain uncertainty bound beta &gt;= 1, E(3)" causality="parameter" variability="tunable" initial="exact">
      <Real start="1.06"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="mu" valueReference="123" description="DSMC boundary-layer adjusting gain 0 &lt; mu &lt; 1, E(27)" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.5"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="dsmc_kc" valueReference="124" description="DSMC sliding gain Kc &gt;= Sigma + 2 eps, E(26)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" start="125.0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="phi_sigma" valueReference="125" description="DSMC uncertainty bound Sigma of E(26)-(27)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" start="121.0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="phi_eps" valueReference="126" description="DSMC margin epsilon &gt; 0 of E(26)-(27)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" start="2.0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="gain_feedforward" valueReference="127" description="K_{k+1} in E(25): 0 none, 1 the latest filter gain K_k" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="vsf_y" valueReference="128" description="VSF Y = y I, y &gt;= 1, A(31)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.9"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="vsf_w_pos" valueReference="129" description="VSF design bound W_max on position, A(31)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.001"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="vsf_w_vel" valueReference="130" description="VSF design bound W_max on velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.001"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="vsf_w_acc" valueReference="131" description="VSF design bound W_max on acceleration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0.001"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="vsf_v" valueReference="132" description="VSF design bound V_max on the position measurement" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.001"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="vsf_psi" valueReference="133" description="VSF output boundary layer psi_f (0: the e-independent part of |H Phi| F_k)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="svsf_gamma_pos" valueReference="134" description="SVSF gamma for position, 0 &lt;= gamma &lt; 1, C(17)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="svsf_gamma_vel" valueReference="135" description="SVSF gamma for velocity" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="svsf_gamma_acc" valueReference="136" description="SVSF gamma for acceleration (revised gain), C(29)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="svsf_psi_pos" valueReference="137" description="SVSF boundary layer psi_z for position, C(32)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="2e-7"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="svsf_psi_vel" valueReference="138" description="SVSF boundary layer psi_z for velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0002"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="svsf_psi_acc" valueReference="139" description="SVSF boundary layer psi_y for acceleration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0.1"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="svsf_revised" valueReference="140" description="Use the revised SVSF gain for acceleration, C(18)-(33)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="svsf_acc_scale" valueReference="141" description="Scale of the revised gain C(29) (0: the seed&apos;s Ts; a3 &lt; 0 needs more than Ts a3)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.3"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="ekf_p0" valueReference="142" description="EKF initial covariance P0 = p0 I, D section 4" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="ekf_q_pos" valueReference="143" description="EKF process covariance Q on position" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m2" start="0.0001"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="ekf_q_vel" valueReference="144" description="EKF process covariance Q on velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m2/s2" start="1e-7"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="ekf_q_acc" valueReference="145" description="EKF process covariance Q on acceleration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m2/s4" start="0.01"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="ekf_r_pos" valueReference="146" description="EKF measurement covariance R on position" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m2" start="1e-9"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="ekf_r_vel" valueReference="147" description="EKF measurement covariance R on velocity (algorithm 4)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m2/s2" start="1e-9"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="pid_kp" valueReference="148" description="PID proportional gain" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/(s.m)" start="48000.0"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="pid_ki" valueReference="149" description="PID integral gain" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/(s2.m)" start="200000.0"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="pid_kd" valueReference="150" description="PID derivative gain" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/m" start="12.0"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="pid_filter_hz" valueReference="151" description="PID second-order derivative-filter cut-off (A: 2.25 Hz)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="Hz" start="2.25"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="spc_p_far" valueReference="152" description="SPC gain when |e| &gt; threshold (B case I: 6980)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/(s.m)" start="9900.0"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="spc_p_near" valueReference="153" description="SPC gain when |e| &lt;= threshold (B case I: 42800)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/(s.m)" start="120000.0"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="spc_threshold" valueReference="154" description="SPC switching threshold (B: 5e-4 m)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" start="0.0005"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="velocity_source" valueReference="155" description="Velocity fed to SSMCF / EKF: 0 none (position difference), 1 measured (z_vel), 2 model reference (E Fig. 1)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="reference" valueReference="156" description="Reference: 0 external (xd_* inputs), 1 periodic, 2 sine, 3 quasi-step, 4 constant" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="ref_amplitude" valueReference="157" description="Reference peak position (constant: its value)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.01"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="ref_period" valueReference="158" description="Reference period (periodic, sine) or rise time (quasi-step)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="4.0"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="xhat0_pos" valueReference="159" description="Initial estimate of position" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="xhat0_vel" valueReference="160" description="Initial estimate of velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="xhat0_acc" valueReference="161" description="Initial estimate of acceleration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="input_mode" valueReference="162" description="Source of u: 0 the control law, 1 random (uniform +-input_amplitude, C and D&apos;s estimation runs), 2 the input u_ext; the filter always runs on the applied u" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="input_amplitude" valueReference="163" description="Random input amplitude (input_mode = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="100.0"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="input_hold" valueReference="164" description="Random input: a new value every input_hold seconds (input_mode = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.001"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="input_seed" valueReference="165" description="Seed of the random input (input_mode = 1)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="7"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="dob_gain" valueReference="166" description="Integral input-disturbance estimate d^ += g C K / (Ts C b^), u = u_law - d^ (model-based algorithms 1-4, 7; 0: off, the seed), 0 &lt;= g &lt;= 1; -1 (start value): the algorithm&apos;s default, 0.7 for algorithms 2, 4, 0.3 for 7 and 0 for 1, 3" causality="parameter" variability="tunable" initial="exact">
      <Real start="-1.0"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="friction_comp" valueReference="167" description="Coulomb-friction feedforward a3f / M at the reference&apos;s velocity reversals (model-based algorithms 1-4, 7; 0: off, the seed; thesis EHA: 46 N / 20 kg = 2.3); -1 (start value): the algorithm&apos;s default, 0.4 for algorithms 2, 4 and 0 for 1, 3, 7" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s2" start="-1.0"/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="friction_comp_samples" valueReference="168" description="Samples the reversal impulse is spread over (&gt;= 1), so that the pump-speed limit can follow it" causality="parameter" variability="fixed" initial="exact">
      <Integer start="2"/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="input_delay" valueReference="169" description="Samples between u_k and the plant applying it (model-based algorithms 1-4, 7): -1 estimate online (the default; output input_delay_est), 0 Gauss-Seidel master or a target that applies u at once, 1 Jacobi master (OMSimulator, fmpy SSP), up to 3" causality="parameter" variability="fixed" initial="exact">
      <Integer start="-1"/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="u_max" valueReference="170" description="Actuator limit: the command is clipped to |u| &lt;= u_max, and the filter and the disturbance estimate run on the clipped command (anti-windup; PID: conditional integration); default the plant&apos;s 3000 rpm pump" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/s" start="314.1592653589793"/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="u_slew" valueReference="171" description="Slew-rate limit of the command (0: none)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="screen_gate" valueReference="172" description="Measurement screening: a channel whose innovation exceeds screen_gate times the RMS of its accepted innovations is rejected and the estimate coasts on its prediction (0: off; missing values are never used; see output fault); -1 (start value): the algorithm&apos;s default, 20, and 50 for algorithm 7" causality="parameter" variability="fixed" initial="exact">
      <Real start="-1.0"/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="coast_max" valueReference="173" description="A channel the estimate needs that stays missing or rejected longer than this takes the loop to the safe state: the pump speed is ramped to zero, which holds the load (fault bit 64)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="1.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="10" dependencies="" dependenciesKind=""/>
      <Unknown index="11" dependencies="" dependenciesKind=""/>
      <Unknown index="12" dependencies="" dependenciesKind=""/>
      <Unknown index="13" dependencies="" dependenciesKind=""/>
      <Unknown index="14" dependencies="" dependenciesKind=""/>
      <Unknown index="15" dependencies="" dependenciesKind=""/>
      <Unknown index="16" dependencies="" dependenciesKind=""/>
      <Unknown index="17" dependencies="" dependenciesKind=""/>
      <Unknown index="18" dependencies="" dependenciesKind=""/>
      <Unknown index="19" dependencies="" dependenciesKind=""/>
      <Unknown index="20" dependencies="" dependenciesKind=""/>
      <Unknown index="21" dependencies="" dependenciesKind=""/>
      <Unknown index="22" dependencies="" dependenciesKind=""/>
      <Unknown index="23" dependencies="" dependenciesKind=""/>
      <Unknown index="24" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10" dependencies="" dependenciesKind=""/>
      <Unknown index="11" dependencies="" dependenciesKind=""/>
      <Unknown index="12" dependencies="" dependenciesKind=""/>
      <Unknown index="13" dependencies="" dependenciesKind=""/>
      <Unknown index="14" dependencies="" dependenciesKind=""/>
      <Unknown index="15" dependencies="" dependenciesKind=""/>
      <Unknown index="16" dependencies="" dependenciesKind=""/>
      <Unknown index="17" dependencies="" dependenciesKind=""/>
      <Unknown index="18" dependencies="" dependenciesKind=""/>
      <Unknown index="19" dependencies="" dependenciesKind=""/>
      <Unknown index="20" dependencies="" dependenciesKind=""/>
      <Unknown index="21" dependencies="" dependenciesKind=""/>
      <Unknown index="22" dependencies="" dependenciesKind=""/>
      <Unknown index="23" dependencies="" dependenciesKind=""/>
      <Unknown index="24" dependencies="" dependenciesKind=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
