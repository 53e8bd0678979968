<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="BouncingBall"
    instantiationToken="{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}"
    description="A bouncing ball, after the Reference FMU of the same name"
    variableNamingConvention="structured">
  <ModelExchange modelIdentifier="BouncingBall"/>
  <CoSimulation modelIdentifier="BouncingBall" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logAll"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="h" valueReference="1" causality="output" variability="continuous" initial="exact" description="height" start="1" unit="m"/>
    <Float64 name="der(h)" valueReference="2" causality="local" variability="continuous" initial="calculated" derivative="1" unit="m/s"/>
    <Float64 name="v" valueReference="3" causality="output" variability="continuous" initial="exact" description="velocity" start="0" unit="m/s"/>
    <Float64 name="der(v)" valueReference="4" causality="local" variability="continuous" initial="calculated" derivative="3" unit="m/s2"/>
    <Float64 name="g" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="gravity" start="-9.81" unit="m/s2"/>
    <Float64 name="e" valueReference="6" causality="parameter" variability="tunable" initial="exact" description="coefficient of restitution" start="0.7" min="0" max="1"/>
    <Float64 name="v_min" valueReference="7" causality="local" variability="constant" initial="exact" description="slowest bounce" start="0.1" unit="m/s"/>
    <Float64 name="contact" valueReference="8" causality="local" variability="continuous" initial="calculated" description="the event indicator: h in flight, 1 at rest" unit="m"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="3"/>
    <ContinuousStateDerivative valueReference="2" dependencies="3"/>
    <ContinuousStateDerivative valueReference="4"/>
    <InitialUnknown valueReference="2" dependencies="3"/>
    <InitialUnknown valueReference="4"/>
    <EventIndicator valueReference="8" dependencies="1"/>
  </ModelStructure>
</fmiModelDescription>
