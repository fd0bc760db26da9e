<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ForeignPlant" guid="{5b1f3c2e-foreign-plant-0001}"
  description="Linear EHA surrogate written in C, with its own names and units (tests/foreign)"
  generationTool="hand-written" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="ForeignPlant"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="mm"><BaseUnit m="1" factor="0.001"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="1/s2"><BaseUnit s="-2"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="1.0"/>
  <ModelVariables>
    <ScalarVariable name="pump_speed" valueReference="0" causality="input" variability="continuous" description="Pump shaft speed command"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <ScalarVariable name="rod.position" valueReference="1" causality="output" variability="continuous" description="Rod position"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="rod.velocity" valueReference="2" causality="output" variability="continuous" description="Rod velocity"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="rod.acceleration" valueReference="3" causality="output" variability="continuous" description="Rod acceleration"><Real unit="m/s2"/></ScalarVariable>
    <ScalarVariable name="rod.position_mm" valueReference="4" causality="output" variability="continuous" description="Rod position in millimetres"><Real unit="mm"/></ScalarVariable>
    <ScalarVariable name="sensor.ok" valueReference="5" causality="output" variability="discrete" description="The rod sensor reads (always true)"><Boolean/></ScalarVariable>
    <ScalarVariable name="steps" valueReference="6" causality="output" variability="discrete" description="Communication steps taken"><Integer/></ScalarVariable>
    <ScalarVariable name="gain" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="Input gain, (m/s3) per (rad/s)"><Real start="13.1"/></ScalarVariable>
    <ScalarVariable name="omega_n2" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="Squared natural frequency"><Real unit="1/s2" start="39165.0"/></ScalarVariable>
    <ScalarVariable name="two_zeta_omega_n" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="Damping term"><Real unit="1/s" start="39.53"/></ScalarVariable>
    <ScalarVariable name="substeps" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="Runge-Kutta steps per communication step"><Integer start="10"/></ScalarVariable>
    <ScalarVariable name="x0" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="Initial rod position"><Real unit="m" start="0.0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2"/><Unknown index="3"/><Unknown index="4"/><Unknown index="5"/><Unknown index="6"/><Unknown index="7"/></Outputs>
    <InitialUnknowns><Unknown index="2"/><Unknown index="3"/><Unknown index="4"/><Unknown index="5"/><Unknown index="6"/><Unknown index="7"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
