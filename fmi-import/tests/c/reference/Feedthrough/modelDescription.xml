<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Feedthrough"
    guid="{37B954F1-CC86-4D8F-B97F-C7C36F6670D2}"
    description="Direct feedthrough of every type and a stair counter, after the Reference FMUs Feedthrough and Stair"
    variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Feedthrough"/>
  <CoSimulation modelIdentifier="Feedthrough" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions>
    <SimpleType name="Option">
      <Enumeration>
        <Item name="first" value="1"/>
        <Item name="second" value="2"/>
        <Item name="third" value="3"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logAll"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.25"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="Float64_fixed_parameter" valueReference="1" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="Float64_tunable_parameter" valueReference="2" causality="parameter" variability="tunable">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="Float64_continuous_input" valueReference="3" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="Float64_continuous_output" valueReference="4" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="Float64_discrete_input" valueReference="5" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="Float64_discrete_output" valueReference="6" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="Int32_parameter" valueReference="0" causality="parameter" variability="fixed">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="Int32_input" valueReference="1" causality="input" variability="discrete">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="Int32_output" valueReference="2" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="counter" valueReference="3" causality="output" variability="discrete" initial="exact" description="steps by one at every full second">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="Boolean_parameter" valueReference="0" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="Boolean_input" valueReference="1" causality="input" variability="discrete">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="Boolean_output" valueReference="2" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="String_parameter" valueReference="0" causality="parameter" variability="fixed">
      <String start="Set me!"/>
    </ScalarVariable>
    <ScalarVariable name="String_input" valueReference="1" causality="input" variability="discrete">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="String_output" valueReference="2" causality="output" variability="discrete" initial="calculated">
      <String/>
    </ScalarVariable>
    <ScalarVariable name="Enumeration_parameter" valueReference="4" causality="parameter" variability="fixed">
      <Enumeration declaredType="Option" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="Enumeration_input" valueReference="5" causality="input" variability="discrete">
      <Enumeration declaredType="Option" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="Enumeration_output" valueReference="6" causality="output" variability="discrete" initial="calculated">
      <Enumeration declaredType="Option"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies="4"/>
      <Unknown index="7" dependencies="6"/>
      <Unknown index="10" dependencies="9"/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="14" dependencies="13"/>
      <Unknown index="17" dependencies="16"/>
      <Unknown index="20" dependencies="19"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5" dependencies="4"/>
      <Unknown index="7" dependencies="6"/>
      <Unknown index="10" dependencies="9"/>
      <Unknown index="14" dependencies="13"/>
      <Unknown index="17" dependencies="16"/>
      <Unknown index="20" dependencies="19"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
