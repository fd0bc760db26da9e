<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="ForeignPlant3" instantiationToken="{5b1f3c2e-foreign-plant-0003}"
  description="The foreign test plant as FMI 3.0 Co-Simulation (tests/foreign)" generationTool="hand-written"
  variableNamingConvention="structured">
  <CoSimulation modelIdentifier="ForeignPlant3" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="mm"><BaseUnit m="1" factor="0.001"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="1/s2"><BaseUnit s="-2"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Acceleration" unit="m/s2"/>
  </TypeDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="999" causality="independent" variability="continuous" description="Simulation time"/>
  <Float64 name="pump_speed" valueReference="0" causality="input" variability="continuous" unit="rad/s" start="0.0" description="Pump shaft speed command"/>
  <Float64 name="rod.position" valueReference="1" causality="output" variability="continuous" unit="m" description="Rod position"/>
  <Float64 name="rod.velocity" valueReference="2" causality="output" variability="continuous" unit="m/s" description="Rod velocity"/>
  <Float64 name="rod.acceleration" valueReference="3" causality="output" variability="continuous" declaredType="Acceleration" description="Rod acceleration"/>
  <Float64 name="rod.position_mm" valueReference="4" causality="output" variability="continuous" unit="mm" description="Rod position in millimetres"/>
  <Boolean name="sensor.ok" valueReference="5" causality="output" variability="discrete" description="The rod sensor reads (always true)"/>
  <Int32 name="steps" valueReference="6" causality="output" variability="discrete" description="Communication steps taken"/>
  <Float64 name="gain" valueReference="7" causality="parameter" variability="fixed" initial="exact" start="13.1" description="Input gain, (m/s3) per (rad/s)"/>
  <Float64 name="omega_n2" valueReference="8" causality="parameter" variability="fixed" initial="exact" unit="1/s2" start="39165.0" description="Squared natural frequency"/>
  <Float64 name="two_zeta_omega_n" valueReference="9" causality="parameter" variability="fixed" initial="exact" unit="1/s" start="39.53" description="Damping term"/>
  <Int32 name="substeps" valueReference="10" causality="parameter" variability="fixed" initial="exact" start="10" description="Runge-Kutta steps per communication step"/>
  <Float64 name="x0" valueReference="11" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.0" description="Initial rod position"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="2"/>
    <Output valueReference="3"/>
    <Output valueReference="4"/>
    <Output valueReference="5"/>
    <Output valueReference="6"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
  </ModelStructure>
</fmiModelDescription>
