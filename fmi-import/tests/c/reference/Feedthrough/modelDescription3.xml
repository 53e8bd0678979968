<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Feedthrough"
    instantiationToken="{37B954F1-CC86-4D8F-B97F-C7C36F6670D2}"
    description="Direct feedthrough of every FMI 3.0 type and a stair counter, after the Reference FMUs Feedthrough and Stair"
    variableNamingConvention="structured">
  <ModelExchange modelIdentifier="Feedthrough"/>
  <CoSimulation modelIdentifier="Feedthrough" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions>
    <EnumerationType name="Option">
      <Item name="first" value="1"/>
      <Item name="second" value="2"/>
      <Item name="third" value="3"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logAll"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.25"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="Float64_fixed_parameter" valueReference="1" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="Float64_tunable_parameter" valueReference="2" causality="parameter" variability="tunable" start="0"/>
    <Float64 name="Float64_continuous_input" valueReference="3" causality="input" variability="continuous" start="0"/>
    <Float64 name="Float64_continuous_output" valueReference="4" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="Float64_discrete_input" valueReference="5" causality="input" variability="discrete" start="0"/>
    <Float64 name="Float64_discrete_output" valueReference="6" causality="output" variability="discrete" initial="calculated"/>
    <Float32 name="Float32_continuous_input" valueReference="1007" causality="input" variability="continuous" start="0"/>
    <Float32 name="Float32_continuous_output" valueReference="1008" causality="output" variability="continuous" initial="calculated"/>
    <Int8 name="Int8_input" valueReference="2007" causality="input" variability="discrete" start="0"/>
    <Int8 name="Int8_output" valueReference="2008" causality="output" variability="discrete" initial="calculated"/>
    <UInt8 name="UInt8_input" valueReference="3009" causality="input" variability="discrete" start="0"/>
    <UInt8 name="UInt8_output" valueReference="3010" causality="output" variability="discrete" initial="calculated"/>
    <Int16 name="Int16_input" valueReference="4011" causality="input" variability="discrete" start="0"/>
    <Int16 name="Int16_output" valueReference="4012" causality="output" variability="discrete" initial="calculated"/>
    <UInt16 name="UInt16_input" valueReference="5013" causality="input" variability="discrete" start="0"/>
    <UInt16 name="UInt16_output" valueReference="5014" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="Int32_parameter" valueReference="6000" causality="parameter" variability="fixed" start="1"/>
    <Int32 name="Int32_input" valueReference="6001" causality="input" variability="discrete" start="0"/>
    <Int32 name="Int32_output" valueReference="6002" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="counter" valueReference="6003" causality="output" variability="discrete" initial="exact" description="steps by one at every full second" start="1"/>
    <UInt32 name="UInt32_input" valueReference="7015" causality="input" variability="discrete" start="0"/>
    <UInt32 name="UInt32_output" valueReference="7016" causality="output" variability="discrete" initial="calculated"/>
    <Int64 name="Int64_input" valueReference="8017" causality="input" variability="discrete" start="0"/>
    <Int64 name="Int64_output" valueReference="8018" causality="output" variability="discrete" initial="calculated"/>
    <UInt64 name="UInt64_input" valueReference="9019" causality="input" variability="discrete" start="0"/>
    <UInt64 name="UInt64_output" valueReference="9020" causality="output" variability="discrete" initial="calculated"/>
    <Enumeration name="Enumeration_parameter" valueReference="8004" causality="parameter" variability="fixed" declaredType="Option" start="1"/>
    <Enumeration name="Enumeration_input" valueReference="8005" causality="input" variability="discrete" declaredType="Option" start="1"/>
    <Enumeration name="Enumeration_output" valueReference="8006" causality="output" variability="discrete" initial="calculated" declaredType="Option"/>
    <Boolean name="Boolean_parameter" valueReference="10000" causality="parameter" variability="fixed" start="false"/>
    <Boolean name="Boolean_input" valueReference="10001" causality="input" variability="discrete" start="false"/>
    <Boolean name="Boolean_output" valueReference="10002" causality="output" variability="discrete" initial="calculated"/>
    <String name="String_parameter" valueReference="11000" causality="parameter" variability="fixed">
      <Start value="Set me!"/>
    </String>
    <String name="String_input" valueReference="11001" causality="input" variability="discrete">
      <Start value=""/>
    </String>
    <String name="String_output" valueReference="11002" causality="output" variability="discrete" initial="calculated"/>
    <Binary name="Binary_input" valueReference="12000" causality="input" variability="discrete">
      <Start value="ff00a5"/>
    </Binary>
    <Binary name="Binary_output" valueReference="12001" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="Binary_input_size" valueReference="6021" causality="output" variability="discrete" initial="calculated" description="the bytes of Binary_input"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="4" dependencies="3"/>
    <Output valueReference="6" dependencies="5"/>
    <Output valueReference="1008" dependencies="1007"/>
    <Output valueReference="2008" dependencies="2007"/>
    <Output valueReference="3010" dependencies="3009"/>
    <Output valueReference="4012" dependencies="4011"/>
    <Output valueReference="5014" dependencies="5013"/>
    <Output valueReference="6002" dependencies="6001"/>
    <Output valueReference="6003" dependencies=""/>
    <Output valueReference="7016" dependencies="7015"/>
    <Output valueReference="8018" dependencies="8017"/>
    <Output valueReference="9020" dependencies="9019"/>
    <Output valueReference="8006" dependencies="8005"/>
    <Output valueReference="10002" dependencies="10001"/>
    <Output valueReference="11002" dependencies="11001"/>
    <Output valueReference="12001" dependencies="12000"/>
    <Output valueReference="6021" dependencies="12000"/>
    <InitialUnknown valueReference="4" dependencies="3"/>
    <InitialUnknown valueReference="6" dependencies="5"/>
    <InitialUnknown valueReference="1008" dependencies="1007"/>
    <InitialUnknown valueReference="2008" dependencies="2007"/>
    <InitialUnknown valueReference="3010" dependencies="3009"/>
    <InitialUnknown valueReference="4012" dependencies="4011"/>
    <InitialUnknown valueReference="5014" dependencies="5013"/>
    <InitialUnknown valueReference="6002" dependencies="6001"/>
    <InitialUnknown valueReference="7016" dependencies="7015"/>
    <InitialUnknown valueReference="8018" dependencies="8017"/>
    <InitialUnknown valueReference="9020" dependencies="9019"/>
    <InitialUnknown valueReference="8006" dependencies="8005"/>
    <InitialUnknown valueReference="10002" dependencies="10001"/>
    <InitialUnknown valueReference="11002" dependencies="11001"/>
    <InitialUnknown valueReference="12001" dependencies="12000"/>
    <InitialUnknown valueReference="6021" dependencies="12000"/>
  </ModelStructure>
</fmiModelDescription>
