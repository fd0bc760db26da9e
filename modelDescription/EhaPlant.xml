<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="EhaPlant" guid="{a035a4d5-8556-82d5-8e9e-74df197dd8b6}" description="Electrohydraulic actuator: linear, nonlinear reduced or physical model with noise, encoder quantisation, pump saturation, injectable sensor faults (dropout, freeze, spike, bias, noise burst) and a load port (external force in, pressure and hydraulic force out, stroke end stops)" generationTool="eha_fmu 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="EhaPlant" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <ScalarVariable name="u" valueReference="1" description="Pump-speed command" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="x_pos" valueReference="10" description="True position" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="x_vel" valueReference="11" description="True velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="x_acc" valueReference="12" description="True acceleration" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="z_pos" valueReference="13" description="Measured position (noise, encoder quantisation), held between samples" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="z_vel" valueReference="14" description="Measured velocity (noise), held between samples" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="z_pos_valid" valueReference="15" description="z_pos is a measurement (false during an injected dropout, when z_pos is NaN); connect to the controller&apos;s z_pos_valid" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="z_vel_valid" valueReference="16" description="z_vel is a measurement (as z_pos_valid)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="f_ext" valueReference="2" description="External force on the load, positive in +x, held over the step (physical model only: a non-zero f_ext on model 1 or 2 is refused at doStep); the test load load_* is added to it" causality="input" variability="continuous">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="dp" valueReference="17" description="Chamber pressure difference dP (physical model&apos;s state; 0 for models 1 and 2, which have no pressure state)" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="f_hyd" valueReference="18" description="Hydraulic force A dP on the load (0 for models 1 and 2, as dp)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="Ts" valueReference="100" description="Sample period: process noise enters and sensors are read once per Ts" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.001"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="model" valueReference="101" description="Plant model: 1 linear (2.1), 2 nonlinear reduced (2.3), 3 physical (SPEC 2.3)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="3"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="integration" valueReference="102" description="1 faithful continuous time (exact ZOH / RK4 substeps), 2 the seed&apos;s forward-Euler map at Ts" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="substeps" valueReference="103" description="RK4 substeps per Ts (faithful integration; 4 moves the default loop&apos;s position by &lt; 4e-8 m from 40, and keeps h = Ts/2 on the substep grid)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="4"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="seed" valueReference="104" description="Seed of the noise generator" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="lin_omega_n2" valueReference="105" description="Linear model omega_n^2, A(47)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" start="39165.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="lin_two_zeta_omega_n" valueReference="106" description="Linear model 2 zeta omega_n, A(47)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="39.53"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="lin_gain" valueReference="107" description="Linear model input gain, A(47)" causality="parameter" variability="fixed" initial="exact">
      <Real start="13.1"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="param_set" valueReference="108" description="Nonlinear coefficients: 0 custom (a3..b below), 1 thesis (2.3), 2 svsf-example (C), 3 ssmcf-voltage E(46), 4 ssmcf-perturbed (E, +20 %)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="a3" valueReference="109" description="Nonlinear a3 (param_set = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="-71.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="a2" valueReference="110" description="Nonlinear a2 (param_set = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" start="39000.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="a11" valueReference="111" description="Nonlinear a11 (param_set = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/m" start="2100.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="a12" valueReference="112" description="Nonlinear a12 (param_set = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/m2" start="1610.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="a13" valueReference="113" description="Nonlinear a13 (param_set = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s3" start="3.5"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="b" valueReference="114" description="Nonlinear input gain b (param_set = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real start="13.1"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="friction" valueReference="115" description="Coulomb term of the reduced model: 0 sign (plant truth), 1 tanh(lambda x2)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="tanh_lambda" valueReference="116" description="lambda of tanh(lambda x2), C(35)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s/m" start="100.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="mass" valueReference="117" description="Physical model: load mass M" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="20.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="area" valueReference="118" description="Physical model: piston area A" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m2" start="0.0005051"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="displacement" valueReference="119" description="Physical model: pump displacement Dp" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3/rad" start="1.6925e-7"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="volume" valueReference="120" description="Physical model: chamber volume V0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" start="6.85e-5"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="bulk_modulus" valueReference="121" description="Physical model: effective bulk modulus beta_e" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" start="210000000.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="leakage" valueReference="122" description="Physical model: leakage coefficient xi + L/2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3/(s.Pa)" start="5e-13"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="a1f" valueReference="123" description="Physical model: friction fit a1f" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s2/m2" start="21000.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="a2f" valueReference="124" description="Physical model: friction fit a2f (negative: Stribeck slope)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="-1450.0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="a3f" valueReference="125" description="Physical model: Coulomb friction a3f (also the breakaway force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="46.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="stiction" valueReference="126" description="Physical model: stick while |v| &lt; 1e-6 m/s and |A dP| &lt;= a3f" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="process_noise" valueReference="127" description="Process noise: 0 none, 1 uniform, 2 Gaussian (sigma = bound/3, clipped)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="w_pos" valueReference="128" description="Process-noise bound on position per sample" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1e-8"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="w_vel" valueReference="129" description="Process-noise bound on velocity per sample" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="1e-6"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="w_acc" valueReference="130" description="Process-noise bound on acceleration per sample" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0.001"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="measurement_noise" valueReference="131" description="Sensor noise: 0 none, 1 uniform, 2 Gaussian (sigma = bound/3, clipped)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="v_pos" valueReference="132" description="Position-sensor noise bound" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1e-7"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="v_vel" valueReference="133" description="Velocity-sensor noise bound" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0001"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="quantum" valueReference="134" description="Encoder resolution (0: none; the seed&apos;s rig: 50 nm)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="5e-8"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="u_max" valueReference="135" description="Pump-speed saturation |u| &lt;= u_max (default 3000 rpm = 314.16 rad/s)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/s" start="314.1592653589793"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="x0_pos" valueReference="136" description="Initial position" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="x0_vel" valueReference="137" description="Initial velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="x0_acc" valueReference="138" description="Initial acceleration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="fault_dropout_start" valueReference="139" description="Injected sensor dropout: start (simulation time); the channels output NaN and z_*_valid = false" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="fault_dropout_duration" valueReference="140" description="Injected sensor dropout: duration (0: none; e.g. 1e9: for good)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="fault_dropout_channels" valueReference="141" description="Injected sensor dropout: 1 position, 2 velocity, 3 both" causality="parameter" variability="fixed" initial="exact">
      <Integer start="3"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="fault_freeze_start" valueReference="142" description="Injected sensor freeze: start; the channels hold the value output just before it" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="fault_freeze_duration" valueReference="143" description="Injected sensor freeze: duration (0: none)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="fault_freeze_channels" valueReference="144" description="Injected sensor freeze: 1 position, 2 velocity, 3 both" causality="parameter" variability="fixed" initial="exact">
      <Integer start="3"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="fault_spike_time" valueReference="145" description="Injected spike: at the first sample instant at or after this time, for one sample" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="fault_spike_pos" valueReference="146" description="Injected spike: added to the position measurement (0: none)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="fault_spike_vel" valueReference="147" description="Injected spike: added to the velocity measurement (0: none)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="fault_bias_start" valueReference="148" description="Injected sensor bias: start" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="fault_bias_duration" valueReference="149" description="Injected sensor bias: duration (0: none)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="fault_bias_pos" valueReference="150" description="Injected sensor bias on the position" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="fault_bias_vel" valueReference="151" description="Injected sensor bias on the velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="fault_burst_start" valueReference="152" description="Injected noise burst: start" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="fault_burst_duration" valueReference="153" description="Injected noise burst: duration (0: none)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="fault_burst_pos" valueReference="154" description="Injected noise burst: uniform noise bound on the position" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="fault_burst_vel" valueReference="155" description="Injected noise burst: uniform noise bound on the velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="load_step_force" valueReference="156" description="Test load added to f_ext (physical model only): step force, positive in +x (0: none)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="load_step_time" valueReference="157" description="Test load: time of the step (simulation time)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="load_ramp_rate" valueReference="158" description="Test load: ramp rate, from load_ramp_start for load_ramp_duration, then held (0: none)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="load_ramp_start" valueReference="159" description="Test load: start of the ramp" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="load_ramp_duration" valueReference="160" description="Test load: duration of the ramp (the force is held after it)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="load_sine_amplitude" valueReference="161" description="Test load: amplitude of a sinusoidal force (0: none)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="load_sine_freq" valueReference="162" description="Test load: frequency of the sinusoidal force" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="load_sine_start" valueReference="163" description="Test load: start of the sinusoidal force (phase 0 there)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="end_stops" valueReference="164" description="Physical model: stroke end stops at x_min, x_max (stiff spring and damper, never pulling; off by default)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="x_min" valueReference="165" description="End stops: lower stroke end" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.05"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="x_max" valueReference="166" description="End stops: upper stroke end" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.05"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="stop_stiffness" valueReference="167" description="End stops: contact stiffness k (default 1e8 N/m; RK4 needs sqrt(k/M) Ts/substeps well below 2.8)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="100000000.0"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="stop_damping" valueReference="168" description="End stops: contact damping c (default 2e4 N.s/m: damping ratio 0.22 with M = 20 kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="20000.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="" dependenciesKind=""/>
      <Unknown index="3" dependencies="" dependenciesKind=""/>
      <Unknown index="4" dependencies="" dependenciesKind=""/>
      <Unknown index="5" dependencies="" dependenciesKind=""/>
      <Unknown index="6" dependencies="" dependenciesKind=""/>
      <Unknown index="7" dependencies="" dependenciesKind=""/>
      <Unknown index="8" dependencies="" dependenciesKind=""/>
      <Unknown index="10" dependencies="" dependenciesKind=""/>
      <Unknown index="11" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2" dependencies="" dependenciesKind=""/>
      <Unknown index="3" dependencies="" dependenciesKind=""/>
      <Unknown index="4" dependencies="" dependenciesKind=""/>
      <Unknown index="5" dependencies="" dependenciesKind=""/>
      <Unknown index="6" dependencies="" dependenciesKind=""/>
      <Unknown index="7" dependencies="" dependenciesKind=""/>
      <Unknown index="8" dependencies="" dependenciesKind=""/>
      <Unknown index="10" dependencies="" dependenciesKind=""/>
      <Unknown index="11" dependencies="" dependenciesKind=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
