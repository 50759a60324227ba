<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ChipSatThermal" guid="{71af8566-6531-161e-4deb-89d410433b35}" description="ChipSat heating (free molecular / Matting / Sutton-Graves), radiation, convection and conduction through an optional aerogel shield, per unit area" author="AEM" version="0.1.0" copyright="Copyright (c) 2026 the AEM developers" license="MIT" generationTool="aem-fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="5">
  <ModelExchange modelIdentifier="ChipSatThermal" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="ChipSatThermal" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="km" factor="0.001"/>
      <DisplayUnit name="mm" factor="1000.0"/>
      <DisplayUnit name="um" factor="1000000.0"/>
    </Unit>
    <Unit name="1/m">
      <BaseUnit m="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="K">
      <BaseUnit K="1"/>
      <DisplayUnit name="degC" offset="-273.15"/>
    </Unit>
    <Unit name="K/s">
      <BaseUnit s="-1" K="1"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="W/m2">
      <BaseUnit kg="1" s="-3"/>
    </Unit>
    <Unit name="J/m2">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="W/(m2.K)">
      <BaseUnit kg="1" s="-3" K="-1"/>
    </Unit>
    <Unit name="W/(m.K)">
      <BaseUnit kg="1" m="1" s="-3" K="-1"/>
    </Unit>
    <Unit name="J/(kg.K)">
      <BaseUnit m="2" s="-2" K="-1"/>
    </Unit>
    <Unit name="kg/mol">
      <BaseUnit kg="1" mol="-1"/>
    </Unit>
    <Unit name="Pa.s">
      <BaseUnit kg="1" m="-1" s="-1"/>
    </Unit>
    <Unit name="kg0.5/m"/>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Length">
      <Real quantity="Length" unit="m" displayUnit="mm"/>
    </SimpleType>
    <SimpleType name="Thickness">
      <Real quantity="Length" unit="m" displayUnit="um"/>
    </SimpleType>
    <SimpleType name="Temperature">
      <Real quantity="ThermodynamicTemperature" unit="K" displayUnit="degC"/>
    </SimpleType>
    <SimpleType name="Angle">
      <Real quantity="Angle" unit="rad" displayUnit="deg"/>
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
  <DefaultExperiment startTime="0.0" stopTime="100.0" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="gas" valueReference="10" description="Planet / gas: &quot;venus&quot; (CO2, VIRA), &quot;earth&quot; (air) or &quot;custom&quot; (gas_molar_mass, gas_heat_capacity_ratio, gas_viscosity_ref, gas_viscosity_ref_temperature, gas_sutherland_constant, sutton_graves_k)" causality="parameter" variability="fixed">
      <String start="venus"/>
    </ScalarVariable>
    <ScalarVariable name="energy_accommodation" valueReference="11" description="Free-molecular energy accommodation coefficient" causality="parameter" variability="fixed">
      <Real start="1.0" unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="nose_radius" valueReference="12" description="Effective nose radius for Sutton-Graves (&gt; 0)" causality="parameter" variability="fixed">
      <Real declaredType="Length" start="0.01" unit="m" displayUnit="mm" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="plate_length" valueReference="13" description="Flat-plate length of the convective correlation (&gt; 0)" causality="parameter" variability="fixed">
      <Real declaredType="Length" start="0.01" unit="m" displayUnit="mm" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="min_nusselt" valueReference="14" description="Still-gas conduction floor of the Nusselt number (8/pi: thin disc)" causality="parameter" variability="fixed">
      <Real start="2.5464790894703255" unit="1" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="smooth_regime_edges" valueReference="15" description="Blend the transitional bridge into the limits so that the flux is continuous in Kn" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="chip_thickness" valueReference="16" description="Silicon chip thickness (&gt; 0)" causality="parameter" variability="fixed">
      <Real declaredType="Thickness" start="2.5e-5" unit="m" displayUnit="um" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="chip_density" valueReference="17" description="Silicon density (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="2330.0" unit="kg/m3" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="aerogel_thickness" valueReference="18" description="Aerogel shield thickness on the windward face (0 = bare chip, else &gt;= 1e-6; set ChipSatEntry's shield_thickness to the same value for the shield's mass)" causality="parameter" variability="fixed">
      <Real declaredType="Thickness" start="0.0" unit="m" displayUnit="um" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="aerogel_nodes" valueReference="19" description="Conduction elements through the aerogel (1 = lumped)" causality="parameter" variability="fixed">
      <Integer start="8" min="1" max="50"/>
    </ScalarVariable>
    <ScalarVariable name="aerogel_density" valueReference="20" description="Aerogel density (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="100.0" unit="kg/m3" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="aerogel_specific_heat" valueReference="21" description="Aerogel specific heat (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="900.0" unit="J/(kg.K)" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="aerogel_conductivity" valueReference="22" description="Aerogel solid + gas conductivity (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="0.0093" unit="W/(m.K)" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="aerogel_extinction" valueReference="23" description="Aerogel Rosseland extinction coefficient (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="2400.0" unit="1/m" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="emissivity" valueReference="24" description="Total hemispherical emissivity of both faces, in (0, 1]" causality="parameter" variability="fixed">
      <Real start="0.8" unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="sink_mode" valueReference="25" description="Radiative sink: &quot;ambient&quot; (input temperature) or &quot;fixed&quot; (sink_temperature)" causality="parameter" variability="fixed">
      <String start="ambient"/>
    </ScalarVariable>
    <ScalarVariable name="sink_temperature" valueReference="26" description="Fixed radiative sink temperature (sink_mode = &quot;fixed&quot;)" causality="parameter" variability="fixed">
      <Real declaredType="Temperature" start="2.725" unit="K" displayUnit="degC" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="initial_temperature" valueReference="27" description="Initial temperature of every node (&gt; 0, below melting_temperature)" causality="parameter" variability="fixed">
      <Real declaredType="Temperature" start="300.0" unit="K" displayUnit="degC" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="temperature_limit" valueReference="28" description="Electronics temperature limit (125 C)" causality="parameter" variability="fixed">
      <Real declaredType="Temperature" start="398.15" unit="K" displayUnit="degC" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="melting_temperature" valueReference="29" description="Silicon melting point" causality="parameter" variability="fixed">
      <Real declaredType="Temperature" start="1687.0" unit="K" displayUnit="degC" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="rtol" valueReference="30" description="Integrator relative tolerance, in [1e-12, 0.1)" causality="parameter" variability="fixed">
      <Real start="1e-8" unit="1" min="1e-12" max="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="atol_temperature" valueReference="31" description="Integrator absolute tolerance on temperatures (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="1e-6" unit="K" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="atol_energy" valueReference="32" description="Integrator absolute tolerance on the energy accumulators (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="0.001" unit="J/m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gas_molar_mass" valueReference="70" description="gas = &quot;custom&quot;: molar mass M (&gt; 0; CO2 0.04401); c_p = gamma/(gamma-1) R*/M" causality="parameter" variability="fixed">
      <Real start="0.0" unit="kg/mol" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gas_heat_capacity_ratio" valueReference="71" description="gas = &quot;custom&quot;: ratio of specific heats gamma, in (1, 5/3] (CO2 1.29 at 300 K, 1.33 at 210 K); conductivity by Eucken, k = mu (c_p + 5/4 R*/M)" causality="parameter" variability="fixed">
      <Real start="0.0" unit="1" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gas_viscosity_ref" valueReference="72" description="gas = &quot;custom&quot;: Sutherland reference viscosity mu_ref (&gt; 0; CO2 1.370e-5), mu = mu_ref (T/T_ref)^1.5 (T_ref + S)/(T + S)" causality="parameter" variability="fixed">
      <Real start="0.0" unit="Pa.s" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gas_viscosity_ref_temperature" valueReference="73" description="gas = &quot;custom&quot;: temperature T_ref of gas_viscosity_ref (&gt; 0; CO2 273)" causality="parameter" variability="fixed">
      <Real start="0.0" unit="K" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gas_sutherland_constant" valueReference="74" description="gas = &quot;custom&quot;: Sutherland constant S (&gt; 0; CO2 222)" causality="parameter" variability="fixed">
      <Real start="0.0" unit="K" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="sutton_graves_k" valueReference="75" description="gas = &quot;custom&quot;: Sutton-Graves k of the continuum heating k sqrt(rho/nose_radius) v^3 (&gt; 0; CO2 1.898e-4)" causality="parameter" variability="fixed">
      <Real start="0.0" unit="kg0.5/m" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="angle_of_attack" valueReference="80" description="Angle between the flow and the plate, in [0, pi/2] (pi/2 = broadside); the aerodynamic flux per plate area scales with its sine (set it as ChipSatEntry's angle_of_attack; attitude = &quot;broadside&quot; only)" causality="parameter" variability="fixed">
      <Real declaredType="Angle" start="1.5707963267948966" unit="rad" displayUnit="deg" min="0.0" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="attitude" valueReference="81" description="&quot;broadside&quot; (at angle_of_attack, the flux on the windward face) or &quot;tumbling&quot; (orientation-averaged projected area: half the broadside flux, shared by both faces)" causality="parameter" variability="fixed">
      <String start="broadside"/>
    </ScalarVariable>
    <ScalarVariable name="solar_flux" valueReference="82" description="Solar irradiance at the chip, normal to the sun (0 = night; Venus above the clouds about 2600; held at all altitudes)" causality="parameter" variability="fixed">
      <Real start="0.0" unit="W/m2" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="solar_absorptivity" valueReference="83" description="Solar absorptivity of the sunlit face (no effect while solar_flux = 0)" causality="parameter" variability="fixed">
      <Real start="0.7" unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="solar_zenith_angle" valueReference="84" description="Angle between the sun and the normal of the sunlit (leeward, chip) face, in [0, pi/2]; absorbed = solar_absorptivity solar_flux cos(solar_zenith_angle)" causality="parameter" variability="fixed">
      <Real declaredType="Angle" start="0.0" unit="rad" displayUnit="deg" min="0.0" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="aerogel_conductivity_model" valueReference="85" description="Aerogel solid + gas conductivity: &quot;constant&quot; (aerogel_conductivity) or &quot;pressure&quot; (rarefied pore gas at the pressure input, fitted to 9.3 mW/(m K) at 1 atm and 3.2 at 0.1 atm; aerogel_conductivity must stay at its start value)" causality="parameter" variability="fixed">
      <String start="constant"/>
    </ScalarVariable>
    <ScalarVariable name="density" valueReference="1" description="Ambient gas density" causality="input" variability="continuous">
      <Real start="2.6303071723057904e-7" unit="kg/m3" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="velocity" valueReference="2" description="Speed relative to the gas (sign ignored)" causality="input" variability="continuous">
      <Real start="4176.1451016167275" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="temperature" valueReference="3" description="Ambient gas temperature (&gt; 0); the radiative sink when sink_mode = &quot;ambient&quot;" causality="input" variability="continuous">
      <Real declaredType="Temperature" start="193.9633451793007" unit="K" displayUnit="degC" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pressure" valueReference="4" description="Ambient pressure: the gas in the aerogel's pores with aerogel_conductivity_model = &quot;pressure&quot; (else validated only)" causality="input" variability="continuous">
      <Real start="0.0100050492974617" unit="Pa" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="knudsen" valueReference="5" description="Knudsen number (&gt; 0): free molecular above 10, continuum below 0.1" causality="input" variability="continuous">
      <Real start="55.55695415856577" unit="1" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="heat_flux" valueReference="40" description="Absorbed aerodynamic heat flux per unit plate area: on the windward face (broadside) or shared by both faces (tumbling); held over a step, or following the inputs extrapolated with their derivatives" causality="output" variability="continuous">
      <Real unit="W/m2"/>
    </ScalarVariable>
    <ScalarVariable name="surface_temperature" valueReference="41" description="Windward surface temperature (= chip temperature for a bare chip)" causality="output" variability="continuous">
      <Real declaredType="Temperature" unit="K" displayUnit="degC"/>
    </ScalarVariable>
    <ScalarVariable name="chip_temperature" valueReference="42" description="Chip temperature" causality="output" variability="continuous">
      <Real declaredType="Temperature" unit="K" displayUnit="degC" nominal="500.0"/>
    </ScalarVariable>
    <ScalarVariable name="heat_load" valueReference="43" description="Time integral of heat_flux (exact)" causality="output" variability="continuous">
      <Real unit="J/m2" nominal="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="peak_chip_temperature" valueReference="44" description="Highest chip temperature so far (internal steps and interior maxima included)" causality="output" variability="continuous">
      <Real declaredType="Temperature" unit="K" displayUnit="degC"/>
    </ScalarVariable>
    <ScalarVariable name="chip_over_limit" valueReference="45" description="The chip is above temperature_limit now" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="melted" valueReference="46" description="The chip has reached melting_temperature (latched; latent heat not modelled)" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="absorbed_energy" valueReference="47" description="Absorbed aerodynamic energy (= heat_load)" causality="output" variability="continuous">
      <Real unit="J/m2"/>
    </ScalarVariable>
    <ScalarVariable name="radiated_energy" valueReference="48" description="Energy radiated away (net of sink back-radiation)" causality="output" variability="continuous">
      <Real unit="J/m2" nominal="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="convected_energy" valueReference="49" description="Energy lost to the gas by convection (negative when the gas heats the chip)" causality="output" variability="continuous">
      <Real unit="J/m2" nominal="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="stored_energy" valueReference="50" description="Heat stored since the start (exact enthalpy change)" causality="output" variability="continuous">
      <Real unit="J/m2"/>
    </ScalarVariable>
    <ScalarVariable name="energy_balance_residual" valueReference="51" description="absorbed - radiated - convected - stored (0 up to integration error)" causality="output" variability="continuous">
      <Real unit="J/m2"/>
    </ScalarVariable>
    <ScalarVariable name="radiated_flux" valueReference="53" description="Net radiated flux from both faces (positive = cooling)" causality="output" variability="continuous">
      <Real unit="W/m2"/>
    </ScalarVariable>
    <ScalarVariable name="convective_flux" valueReference="54" description="Net convective flux from the gas into the body, both faces (positive = heating)" causality="output" variability="continuous">
      <Real unit="W/m2"/>
    </ScalarVariable>
    <ScalarVariable name="heat_transfer_coefficient" valueReference="55" description="Convective heat-transfer coefficient on each face" causality="output" variability="continuous">
      <Real unit="W/(m2.K)"/>
    </ScalarVariable>
    <ScalarVariable name="flow_regime" valueReference="56" description="Flow regime of the inputs: 0 free molecular, 1 transitional, 2 continuum" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="solar_flux_absorbed" valueReference="60" description="Absorbed solar flux on the sunlit (leeward, chip) face" causality="output" variability="continuous">
      <Real unit="W/m2"/>
    </ScalarVariable>
    <ScalarVariable name="aerogel_solid_gas_conductivity" valueReference="61" description="Aerogel solid + gas conductivity at the current pressure (the radiative part 16 sigma T^3/(3 extinction) adds at each element's temperature)" causality="output" variability="continuous">
      <Real unit="W/(m.K)"/>
    </ScalarVariable>
    <ScalarVariable name="peak_heat_flux" valueReference="52" description="Maximum of heat_flux over the run (exact: heat_flux is constant over each step)" causality="output" variability="continuous">
      <Real unit="W/m2"/>
    </ScalarVariable>
    <ScalarVariable name="limit_crossings" valueReference="57" description="Number of crossings of temperature_limit by the chip (either direction)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="melt_time" valueReference="58" description="Time the chip reached melting_temperature; 0 while melted is false" causality="output" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="der_chip_temperature" valueReference="90" description="d chip_temperature/dt: absorbed + convected - radiated flux over the chip's heat capacity" causality="local" variability="continuous">
      <Real derivative="44" unit="K/s"/>
    </ScalarVariable>
    <ScalarVariable name="der_radiated_energy" valueReference="91" description="d radiated_energy/dt = radiated_flux" causality="local" variability="continuous">
      <Real derivative="50" unit="W/m2"/>
    </ScalarVariable>
    <ScalarVariable name="der_convected_energy" valueReference="92" description="d convected_energy/dt = -convective_flux" causality="local" variability="continuous">
      <Real derivative="51" unit="W/m2"/>
    </ScalarVariable>
    <ScalarVariable name="der_heat_load" valueReference="93" description="d heat_load/dt = heat_flux" causality="local" variability="continuous">
      <Real derivative="45" unit="W/m2"/>
    </ScalarVariable>
    <ScalarVariable name="melt_margin" valueReference="94" description="Event indicator: chip_temperature - melting_temperature until melted (then 1)" causality="local" variability="continuous">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="limit_margin" valueReference="95" description="Event indicator: chip_temperature - temperature_limit" causality="local" variability="continuous">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="heating_rate" valueReference="96" description="Event indicator: d chip_temperature/dt (from + to -: a peak of the chip temperature)" causality="local" variability="continuous">
      <Real unit="K/s"/>
    </ScalarVariable>
    <ScalarVariable name="free_molecular_edge" valueReference="97" description="Event indicator: knudsen - 10 (the free-molecular edge of the heating)" causality="local" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="continuum_edge" valueReference="98" description="Event indicator: knudsen - 0.1 (the continuum edge of the heating)" causality="local" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="42" dependencies="37 38 41" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="43" dependencies="44" dependenciesKind="dependent"/>
      <Unknown index="44" dependencies="44" dependenciesKind="dependent"/>
      <Unknown index="45" dependencies="45" dependenciesKind="dependent"/>
      <Unknown index="46" dependencies="44" dependenciesKind="dependent"/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies="45" dependenciesKind="dependent"/>
      <Unknown index="50" dependencies="50" dependenciesKind="dependent"/>
      <Unknown index="51" dependencies="51" dependenciesKind="dependent"/>
      <Unknown index="52" dependencies="44" dependenciesKind="dependent"/>
      <Unknown index="53" dependencies="44 45 50 51" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="54" dependencies="39 44" dependenciesKind="dependent dependent"/>
      <Unknown index="55" dependencies="37 38 39 41 44" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="56" dependencies="37 38 39 41" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="57" dependencies="41" dependenciesKind="dependent"/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies="40" dependenciesKind="dependent"/>
      <Unknown index="60" dependencies="37 38 41" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="63" dependencies="37 38 39 41 44" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="64" dependencies="39 44" dependenciesKind="dependent dependent"/>
      <Unknown index="65" dependencies="37 38 39 41 44" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="66" dependencies="37 38 41" dependenciesKind="dependent dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="42" dependencies="2 3 4 5 6 7 25 26 27 28 29 30 31 32 37 38 39 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="43" dependencies="19" dependenciesKind="dependent"/>
      <Unknown index="44" dependencies="19" dependenciesKind="dependent"/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies="19" dependenciesKind="dependent"/>
      <Unknown index="47" dependencies="19 20" dependenciesKind="dependent dependent"/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies="16 17 18 19 39" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="55" dependencies="2 5 6 19 25 26 27 28 29 37 38 39 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="56" dependencies="2 3 4 5 6 7 25 26 27 28 29 30 31 32 37 38 39 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="57" dependencies="41" dependenciesKind="dependent"/>
      <Unknown index="58" dependencies="33 34 35" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="59" dependencies="14 36 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="60" dependencies="2 3 4 5 6 7 25 26 27 28 29 30 31 32 37 38 39 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
