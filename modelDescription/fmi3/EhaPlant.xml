<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="EhaPlant" instantiationToken="{a035a4d5-8556-82d5-8e9e-74df197dd8b6}" description="Electrohydraulic actuator: linear, nonlinear reduced or physical model with noise, encoder quantisation, pump saturation, injectable sensor faults (dropout, freeze, spike, bias, noise burst) and a load port (external force in, pressure and hydraulic force out, stroke end stops)" generationTool="eha_fmu 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="EhaPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N.s2/m2">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N/s">
      <BaseUnit kg="1" m="1" s="-3"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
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
    <Unit name="m3">
      <BaseUnit m="3"/>
    </Unit>
    <Unit name="m3/(s.Pa)">
      <BaseUnit kg="-1" m="4" s="1"/>
    </Unit>
    <Unit name="m3/rad">
      <BaseUnit m="3" rad="-1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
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
    <Float64Type name="N" unit="N"/>
    <Float64Type name="N.s/m" unit="N.s/m"/>
    <Float64Type name="N.s2/m2" unit="N.s2/m2"/>
    <Float64Type name="N/m" unit="N/m"/>
    <Float64Type name="N/s" unit="N/s"/>
    <Float64Type name="Pa" unit="Pa"/>
    <Float64Type name="kg" unit="kg"/>
    <Float64Type name="m" unit="m" displayUnit="mm"/>
    <Float64Type name="m/s" unit="m/s" displayUnit="mm/s"/>
    <Float64Type name="m/s2" unit="m/s2" displayUnit="mm/s2"/>
    <Float64Type name="m/s3" unit="m/s3" displayUnit="mm/s3"/>
    <Float64Type name="m2" unit="m2"/>
    <Float64Type name="m3" unit="m3"/>
    <Float64Type name="m3/(s.Pa)" unit="m3/(s.Pa)"/>
    <Float64Type name="m3/rad" unit="m3/rad"/>
    <Float64Type name="rad/s" unit="rad/s"/>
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
    <Float64 name="u" valueReference="1" declaredType="rad/s" description="Pump-speed command" causality="input" variability="continuous" start="0.0"/>
    <!-- index 2 -->
    <Float64 name="x_pos" valueReference="10" declaredType="m" description="True position" causality="output" variability="continuous" initial="calculated"/>
    <!-- index 3 -->
    <Float64 name="x_vel" valueReference="11" declaredType="m/s" description="True velocity" causality="output" variability="continuous" initial="calculated"/>
    <!-- index 4 -->
    <Float64 name="x_acc" valueReference="12" declaredType="m/s2" description="True acceleration" causality="output" variability="continuous" initial="calculated"/>
    <!-- index 5 -->
    <Float64 name="z_pos" valueReference="13" declaredType="m" description="Measured position (noise, encoder quantisation), held between samples" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 6 -->
    <Float64 name="z_vel" valueReference="14" declaredType="m/s" description="Measured velocity (noise), held between samples" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 7 -->
    <Boolean name="z_pos_valid" valueReference="15" description="z_pos is a measurement (false during an injected dropout, when z_pos is NaN); connect to the controller&apos;s z_pos_valid" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 8 -->
    <Boolean name="z_vel_valid" valueReference="16" description="z_vel is a measurement (as z_pos_valid)" causality="output" variability="discrete" initial="calculated"/>
    <!-- index 9 -->
    <Float64 name="f_ext" valueReference="2" declaredType="N" description="External force on the load, positive in +x, held over the step (physical model only: a non-zero f_ext on model 1 or 2 is refused at doStep); the test load load_* is added to it" causality="input" variability="continuous" start="0.0"/>
    <!-- index 10 -->
    <Float64 name="dp" valueReference="17" declaredType="Pa" description="Chamber pressure difference dP (physical model&apos;s state; 0 for models 1 and 2, which have no pressure state)" causality="output" variability="continuous" initial="calculated"/>
    <!-- index 11 -->
    <Float64 name="f_hyd" valueReference="18" declaredType="N" description="Hydraulic force A dP on the load (0 for models 1 and 2, as dp)" causality="output" variability="continuous" initial="calculated"/>
    <!-- index 12 -->
    <Float64 name="Ts" valueReference="100" declaredType="s" description="Sample period: process noise enters and sensors are read once per Ts" causality="parameter" variability="fixed" initial="exact" start="0.001"/>
    <!-- index 13 -->
    <Int32 name="model" valueReference="101" description="Plant model: 1 linear (2.1), 2 nonlinear reduced (2.3), 3 physical (SPEC 2.3)" causality="parameter" variability="fixed" initial="exact" start="3"/>
    <!-- index 14 -->
    <Int32 name="integration" valueReference="102" description="1 faithful continuous time (exact ZOH / RK4 substeps), 2 the seed&apos;s forward-Euler map at Ts" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <!-- index 15 -->
    <Int32 name="substeps" valueReference="103" description="RK4 substeps per Ts (faithful integration; 4 moves the default loop&apos;s position by &lt; 4e-8 m from 40, and keeps h = Ts/2 on the substep grid)" causality="parameter" variability="fixed" initial="exact" start="4"/>
    <!-- index 16 -->
    <Int32 name="seed" valueReference="104" description="Seed of the noise generator" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <!-- index 17 -->
    <Float64 name="lin_omega_n2" valueReference="105" declaredType="1/s2" description="Linear model omega_n^2, A(47)" causality="parameter" variability="fixed" initial="exact" start="39165.0"/>
    <!-- index 18 -->
    <Float64 name="lin_two_zeta_omega_n" valueReference="106" declaredType="1/s" description="Linear model 2 zeta omega_n, A(47)" causality="parameter" variability="fixed" initial="exact" start="39.53"/>
    <!-- index 19 -->
    <Float64 name="lin_gain" valueReference="107" description="Linear model input gain, A(47)" causality="parameter" variability="fixed" initial="exact" start="13.1"/>
    <!-- index 20 -->
    <Int32 name="param_set" valueReference="108" description="Nonlinear coefficients: 0 custom (a3..b below), 1 thesis (2.3), 2 svsf-example (C), 3 ssmcf-voltage E(46), 4 ssmcf-perturbed (E, +20 %)" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <!-- index 21 -->
    <Float64 name="a3" valueReference="109" declaredType="1/s" description="Nonlinear a3 (param_set = 0)" causality="parameter" variability="fixed" initial="exact" start="-71.0"/>
    <!-- index 22 -->
    <Float64 name="a2" valueReference="110" declaredType="1/s2" description="Nonlinear a2 (param_set = 0)" causality="parameter" variability="fixed" initial="exact" start="39000.0"/>
    <!-- index 23 -->
    <Float64 name="a11" valueReference="111" declaredType="1/m" description="Nonlinear a11 (param_set = 0)" causality="parameter" variability="fixed" initial="exact" start="2100.0"/>
    <!-- index 24 -->
    <Float64 name="a12" valueReference="112" declaredType="1/m2" description="Nonlinear a12 (param_set = 0)" causality="parameter" variability="fixed" initial="exact" start="1610.0"/>
    <!-- index 25 -->
    <Float64 name="a13" valueReference="113" declaredType="m/s3" description="Nonlinear a13 (param_set = 0)" causality="parameter" variability="fixed" initial="exact" start="3.5"/>
    <!-- index 26 -->
    <Float64 name="b" valueReference="114" description="Nonlinear input gain b (param_set = 0)" causality="parameter" variability="fixed" initial="exact" start="13.1"/>
    <!-- index 27 -->
    <Int32 name="friction" valueReference="115" description="Coulomb term of the reduced model: 0 sign (plant truth), 1 tanh(lambda x2)" causality="parameter" variability="fixed" initial="exact" start="0"/>
    <!-- index 28 -->
    <Float64 name="tanh_lambda" valueReference="116" declaredType="s/m" description="lambda of tanh(lambda x2), C(35)" causality="parameter" variability="fixed" initial="exact" start="100.0"/>
    <!-- index 29 -->
    <Float64 name="mass" valueReference="117" declaredType="kg" description="Physical model: load mass M" causality="parameter" variability="fixed" initial="exact" start="20.0"/>
    <!-- index 30 -->
    <Float64 name="area" valueReference="118" declaredType="m2" description="Physical model: piston area A" causality="parameter" variability="fixed" initial="exact" start="0.0005051"/>
    <!-- index 31 -->
    <Float64 name="displacement" valueReference="119" declaredType="m3/rad" description="Physical model: pump displacement Dp" causality="parameter" variability="fixed" initial="exact" start="1.6925e-7"/>
    <!-- index 32 -->
    <Float64 name="volume" valueReference="120" declaredType="m3" description="Physical model: chamber volume V0" causality="parameter" variability="fixed" initial="exact" start="6.85e-5"/>
    <!-- index 33 -->
    <Float64 name="bulk_modulus" valueReference="121" declaredType="Pa" description="Physical model: effective bulk modulus beta_e" causality="parameter" variability="fixed" initial="exact" start="210000000.0"/>
    <!-- index 34 -->
    <Float64 name="leakage" valueReference="122" declaredType="m3/(s.Pa)" description="Physical model: leakage coefficient xi + L/2" causality="parameter" variability="fixed" initial="exact" start="5e-13"/>
    <!-- index 35 -->
    <Float64 name="a1f" valueReference="123" declaredType="N.s2/m2" description="Physical model: friction fit a1f" causality="parameter" variability="fixed" initial="exact" start="21000.0"/>
    <!-- index 36 -->
    <Float64 name="a2f" valueReference="124" declaredType="N.s/m" description="Physical model: friction fit a2f (negative: Stribeck slope)" causality="parameter" variability="fixed" initial="exact" start="-1450.0"/>
    <!-- index 37 -->
    <Float64 name="a3f" valueReference="125" declaredType="N" description="Physical model: Coulomb friction a3f (also the breakaway force)" causality="parameter" variability="fixed" initial="exact" start="46.0"/>
    <!-- index 38 -->
    <Boolean name="stiction" valueReference="126" description="Physical model: stick while |v| &lt; 1e-6 m/s and |A dP| &lt;= a3f" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <!-- index 39 -->
    <Int32 name="process_noise" valueReference="127" description="Process noise: 0 none, 1 uniform, 2 Gaussian (sigma = bound/3, clipped)" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <!-- index 40 -->
    <Float64 name="w_pos" valueReference="128" declaredType="m" description="Process-noise bound on position per sample" causality="parameter" variability="fixed" initial="exact" start="1e-8"/>
    <!-- index 41 -->
    <Float64 name="w_vel" valueReference="129" declaredType="m/s" description="Process-noise bound on velocity per sample" causality="parameter" variability="fixed" initial="exact" start="1e-6"/>
    <!-- index 42 -->
    <Float64 name="w_acc" valueReference="130" declaredType="m/s2" description="Process-noise bound on acceleration per sample" causality="parameter" variability="fixed" initial="exact" start="0.001"/>
    <!-- index 43 -->
    <Int32 name="measurement_noise" valueReference="131" description="Sensor noise: 0 none, 1 uniform, 2 Gaussian (sigma = bound/3, clipped)" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <!-- index 44 -->
    <Float64 name="v_pos" valueReference="132" declaredType="m" description="Position-sensor noise bound" causality="parameter" variability="fixed" initial="exact" start="1e-7"/>
    <!-- index 45 -->
    <Float64 name="v_vel" valueReference="133" declaredType="m/s" description="Velocity-sensor noise bound" causality="parameter" variability="fixed" initial="exact" start="0.0001"/>
    <!-- index 46 -->
    <Float64 name="quantum" valueReference="134" declaredType="m" description="Encoder resolution (0: none; the seed&apos;s rig: 50 nm)" causality="parameter" variability="fixed" initial="exact" start="5e-8"/>
    <!-- index 47 -->
    <Float64 name="u_max" valueReference="135" declaredType="rad/s" description="Pump-speed saturation |u| &lt;= u_max (default 3000 rpm = 314.16 rad/s)" causality="parameter" variability="tunable" initial="exact" start="314.1592653589793"/>
    <!-- index 48 -->
    <Float64 name="x0_pos" valueReference="136" declaredType="m" description="Initial position" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 49 -->
    <Float64 name="x0_vel" valueReference="137" declaredType="m/s" description="Initial velocity" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 50 -->
    <Float64 name="x0_acc" valueReference="138" declaredType="m/s2" description="Initial acceleration" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 51 -->
    <Float64 name="fault_dropout_start" valueReference="139" declaredType="s" description="Injected sensor dropout: start (simulation time); the channels output NaN and z_*_valid = false" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 52 -->
    <Float64 name="fault_dropout_duration" valueReference="140" declaredType="s" description="Injected sensor dropout: duration (0: none; e.g. 1e9: for good)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 53 -->
    <Int32 name="fault_dropout_channels" valueReference="141" description="Injected sensor dropout: 1 position, 2 velocity, 3 both" causality="parameter" variability="fixed" initial="exact" start="3"/>
    <!-- index 54 -->
    <Float64 name="fault_freeze_start" valueReference="142" declaredType="s" description="Injected sensor freeze: start; the channels hold the value output just before it" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 55 -->
    <Float64 name="fault_freeze_duration" valueReference="143" declaredType="s" description="Injected sensor freeze: duration (0: none)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 56 -->
    <Int32 name="fault_freeze_channels" valueReference="144" description="Injected sensor freeze: 1 position, 2 velocity, 3 both" causality="parameter" variability="fixed" initial="exact" start="3"/>
    <!-- index 57 -->
    <Float64 name="fault_spike_time" valueReference="145" declaredType="s" description="Injected spike: at the first sample instant at or after this time, for one sample" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 58 -->
    <Float64 name="fault_spike_pos" valueReference="146" declaredType="m" description="Injected spike: added to the position measurement (0: none)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 59 -->
    <Float64 name="fault_spike_vel" valueReference="147" declaredType="m/s" description="Injected spike: added to the velocity measurement (0: none)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 60 -->
    <Float64 name="fault_bias_start" valueReference="148" declaredType="s" description="Injected sensor bias: start" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 61 -->
    <Float64 name="fault_bias_duration" valueReference="149" declaredType="s" description="Injected sensor bias: duration (0: none)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 62 -->
    <Float64 name="fault_bias_pos" valueReference="150" declaredType="m" description="Injected sensor bias on the position" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 63 -->
    <Float64 name="fault_bias_vel" valueReference="151" declaredType="m/s" description="Injected sensor bias on the velocity" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 64 -->
    <Float64 name="fault_burst_start" valueReference="152" declaredType="s" description="Injected noise burst: start" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 65 -->
    <Float64 name="fault_burst_duration" valueReference="153" declaredType="s" description="Injected noise burst: duration (0: none)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 66 -->
    <Float64 name="fault_burst_pos" valueReference="154" declaredType="m" description="Injected noise burst: uniform noise bound on the position" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 67 -->
    <Float64 name="fault_burst_vel" valueReference="155" declaredType="m/s" description="Injected noise burst: uniform noise bound on the velocity" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 68 -->
    <Float64 name="load_step_force" valueReference="156" declaredType="N" description="Test load added to f_ext (physical model only): step force, positive in +x (0: none)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 69 -->
    <Float64 name="load_step_time" valueReference="157" declaredType="s" description="Test load: time of the step (simulation time)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 70 -->
    <Float64 name="load_ramp_rate" valueReference="158" declaredType="N/s" description="Test load: ramp rate, from load_ramp_start for load_ramp_duration, then held (0: none)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 71 -->
    <Float64 name="load_ramp_start" valueReference="159" declaredType="s" description="Test load: start of the ramp" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 72 -->
    <Float64 name="load_ramp_duration" valueReference="160" declaredType="s" description="Test load: duration of the ramp (the force is held after it)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 73 -->
    <Float64 name="load_sine_amplitude" valueReference="161" declaredType="N" description="Test load: amplitude of a sinusoidal force (0: none)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 74 -->
    <Float64 name="load_sine_freq" valueReference="162" declaredType="Hz" description="Test load: frequency of the sinusoidal force" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 75 -->
    <Float64 name="load_sine_start" valueReference="163" declaredType="s" description="Test load: start of the sinusoidal force (phase 0 there)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 76 -->
    <Boolean name="end_stops" valueReference="164" description="Physical model: stroke end stops at x_min, x_max (stiff spring and damper, never pulling; off by default)" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <!-- index 77 -->
    <Float64 name="x_min" valueReference="165" declaredType="m" description="End stops: lower stroke end" causality="parameter" variability="fixed" initial="exact" start="-0.05"/>
    <!-- index 78 -->
    <Float64 name="x_max" valueReference="166" declaredType="m" description="End stops: upper stroke end" causality="parameter" variability="fixed" initial="exact" start="0.05"/>
    <!-- index 79 -->
    <Float64 name="stop_stiffness" valueReference="167" declaredType="N/m" description="End stops: contact stiffness k (default 1e8 N/m; RK4 needs sqrt(k/M) Ts/substeps well below 2.8)" causality="parameter" variability="fixed" initial="exact" start="100000000.0"/>
    <!-- index 80 -->
    <Float64 name="stop_damping" valueReference="168" declaredType="N.s/m" description="End stops: contact damping c (default 2e4 N.s/m: damping ratio 0.22 with M = 20 kg)" causality="parameter" variability="fixed" initial="exact" start="20000.0"/>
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
    <InitialUnknown valueReference="10" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="11" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="12" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="13" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="14" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="15" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="16" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="17" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="18" dependencies="" dependenciesKind=""/>
  </ModelStructure>
</fmiModelDescription>
