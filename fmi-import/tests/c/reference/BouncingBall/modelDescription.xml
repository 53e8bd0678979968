<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="BouncingBall"
    guid="{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}"
    description="A bouncing ball, after the Reference FMU of the same name"
    variableNamingConvention="structured" numberOfEventIndicators="1">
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
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="h" valueReference="1" causality="output" variability="continuous" initial="exact" description="height">
      <Real start="1" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="der(h)" valueReference="2" causality="local" variability="continuous" initial="calculated">
      <Real derivative="2" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="3" causality="output" variability="continuous" initial="exact" description="velocity">
      <Real start="0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="4" causality="local" variability="continuous" initial="calculated">
      <Real derivative="4" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="gravity">
      <Real start="-9.81" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="e" valueReference="6" causality="parameter" variability="tunable" initial="exact" description="coefficient of restitution">
      <Real start="0.7" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="v_min" valueReference="7" causality="local" variability="constant" initial="exact" description="slowest bounce">
      <Real start="0.1" unit="m/s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2"/>
      <Unknown index="4"/>
    </Outputs>
    <Derivatives>
      <Unknown index="3" dependencies="4"/>
      <Unknown index="5" dependencies="6"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3" dependencies="4"/>
      <Unknown index="5" dependencies="6"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
