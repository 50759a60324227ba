<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ChipSatEntry" guid="{7a51d08b-d1d4-f163-b709-6ae97faff506}" description="ChipSat atmospheric entry: planar point mass, rarefied-flow flat-plate aerodynamics, tabulated atmospheres (Vivenzio, Fries and Welch, IAC 2019), integrated by CVODE" author="AEM" version="0.1.0" copyright="Copyright (c) 2026 the AEM developers" license="MIT" generationTool="aem-fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="11">
  <ModelExchange modelIdentifier="ChipSatEntry" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="ChipSatEntry" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="1" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="kg/m2">
      <BaseUnit kg="1" m="-2"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="K">
      <BaseUnit K="1"/>
      <DisplayUnit name="degC" offset="-273.15"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Angle">
      <Real quantity="Angle" unit="rad" displayUnit="deg"/>
    </SimpleType>
    <SimpleType name="Altitude">
      <Real quantity="Length" unit="m" displayUnit="km"/>
    </SimpleType>
    <SimpleType name="Length">
      <Real quantity="Length" unit="m" displayUnit="mm"/>
    </SimpleType>
    <SimpleType name="Thickness">
      <Real quantity="Length" unit="m" displayUnit="um"/>
    </SimpleType>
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
  <DefaultExperiment startTime="0.0" stopTime="1000.0" tolerance="1e-8" stepSize="1.0"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="planet" valueReference="1" description="Planet: &quot;venus&quot; (R0 = 6051.8 km, g0 = 8.87 m/s2), &quot;earth&quot; (R0 = 6371 km, g0 = 9.80665 m/s2) or &quot;custom&quot; (planet_radius, surface_gravity and atmosphere_file required)" causality="parameter" variability="fixed">
      <String start="venus"/>
    </ScalarVariable>
    <ScalarVariable name="atmosphere_file" valueReference="2" description="Atmosphere table CSV (empty: the planet's built-in table; a relative path is relative to the process working directory)" causality="parameter" variability="fixed">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="upper_atmosphere" valueReference="3" description="Venus built-in table only: &quot;day&quot; or &quot;night&quot; side upper atmosphere (Keating 1985)" causality="parameter" variability="fixed">
      <String start="day"/>
    </ScalarVariable>
    <ScalarVariable name="shape" valueReference="4" description="Vehicle: &quot;flat_plate&quot; (side_length, thickness, material_density, angle_of_attack, eta_n, eta_t, cd_continuum) or &quot;fixed_coefficients&quot; (mass, reference_area, cd, cl)" causality="parameter" variability="fixed">
      <String start="flat_plate"/>
    </ScalarVariable>
    <ScalarVariable name="transitional_model" valueReference="5" description="Transitional C_D rule: &quot;linear_altitude&quot; (the paper's) or &quot;sine_squared_bridge&quot; (Wilmoth et al. 1997)" causality="parameter" variability="fixed">
      <String start="linear_altitude"/>
    </ScalarVariable>
    <ScalarVariable name="attitude" valueReference="70" description="Flat plate attitude: &quot;broadside&quot; (the paper's: held at angle_of_attack) or &quot;tumbling&quot; (coefficients averaged over uniformly random orientations: Storch's C_D averaged analytically, no lift, the continuum value on the mean projected area A/2)" causality="parameter" variability="fixed">
      <String start="broadside"/>
    </ScalarVariable>
    <ScalarVariable name="continuum_drag" valueReference="71" description="Flat plate continuum C_D: &quot;constant&quot; (the paper's cd_continuum) or &quot;disc&quot; (Clift, Grace and Weber 1978 broadside disc in the Reynolds number below Mach 0.8, modified Newtonian with the normal-shock C_p,max above Mach 1.2, a smoothstep between)" causality="parameter" variability="fixed">
      <String start="constant"/>
    </ScalarVariable>
    <ScalarVariable name="reemission_temperature" valueReference="72" description="Flat plate: temperature of Storch's diffuse re-emission v_w = sqrt(pi R T / 2): &quot;gas&quot; (the paper's) or &quot;wall&quot; (the wall_temperature input; also in the value frozen at Kn = 10)" causality="parameter" variability="fixed">
      <String start="gas"/>
    </ScalarVariable>
    <ScalarVariable name="side_length" valueReference="10" description="Flat plate side length, also the Knudsen length (&gt; 0)" causality="parameter" variability="fixed">
      <Real declaredType="Length" start="0.01" unit="m" displayUnit="mm" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="thickness" valueReference="11" description="Flat plate thickness (&gt; 0)" causality="parameter" variability="fixed">
      <Real declaredType="Thickness" start="2.5e-5" unit="m" displayUnit="um" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="material_density" valueReference="12" description="Flat plate material density (&gt; 0; silicon 2330)" causality="parameter" variability="fixed">
      <Real start="2330.0" unit="kg/m3" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="angle_of_attack" valueReference="13" description="Flat plate angle of attack, in (0, pi/2]; pi/2 = face on" causality="parameter" variability="fixed">
      <Real declaredType="Angle" start="1.5707963267948966" unit="rad" displayUnit="deg" min="0.0" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="eta_n" valueReference="14" description="Normal momentum accommodation coefficient, in [0, 1]" causality="parameter" variability="fixed">
      <Real start="1.0" unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="eta_t" valueReference="15" description="Tangential momentum accommodation coefficient, in [0, 1]" causality="parameter" variability="fixed">
      <Real start="1.0" unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="cd_continuum" valueReference="16" description="Flat plate continuum drag coefficient (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="1.28" unit="1" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="shield_thickness" valueReference="17" description="Flat plate: thickness of a heat shield (aerogel) on the face (&gt;= 0; 0 = bare chip); adds shield_density * shield_thickness per area to the mass (set it with ChipSatThermal's aerogel_thickness)" causality="parameter" variability="fixed">
      <Real declaredType="Thickness" start="0.0" unit="m" displayUnit="um" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="shield_density" valueReference="18" description="Flat plate: density of the heat shield (&gt;= 0; silica aerogel 100, as ChipSatThermal's aerogel_density)" causality="parameter" variability="fixed">
      <Real start="100.0" unit="kg/m3" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="mass" valueReference="20" description="fixed_coefficients only: vehicle mass (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="2800.0" unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="reference_area" valueReference="21" description="fixed_coefficients only: reference area (&gt; 0; Kn length = diameter of a disc of this area)" causality="parameter" variability="fixed">
      <Real start="6.157521601035994" unit="m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="cd" valueReference="22" description="fixed_coefficients only: drag coefficient (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="1.0" unit="1" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="cl" valueReference="23" description="fixed_coefficients only: lift coefficient" causality="parameter" variability="fixed">
      <Real start="0.0" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="h0" valueReference="30" description="Initial altitude (&gt; 0)" causality="parameter" variability="fixed">
      <Real declaredType="Altitude" start="150000.0" unit="m" displayUnit="km" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="v0" valueReference="31" description="Initial speed (&gt; 0)" causality="parameter" variability="fixed">
      <Real start="7237.0" unit="m/s" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gamma0" valueReference="32" description="Initial flight-path angle, positive below the horizontal, in [-pi/2, pi/2]" causality="parameter" variability="fixed">
      <Real declaredType="Angle" start="0.0" unit="rad" displayUnit="deg" min="-1.5707963267948966" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="band_low" valueReference="33" description="Lower edge of the science altitude band (&gt;= 0)" causality="parameter" variability="fixed">
      <Real declaredType="Altitude" start="47000.0" unit="m" displayUnit="km" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="band_high" valueReference="34" description="Upper edge of the science altitude band (&gt; band_low)" causality="parameter" variability="fixed">
      <Real declaredType="Altitude" start="51000.0" unit="m" displayUnit="km" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="rtol" valueReference="35" description="Integrator relative tolerance, in [1e-14, 1e-2]; a tolerance passed by the master in fmi2SetupExperiment takes precedence" causality="parameter" variability="fixed">
      <Real start="1e-8" unit="1" min="1e-14" max="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="planet_radius" valueReference="50" description="Reference radius R0 of the planet (altitude 0 of the atmosphere table); required (&gt; 0) for planet = &quot;custom&quot; (Mars: 3389.5e3); 0 = the built-in planet's, &gt; 0 overrides it" causality="parameter" variability="fixed">
      <Real start="0.0" unit="m" min="0.0" max="1000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="surface_gravity" valueReference="51" description="Gravity g0 at R0 (g = g0 R0^2 / (R0 + h)^2; also the unit of acceleration_load); required (&gt; 0) for planet = &quot;custom&quot; (Mars: 3.71); 0 = the built-in planet's, &gt; 0 overrides it" causality="parameter" variability="fixed">
      <Real start="0.0" unit="m/s2" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="wind_model" valueReference="60" description="Built-in mean wind, added to the inputs: &quot;none&quot; or &quot;venus_zonal_mean&quot; (Venus-GRAM's westward zonal wind: 1 + 99 h/80 m/s below 80 km (h in km), linear to 0 at 110 km, 0 above, times 1 - (latitude/90 deg)^4; relative to the rotating surface; only its component along the flight direction, cos(wind_azimuth), is modelled)" causality="parameter" variability="fixed">
      <String start="none"/>
    </ScalarVariable>
    <ScalarVariable name="latitude" valueReference="61" description="wind_model = &quot;venus_zonal_mean&quot;: latitude of the latitude factor, in [-pi/2, pi/2]" causality="parameter" variability="fixed">
      <Real declaredType="Angle" start="0.0" unit="rad" displayUnit="deg" min="-1.5707963267948966" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="wind_azimuth" valueReference="62" description="wind_model = &quot;venus_zonal_mean&quot;: angle between the flight direction and the westward zonal flow, in [-pi, pi] (0: the chip flies west, with the wind); the along-track wind is |u| cos(wind_azimuth), the cross-track part is not modelled" causality="parameter" variability="fixed">
      <Real declaredType="Angle" start="0.0" unit="rad" displayUnit="deg" min="-3.141592653589793" max="3.141592653589793"/>
    </ScalarVariable>
    <ScalarVariable name="turbulence_sigma" valueReference="63" description="Vertical turbulence: standard deviation of an Ornstein-Uhlenbeck vertical wind inside [turbulence_low, turbulence_high] (0 = none), sampled exactly every turbulence_time/50 from the start time and interpolated linearly: independent of the communication step, reproducible from seed" causality="parameter" variability="fixed">
      <Real start="0.0" unit="m/s" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="turbulence_time" valueReference="64" description="Vertical turbulence: correlation time tau of the Ornstein-Uhlenbeck process (&gt;= 10 s)" causality="parameter" variability="fixed">
      <Real start="1000.0" unit="s" min="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="turbulence_low" valueReference="65" description="Vertical turbulence: lower edge of its layer (&gt;= 0; the convective cloud layer of Venus starts at 48 km); faded in over 250 m" causality="parameter" variability="fixed">
      <Real declaredType="Altitude" start="48000.0" unit="m" displayUnit="km" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="turbulence_high" valueReference="66" description="Vertical turbulence: upper edge of its layer (&gt; turbulence_low; 55 km at Venus); faded out over 250 m" causality="parameter" variability="fixed">
      <Real declaredType="Altitude" start="55000.0" unit="m" displayUnit="km" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="67" description="Vertical turbulence: seed of its random numbers (any integer; the same seed, the same wind)" causality="parameter" variability="fixed">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="density_scale" valueReference="40" description="Factor on the tabulated density (in [1e-30, 1e3]; also scales pressure, divides the mean free path); a change applies from the current communication point" causality="input" variability="continuous">
      <Real start="1.0" unit="1" min="1e-30" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="wind_horizontal" valueReference="41" description="Horizontal wind along the flight direction, positive towards increasing downrange, relative to the rotating surface; added to wind_model's; held over a step, a change applies from the current communication point" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s" min="-300.0" max="300.0"/>
    </ScalarVariable>
    <ScalarVariable name="wind_vertical" valueReference="42" description="Vertical wind, positive up; added to the turbulence; held over a step, a change applies from the current communication point" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s" min="-300.0" max="300.0"/>
    </ScalarVariable>
    <ScalarVariable name="wall_temperature" valueReference="43" description="Wall (chip surface) temperature of the diffuse re-emission, used only with reemission_temperature = &quot;wall&quot; (&gt; 0; e.g. ChipSatThermal's surface_temperature); held over each step, a change applies from the current communication point" causality="input" variability="continuous">
      <Real declaredType="Temperature" start="300.0" unit="K" displayUnit="degC" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <ScalarVariable name="altitude" valueReference="100" description="Altitude above the reference radius" causality="output" variability="continuous">
      <Real declaredType="Altitude" unit="m" displayUnit="km" nominal="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="velocity" valueReference="101" description="Ground speed (relative to the rotating surface; the airspeed is airspeed)" causality="output" variability="continuous">
      <Real unit="m/s" nominal="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="flight_path_angle" valueReference="102" description="Flight-path angle of the ground velocity, positive below the horizontal (with wind it may leave [-pi/2, pi/2]: pi = flying backwards, carried by a headwind)" causality="output" variability="continuous">
      <Real declaredType="Angle" unit="rad" displayUnit="deg" nominal="1e-6"/>
    </ScalarVariable>
    <ScalarVariable name="downrange" valueReference="103" description="Ground track at the reference radius, over the rotating surface" causality="output" variability="continuous">
      <Real declaredType="Altitude" unit="m" displayUnit="km" nominal="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="mach" valueReference="104" description="Mach number of the airspeed" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="knudsen" valueReference="105" description="Knudsen number (mean free path / characteristic length)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="regime" valueReference="106" description="Flow regime: 0 free molecular, 1 transitional, 2 continuum" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="drag_coefficient" valueReference="107" description="C_D" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="lift_coefficient" valueReference="108" description="C_L" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="ballistic_coefficient" valueReference="109" description="m / (C_D A)" causality="output" variability="continuous">
      <Real unit="kg/m2"/>
    </ScalarVariable>
    <ScalarVariable name="acceleration_load" valueReference="110" description="Aerodynamic acceleration |D + L| / m in units of the planet's g0" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="dynamic_pressure" valueReference="111" description="rho V^2 / 2, V the airspeed" causality="output" variability="continuous">
      <Real unit="Pa"/>
    </ScalarVariable>
    <ScalarVariable name="density" valueReference="112" description="Atmospheric density (scaled)" causality="output" variability="continuous">
      <Real unit="kg/m3"/>
    </ScalarVariable>
    <ScalarVariable name="temperature" valueReference="113" description="Atmospheric temperature" causality="output" variability="continuous">
      <Real declaredType="Temperature" unit="K" displayUnit="degC"/>
    </ScalarVariable>
    <ScalarVariable name="pressure" valueReference="114" description="Atmospheric pressure (scaled)" causality="output" variability="continuous">
      <Real unit="Pa"/>
    </ScalarVariable>
    <ScalarVariable name="airspeed" valueReference="130" description="Speed relative to the air (velocity minus the wind): what the aerodynamics and heating use (connect it to ChipSatThermal's velocity when there is wind; equal to velocity without wind)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="wind_horizontal_total" valueReference="131" description="Total horizontal wind applied (input + wind_model), along the flight direction" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="wind_vertical_total" valueReference="132" description="Total vertical wind applied (input + turbulence), positive up" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="reynolds" valueReference="140" description="Reynolds number rho v L / mu (L: the Knudsen length; mu: Sutherland's law, CO2 for Venus, air for Earth, the nearer in molar mass for a custom table)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="time_in_band" valueReference="115" description="Time spent in [band_low, band_high] so far (the paper's useful time)" causality="output" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="in_band" valueReference="116" description="Inside the science altitude band" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="impact" valueReference="117" description="The vehicle reached the ground" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="peak_acceleration_load" valueReference="120" description="Peak acceleration load so far (g0 units)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="peak_acceleration_altitude" valueReference="121" description="Altitude of the peak acceleration load so far" causality="output" variability="continuous">
      <Real declaredType="Altitude" unit="m" displayUnit="km"/>
    </ScalarVariable>
    <ScalarVariable name="peak_acceleration_time" valueReference="122" description="Time of the peak acceleration load so far" causality="output" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="time_to_ground" valueReference="123" description="Time from the start to ground impact; -1 until impact" causality="output" variability="discrete">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="mach1_altitude" valueReference="124" description="Altitude of the first decreasing Mach 1 crossing; -1 until it happens" causality="output" variability="discrete">
      <Real declaredType="Altitude" unit="m" displayUnit="km"/>
    </ScalarVariable>
    <ScalarVariable name="kn10_altitude" valueReference="125" description="Altitude of the first downward Kn = 10 crossing; -1 until it happens" causality="output" variability="discrete">
      <Real declaredType="Altitude" unit="m" displayUnit="km"/>
    </ScalarVariable>
    <ScalarVariable name="kn01_altitude" valueReference="126" description="Altitude of the first downward Kn = 0.1 crossing; -1 until it happens" causality="output" variability="discrete">
      <Real declaredType="Altitude" unit="m" displayUnit="km"/>
    </ScalarVariable>
    <ScalarVariable name="escaped" valueReference="118" description="The vehicle escaped the planet (climbing out of the atmosphere unbound, or towards an apoapsis beyond 100 planet radii); the run ends there, as at impact, and the log says why (true at initialization if the start itself escapes: at or above the table's top, not descending)" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="der_altitude" valueReference="150" description="d altitude/dt = -v sin(gamma)" causality="local" variability="continuous">
      <Real derivative="43" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="der_velocity" valueReference="151" description="d velocity/dt: drag and gravity along the path" causality="local" variability="continuous">
      <Real derivative="44" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="der_flight_path_angle" valueReference="152" description="d flight_path_angle/dt: gravity, lift and the curvature of the planet" causality="local" variability="continuous">
      <Real derivative="45" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="der_downrange" valueReference="153" description="d downrange/dt = v cos(gamma) R0 / (R0 + h)" causality="local" variability="continuous">
      <Real derivative="46" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="ground_indicator" valueReference="160" description="Event indicator: altitude; ground impact at 0 (terminates)" causality="local" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="band_high_indicator" valueReference="161" description="Event indicator: altitude - band_high; entering or leaving the band at 0" causality="local" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="band_low_indicator" valueReference="162" description="Event indicator: altitude - band_low; leaving or entering the band at 0" causality="local" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="kn10_indicator" valueReference="163" description="Event indicator: ln(mean free path) - ln(10 L s); Kn = 10 at 0 (free molecular to transitional, Storch's coefficients frozen)" causality="local" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="kn01_indicator" valueReference="164" description="Event indicator: ln(mean free path) - ln(0.1 L s); Kn = 0.1 at 0 (transitional to continuum)" causality="local" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="mach1_indicator" valueReference="165" description="Event indicator: Mach - 1" causality="local" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="table_top_indicator" valueReference="166" description="Event indicator: altitude - the atmosphere table's top (+-1 after it fired until 1 km away); the escape check when climbing through it" causality="local" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="ceiling_indicator" valueReference="167" description="Event indicator: altitude - the escape ceiling (100 planet radii)" causality="local" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="altitude_event_indicator" valueReference="168" description="Event indicator: altitude - 100 km (the library's event altitude)" causality="local" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="speed_event_indicator" valueReference="169" description="Event indicator: velocity - 1 m/s (the library's event speed)" causality="local" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="load_rate_indicator" valueReference="170" description="Event indicator: d acceleration_load/dt along the trajectory (the regime held); a peak of the load at a decreasing 0 (peak_acceleration_load is exact there)" causality="local" variability="continuous">
      <Real unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle_mass" valueReference="200" description="Mass of the vehicle (flat plate: (material_density * thickness + shield_density * shield_thickness) * side_length^2)" causality="calculatedParameter" variability="fixed">
      <Real unit="kg"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle_reference_area" valueReference="201" description="Reference area of the vehicle (flat plate: side_length^2)" causality="calculatedParameter" variability="fixed">
      <Real unit="m2"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="43" dependencies="43" dependenciesKind="dependent"/>
      <Unknown index="44" dependencies="44" dependenciesKind="dependent"/>
      <Unknown index="45" dependencies="44 45" dependenciesKind="dependent dependent"/>
      <Unknown index="46" dependencies="46" dependenciesKind="dependent"/>
      <Unknown index="47" dependencies="1 40 41 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="48" dependencies="39 43" dependenciesKind="dependent dependent"/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies="1 39 40 41 42 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="51" dependencies="1 39 40 41 42 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="52" dependencies="1 39 40 41 42 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="53" dependencies="1 39 40 41 42 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="54" dependencies="1 39 40 41 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="55" dependencies="39 43" dependenciesKind="dependent dependent"/>
      <Unknown index="56" dependencies="43" dependenciesKind="dependent"/>
      <Unknown index="57" dependencies="39 43" dependenciesKind="dependent dependent"/>
      <Unknown index="58" dependencies="1 40 41 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="59" dependencies="40 43" dependenciesKind="dependent dependent"/>
      <Unknown index="60" dependencies="1 41 43" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="61" dependencies="1 39 40 41 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="73" dependencies="44 45" dependenciesKind="dependent dependent"/>
      <Unknown index="74" dependencies="1 39 40 41 42 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="75" dependencies="1 39 40 41 42 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="76" dependencies="43 44 45" dependenciesKind="dependent dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="43" dependencies="23" dependenciesKind="dependent"/>
      <Unknown index="44" dependencies="24" dependenciesKind="dependent"/>
      <Unknown index="45" dependencies="25" dependenciesKind="dependent"/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies="2 3 4 23 24 25 31 32 33 34 35 36 37 38 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="48" dependencies="2 3 4 5 10 20 23 39" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="49" dependencies="2 3 4 5 10 20 23 39" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="50" dependencies="2 3 4 5 6 7 8 9 10 13 14 15 16 20 21 22 23 24 25 31 32 33 34 35 36 37 38 39 40 41 42" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="51" dependencies="2 3 4 5 6 7 8 9 10 13 14 15 16 20 21 22 23 24 25 31 32 33 34 35 36 37 38 39 40 41 42" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="52" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 30 31 32 33 34 35 36 37 38 39 40 41 42" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="53" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 30 31 32 33 34 35 36 37 38 39 40 41 42" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="54" dependencies="2 3 4 23 24 25 31 32 33 34 35 36 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="55" dependencies="2 3 4 23 39" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="56" dependencies="2 3 4 23" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="57" dependencies="2 3 4 23 39" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="58" dependencies="23 24 25 31 32 33 34 35 36 37 38 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="59" dependencies="23 31 32 33 34 35 36 37 38 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="60" dependencies="23 31 32 33 34 35 36 37 38 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="61" dependencies="2 3 4 5 10 20 23 24 25 31 32 33 34 35 36 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies="23 26 27" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 30 31 32 33 34 35 36 37 38 39 40 41 42" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="66" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 30 31 32 33 34 35 36 37 38 39 40 41 42" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="67" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 30 31 32 33 34 35 36 37 38 39 40 41 42" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies="2 3 4 23 24 25 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="88" dependencies="5 10 11 12 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="89" dependencies="5 10 20" dependenciesKind="dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
