<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="EhaLoad" instantiationToken="{f6c6c4ab-7ed2-8f70-958a-fe042dd80886}" description="Mechanical load for the EHA&apos;s load port: a mass on a compliant coupling to the rod, with a ground spring and damper and an external force; position and velocity in, the force on the actuator out" generationTool="eha_fmu 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="EhaLoad" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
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
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Hz" unit="Hz"/>
    <Float64Type name="N" unit="N"/>
    <Float64Type name="N.s/m" unit="N.s/m"/>
    <Float64Type name="N/m" unit="N/m"/>
    <Float64Type name="kg" unit="kg"/>
    <Float64Type name="m" unit="m" displayUnit="mm"/>
    <Float64Type name="m/s" unit="m/s" displayUnit="mm/s"/>
    <Float64Type name="s" unit="s"/>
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
    <Float64 name="x_pos" valueReference="1" declaredType="m" description="Actuator position (connect the plant&apos;s x_pos)" causality="input" variability="continuous" start="0.0"/>
    <!-- index 2 -->
    <Float64 name="x_vel" valueReference="2" declaredType="m/s" description="Actuator velocity (connect the plant&apos;s x_vel); the rod is taken to move at it over the step" causality="input" variability="continuous" start="0.0"/>
    <!-- index 3 -->
    <Float64 name="f_ext" valueReference="10" declaredType="N" description="Force of the load on the actuator, -(k_c (x - y) + c_c (v - y&apos;)), at the end of the step (connect to the plant&apos;s f_ext)" causality="output" variability="continuous" initial="calculated"/>
    <!-- index 4 -->
    <Float64 name="y_pos" valueReference="11" declaredType="m" description="Load position y" causality="output" variability="continuous" initial="calculated"/>
    <!-- index 5 -->
    <Float64 name="y_vel" valueReference="12" declaredType="m/s" description="Load velocity y&apos;" causality="output" variability="continuous" initial="calculated"/>
    <!-- index 6 -->
    <Float64 name="mass" valueReference="100" declaredType="kg" description="Load mass m_L" causality="parameter" variability="fixed" initial="exact" start="10.0"/>
    <!-- index 7 -->
    <Float64 name="coupling_stiffness" valueReference="101" declaredType="N/m" description="Stiffness k_c of the coupling between the actuator rod and the load" causality="parameter" variability="fixed" initial="exact" start="1000000.0"/>
    <!-- index 8 -->
    <Float64 name="coupling_damping" valueReference="102" declaredType="N.s/m" description="Damping c_c of the coupling" causality="parameter" variability="fixed" initial="exact" start="2000.0"/>
    <!-- index 9 -->
    <Float64 name="ground_stiffness" valueReference="103" declaredType="N/m" description="Spring k_g from the load to the ground (work piece, aerodynamic hinge stiffness; 0: none)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 10 -->
    <Float64 name="ground_damping" valueReference="104" declaredType="N.s/m" description="Damper c_g from the load to the ground (0: none)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 11 -->
    <Float64 name="force" valueReference="105" declaredType="N" description="Constant external force F_0 on the load, positive in +x" causality="parameter" variability="tunable" initial="exact" start="0.0"/>
    <!-- index 12 -->
    <Float64 name="force_sine_amplitude" valueReference="106" declaredType="N" description="Sinusoidal external force on the load: amplitude F_1 (0: none)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 13 -->
    <Float64 name="force_sine_freq" valueReference="107" declaredType="Hz" description="Sinusoidal external force on the load: frequency f_1 (phase 0 at t = 0)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
    <!-- index 14 -->
    <Float64 name="max_step" valueReference="108" declaredType="s" description="Longest RK4 substep of the load&apos;s integration within a communication step" causality="parameter" variability="fixed" initial="exact" start="0.0001"/>
    <!-- index 15 -->
    <Int32 name="substeps" valueReference="110" description="Least RK4 substeps per communication step (more when h / max_step is larger)" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <!-- index 16 -->
    <Boolean name="extrapolate" valueReference="111" description="Over a step, move the rod at its held x_vel from x_pos (true) or hold x_pos (false)" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <!-- index 17 -->
    <Float64 name="y0_pos" valueReference="109" declaredType="m" description="Initial load position (at rest; the coupling is unstretched for x_pos = y0_pos)" causality="parameter" variability="fixed" initial="exact" start="0.0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="" dependenciesKind=""/>
    <Output valueReference="11" dependencies="" dependenciesKind=""/>
    <Output valueReference="12" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="10" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="11" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="12" dependencies="" dependenciesKind=""/>
  </ModelStructure>
</fmiModelDescription>
