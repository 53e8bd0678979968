<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Dahlquist"
    instantiationToken="{221063D2-EF4A-45FE-B954-B5BFEEA9A59B}"
    description="Dahlquist's test equation der(x) = -k x, after the Reference FMU of the same name"
    variableNamingConvention="structured">
  <ModelExchange modelIdentifier="Dahlquist"/>
  <CoSimulation modelIdentifier="Dahlquist" canHandleVariableCommunicationStepSize="true"/>
  <LogCategories>
    <Category name="logAll"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" causality="output" variability="continuous" initial="exact" start="1"/>
    <Float64 name="der(x)" valueReference="2" causality="local" variability="continuous" initial="calculated" derivative="1"/>
    <Float64 name="k" valueReference="3" causality="parameter" variability="fixed" initial="exact" start="1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies=""/>
    <ContinuousStateDerivative valueReference="2" dependencies="1"/>
    <InitialUnknown valueReference="2" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
