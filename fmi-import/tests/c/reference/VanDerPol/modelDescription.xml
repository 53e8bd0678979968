<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="VanDerPol"
    guid="{8C4E810F-3DF3-4A00-8276-176FA3C9F9E0}"
    description="The Van der Pol oscillator, after the Reference FMU of the same name"
    variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="VanDerPol"/>
  <CoSimulation modelIdentifier="VanDerPol" canHandleVariableCommunicationStepSize="true"/>
  <LogCategories>
    <Category name="logAll"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="20" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="x0" valueReference="1" causality="output" variability="continuous" initial="exact">
      <Real start="2"/>
    </ScalarVariable>
    <ScalarVariable name="der(x0)" valueReference="2" causality="local" variability="continuous" initial="calculated">
      <Real derivative="2"/>
    </ScalarVariable>
    <ScalarVariable name="x1" valueReference="3" causality="output" variability="continuous" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="der(x1)" valueReference="4" causality="local" variability="continuous" initial="calculated">
      <Real derivative="4"/>
    </ScalarVariable>
    <ScalarVariable name="mu" valueReference="5" causality="parameter" variability="fixed" initial="exact">
      <Real start="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="4" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="3" dependencies="4"/>
      <Unknown index="5" dependencies="2 4"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3" dependencies=""/>
      <Unknown index="5" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
