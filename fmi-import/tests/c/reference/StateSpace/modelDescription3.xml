<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="StateSpace"
    instantiationToken="{5B7C3F0E-8D41-4A1B-9E62-0C3D5A7F9B14}"
    description="der(x) = A x + B u, y = C x + D u with arrays, after the Reference FMU of the same name"
    variableNamingConvention="structured">
  <ModelExchange modelIdentifier="StateSpace"/>
  <CoSimulation modelIdentifier="StateSpace" canHandleVariableCommunicationStepSize="true"/>
  <LogCategories>
    <Category name="logAll"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="A" valueReference="1" causality="parameter" variability="fixed" start="0 1 -4 -0.4" description="system matrix">
      <Dimension start="2"/>
      <Dimension start="2"/>
    </Float64>
    <Float64 name="B" valueReference="5" causality="parameter" variability="fixed" start="1 0 0 1" description="input matrix">
      <Dimension start="2"/>
      <Dimension start="2"/>
    </Float64>
    <Float64 name="C" valueReference="9" causality="parameter" variability="fixed" start="1 0 0 1" description="output matrix">
      <Dimension start="2"/>
      <Dimension start="2"/>
    </Float64>
    <Float64 name="D" valueReference="13" causality="parameter" variability="fixed" start="0 0 0 0" description="feedthrough matrix">
      <Dimension start="2"/>
      <Dimension start="2"/>
    </Float64>
    <Float64 name="u" valueReference="17" causality="input" variability="continuous" start="0 0">
      <Dimension start="2"/>
    </Float64>
    <Float64 name="y" valueReference="19" causality="output" variability="continuous" initial="calculated">
      <Dimension start="2"/>
    </Float64>
    <Float64 name="x" valueReference="21" causality="local" variability="continuous" initial="exact" start="1 0">
      <Dimension start="2"/>
    </Float64>
    <Float64 name="der(x)" valueReference="23" causality="local" variability="continuous" initial="calculated" derivative="21">
      <Dimension start="2"/>
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="19" dependencies="17 21"/>
    <ContinuousStateDerivative valueReference="23" dependencies="17 21"/>
    <InitialUnknown valueReference="19" dependencies="17 21"/>
    <InitialUnknown valueReference="23" dependencies="17 21"/>
  </ModelStructure>
</fmiModelDescription>
