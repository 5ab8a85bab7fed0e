<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="QuadrotorPlant" instantiationToken="{0e6b7c1f-2a4d-4f0e-8d53-7b9a1c2e4f60}" description="Quadrotor rigid-body plant (rapier3d or RK4 Newton-Euler) with rotor speed limits, motor model, scheduled rotor faults, seeded sensor noise, yaw damping and ground contact: rotor speed commands in, measured state out" author="FtSta project" version="0.1.0" license="MIT OR Apache-2.0" generationTool="fmi2-export (cargo xtask model-description)" generationDateAndTime="2026-12-22T05:21:34Z" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="QuadrotorPlant"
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
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N.s2/rad2"><BaseUnit kg="1" m="1" rad="-2"/></Unit>
    <Unit name="N.m.s2/rad2"><BaseUnit kg="1" m="2" rad="-2"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="rad/s2" unit="rad/s2"/>
    <Float64Type name="m" unit="m"/>
    <Float64Type name="m/s" unit="m/s"/>
    <Float64Type name="m/s2" unit="m/s2"/>
    <Float64Type name="rad" unit="rad"/>
    <Float64Type name="rad/s" unit="rad/s"/>
    <Float64Type name="s" unit="s"/>
    <Float64Type name="kg" unit="kg"/>
    <Float64Type name="kg.m2" unit="kg.m2"/>
    <Float64Type name="N.s2/rad2" unit="N.s2/rad2"/>
    <Float64Type name="N.m.s2/rad2" unit="N.m.s2/rad2"/>
    <Float64Type name="N.m.s/rad" unit="N.m.s/rad"/>
    <Float64Type name="1" unit="1"/>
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
    <Float64 name="omega_cmd[1]" valueReference="0" description="Speed command of rotor 1 (numbering of eq. (6)), held over the step; limited to [0, omega_max]" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="omega_cmd[2]" valueReference="1" description="Speed command of rotor 2 (numbering of eq. (6)), held over the step; limited to [0, omega_max]" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="omega_cmd[3]" valueReference="2" description="Speed command of rotor 3 (numbering of eq. (6)), held over the step; limited to [0, omega_max]" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="omega_cmd[4]" valueReference="3" description="Speed command of rotor 4 (numbering of eq. (6)), held over the step; limited to [0, omega_max]" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="x" valueReference="4" description="Measured position x, world frame (z up)" causality="output" variability="continuous" declaredType="m"/>
    <Float64 name="y" valueReference="5" description="Measured position y, world frame (z up)" causality="output" variability="continuous" declaredType="m"/>
    <Float64 name="z" valueReference="6" description="Measured position z (altitude), world frame (z up)" causality="output" variability="continuous" declaredType="m"/>
    <Float64 name="vx" valueReference="7" description="Measured velocity x, world frame" causality="output" variability="continuous" declaredType="m/s"/>
    <Float64 name="vy" valueReference="8" description="Measured velocity y, world frame" causality="output" variability="continuous" declaredType="m/s"/>
    <Float64 name="vz" valueReference="9" description="Measured velocity z, world frame (z up)" causality="output" variability="continuous" declaredType="m/s"/>
    <Float64 name="phi" valueReference="10" description="Measured roll angle, ZYX Euler angles of eq. (1)" causality="output" variability="continuous" declaredType="rad"/>
    <Float64 name="theta" valueReference="11" description="Measured pitch angle, ZYX Euler angles of eq. (1)" causality="output" variability="continuous" declaredType="rad"/>
    <Float64 name="psi" valueReference="12" description="Measured yaw angle, ZYX Euler angles of eq. (1)" causality="output" variability="continuous" declaredType="rad"/>
    <Float64 name="p" valueReference="13" description="Measured angular velocity about body x (forward), body frame" causality="output" variability="continuous" declaredType="rad/s"/>
    <Float64 name="q" valueReference="14" description="Measured angular velocity about body y (left), body frame" causality="output" variability="continuous" declaredType="rad/s"/>
    <Float64 name="r" valueReference="15" description="Measured angular velocity about body z (up), body frame" causality="output" variability="continuous" declaredType="rad/s"/>
    <Float64 name="omega_meas[1]" valueReference="16" description="Measured speed of rotor 1 (numbering of eq. (6)), &gt;= 0" causality="output" variability="continuous" declaredType="rad/s"/>
    <Float64 name="omega_meas[2]" valueReference="17" description="Measured speed of rotor 2 (numbering of eq. (6)), &gt;= 0" causality="output" variability="continuous" declaredType="rad/s"/>
    <Float64 name="omega_meas[3]" valueReference="18" description="Measured speed of rotor 3 (numbering of eq. (6)), &gt;= 0" causality="output" variability="continuous" declaredType="rad/s"/>
    <Float64 name="omega_meas[4]" valueReference="19" description="Measured speed of rotor 4 (numbering of eq. (6)), &gt;= 0" causality="output" variability="continuous" declaredType="rad/s"/>
    <Float64 name="k_true[1]" valueReference="20" description="True thrust effectiveness of rotor 1 (1 healthy, 0 lost; a stuck rotor reads 1): wire to the controller&apos;s k_ext[1] for allocation 2" causality="output" variability="continuous" declaredType="1"/>
    <Float64 name="k_true[2]" valueReference="21" description="True thrust effectiveness of rotor 2 (1 healthy, 0 lost; a stuck rotor reads 1): wire to the controller&apos;s k_ext[2] for allocation 2" causality="output" variability="continuous" declaredType="1"/>
    <Float64 name="k_true[3]" valueReference="22" description="True thrust effectiveness of rotor 3 (1 healthy, 0 lost; a stuck rotor reads 1): wire to the controller&apos;s k_ext[3] for allocation 2" causality="output" variability="continuous" declaredType="1"/>
    <Float64 name="k_true[4]" valueReference="23" description="True thrust effectiveness of rotor 4 (1 healthy, 0 lost; a stuck rotor reads 1): wire to the controller&apos;s k_ext[4] for allocation 2" causality="output" variability="continuous" declaredType="1"/>
    <Boolean name="crashed" valueReference="24" description="The airframe has touched the ground (ground = true); the plant keeps integrating" causality="output" variability="discrete"/>
    <Float64 name="mass" valueReference="25" description="True total mass m (Table 1 by default)" causality="parameter" variability="fixed" initial="exact" declaredType="kg" start="0.429" min="0.0" max="10000.0"/>
    <Float64 name="arm_length" valueReference="26" description="True distance l from the centre of mass to each rotor axis" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.1785" min="0.0" max="100.0"/>
    <Float64 name="rotor_inertia" valueReference="27" description="True moment of inertia J_R of one rotor about its spin axis" causality="parameter" variability="fixed" initial="exact" declaredType="kg.m2" start="2.03e-5" min="0.0" max="1000.0"/>
    <Float64 name="inertia_x" valueReference="28" description="True principal moment of inertia I_x about body x" causality="parameter" variability="fixed" initial="exact" declaredType="kg.m2" start="0.00224" min="0.0" max="1000000.0"/>
    <Float64 name="inertia_y" valueReference="29" description="True principal moment of inertia I_y about body y" causality="parameter" variability="fixed" initial="exact" declaredType="kg.m2" start="0.00298" min="0.0" max="1000000.0"/>
    <Float64 name="inertia_z" valueReference="30" description="True principal moment of inertia I_z about body z" causality="parameter" variability="fixed" initial="exact" declaredType="kg.m2" start="0.0048" min="0.0" max="1000000.0"/>
    <Float64 name="thrust_coefficient" valueReference="31" description="True thrust coefficient K_f: rotor thrust = K_f omega^2" causality="parameter" variability="fixed" initial="exact" declaredType="N.s2/rad2" start="8.05e-6" min="0.0" max="1000.0"/>
    <Float64 name="drag_coefficient" valueReference="32" description="True drag-torque coefficient K_m: reaction torque = K_m omega^2" causality="parameter" variability="fixed" initial="exact" declaredType="N.m.s2/rad2" start="2.42e-7" min="0.0" max="1000.0"/>
    <Float64 name="omega_max" valueReference="33" description="Maximum rotor speed: commands are limited to [0, omega_max]" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="1047.2" min="0.0" max="100000.0"/>
    <Float64 name="gravity" valueReference="34" description="Gravitational acceleration g, along -z of the world frame" causality="parameter" variability="fixed" initial="exact" declaredType="m/s2" start="9.81" min="0.0" max="100.0"/>
    <Int32 name="motor.kind" valueReference="35" description="Motor model: 0 = ideal (speed = limited command at once, the paper&apos;s assumption); 1 = first-order lag with motor.time_constant" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="1"/>
    <Float64 name="motor.time_constant" valueReference="36" description="Time constant T of the first-order motor, T dw/dt = w_target - w (motor.kind = 1)" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.02" min="0.0" max="1000.0"/>
    <Float64 name="motor.time_constant_down" valueReference="37" description="Time constant of the first-order motor while the speed falls (motor.kind = 1); 0 = motor.time_constant" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0" min="0.0" max="1000.0"/>
    <Float64 name="motor.slew_limit" valueReference="38" description="Largest rotor acceleration |dw/dt| of the first-order motor (motor.kind = 1); 0 = no limit" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s2" start="0.0" min="0.0" max="1000000000.0"/>
    <Int32 name="fault[1].rotor" valueReference="39" description="Fault event 1: rotor 1..4 it hits (numbering of eq. (6)); 0 = no event in this slot" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="4"/>
    <Float64 name="fault[1].time" valueReference="40" description="Fault event 1: time at which it starts, counted from the start of the plant" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0" min="0.0" max="1000000000.0"/>
    <Int32 name="fault[1].kind" valueReference="41" description="Fault event 1: 0 thrust (propeller damage: thrust and drag x level, speed as commanded), 1 speed (motor: spins at sqrt(level) x command), 2 stuck (speed frozen), 3 loss (no thrust, speed 0)" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="3"/>
    <Float64 name="fault[1].level" valueReference="42" description="Fault event 1: thrust effectiveness k left to the rotor (kinds 0 and 1; ignored for stuck and loss)" causality="parameter" variability="fixed" initial="exact" declaredType="1" start="0.0" min="0.0" max="1.0"/>
    <Int32 name="fault[2].rotor" valueReference="43" description="Fault event 2: rotor 1..4 it hits (numbering of eq. (6)); 0 = no event in this slot" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="4"/>
    <Float64 name="fault[2].time" valueReference="44" description="Fault event 2: time at which it starts, counted from the start of the plant" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0" min="0.0" max="1000000000.0"/>
    <Int32 name="fault[2].kind" valueReference="45" description="Fault event 2: 0 thrust (propeller damage: thrust and drag x level, speed as commanded), 1 speed (motor: spins at sqrt(level) x command), 2 stuck (speed frozen), 3 loss (no thrust, speed 0)" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="3"/>
    <Float64 name="fault[2].level" valueReference="46" description="Fault event 2: thrust effectiveness k left to the rotor (kinds 0 and 1; ignored for stuck and loss)" causality="parameter" variability="fixed" initial="exact" declaredType="1" start="0.0" min="0.0" max="1.0"/>
    <Int32 name="fault[3].rotor" valueReference="47" description="Fault event 3: rotor 1..4 it hits (numbering of eq. (6)); 0 = no event in this slot" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="4"/>
    <Float64 name="fault[3].time" valueReference="48" description="Fault event 3: time at which it starts, counted from the start of the plant" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0" min="0.0" max="1000000000.0"/>
    <Int32 name="fault[3].kind" valueReference="49" description="Fault event 3: 0 thrust (propeller damage: thrust and drag x level, speed as commanded), 1 speed (motor: spins at sqrt(level) x command), 2 stuck (speed frozen), 3 loss (no thrust, speed 0)" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="3"/>
    <Float64 name="fault[3].level" valueReference="50" description="Fault event 3: thrust effectiveness k left to the rotor (kinds 0 and 1; ignored for stuck and loss)" causality="parameter" variability="fixed" initial="exact" declaredType="1" start="0.0" min="0.0" max="1.0"/>
    <Int32 name="fault[4].rotor" valueReference="51" description="Fault event 4: rotor 1..4 it hits (numbering of eq. (6)); 0 = no event in this slot" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="4"/>
    <Float64 name="fault[4].time" valueReference="52" description="Fault event 4: time at which it starts, counted from the start of the plant" causality="parameter" variability="fixed" initial="exact" declaredType="s" start="0.0" min="0.0" max="1000000000.0"/>
    <Int32 name="fault[4].kind" valueReference="53" description="Fault event 4: 0 thrust (propeller damage: thrust and drag x level, speed as commanded), 1 speed (motor: spins at sqrt(level) x command), 2 stuck (speed frozen), 3 loss (no thrust, speed 0)" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="3"/>
    <Float64 name="fault[4].level" valueReference="54" description="Fault event 4: thrust effectiveness k left to the rotor (kinds 0 and 1; ignored for stuck and loss)" causality="parameter" variability="fixed" initial="exact" declaredType="1" start="0.0" min="0.0" max="1.0"/>
    <Float64 name="sensor_noise.position" valueReference="55" description="Standard deviation of the Gaussian noise on each measured position component (0 = exact)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0" min="0.0" max="1000.0"/>
    <Float64 name="sensor_noise.velocity" valueReference="56" description="Standard deviation of the Gaussian noise on each measured velocity component" causality="parameter" variability="fixed" initial="exact" declaredType="m/s" start="0.0" min="0.0" max="1000.0"/>
    <Float64 name="sensor_noise.euler" valueReference="57" description="Standard deviation of the Gaussian noise on each measured Euler angle" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0" min="0.0" max="10.0"/>
    <Float64 name="sensor_noise.body_rates" valueReference="58" description="Standard deviation of the Gaussian noise on each measured body rate" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0.0" min="0.0" max="1000.0"/>
    <Float64 name="sensor_noise.rotor_speeds" valueReference="59" description="Standard deviation of the Gaussian noise on each measured rotor speed (readings stay &gt;= 0)" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0.0" min="0.0" max="100000.0"/>
    <Int32 name="seed" valueReference="60" description="Seed of the measurement-noise stream (ChaCha8), so a run is reproducible" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="2147483647"/>
    <Float64 name="yaw_damping" valueReference="61" description="Aerodynamic yaw damping c: torque -c r about body z" causality="parameter" variability="fixed" initial="exact" declaredType="N.m.s/rad" start="0.0" min="0.0" max="1000000.0"/>
    <Boolean name="ground" valueReference="62" description="A ground plane at ground_height exists; touching it sets crashed" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="ground_height" valueReference="63" description="Height of the ground plane, world z" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0" min="-1000000.0" max="1000000.0"/>
    <Int32 name="plant" valueReference="64" description="Integrator: 0 = rapier3d rigid body; 1 = Newton-Euler equations with fixed-step RK4" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="1"/>
    <Int32 name="substeps" valueReference="65" description="Plant integration steps per communication step" causality="parameter" variability="fixed" initial="exact" start="1" min="1" max="1000"/>
    <Float64 name="initial.x" valueReference="66" description="Initial position x, world frame" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0" min="-1000000.0" max="1000000.0"/>
    <Float64 name="initial.y" valueReference="67" description="Initial position y, world frame" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0" min="-1000000.0" max="1000000.0"/>
    <Float64 name="initial.z" valueReference="68" description="Initial position z (altitude), world frame (z up)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.0" min="-1000000.0" max="1000000.0"/>
    <Float64 name="initial.vx" valueReference="69" description="Initial velocity x, world frame" causality="parameter" variability="fixed" initial="exact" declaredType="m/s" start="0.0" min="-10000.0" max="10000.0"/>
    <Float64 name="initial.vy" valueReference="70" description="Initial velocity y, world frame" causality="parameter" variability="fixed" initial="exact" declaredType="m/s" start="0.0" min="-10000.0" max="10000.0"/>
    <Float64 name="initial.vz" valueReference="71" description="Initial velocity z, world frame" causality="parameter" variability="fixed" initial="exact" declaredType="m/s" start="0.0" min="-10000.0" max="10000.0"/>
    <Float64 name="initial.phi" valueReference="72" description="Initial roll angle (ZYX Euler)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0" min="-6283.185307179586" max="6283.185307179586"/>
    <Float64 name="initial.theta" valueReference="73" description="Initial pitch angle (ZYX Euler), inside (-pi/2, pi/2)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0" min="-1.5707963267948966" max="1.5707963267948966"/>
    <Float64 name="initial.psi" valueReference="74" description="Initial yaw angle (ZYX Euler)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" start="0.0" min="-6283.185307179586" max="6283.185307179586"/>
    <Float64 name="initial.p" valueReference="75" description="Initial angular velocity about body x" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0.0" min="-10000.0" max="10000.0"/>
    <Float64 name="initial.q" valueReference="76" description="Initial angular velocity about body y" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0.0" min="-10000.0" max="10000.0"/>
    <Float64 name="initial.r" valueReference="77" description="Initial angular velocity about body z" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0.0" min="-10000.0" max="10000.0"/>
    <Int32 name="computation_delay_steps" valueReference="78" description="Computation delay in communication steps: the rotor command set for t_i acts from t_(i+d) on; until then the rotors keep their initial speeds (0 = none, the paper&apos;s setting)" causality="parameter" variability="fixed" initial="exact" start="0" min="0" max="100"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="5" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="13" dependencies=""/>
    <Output valueReference="14" dependencies=""/>
    <Output valueReference="15" dependencies=""/>
    <Output valueReference="16" dependencies=""/>
    <Output valueReference="17" dependencies=""/>
    <Output valueReference="18" dependencies=""/>
    <Output valueReference="19" dependencies=""/>
    <Output valueReference="20" dependencies=""/>
    <Output valueReference="21" dependencies=""/>
    <Output valueReference="22" dependencies=""/>
    <Output valueReference="23" dependencies=""/>
    <Output valueReference="24" dependencies=""/>
    <InitialUnknown valueReference="4" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="5" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="6" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="7" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="8" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="9" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="10" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="11" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="12" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="13" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="14" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="15" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="16" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="17" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="18" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="19" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="20" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="21" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="22" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="23" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="24" dependencies="25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78"/>
  </ModelStructure>
</fmiModelDescription>
