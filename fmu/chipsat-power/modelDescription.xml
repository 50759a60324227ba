<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ChipSatPower" guid="{a39b51ce-6c10-2670-9f6d-0327ade2b9c0}" description="ChipSat micro-supercapacitor (ESR, leakage, temperature derating) with constant-power MCU, payload and radio loads; exact brown-out" author="AEM" version="0.1.0" copyright="Copyright (c) 2026 the AEM developers" license="MIT" generationTool="aem-fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="5">
  <ModelExchange modelIdentifier="ChipSatPower" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="ChipSatPower" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="K">
      <BaseUnit K="1"/>
      <DisplayUnit name="degC" offset="-273.15"/>
    </Unit>
    <Unit name="1/K">
      <BaseUnit K="-1"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="F">
      <BaseUnit kg="-1" m="-2" s="4" A="2"/>
    </Unit>
    <Unit name="F/m2">
      <BaseUnit kg="-1" m="-4" s="4" A="2"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="C">
      <BaseUnit s="1" A="1"/>
    </Unit>
    <Unit name="Ohm">
      <BaseUnit kg="1" m="2" s="-3" A="-2"/>
    </Unit>
    <Unit name="S">
      <BaseUnit kg="-1" m="-2" s="3" A="2"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="V2">
      <BaseUnit kg="2" m="4" s="-6" A="-2"/>
    </Unit>
    <Unit name="bit">
      <BaseUnit/>
    </Unit>
    <Unit name="bit/s">
      <BaseUnit s="-1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Temperature">
      <Real quantity="ThermodynamicTemperature" unit="K" displayUnit="degC"/>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Log events and informational messages"/>
    <Category name="logStatusWarning" description="Log messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Log messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Log messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Log messages with status fmi2Fatal"/>
    <Category name="logAll" description="Log everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="60.0" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="payload_enable" valueReference="1" description="Payload and radio on (ChipSatEntry.in_band)" causality="input" variability="discrete">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="chip_temperature" valueReference="2" description="Chip temperature for the derating (&gt; 0; ChipSatThermal.chip_temperature)" causality="input" variability="continuous">
      <Real declaredType="Temperature" start="298.15" unit="K" displayUnit="degC" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="harvest_power" valueReference="3" description="Harvested power delivered at the terminals" causality="input" variability="continuous">
      <Real start="0.0" unit="W" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="areal_capacitance" valueReference="10" description="Areal capacitance of the micro-supercapacitor (&gt; 0; 80.5 uF/cm2)" causality="parameter" variability="fixed">
      <Real start="0.805" unit="F/m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="area" valueReference="11" description="Electrode area (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="0.0001" unit="m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="initial_voltage" valueReference="12" description="Initial capacitor voltage (&gt; min_voltage, &lt;= max_voltage)" causality="parameter" variability="fixed">
      <Real start="2.7" unit="V" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="min_voltage" valueReference="13" description="Brown-out voltage at the terminals (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="1.8" unit="V" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="max_voltage" valueReference="14" description="Charging limit of the harvester (&gt;= initial_voltage)" causality="parameter" variability="fixed">
      <Real start="2.7" unit="V" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="esr" valueReference="15" description="Equivalent series resistance at reference_temperature" causality="parameter" variability="fixed">
      <Real start="10.0" unit="Ohm" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="leakage_conductance" valueReference="16" description="Parallel leakage conductance at reference_temperature (0 = none)" causality="parameter" variability="fixed">
      <Real start="1e-7" unit="S" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="mcu_sleep_power" valueReference="17" description="MCU power with the payload disabled" causality="parameter" variability="fixed">
      <Real start="5e-6" unit="W" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="mcu_active_power" valueReference="18" description="MCU power with the payload enabled" causality="parameter" variability="fixed">
      <Real start="0.003" unit="W" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="radio_power" valueReference="19" description="Radio transmit power" causality="parameter" variability="fixed">
      <Real start="0.025" unit="W" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="radio_duty_cycle" valueReference="20" description="Fraction of the payload-enabled time the radio transmits (averaged)" causality="parameter" variability="fixed">
      <Real start="0.1" unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="payload_power" valueReference="21" description="Science payload power (payload enabled)" causality="parameter" variability="fixed">
      <Real start="0.001" unit="W" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="data_rate" valueReference="22" description="Radio data rate while transmitting" causality="parameter" variability="fixed">
      <Real start="84000.0" unit="bit/s" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="allow_restart" valueReference="23" description="After a brown-out, restart when harvesting recharges to restart_voltage" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="restart_voltage" valueReference="24" description="Restart voltage (&gt; min_voltage, &lt;= max_voltage)" causality="parameter" variability="fixed">
      <Real start="2.2" unit="V" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="reference_temperature" valueReference="25" description="Temperature at which the derating is neutral (&gt; 0)" causality="parameter" variability="fixed">
      <Real declaredType="Temperature" start="298.15" unit="K" displayUnit="degC" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="capacitance_temp_coeff" valueReference="26" description="C = C0 (1 + a (T - T_ref)), floored at 1 % of C0" causality="parameter" variability="fixed">
      <Real start="0.0" unit="1/K"/>
    </ScalarVariable>
    <ScalarVariable name="esr_temp_coeff" valueReference="27" description="ESR = ESR0 (1 + b (T - T_ref)), floored at 0" causality="parameter" variability="fixed">
      <Real start="0.0" unit="1/K"/>
    </ScalarVariable>
    <ScalarVariable name="leakage_doubling" valueReference="28" description="Leakage doubles every this many kelvin (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="10.0" unit="K" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="rtol" valueReference="29" description="Integrator relative tolerance, in [1e-12, 0.1)" causality="parameter" variability="fixed">
      <Real start="1e-10" unit="1" min="1e-12" max="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="atol_charge" valueReference="30" description="Integrator absolute tolerance on the charge, in (0, 1e-9]" causality="parameter" variability="fixed">
      <Real start="1e-16" unit="C" min="0.0" max="1e-9"/>
    </ScalarVariable>
    <ScalarVariable name="atol_energy" valueReference="31" description="Integrator absolute tolerance on the loss accumulators (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="1e-16" unit="J" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="voltage" valueReference="40" description="Capacitor (open-circuit) voltage" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="terminal_voltage" valueReference="41" description="Terminal voltage seen by the electronics" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="stored_energy" valueReference="42" description="Stored energy 1/2 C v^2" causality="output" variability="continuous">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="state_of_charge" valueReference="43" description="(v^2 - min_voltage^2) / (initial_voltage^2 - min_voltage^2), clamped to [0, 1]" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="brownout" valueReference="44" description="Browned out now: every load is off" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="brownout_count" valueReference="46" description="Number of brown-outs so far" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="energy_delivered" valueReference="47" description="Energy delivered to the loads" causality="output" variability="continuous">
      <Real unit="J" nominal="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="energy_harvested" valueReference="48" description="Harvested energy taken in at the terminals" causality="output" variability="continuous">
      <Real unit="J" nominal="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="esr_loss" valueReference="49" description="Energy dissipated in the ESR" causality="output" variability="continuous">
      <Real unit="J" nominal="1e-9"/>
    </ScalarVariable>
    <ScalarVariable name="leakage_loss" valueReference="50" description="Energy lost to leakage" causality="output" variability="continuous">
      <Real unit="J" nominal="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="derating_energy" valueReference="51" description="Change of stored energy caused by capacitance derating at constant charge" causality="output" variability="continuous">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="bits_transmitted" valueReference="52" description="data_rate x radio_duty_cycle x payload_on_time" causality="output" variability="continuous">
      <Real unit="bit"/>
    </ScalarVariable>
    <ScalarVariable name="payload_on_time" valueReference="53" description="Time with the payload enabled and the chip alive" causality="output" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="load_power" valueReference="54" description="Present load power at the terminals" causality="output" variability="continuous">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="capacitance" valueReference="55" description="Derated capacitance in use" causality="output" variability="continuous">
      <Real unit="F"/>
    </ScalarVariable>
    <ScalarVariable name="charge" valueReference="56" description="Capacitor charge" causality="output" variability="continuous">
      <Real unit="C" nominal="0.0002"/>
    </ScalarVariable>
    <ScalarVariable name="at_charge_limit" valueReference="57" description="The harvester holds the capacitor at max_voltage" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="energy_balance_residual" valueReference="58" description="E0 + harvested + derating - stored - delivered - ESR - leakage (0 up to integration error)" causality="output" variability="continuous">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="current" valueReference="59" description="Current from the capacitor to the terminals (negative = charging)" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="brownout_time" valueReference="45" description="Time of the first brown-out (exact); 0 while brownout_count = 0" causality="output" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="der_charge" valueReference="60" description="d charge/dt = -(current + leakage current) (0 at the charging limit)" causality="local" variability="continuous">
      <Real derivative="42" unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="der_esr_loss" valueReference="61" description="d esr_loss/dt = current^2 ESR" causality="local" variability="continuous">
      <Real derivative="35" unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="der_leakage_loss" valueReference="62" description="d leakage_loss/dt = leakage current x voltage" causality="local" variability="continuous">
      <Real derivative="36" unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="der_energy_delivered" valueReference="63" description="d energy_delivered/dt = load_power" causality="local" variability="continuous">
      <Real derivative="33" unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="der_energy_harvested" valueReference="64" description="d energy_harvested/dt = the harvested power used (at the charging limit: what holds the voltage there)" causality="local" variability="continuous">
      <Real derivative="34" unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="der_payload_on_time" valueReference="65" description="d payload_on_time/dt: 1 with the payload enabled and the chip alive, else 0" causality="local" variability="continuous">
      <Real derivative="39" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="brownout_margin" valueReference="70" description="Event indicator: terminal_voltage - min_voltage while the load draws (else 1); brown-out at 0" causality="local" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="collapse_margin" valueReference="71" description="Event indicator: v^2 - 4 ESR (load - harvest) while the load draws (else 1); the load collapses at 0" causality="local" variability="continuous">
      <Real unit="V2"/>
    </ScalarVariable>
    <ScalarVariable name="charge_limit_margin" valueReference="72" description="Event indicator: voltage - max_voltage while harvesting below the limit (else -1)" causality="local" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="restart_margin" valueReference="73" description="Event indicator: voltage - restart_voltage while browned out with allow_restart (else -1)" causality="local" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="float_margin" valueReference="74" description="Event indicator: harvest_power - the power that holds max_voltage at the limit (else 1)" causality="local" variability="continuous">
      <Real unit="W"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="27" dependencies="3 42" dependenciesKind="dependent dependent"/>
      <Unknown index="28" dependencies="2 3 4 42" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="29" dependencies="3 42" dependenciesKind="dependent dependent"/>
      <Unknown index="30" dependencies="3 42" dependenciesKind="dependent dependent"/>
      <Unknown index="31" dependencies="2 3 4 42" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="32" dependencies="2 3 4 42" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="33" dependencies="33" dependenciesKind="dependent"/>
      <Unknown index="34" dependencies="34" dependenciesKind="dependent"/>
      <Unknown index="35" dependencies="35" dependenciesKind="dependent"/>
      <Unknown index="36" dependencies="36" dependenciesKind="dependent"/>
      <Unknown index="37" dependencies="3 42" dependenciesKind="dependent dependent"/>
      <Unknown index="38" dependencies="39" dependenciesKind="dependent"/>
      <Unknown index="39" dependencies="39" dependenciesKind="dependent"/>
      <Unknown index="40" dependencies="2" dependenciesKind="dependent"/>
      <Unknown index="41" dependencies="3" dependenciesKind="dependent"/>
      <Unknown index="42" dependencies="42" dependenciesKind="dependent"/>
      <Unknown index="43" dependencies="2 3 4 42" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="44" dependencies="3 33 34 35 36 39 42" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="45" dependencies="2 3 4 42" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="46" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="47" dependencies="2 3 4 42" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="48" dependencies="2 3 4 42" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="49" dependencies="3 42" dependenciesKind="dependent dependent"/>
      <Unknown index="50" dependencies="2" dependenciesKind="dependent"/>
      <Unknown index="51" dependencies="2 3 4 42" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="52" dependencies="2" dependenciesKind="dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="27" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 18 19 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="28" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 18 19 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="29" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 18 19 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="30" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 18 19 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="31" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 18 19 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="32" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 18 19 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 18 19 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 18 19 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="41" dependencies="3 5 6 7 8 20 21" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="42" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 18 19 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="43" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 18 19 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="44" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 18 19 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="45" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 18 19 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="46" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 18 19 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
