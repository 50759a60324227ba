<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="BadFmu" guid="{aem-fuzz-badfmu-1}" description="aem-fuzz's deliberately bad test FMU: mode 0 is a correct FMU, modes 1-8 each break one invariant" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="BadFmu" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true" providesDirectionalDerivative="false"/>
  <LogCategories>
    <Category name="logEvents"/>
    <Category name="logStatusDiscard"/>
    <Category name="logStatusError"/>
    <Category name="logAll"/>
  </LogCategories>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="1" causality="parameter" variability="fixed" description="0 correct; 1 print to stdout; 2 NaN output with OK; 3 hang; 4 crash; 5 error without a log line; 6 inexact restore; 7 accept doStep before initialization; 8 a refused set changes the value"><Integer start="0" min="0" max="8"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="tunable"><Real start="1.0" min="0.0" max="10.0"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="3" causality="input" variability="continuous"><Real start="0.0" min="-1e6" max="1e6"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="4" causality="output" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="flag" valueReference="5" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="6" causality="parameter" variability="fixed"><String start="a"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="5"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
