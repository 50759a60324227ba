<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="AemDahlquist" guid="{eba7bfb3-38ea-47a4-0613-d5680938459c}" description="Dahlquist test equation x' = -k x + u (test FMU of aem-fmu)" author="AEM" version="0.1.0" copyright="Copyright (c) 2026 the AEM developers" license="MIT" generationTool="aem-fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="AemDahlquist" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="AemDahlquist" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Log events and informational messages"/>
    <Category name="logStatusWarning" description="Log messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Log messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Log messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Log messages with status fmi2Fatal"/>
    <Category name="logAll" description="Log everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="3.0" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="1" description="Decay rate" causality="parameter" variability="tunable">
      <Real start="1.0" unit="1/s" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="x0" valueReference="2" description="Initial value of x" causality="parameter" variability="fixed">
      <Real start="1.0" unit="1" min="-1000000000000.0" max="1000000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="3" description="Additive input" causality="input" variability="continuous">
      <Real start="0.0" unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="4" description="State x (the model's domain: |x| &lt;= 1e15)" causality="output" variability="continuous">
      <Real unit="1" min="-1000000000000000.0" max="1000000000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="steps" valueReference="5" description="Number of completed steps" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="frozen" valueReference="6" description="If true, x stays at x0" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="label" valueReference="7" description="Free text label" causality="parameter" variability="fixed">
      <String start="dahlquist"/>
    </ScalarVariable>
    <ScalarVariable name="x_min" valueReference="8" description="The model terminates the simulation when x &lt; x_min" causality="parameter" variability="tunable">
      <Real start="-1e300" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="fault" valueReference="9" description="Test hook: 1 panic, 2 error, 3 discard in the next doStep" causality="parameter" variability="tunable">
      <Integer start="0" min="0" max="3"/>
    </ScalarVariable>
    <ScalarVariable name="der_x" valueReference="10" description="Derivative of x (Model Exchange: of the state x)" causality="local" variability="continuous">
      <Real derivative="5" unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="x_margin" valueReference="11" description="x - x_min: the event indicator of the termination (x &lt; x_min)" causality="local" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5"/>
      <Unknown index="6"/>
    </Outputs>
    <Derivatives>
      <Unknown index="11" dependencies="4 5" dependenciesKind="dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="11"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
