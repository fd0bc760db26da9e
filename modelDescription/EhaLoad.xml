<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="EhaLoad" guid="{f6c6c4ab-7ed2-8f70-958a-fe042dd80886}" description="Mechanical load for the EHA&apos;s load port: a mass on a compliant coupling to the rod, with a ground spring and damper and an external force; position and velocity in, the force on the actuator out" generationTool="eha_fmu 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="EhaLoad" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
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
    <ScalarVariable name="x_pos" valueReference="1" description="Actuator position (connect the plant&apos;s x_pos)" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="x_vel" valueReference="2" description="Actuator velocity (connect the plant&apos;s x_vel); the rod is taken to move at it over the step" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="f_ext" valueReference="10" description="Force of the load on the actuator, -(k_c (x - y) + c_c (v - y&apos;)), at the end of the step (connect to the plant&apos;s f_ext)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="y_pos" valueReference="11" description="Load position y" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="y_vel" valueReference="12" description="Load velocity y&apos;" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="mass" valueReference="100" description="Load mass m_L" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="10.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="coupling_stiffness" valueReference="101" description="Stiffness k_c of the coupling between the actuator rod and the load" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="1000000.0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="coupling_damping" valueReference="102" description="Damping c_c of the coupling" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="2000.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="ground_stiffness" valueReference="103" description="Spring k_g from the load to the ground (work piece, aerodynamic hinge stiffness; 0: none)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="ground_damping" valueReference="104" description="Damper c_g from the load to the ground (0: none)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="0.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="force" valueReference="105" description="Constant external force F_0 on the load, positive in +x" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="force_sine_amplitude" valueReference="106" description="Sinusoidal external force on the load: amplitude F_1 (0: none)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="force_sine_freq" valueReference="107" description="Sinusoidal external force on the load: frequency f_1 (phase 0 at t = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="max_step" valueReference="108" description="Longest RK4 substep of the load&apos;s integration within a communication step" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0001"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="substeps" valueReference="110" description="Least RK4 substeps per communication step (more when h / max_step is larger)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="extrapolate" valueReference="111" description="Over a step, move the rod at its held x_vel from x_pos (true) or hold x_pos (false)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="y0_pos" valueReference="109" description="Initial load position (at rest; the coupling is unstretched for x_pos = y0_pos)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="" dependenciesKind=""/>
      <Unknown index="4" dependencies="" dependenciesKind=""/>
      <Unknown index="5" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="" dependenciesKind=""/>
      <Unknown index="4" dependencies="" dependenciesKind=""/>
      <Unknown index="5" dependencies="" dependenciesKind=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
