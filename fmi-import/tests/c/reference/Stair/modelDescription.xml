<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Stair"
    guid="{BD403596-3166-4232-ABC2-132BDF73E644}"
    description="A counter that goes up by one every second (time events), after the Reference FMU of the same name"
    variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Stair"/>
  <CoSimulation modelIdentifier="Stair" canHandleVariableCommunicationStepSize="true"/>
  <LogCategories>
    <Category name="logAll"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.2"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="counter" valueReference="1" causality="output" variability="discrete" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="last" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="end the simulation when the counter reaches it (0: never)">
      <Integer start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
