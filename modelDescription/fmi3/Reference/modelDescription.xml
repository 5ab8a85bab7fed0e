<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Reference" instantiationToken="{5d0c7a52-8f4e-4d1b-9a57-3c2e61f0b9a4}" description="Reference signals (constant, step, sine, table) with their first two time derivatives for the altitude, attitude and horizontal position channels of a quadrotor flight controller" author="FtSta project" version="0.1.0" license="MIT OR Apache-2.0" generationTool="fmi2-export (cargo xtask model-description)" generationDateAndTime="2026-12-22T04:35:00Z" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="Reference"
    needsExecutionTool="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    providesDirectionalDerivatives="false"
    providesAdjointDerivatives="false"
    providesPerElementDependencies="false"
    canHandleVariableCommunicationStepSize="true"
    maxOutputDerivativeOrder="0"
    providesIntermediateUpdate="false"
    mightReturnEarlyFromDoStep="false"
    canReturnEarlyAfterIntermediateUpdate="false"
    hasEventMode="false"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="m" unit="m"/>
    <Float64Type name="m/s" unit="m/s"/>
    <Float64Type name="m/s2" unit="m/s2"/>
    <Float64Type name="rad" unit="rad"/>
    <Float64Type name="rad/s" unit="rad/s"/>
    <Float64Type name="rad/s2" unit="rad/s2"/>
    <Float64Type name="s" unit="s"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Calls that returned fmi3Warning"/>
    <Category name="logStatusDiscard" description="Calls that returned fmi3Discard (always logged): a non-finite input refused, naming the variable and the value; the instance is unchanged"/>
    <Category name="logStatusError" description="Calls that returned fmi3Error (always logged, whatever fmi3SetDebugLogging says)"/>
    <Category name="logStatusFatal" description="Calls that returned fmi3Fatal (always logged)"/>
    <Category name="logCalls" description="Every FMI function call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000000" description="Simulation time: the end of the last step (the start time before the first)" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="ref.z" valueReference="0" description="Altitude reference z_d, world frame (z up)" causality="output" variability="continuous" declaredType="m"/>
    <Float64 name="ref.z_dot" valueReference="1" description="First time derivative of ref.z" causality="output" variability="continuous" declaredType="m/s"/>
    <Float64 name="ref.z_ddot" valueReference="2" description="Second time derivative of ref.z" causality="output" variability="continuous" declaredType="m/s2"/>
    <Int32 name="z.kind" valueReference="3" description="Shape of ref.z: 0 constant (z.value), 1 step (z.from before z.time, z.to from then on), 2 sine (z.offset + z.amplitude sin(z.angular_frequency t + z.phase)), 3 table (linear between the z.table_points samples z.table.t/v[k], held outside)" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="3"/>
    <Float64 name="z.value" valueReference="4" description="Constant reference value (kind 0) of ref.z" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.from" valueReference="5" description="Step: value before the switch time (kind 1) of ref.z" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.to" valueReference="6" description="Step: value from the switch time on (kind 1) of ref.z" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.time" valueReference="7" description="Step: switch time (kind 1) of ref.z" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0"/>
    <Float64 name="z.amplitude" valueReference="8" description="Sine: amplitude (kind 2) of ref.z" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.angular_frequency" valueReference="9" description="Sine: angular frequency omega (kind 2) of ref.z" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0.0"/>
    <Float64 name="z.phase" valueReference="10" description="Sine: phase at t = 0 (kind 2) of ref.z" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="z.offset" valueReference="11" description="Sine: offset added to the sine (kind 2) of ref.z" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Int32 name="z.table_points" valueReference="12" description="Table: number of samples of ref.z used (kind 3), the first z.table.t/v[1..n]" causality="parameter" variability="fixed" initial="exact" start="2" min="2" max="16"/>
    <Float64 name="z.table.t[1]" valueReference="13" description="Table: time of sample 1 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0"/>
    <Float64 name="z.table.v[1]" valueReference="14" description="Table: value of sample 1 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[2]" valueReference="15" description="Table: time of sample 2 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="1.0"/>
    <Float64 name="z.table.v[2]" valueReference="16" description="Table: value of sample 2 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[3]" valueReference="17" description="Table: time of sample 3 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="2.0"/>
    <Float64 name="z.table.v[3]" valueReference="18" description="Table: value of sample 3 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[4]" valueReference="19" description="Table: time of sample 4 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="3.0"/>
    <Float64 name="z.table.v[4]" valueReference="20" description="Table: value of sample 4 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[5]" valueReference="21" description="Table: time of sample 5 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="4.0"/>
    <Float64 name="z.table.v[5]" valueReference="22" description="Table: value of sample 5 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[6]" valueReference="23" description="Table: time of sample 6 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="5.0"/>
    <Float64 name="z.table.v[6]" valueReference="24" description="Table: value of sample 6 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[7]" valueReference="25" description="Table: time of sample 7 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="6.0"/>
    <Float64 name="z.table.v[7]" valueReference="26" description="Table: value of sample 7 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[8]" valueReference="27" description="Table: time of sample 8 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="7.0"/>
    <Float64 name="z.table.v[8]" valueReference="28" description="Table: value of sample 8 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[9]" valueReference="29" description="Table: time of sample 9 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="8.0"/>
    <Float64 name="z.table.v[9]" valueReference="30" description="Table: value of sample 9 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[10]" valueReference="31" description="Table: time of sample 10 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="9.0"/>
    <Float64 name="z.table.v[10]" valueReference="32" description="Table: value of sample 10 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[11]" valueReference="33" description="Table: time of sample 11 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="10.0"/>
    <Float64 name="z.table.v[11]" valueReference="34" description="Table: value of sample 11 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[12]" valueReference="35" description="Table: time of sample 12 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="11.0"/>
    <Float64 name="z.table.v[12]" valueReference="36" description="Table: value of sample 12 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[13]" valueReference="37" description="Table: time of sample 13 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="12.0"/>
    <Float64 name="z.table.v[13]" valueReference="38" description="Table: value of sample 13 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[14]" valueReference="39" description="Table: time of sample 14 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="13.0"/>
    <Float64 name="z.table.v[14]" valueReference="40" description="Table: value of sample 14 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[15]" valueReference="41" description="Table: time of sample 15 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="14.0"/>
    <Float64 name="z.table.v[15]" valueReference="42" description="Table: value of sample 15 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="z.table.t[16]" valueReference="43" description="Table: time of sample 16 of ref.z (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="15.0"/>
    <Float64 name="z.table.v[16]" valueReference="44" description="Table: value of sample 16 of ref.z (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="ref.phi" valueReference="45" description="Roll reference phi_d" causality="output" variability="continuous" declaredType="rad"/>
    <Float64 name="ref.phi_dot" valueReference="46" description="First time derivative of ref.phi" causality="output" variability="continuous" declaredType="rad/s"/>
    <Float64 name="ref.phi_ddot" valueReference="47" description="Second time derivative of ref.phi" causality="output" variability="continuous" declaredType="rad/s2"/>
    <Int32 name="phi.kind" valueReference="48" description="Shape of ref.phi: 0 constant (phi.value), 1 step (phi.from before phi.time, phi.to from then on), 2 sine (phi.offset + phi.amplitude sin(phi.angular_frequency t + phi.phase)), 3 table (linear between the phi.table_points samples phi.table.t/v[k], held outside)" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="3"/>
    <Float64 name="phi.value" valueReference="49" description="Constant reference value (kind 0) of ref.phi" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.from" valueReference="50" description="Step: value before the switch time (kind 1) of ref.phi" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.to" valueReference="51" description="Step: value from the switch time on (kind 1) of ref.phi" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.time" valueReference="52" description="Step: switch time (kind 1) of ref.phi" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0"/>
    <Float64 name="phi.amplitude" valueReference="53" description="Sine: amplitude (kind 2) of ref.phi" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.angular_frequency" valueReference="54" description="Sine: angular frequency omega (kind 2) of ref.phi" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0.0"/>
    <Float64 name="phi.phase" valueReference="55" description="Sine: phase at t = 0 (kind 2) of ref.phi" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.offset" valueReference="56" description="Sine: offset added to the sine (kind 2) of ref.phi" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Int32 name="phi.table_points" valueReference="57" description="Table: number of samples of ref.phi used (kind 3), the first phi.table.t/v[1..n]" causality="parameter" variability="fixed" initial="exact" start="2" min="2" max="16"/>
    <Float64 name="phi.table.t[1]" valueReference="58" description="Table: time of sample 1 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0"/>
    <Float64 name="phi.table.v[1]" valueReference="59" description="Table: value of sample 1 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[2]" valueReference="60" description="Table: time of sample 2 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="1.0"/>
    <Float64 name="phi.table.v[2]" valueReference="61" description="Table: value of sample 2 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[3]" valueReference="62" description="Table: time of sample 3 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="2.0"/>
    <Float64 name="phi.table.v[3]" valueReference="63" description="Table: value of sample 3 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[4]" valueReference="64" description="Table: time of sample 4 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="3.0"/>
    <Float64 name="phi.table.v[4]" valueReference="65" description="Table: value of sample 4 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[5]" valueReference="66" description="Table: time of sample 5 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="4.0"/>
    <Float64 name="phi.table.v[5]" valueReference="67" description="Table: value of sample 5 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[6]" valueReference="68" description="Table: time of sample 6 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="5.0"/>
    <Float64 name="phi.table.v[6]" valueReference="69" description="Table: value of sample 6 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[7]" valueReference="70" description="Table: time of sample 7 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="6.0"/>
    <Float64 name="phi.table.v[7]" valueReference="71" description="Table: value of sample 7 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[8]" valueReference="72" description="Table: time of sample 8 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="7.0"/>
    <Float64 name="phi.table.v[8]" valueReference="73" description="Table: value of sample 8 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[9]" valueReference="74" description="Table: time of sample 9 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="8.0"/>
    <Float64 name="phi.table.v[9]" valueReference="75" description="Table: value of sample 9 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[10]" valueReference="76" description="Table: time of sample 10 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="9.0"/>
    <Float64 name="phi.table.v[10]" valueReference="77" description="Table: value of sample 10 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[11]" valueReference="78" description="Table: time of sample 11 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="10.0"/>
    <Float64 name="phi.table.v[11]" valueReference="79" description="Table: value of sample 11 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[12]" valueReference="80" description="Table: time of sample 12 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="11.0"/>
    <Float64 name="phi.table.v[12]" valueReference="81" description="Table: value of sample 12 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[13]" valueReference="82" description="Table: time of sample 13 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="12.0"/>
    <Float64 name="phi.table.v[13]" valueReference="83" description="Table: value of sample 13 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[14]" valueReference="84" description="Table: time of sample 14 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="13.0"/>
    <Float64 name="phi.table.v[14]" valueReference="85" description="Table: value of sample 14 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[15]" valueReference="86" description="Table: time of sample 15 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="14.0"/>
    <Float64 name="phi.table.v[15]" valueReference="87" description="Table: value of sample 15 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="phi.table.t[16]" valueReference="88" description="Table: time of sample 16 of ref.phi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="15.0"/>
    <Float64 name="phi.table.v[16]" valueReference="89" description="Table: value of sample 16 of ref.phi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="ref.theta" valueReference="90" description="Pitch reference theta_d" causality="output" variability="continuous" declaredType="rad"/>
    <Float64 name="ref.theta_dot" valueReference="91" description="First time derivative of ref.theta" causality="output" variability="continuous" declaredType="rad/s"/>
    <Float64 name="ref.theta_ddot" valueReference="92" description="Second time derivative of ref.theta" causality="output" variability="continuous" declaredType="rad/s2"/>
    <Int32 name="theta.kind" valueReference="93" description="Shape of ref.theta: 0 constant (theta.value), 1 step (theta.from before theta.time, theta.to from then on), 2 sine (theta.offset + theta.amplitude sin(theta.angular_frequency t + theta.phase)), 3 table (linear between the theta.table_points samples theta.table.t/v[k], held outside)" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="3"/>
    <Float64 name="theta.value" valueReference="94" description="Constant reference value (kind 0) of ref.theta" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.from" valueReference="95" description="Step: value before the switch time (kind 1) of ref.theta" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.to" valueReference="96" description="Step: value from the switch time on (kind 1) of ref.theta" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.time" valueReference="97" description="Step: switch time (kind 1) of ref.theta" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0"/>
    <Float64 name="theta.amplitude" valueReference="98" description="Sine: amplitude (kind 2) of ref.theta" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.angular_frequency" valueReference="99" description="Sine: angular frequency omega (kind 2) of ref.theta" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0.0"/>
    <Float64 name="theta.phase" valueReference="100" description="Sine: phase at t = 0 (kind 2) of ref.theta" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.offset" valueReference="101" description="Sine: offset added to the sine (kind 2) of ref.theta" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Int32 name="theta.table_points" valueReference="102" description="Table: number of samples of ref.theta used (kind 3), the first theta.table.t/v[1..n]" causality="parameter" variability="fixed" initial="exact" start="2" min="2" max="16"/>
    <Float64 name="theta.table.t[1]" valueReference="103" description="Table: time of sample 1 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0"/>
    <Float64 name="theta.table.v[1]" valueReference="104" description="Table: value of sample 1 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[2]" valueReference="105" description="Table: time of sample 2 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="1.0"/>
    <Float64 name="theta.table.v[2]" valueReference="106" description="Table: value of sample 2 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[3]" valueReference="107" description="Table: time of sample 3 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="2.0"/>
    <Float64 name="theta.table.v[3]" valueReference="108" description="Table: value of sample 3 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[4]" valueReference="109" description="Table: time of sample 4 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="3.0"/>
    <Float64 name="theta.table.v[4]" valueReference="110" description="Table: value of sample 4 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[5]" valueReference="111" description="Table: time of sample 5 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="4.0"/>
    <Float64 name="theta.table.v[5]" valueReference="112" description="Table: value of sample 5 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[6]" valueReference="113" description="Table: time of sample 6 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="5.0"/>
    <Float64 name="theta.table.v[6]" valueReference="114" description="Table: value of sample 6 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[7]" valueReference="115" description="Table: time of sample 7 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="6.0"/>
    <Float64 name="theta.table.v[7]" valueReference="116" description="Table: value of sample 7 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[8]" valueReference="117" description="Table: time of sample 8 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="7.0"/>
    <Float64 name="theta.table.v[8]" valueReference="118" description="Table: value of sample 8 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[9]" valueReference="119" description="Table: time of sample 9 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="8.0"/>
    <Float64 name="theta.table.v[9]" valueReference="120" description="Table: value of sample 9 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[10]" valueReference="121" description="Table: time of sample 10 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="9.0"/>
    <Float64 name="theta.table.v[10]" valueReference="122" description="Table: value of sample 10 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[11]" valueReference="123" description="Table: time of sample 11 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="10.0"/>
    <Float64 name="theta.table.v[11]" valueReference="124" description="Table: value of sample 11 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[12]" valueReference="125" description="Table: time of sample 12 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="11.0"/>
    <Float64 name="theta.table.v[12]" valueReference="126" description="Table: value of sample 12 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[13]" valueReference="127" description="Table: time of sample 13 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="12.0"/>
    <Float64 name="theta.table.v[13]" valueReference="128" description="Table: value of sample 13 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[14]" valueReference="129" description="Table: time of sample 14 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="13.0"/>
    <Float64 name="theta.table.v[14]" valueReference="130" description="Table: value of sample 14 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[15]" valueReference="131" description="Table: time of sample 15 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="14.0"/>
    <Float64 name="theta.table.v[15]" valueReference="132" description="Table: value of sample 15 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="theta.table.t[16]" valueReference="133" description="Table: time of sample 16 of ref.theta (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="15.0"/>
    <Float64 name="theta.table.v[16]" valueReference="134" description="Table: value of sample 16 of ref.theta (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="ref.psi" valueReference="135" description="Yaw reference psi_d" causality="output" variability="continuous" declaredType="rad"/>
    <Float64 name="ref.psi_dot" valueReference="136" description="First time derivative of ref.psi" causality="output" variability="continuous" declaredType="rad/s"/>
    <Float64 name="ref.psi_ddot" valueReference="137" description="Second time derivative of ref.psi" causality="output" variability="continuous" declaredType="rad/s2"/>
    <Int32 name="psi.kind" valueReference="138" description="Shape of ref.psi: 0 constant (psi.value), 1 step (psi.from before psi.time, psi.to from then on), 2 sine (psi.offset + psi.amplitude sin(psi.angular_frequency t + psi.phase)), 3 table (linear between the psi.table_points samples psi.table.t/v[k], held outside)" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="3"/>
    <Float64 name="psi.value" valueReference="139" description="Constant reference value (kind 0) of ref.psi" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.from" valueReference="140" description="Step: value before the switch time (kind 1) of ref.psi" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.to" valueReference="141" description="Step: value from the switch time on (kind 1) of ref.psi" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.time" valueReference="142" description="Step: switch time (kind 1) of ref.psi" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0"/>
    <Float64 name="psi.amplitude" valueReference="143" description="Sine: amplitude (kind 2) of ref.psi" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.angular_frequency" valueReference="144" description="Sine: angular frequency omega (kind 2) of ref.psi" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0.0"/>
    <Float64 name="psi.phase" valueReference="145" description="Sine: phase at t = 0 (kind 2) of ref.psi" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.offset" valueReference="146" description="Sine: offset added to the sine (kind 2) of ref.psi" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Int32 name="psi.table_points" valueReference="147" description="Table: number of samples of ref.psi used (kind 3), the first psi.table.t/v[1..n]" causality="parameter" variability="fixed" initial="exact" start="2" min="2" max="16"/>
    <Float64 name="psi.table.t[1]" valueReference="148" description="Table: time of sample 1 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0"/>
    <Float64 name="psi.table.v[1]" valueReference="149" description="Table: value of sample 1 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[2]" valueReference="150" description="Table: time of sample 2 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="1.0"/>
    <Float64 name="psi.table.v[2]" valueReference="151" description="Table: value of sample 2 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[3]" valueReference="152" description="Table: time of sample 3 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="2.0"/>
    <Float64 name="psi.table.v[3]" valueReference="153" description="Table: value of sample 3 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[4]" valueReference="154" description="Table: time of sample 4 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="3.0"/>
    <Float64 name="psi.table.v[4]" valueReference="155" description="Table: value of sample 4 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[5]" valueReference="156" description="Table: time of sample 5 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="4.0"/>
    <Float64 name="psi.table.v[5]" valueReference="157" description="Table: value of sample 5 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[6]" valueReference="158" description="Table: time of sample 6 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="5.0"/>
    <Float64 name="psi.table.v[6]" valueReference="159" description="Table: value of sample 6 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[7]" valueReference="160" description="Table: time of sample 7 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="6.0"/>
    <Float64 name="psi.table.v[7]" valueReference="161" description="Table: value of sample 7 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[8]" valueReference="162" description="Table: time of sample 8 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="7.0"/>
    <Float64 name="psi.table.v[8]" valueReference="163" description="Table: value of sample 8 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[9]" valueReference="164" description="Table: time of sample 9 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="8.0"/>
    <Float64 name="psi.table.v[9]" valueReference="165" description="Table: value of sample 9 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[10]" valueReference="166" description="Table: time of sample 10 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="9.0"/>
    <Float64 name="psi.table.v[10]" valueReference="167" description="Table: value of sample 10 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[11]" valueReference="168" description="Table: time of sample 11 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="10.0"/>
    <Float64 name="psi.table.v[11]" valueReference="169" description="Table: value of sample 11 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[12]" valueReference="170" description="Table: time of sample 12 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="11.0"/>
    <Float64 name="psi.table.v[12]" valueReference="171" description="Table: value of sample 12 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[13]" valueReference="172" description="Table: time of sample 13 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="12.0"/>
    <Float64 name="psi.table.v[13]" valueReference="173" description="Table: value of sample 13 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[14]" valueReference="174" description="Table: time of sample 14 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="13.0"/>
    <Float64 name="psi.table.v[14]" valueReference="175" description="Table: value of sample 14 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[15]" valueReference="176" description="Table: time of sample 15 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="14.0"/>
    <Float64 name="psi.table.v[15]" valueReference="177" description="Table: value of sample 15 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="psi.table.t[16]" valueReference="178" description="Table: time of sample 16 of ref.psi (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="15.0"/>
    <Float64 name="psi.table.v[16]" valueReference="179" description="Table: value of sample 16 of ref.psi (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="ref.x" valueReference="180" description="Horizontal position reference x_d, world frame (the controller&apos;s outer loop)" causality="output" variability="continuous" declaredType="m"/>
    <Float64 name="ref.x_dot" valueReference="181" description="First time derivative of ref.x" causality="output" variability="continuous" declaredType="m/s"/>
    <Float64 name="ref.x_ddot" valueReference="182" description="Second time derivative of ref.x" causality="output" variability="continuous" declaredType="m/s2"/>
    <Int32 name="x.kind" valueReference="183" description="Shape of ref.x: 0 constant (x.value), 1 step (x.from before x.time, x.to from then on), 2 sine (x.offset + x.amplitude sin(x.angular_frequency t + x.phase)), 3 table (linear between the x.table_points samples x.table.t/v[k], held outside)" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="3"/>
    <Float64 name="x.value" valueReference="184" description="Constant reference value (kind 0) of ref.x" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.from" valueReference="185" description="Step: value before the switch time (kind 1) of ref.x" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.to" valueReference="186" description="Step: value from the switch time on (kind 1) of ref.x" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.time" valueReference="187" description="Step: switch time (kind 1) of ref.x" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0"/>
    <Float64 name="x.amplitude" valueReference="188" description="Sine: amplitude (kind 2) of ref.x" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.angular_frequency" valueReference="189" description="Sine: angular frequency omega (kind 2) of ref.x" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0.0"/>
    <Float64 name="x.phase" valueReference="190" description="Sine: phase at t = 0 (kind 2) of ref.x" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="x.offset" valueReference="191" description="Sine: offset added to the sine (kind 2) of ref.x" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Int32 name="x.table_points" valueReference="192" description="Table: number of samples of ref.x used (kind 3), the first x.table.t/v[1..n]" causality="parameter" variability="fixed" initial="exact" start="2" min="2" max="16"/>
    <Float64 name="x.table.t[1]" valueReference="193" description="Table: time of sample 1 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0"/>
    <Float64 name="x.table.v[1]" valueReference="194" description="Table: value of sample 1 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[2]" valueReference="195" description="Table: time of sample 2 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="1.0"/>
    <Float64 name="x.table.v[2]" valueReference="196" description="Table: value of sample 2 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[3]" valueReference="197" description="Table: time of sample 3 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="2.0"/>
    <Float64 name="x.table.v[3]" valueReference="198" description="Table: value of sample 3 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[4]" valueReference="199" description="Table: time of sample 4 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="3.0"/>
    <Float64 name="x.table.v[4]" valueReference="200" description="Table: value of sample 4 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[5]" valueReference="201" description="Table: time of sample 5 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="4.0"/>
    <Float64 name="x.table.v[5]" valueReference="202" description="Table: value of sample 5 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[6]" valueReference="203" description="Table: time of sample 6 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="5.0"/>
    <Float64 name="x.table.v[6]" valueReference="204" description="Table: value of sample 6 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[7]" valueReference="205" description="Table: time of sample 7 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="6.0"/>
    <Float64 name="x.table.v[7]" valueReference="206" description="Table: value of sample 7 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[8]" valueReference="207" description="Table: time of sample 8 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="7.0"/>
    <Float64 name="x.table.v[8]" valueReference="208" description="Table: value of sample 8 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[9]" valueReference="209" description="Table: time of sample 9 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="8.0"/>
    <Float64 name="x.table.v[9]" valueReference="210" description="Table: value of sample 9 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[10]" valueReference="211" description="Table: time of sample 10 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="9.0"/>
    <Float64 name="x.table.v[10]" valueReference="212" description="Table: value of sample 10 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[11]" valueReference="213" description="Table: time of sample 11 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="10.0"/>
    <Float64 name="x.table.v[11]" valueReference="214" description="Table: value of sample 11 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[12]" valueReference="215" description="Table: time of sample 12 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="11.0"/>
    <Float64 name="x.table.v[12]" valueReference="216" description="Table: value of sample 12 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[13]" valueReference="217" description="Table: time of sample 13 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="12.0"/>
    <Float64 name="x.table.v[13]" valueReference="218" description="Table: value of sample 13 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[14]" valueReference="219" description="Table: time of sample 14 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="13.0"/>
    <Float64 name="x.table.v[14]" valueReference="220" description="Table: value of sample 14 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[15]" valueReference="221" description="Table: time of sample 15 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="14.0"/>
    <Float64 name="x.table.v[15]" valueReference="222" description="Table: value of sample 15 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="x.table.t[16]" valueReference="223" description="Table: time of sample 16 of ref.x (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="15.0"/>
    <Float64 name="x.table.v[16]" valueReference="224" description="Table: value of sample 16 of ref.x (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="ref.y" valueReference="225" description="Horizontal position reference y_d, world frame (the controller&apos;s outer loop)" causality="output" variability="continuous" declaredType="m"/>
    <Float64 name="ref.y_dot" valueReference="226" description="First time derivative of ref.y" causality="output" variability="continuous" declaredType="m/s"/>
    <Float64 name="ref.y_ddot" valueReference="227" description="Second time derivative of ref.y" causality="output" variability="continuous" declaredType="m/s2"/>
    <Int32 name="y.kind" valueReference="228" description="Shape of ref.y: 0 constant (y.value), 1 step (y.from before y.time, y.to from then on), 2 sine (y.offset + y.amplitude sin(y.angular_frequency t + y.phase)), 3 table (linear between the y.table_points samples y.table.t/v[k], held outside)" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="3"/>
    <Float64 name="y.value" valueReference="229" description="Constant reference value (kind 0) of ref.y" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.from" valueReference="230" description="Step: value before the switch time (kind 1) of ref.y" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.to" valueReference="231" description="Step: value from the switch time on (kind 1) of ref.y" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.time" valueReference="232" description="Step: switch time (kind 1) of ref.y" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0"/>
    <Float64 name="y.amplitude" valueReference="233" description="Sine: amplitude (kind 2) of ref.y" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.angular_frequency" valueReference="234" description="Sine: angular frequency omega (kind 2) of ref.y" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0.0"/>
    <Float64 name="y.phase" valueReference="235" description="Sine: phase at t = 0 (kind 2) of ref.y" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0"/>
    <Float64 name="y.offset" valueReference="236" description="Sine: offset added to the sine (kind 2) of ref.y" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Int32 name="y.table_points" valueReference="237" description="Table: number of samples of ref.y used (kind 3), the first y.table.t/v[1..n]" causality="parameter" variability="fixed" initial="exact" start="2" min="2" max="16"/>
    <Float64 name="y.table.t[1]" valueReference="238" description="Table: time of sample 1 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0"/>
    <Float64 name="y.table.v[1]" valueReference="239" description="Table: value of sample 1 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[2]" valueReference="240" description="Table: time of sample 2 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="1.0"/>
    <Float64 name="y.table.v[2]" valueReference="241" description="Table: value of sample 2 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[3]" valueReference="242" description="Table: time of sample 3 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="2.0"/>
    <Float64 name="y.table.v[3]" valueReference="243" description="Table: value of sample 3 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[4]" valueReference="244" description="Table: time of sample 4 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="3.0"/>
    <Float64 name="y.table.v[4]" valueReference="245" description="Table: value of sample 4 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[5]" valueReference="246" description="Table: time of sample 5 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="4.0"/>
    <Float64 name="y.table.v[5]" valueReference="247" description="Table: value of sample 5 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[6]" valueReference="248" description="Table: time of sample 6 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="5.0"/>
    <Float64 name="y.table.v[6]" valueReference="249" description="Table: value of sample 6 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[7]" valueReference="250" description="Table: time of sample 7 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="6.0"/>
    <Float64 name="y.table.v[7]" valueReference="251" description="Table: value of sample 7 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[8]" valueReference="252" description="Table: time of sample 8 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="7.0"/>
    <Float64 name="y.table.v[8]" valueReference="253" description="Table: value of sample 8 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[9]" valueReference="254" description="Table: time of sample 9 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="8.0"/>
    <Float64 name="y.table.v[9]" valueReference="255" description="Table: value of sample 9 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[10]" valueReference="256" description="Table: time of sample 10 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="9.0"/>
    <Float64 name="y.table.v[10]" valueReference="257" description="Table: value of sample 10 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[11]" valueReference="258" description="Table: time of sample 11 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="10.0"/>
    <Float64 name="y.table.v[11]" valueReference="259" description="Table: value of sample 11 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[12]" valueReference="260" description="Table: time of sample 12 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="11.0"/>
    <Float64 name="y.table.v[12]" valueReference="261" description="Table: value of sample 12 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[13]" valueReference="262" description="Table: time of sample 13 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="12.0"/>
    <Float64 name="y.table.v[13]" valueReference="263" description="Table: value of sample 13 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[14]" valueReference="264" description="Table: time of sample 14 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="13.0"/>
    <Float64 name="y.table.v[14]" valueReference="265" description="Table: value of sample 14 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[15]" valueReference="266" description="Table: time of sample 15 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="14.0"/>
    <Float64 name="y.table.v[15]" valueReference="267" description="Table: value of sample 15 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
    <Float64 name="y.table.t[16]" valueReference="268" description="Table: time of sample 16 of ref.y (kind 3), strictly increasing" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="15.0"/>
    <Float64 name="y.table.v[16]" valueReference="269" description="Table: value of sample 16 of ref.y (kind 3)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0" dependencies=""/>
    <Output valueReference="1" dependencies=""/>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="45" dependencies=""/>
    <Output valueReference="46" dependencies=""/>
    <Output valueReference="47" dependencies=""/>
    <Output valueReference="90" dependencies=""/>
    <Output valueReference="91" dependencies=""/>
    <Output valueReference="92" dependencies=""/>
    <Output valueReference="135" dependencies=""/>
    <Output valueReference="136" dependencies=""/>
    <Output valueReference="137" dependencies=""/>
    <Output valueReference="180" dependencies=""/>
    <Output valueReference="181" dependencies=""/>
    <Output valueReference="182" dependencies=""/>
    <Output valueReference="225" dependencies=""/>
    <Output valueReference="226" dependencies=""/>
    <Output valueReference="227" dependencies=""/>
    <InitialUnknown valueReference="0" dependencies="3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44"/>
    <InitialUnknown valueReference="1" dependencies="3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44"/>
    <InitialUnknown valueReference="2" dependencies="3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44"/>
    <InitialUnknown valueReference="45" dependencies="48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89"/>
    <InitialUnknown valueReference="46" dependencies="48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89"/>
    <InitialUnknown valueReference="47" dependencies="48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89"/>
    <InitialUnknown valueReference="90" dependencies="93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134"/>
    <InitialUnknown valueReference="91" dependencies="93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134"/>
    <InitialUnknown valueReference="92" dependencies="93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134"/>
    <InitialUnknown valueReference="135" dependencies="138 139 140 141 142 143 144 145 146 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 167 168 169 170 171 172 173 174 175 176 177 178 179"/>
    <InitialUnknown valueReference="136" dependencies="138 139 140 141 142 143 144 145 146 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 167 168 169 170 171 172 173 174 175 176 177 178 179"/>
    <InitialUnknown valueReference="137" dependencies="138 139 140 141 142 143 144 145 146 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 167 168 169 170 171 172 173 174 175 176 177 178 179"/>
    <InitialUnknown valueReference="180" dependencies="183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217 218 219 220 221 222 223 224"/>
    <InitialUnknown valueReference="181" dependencies="183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217 218 219 220 221 222 223 224"/>
    <InitialUnknown valueReference="182" dependencies="183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217 218 219 220 221 222 223 224"/>
    <InitialUnknown valueReference="225" dependencies="228 229 230 231 232 233 234 235 236 237 238 239 240 241 242 243 244 245 246 247 248 249 250 251 252 253 254 255 256 257 258 259 260 261 262 263 264 265 266 267 268 269"/>
    <InitialUnknown valueReference="226" dependencies="228 229 230 231 232 233 234 235 236 237 238 239 240 241 242 243 244 245 246 247 248 249 250 251 252 253 254 255 256 257 258 259 260 261 262 263 264 265 266 267 268 269"/>
    <InitialUnknown valueReference="227" dependencies="228 229 230 231 232 233 234 235 236 237 238 239 240 241 242 243 244 245 246 247 248 249 250 251 252 253 254 255 256 257 258 259 260 261 262 263 264 265 266 267 268 269"/>
  </ModelStructure>
</fmiModelDescription>
