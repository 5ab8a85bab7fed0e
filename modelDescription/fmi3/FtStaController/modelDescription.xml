<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="FtStaController" instantiationToken="{befdcc47-cbae-4974-8bae-e17875dc71e4}" description="Fault-tolerant super-twisting sliding-mode flight controller with control allocation for a quadrotor (altitude and attitude channels, rotor speed commands)" author="FtSta project" version="0.1.0" license="MIT OR Apache-2.0" generationTool="fmi2-export (cargo xtask model-description)" generationDateAndTime="2026-12-22T15:01:23Z" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="FtStaController"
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
    <Unit name="m/s3"><BaseUnit m="1" s="-3"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="rad/s3"><BaseUnit s="-3" rad="1"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="1/s2"><BaseUnit s="-2"/></Unit>
    <Unit name="1/s3"><BaseUnit s="-3"/></Unit>
    <Unit name="N.m.s"><BaseUnit kg="1" m="2" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.s2/rad2"><BaseUnit kg="1" m="1" rad="-2"/></Unit>
    <Unit name="N.m.s2/rad2"><BaseUnit kg="1" m="2" rad="-2"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="m" unit="m"/>
    <Float64Type name="m/s" unit="m/s"/>
    <Float64Type name="m/s2" unit="m/s2"/>
    <Float64Type name="m/s3" unit="m/s3"/>
    <Float64Type name="rad" unit="rad"/>
    <Float64Type name="rad/s" unit="rad/s"/>
    <Float64Type name="rad/s2" unit="rad/s2"/>
    <Float64Type name="rad/s3" unit="rad/s3"/>
    <Float64Type name="1" unit="1"/>
    <Float64Type name="1/s" unit="1/s"/>
    <Float64Type name="1/s2" unit="1/s2"/>
    <Float64Type name="1/s3" unit="1/s3"/>
    <Float64Type name="N.m.s" unit="N.m.s"/>
    <Float64Type name="s" unit="s"/>
    <Float64Type name="kg" unit="kg"/>
    <Float64Type name="kg.m2" unit="kg.m2"/>
    <Float64Type name="N" unit="N"/>
    <Float64Type name="N.m" unit="N.m"/>
    <Float64Type name="N.s2/rad2" unit="N.s2/rad2"/>
    <Float64Type name="N.m.s2/rad2" unit="N.m.s2/rad2"/>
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
    <Float64 name="x" valueReference="0" description="Position x, world frame (z up); used by the position loop (outer_loop = 1) and the loss modes" causality="input" variability="continuous" declaredType="m" start="0.0"/>
    <Float64 name="y" valueReference="1" description="Position y, world frame (z up); used by the position loop (outer_loop = 1) and the loss modes" causality="input" variability="continuous" declaredType="m" start="0.0"/>
    <Float64 name="z" valueReference="2" description="Position z (altitude), world frame (z up)" causality="input" variability="continuous" declaredType="m" start="0.0"/>
    <Float64 name="vx" valueReference="3" description="Velocity x, world frame; used by the position loop (outer_loop = 1) and the loss modes" causality="input" variability="continuous" declaredType="m/s" start="0.0"/>
    <Float64 name="vy" valueReference="4" description="Velocity y, world frame; used by the position loop (outer_loop = 1) and the loss modes" causality="input" variability="continuous" declaredType="m/s" start="0.0"/>
    <Float64 name="vz" valueReference="5" description="Velocity z, world frame (z up)" causality="input" variability="continuous" declaredType="m/s" start="0.0"/>
    <Float64 name="phi" valueReference="6" description="Roll angle, ZYX Euler angles of eq. (1)" causality="input" variability="continuous" declaredType="rad" start="0.0"/>
    <Float64 name="theta" valueReference="7" description="Pitch angle, ZYX Euler angles of eq. (1)" causality="input" variability="continuous" declaredType="rad" start="0.0"/>
    <Float64 name="psi" valueReference="8" description="Yaw angle, ZYX Euler angles of eq. (1)" causality="input" variability="continuous" declaredType="rad" start="0.0"/>
    <Float64 name="p" valueReference="9" description="Angular velocity about body x (forward), body frame, as a gyro measures it" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="q" valueReference="10" description="Angular velocity about body y (left), body frame, as a gyro measures it" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="r" valueReference="11" description="Angular velocity about body z (up), body frame, as a gyro measures it" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="omega_meas[1]" valueReference="12" description="Measured speed of rotor 1 (numbering of eq. (6))" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="omega_meas[2]" valueReference="13" description="Measured speed of rotor 2 (numbering of eq. (6))" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="omega_meas[3]" valueReference="14" description="Measured speed of rotor 3 (numbering of eq. (6))" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="omega_meas[4]" valueReference="15" description="Measured speed of rotor 4 (numbering of eq. (6))" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="ref.z" valueReference="16" description="Altitude reference z_d, world frame (z up)" causality="input" variability="continuous" declaredType="m" start="0.0"/>
    <Float64 name="ref.phi" valueReference="17" description="Roll reference phi_d" causality="input" variability="continuous" declaredType="rad" start="0.0"/>
    <Float64 name="ref.theta" valueReference="18" description="Pitch reference theta_d" causality="input" variability="continuous" declaredType="rad" start="0.0"/>
    <Float64 name="ref.psi" valueReference="19" description="Yaw reference psi_d" causality="input" variability="continuous" declaredType="rad" start="0.0"/>
    <Float64 name="ref.z_dot" valueReference="20" description="First time derivative of ref.z" causality="input" variability="continuous" declaredType="m/s" start="0.0"/>
    <Float64 name="ref.phi_dot" valueReference="21" description="First time derivative of ref.phi" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="ref.theta_dot" valueReference="22" description="First time derivative of ref.theta" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="ref.psi_dot" valueReference="23" description="First time derivative of ref.psi" causality="input" variability="continuous" declaredType="rad/s" start="0.0"/>
    <Float64 name="ref.z_ddot" valueReference="24" description="Second time derivative of ref.z" causality="input" variability="continuous" declaredType="m/s2" start="0.0"/>
    <Float64 name="ref.phi_ddot" valueReference="25" description="Second time derivative of ref.phi" causality="input" variability="continuous" declaredType="rad/s2" start="0.0"/>
    <Float64 name="ref.theta_ddot" valueReference="26" description="Second time derivative of ref.theta" causality="input" variability="continuous" declaredType="rad/s2" start="0.0"/>
    <Float64 name="ref.psi_ddot" valueReference="27" description="Second time derivative of ref.psi" causality="input" variability="continuous" declaredType="rad/s2" start="0.0"/>
    <Float64 name="k_ext[1]" valueReference="28" description="Thrust effectiveness of rotor 1 supplied from outside, used when allocation = 2 (clamped to [0, 1])" causality="input" variability="continuous" declaredType="1" start="1.0"/>
    <Float64 name="k_ext[2]" valueReference="29" description="Thrust effectiveness of rotor 2 supplied from outside, used when allocation = 2 (clamped to [0, 1])" causality="input" variability="continuous" declaredType="1" start="1.0"/>
    <Float64 name="k_ext[3]" valueReference="30" description="Thrust effectiveness of rotor 3 supplied from outside, used when allocation = 2 (clamped to [0, 1])" causality="input" variability="continuous" declaredType="1" start="1.0"/>
    <Float64 name="k_ext[4]" valueReference="31" description="Thrust effectiveness of rotor 4 supplied from outside, used when allocation = 2 (clamped to [0, 1])" causality="input" variability="continuous" declaredType="1" start="1.0"/>
    <Float64 name="omega_cmd[1]" valueReference="32" description="Speed command of rotor 1, within [0, omega_max], held over the step" causality="output" variability="discrete" declaredType="rad/s"/>
    <Float64 name="omega_cmd[2]" valueReference="33" description="Speed command of rotor 2, within [0, omega_max], held over the step" causality="output" variability="discrete" declaredType="rad/s"/>
    <Float64 name="omega_cmd[3]" valueReference="34" description="Speed command of rotor 3, within [0, omega_max], held over the step" causality="output" variability="discrete" declaredType="rad/s"/>
    <Float64 name="omega_cmd[4]" valueReference="35" description="Speed command of rotor 4, within [0, omega_max], held over the step" causality="output" variability="discrete" declaredType="rad/s"/>
    <Float64 name="u.thrust" valueReference="36" description="Total thrust U1 (along body z) that the commanded rotor speeds produce with the effectiveness in use" causality="output" variability="discrete" declaredType="N"/>
    <Float64 name="u.tau_phi" valueReference="37" description="Roll torque U2 (about body x) that the commanded rotor speeds produce with the effectiveness in use" causality="output" variability="discrete" declaredType="N.m"/>
    <Float64 name="u.tau_theta" valueReference="38" description="Pitch torque U3 (about body y) that the commanded rotor speeds produce with the effectiveness in use" causality="output" variability="discrete" declaredType="N.m"/>
    <Float64 name="u.tau_psi" valueReference="39" description="Yaw torque U4 (about body z) that the commanded rotor speeds produce with the effectiveness in use" causality="output" variability="discrete" declaredType="N.m"/>
    <Float64 name="s.z" valueReference="40" description="Sliding variable of the altitude channel, eq. (13): s = de/dt + lambda e, e = z - z_d" causality="output" variability="discrete" declaredType="m/s"/>
    <Float64 name="s.phi" valueReference="41" description="Sliding variable of the roll channel, eq. (13), with Euler rates from p, q, r" causality="output" variability="discrete" declaredType="rad/s"/>
    <Float64 name="s.theta" valueReference="42" description="Sliding variable of the pitch channel, eq. (13), with Euler rates from p, q, r" causality="output" variability="discrete" declaredType="rad/s"/>
    <Float64 name="s.psi" valueReference="43" description="Sliding variable of the yaw channel, eq. (13), with Euler rates from p, q, r" causality="output" variability="discrete" declaredType="rad/s"/>
    <Float64 name="k_est[1]" valueReference="44" description="Thrust effectiveness of rotor 1 the allocator is using" causality="output" variability="discrete" declaredType="1"/>
    <Float64 name="k_est[2]" valueReference="45" description="Thrust effectiveness of rotor 2 the allocator is using" causality="output" variability="discrete" declaredType="1"/>
    <Float64 name="k_est[3]" valueReference="46" description="Thrust effectiveness of rotor 3 the allocator is using" causality="output" variability="discrete" declaredType="1"/>
    <Float64 name="k_est[4]" valueReference="47" description="Thrust effectiveness of rotor 4 the allocator is using" causality="output" variability="discrete" declaredType="1"/>
    <Boolean name="saturated" valueReference="48" description="A rotor speed limit was hit, or an axis was given up, in the last step" causality="output" variability="discrete"/>
    <Float64 name="mass" valueReference="49" description="Total mass m (Table 1)" causality="parameter" variability="fixed" initial="exact" declaredType="kg" start="0.429" min="0.0"/>
    <Float64 name="arm_length" valueReference="50" description="Distance l from the centre of mass to each rotor axis (Table 1)" causality="parameter" variability="fixed" initial="exact" declaredType="m" start="0.1785" min="0.0"/>
    <Float64 name="rotor_inertia" valueReference="51" description="Moment of inertia J_R of one rotor about its spin axis (Table 1)" causality="parameter" variability="fixed" initial="exact" declaredType="kg.m2" start="2.03e-5" min="0.0"/>
    <Float64 name="inertia_x" valueReference="52" description="Principal moment of inertia I_x about body x (Table 1)" causality="parameter" variability="fixed" initial="exact" declaredType="kg.m2" start="0.00224" min="0.0"/>
    <Float64 name="inertia_y" valueReference="53" description="Principal moment of inertia I_y about body y (Table 1)" causality="parameter" variability="fixed" initial="exact" declaredType="kg.m2" start="0.00298" min="0.0"/>
    <Float64 name="inertia_z" valueReference="54" description="Principal moment of inertia I_z about body z (Table 1)" causality="parameter" variability="fixed" initial="exact" declaredType="kg.m2" start="0.0048" min="0.0"/>
    <Float64 name="thrust_coefficient" valueReference="55" description="Thrust coefficient K_f: rotor thrust = K_f omega^2 (Table 1)" causality="parameter" variability="fixed" initial="exact" declaredType="N.s2/rad2" start="8.05e-6" min="0.0"/>
    <Float64 name="drag_coefficient" valueReference="56" description="Drag-torque coefficient K_m: reaction torque = K_m omega^2 (Table 1)" causality="parameter" variability="fixed" initial="exact" declaredType="N.m.s2/rad2" start="2.42e-7" min="0.0"/>
    <Float64 name="omega_max" valueReference="57" description="Maximum rotor speed Omega_max (Table 1)" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="1047.2" min="0.0"/>
    <Float64 name="gravity" valueReference="58" description="Gravitational acceleration g, along -z of the world frame" causality="parameter" variability="fixed" initial="exact" declaredType="m/s2" start="9.81" min="0.0"/>
    <Int32 name="switching" valueReference="59" description="Switching law: 0 = sign, eqs. (20)-(23); 1 = continuous function, eq. (24); 2 = super-twisting, eqs. (26)-(29)" causality="parameter" variability="fixed" initial="exact" start="2" min="0" max="2"/>
    <Int32 name="allocation" valueReference="60" description="Rotor effectiveness used by the allocator: 0 = nominal (k = 1); 1 = estimated from commanded vs measured rotor speed, eqs. (30)-(33); 2 = k_ext" causality="parameter" variability="tunable" initial="exact" start="1" min="0" max="2"/>
    <Int32 name="continuous_exponent" valueReference="61" description="Even exponent n of the continuous function of eq. (24) (switching = 1)" causality="parameter" variability="fixed" initial="exact" start="2" min="2" max="64"/>
    <Float64 name="boundary_layer" valueReference="62" description="Width w of the continuous law (switching = 1): |s| at which fun(s/w) reaches +-1, in the channel&apos;s units of s (m/s or rad/s)" causality="parameter" variability="fixed" initial="exact" start="1.0" min="0.0" max="1000000.0"/>
    <Float64 name="gains.z.lambda" valueReference="63" description="Sliding-surface slope lambda of the altitude channel" causality="parameter" variability="tunable" initial="exact" declaredType="1/s" start="12.0" min="0.0" max="1000000.0"/>
    <Float64 name="gains.z.k" valueReference="64" description="Switching gain k of the altitude channel: bound on the disturbance rate for super-twisting (m/s3; alpha = 1.5 sqrt(k), beta = 1.1 k), on the disturbance for sign/continuous (m/s2)" causality="parameter" variability="tunable" initial="exact" declaredType="m/s3" start="30.0" min="0.0" max="1000000000.0"/>
    <Float64 name="gains.phi.lambda" valueReference="65" description="Sliding-surface slope lambda of the roll channel" causality="parameter" variability="tunable" initial="exact" declaredType="1/s" start="30.0" min="0.0" max="1000000.0"/>
    <Float64 name="gains.phi.k" valueReference="66" description="Switching gain k of the roll channel (rad/s3 for super-twisting, rad/s2 for sign/continuous)" causality="parameter" variability="tunable" initial="exact" declaredType="rad/s3" start="500.0" min="0.0" max="1000000000.0"/>
    <Float64 name="gains.theta.lambda" valueReference="67" description="Sliding-surface slope lambda of the pitch channel" causality="parameter" variability="tunable" initial="exact" declaredType="1/s" start="30.0" min="0.0" max="1000000.0"/>
    <Float64 name="gains.theta.k" valueReference="68" description="Switching gain k of the pitch channel (rad/s3 for super-twisting, rad/s2 for sign/continuous)" causality="parameter" variability="tunable" initial="exact" declaredType="rad/s3" start="500.0" min="0.0" max="1000000000.0"/>
    <Float64 name="gains.psi.lambda" valueReference="69" description="Sliding-surface slope lambda of the yaw channel" causality="parameter" variability="tunable" initial="exact" declaredType="1/s" start="20.0" min="0.0" max="1000000.0"/>
    <Float64 name="gains.psi.k" valueReference="70" description="Switching gain k of the yaw channel (rad/s3 for super-twisting, rad/s2 for sign/continuous)" causality="parameter" variability="tunable" initial="exact" declaredType="rad/s3" start="500.0" min="0.0" max="1000000000.0"/>
    <Float64 name="estimator.time_constant" valueReference="71" description="Time constant of the first-order low-pass on (omega_meas/omega_cmd)^2 of the effectiveness estimator" causality="parameter" variability="tunable" initial="exact" declaredType="s" start="0.005" min="0.0" max="1000000.0"/>
    <Float64 name="estimator.min_command_speed" valueReference="72" description="Commanded rotor speed below which the estimate of that rotor is held" causality="parameter" variability="tunable" initial="exact" declaredType="rad/s" start="50.0" min="0.0" max="1000000.0"/>
    <Float64 name="estimator.activation_threshold" valueReference="73" description="Estimated loss 1 - k below which a rotor is taken as healthy (k = 1)" causality="parameter" variability="tunable" initial="exact" declaredType="1" start="0.05" min="0.0" max="1.0"/>
    <Float64 name="estimator.motor_time_constant" valueReference="74" description="Time constant of the motors&apos; first-order response assumed by the estimator (0 = ideal motors, the paper): the measured speed is compared with the speed a healthy motor would have reached, so motor lag is not read as a loss; also the motor model of the lag compensation (actuator.*)" causality="parameter" variability="tunable" initial="exact" declaredType="s" start="0.0" min="0.0" max="1000.0"/>
    <Float64 name="actuator.response_time" valueReference="75" description="Lag compensation: response time T_c asked of the rotor speeds (thrust, roll, pitch modes); the command gain is estimator.motor_time_constant / T_c. 0 = off (the paper)" causality="parameter" variability="tunable" initial="exact" declaredType="s" start="0.0" min="0.0" max="1000.0"/>
    <Int32 name="actuator.spin_up_compensation" valueReference="76" description="Lag compensation of the yaw mode: 1 = drive it with T_z = J_R/(2 K_m omega) so that spin-up torque plus drag torque is the requested yaw torque; 0 = the same gain as the other modes" causality="parameter" variability="tunable" initial="exact" start="0" min="0" max="1"/>
    <Int32 name="actuator.delay_steps" valueReference="77" description="Communication steps between the sample and the command taking effect, assumed by the lag compensation and the estimator (0 = none, the paper)" causality="parameter" variability="tunable" initial="exact" start="0" min="0" max="1"/>
    <Float64 name="actuator.speed_observer_time_constant" valueReference="78" description="Time constant with which the lag compensation&apos;s motor model is pulled toward omega_meas (0 = use omega_meas directly)" causality="parameter" variability="tunable" initial="exact" declaredType="s" start="0.0" min="0.0" max="1000.0"/>
    <Float64 name="filter.attitude_time_constant" valueReference="79" description="Crossover time constant of the attitude complementary filter (body rates integrated, corrected toward the measured angles); 0 = measured angles used directly (the paper)" causality="parameter" variability="tunable" initial="exact" declaredType="s" start="0.0" min="0.0" max="1000.0"/>
    <Float64 name="filter.position_time_constant" valueReference="80" description="Crossover time constant of the position complementary filter (velocity integrated, corrected toward the measured position); 0 = off" causality="parameter" variability="tunable" initial="exact" declaredType="s" start="0.0" min="0.0" max="1000.0"/>
    <Float64 name="filter.velocity_time_constant" valueReference="81" description="1/omega_n of the observer of velocity and body rates driven by the predicted rotor forces and torques, with a bias state for model error; 0 = off" causality="parameter" variability="tunable" initial="exact" declaredType="s" start="0.0" min="0.0" max="1000.0"/>
    <Float64 name="estimator.activation_hysteresis" valueReference="82" description="A rotor taken as faulty returns to k = 1 only when its estimated loss falls below activation_threshold minus this (0 = no hysteresis; at or above activation_threshold a faulty rotor stays faulty)" causality="parameter" variability="tunable" initial="exact" declaredType="1" start="0.0" min="0.0" max="1.0"/>
    <Float64 name="ref.x" valueReference="83" description="Position reference x_d, world frame (used when outer_loop = 1, and by the loss modes)" causality="input" variability="continuous" declaredType="m" start="0.0"/>
    <Float64 name="ref.y" valueReference="84" description="Position reference y_d, world frame (used when outer_loop = 1, and by the loss modes)" causality="input" variability="continuous" declaredType="m" start="0.0"/>
    <Float64 name="ref.x_dot" valueReference="85" description="First time derivative of ref.x" causality="input" variability="continuous" declaredType="m/s" start="0.0"/>
    <Float64 name="ref.y_dot" valueReference="86" description="First time derivative of ref.y" causality="input" variability="continuous" declaredType="m/s" start="0.0"/>
    <Float64 name="ref.x_ddot" valueReference="87" description="Second time derivative of ref.x" causality="input" variability="continuous" declaredType="m/s2" start="0.0"/>
    <Float64 name="ref.y_ddot" valueReference="88" description="Second time derivative of ref.y" causality="input" variability="continuous" declaredType="m/s2" start="0.0"/>
    <Int32 name="outer_loop" valueReference="89" description="Source of the roll/pitch references: 0 = the inputs ref.phi, ref.theta (the paper); 1 = a position loop on ref.x, ref.y (yaw reference still ref.psi)" causality="parameter" variability="tunable" initial="exact" start="0" min="0" max="1"/>
    <Float64 name="position.kp" valueReference="90" description="Stiffness k_p of the horizontal position loop (outer_loop = 1)" causality="parameter" variability="tunable" initial="exact" declaredType="1/s2" start="4.0" min="0.0" max="10000.0"/>
    <Float64 name="position.kd" valueReference="91" description="Damping k_d of the horizontal position loop (outer_loop = 1)" causality="parameter" variability="tunable" initial="exact" declaredType="1/s" start="3.5" min="0.0" max="10000.0"/>
    <Float64 name="position.ki" valueReference="92" description="Integral gain k_i of the horizontal position loop (outer_loop = 1)" causality="parameter" variability="tunable" initial="exact" declaredType="1/s3" start="1.0" min="0.0" max="10000.0"/>
    <Float64 name="position.max_tilt" valueReference="93" description="Largest tilt of the thrust direction the position loop asks for" causality="parameter" variability="tunable" initial="exact" declaredType="rad" start="0.5" min="0.0" max="1.5"/>
    <Int32 name="total_loss.rotor" valueReference="94" description="Loss of a rotor: -1 = never leave the normal mode; 0 = enter the relaxed-hover mode automatically when a rotor&apos;s effectiveness in use (estimated with allocation = 1, k_ext with allocation = 2) falls below total_loss.threshold; 1..4 = take that rotor as lost from the first step" causality="parameter" variability="tunable" initial="exact" start="0" min="-1" max="4"/>
    <Float64 name="total_loss.threshold" valueReference="95" description="Thrust effectiveness below which a rotor counts as lost (total_loss.rotor = 0)" causality="parameter" variability="tunable" initial="exact" declaredType="1" start="0.1" min="0.0" max="1.0"/>
    <Float64 name="total_loss.tilt" valueReference="96" description="Tilt of the spin axis from body z at the nominal spin, relaxed-hover mode" causality="parameter" variability="tunable" initial="exact" declaredType="rad" start="0.17453292519943295" min="0.0" max="0.6"/>
    <Float64 name="total_loss.yaw_damping" valueReference="97" description="Aerodynamic yaw damping assumed by the relaxed-hover mode (sets the nominal spin of the tilt schedule)" causality="parameter" variability="tunable" initial="exact" declaredType="N.m.s" start="0.0" min="0.0" max="1.0"/>
    <Float64 name="total_loss.spin_fraction" valueReference="98" description="Fraction of the nominal spin at which the full tilt is scheduled (and mode 1 becomes 2)" causality="parameter" variability="tunable" initial="exact" declaredType="1" start="0.7" min="0.0" max="1000.0"/>
    <Float64 name="total_loss.max_tilt_factor" valueReference="99" description="Upper bound of the tilt schedule factor: a faster spin tilts the axis up to this multiple of total_loss.tilt" causality="parameter" variability="tunable" initial="exact" declaredType="1" start="1.5" min="1.0" max="5.0"/>
    <Float64 name="total_loss.axis_gain" valueReference="100" description="Gain of the spin-axis direction loop, relaxed-hover mode" causality="parameter" variability="tunable" initial="exact" declaredType="1/s" start="6.0" min="0.0" max="10000.0"/>
    <Float64 name="total_loss.rate_gain" valueReference="101" description="Gain of the roll/pitch-rate loop, relaxed-hover mode" causality="parameter" variability="tunable" initial="exact" declaredType="1/s" start="20.0" min="0.0" max="10000.0"/>
    <Float64 name="total_loss.kp_xy" valueReference="102" description="Horizontal position stiffness, relaxed-hover mode" causality="parameter" variability="tunable" initial="exact" declaredType="1/s2" start="4.0" min="0.0" max="10000.0"/>
    <Float64 name="total_loss.kd_xy" valueReference="103" description="Horizontal position damping, relaxed-hover mode" causality="parameter" variability="tunable" initial="exact" declaredType="1/s" start="3.5" min="0.0" max="10000.0"/>
    <Float64 name="total_loss.kp_z" valueReference="104" description="Altitude stiffness, relaxed-hover mode" causality="parameter" variability="tunable" initial="exact" declaredType="1/s2" start="6.0" min="0.0" max="10000.0"/>
    <Float64 name="total_loss.kd_z" valueReference="105" description="Altitude damping, relaxed-hover mode" causality="parameter" variability="tunable" initial="exact" declaredType="1/s" start="4.5" min="0.0" max="10000.0"/>
    <Float64 name="total_loss.ki_z" valueReference="106" description="Altitude integral gain, relaxed-hover mode" causality="parameter" variability="tunable" initial="exact" declaredType="1/s3" start="2.0" min="0.0" max="10000.0"/>
    <Float64 name="total_loss.max_horizontal_accel" valueReference="107" description="Largest horizontal acceleration the relaxed-hover position loop asks for" causality="parameter" variability="tunable" initial="exact" declaredType="m/s2" start="4.0" min="0.0" max="1000.0"/>
    <Int32 name="mode" valueReference="108" description="Flight mode of the last step: 0 = normal (super-twisting, four rotors); 1 = one rotor lost, spin-up; 2 = one rotor lost, relaxed hover (yaw given up); 3 = two opposing rotors lost, spinning on the live pair (yaw given up; lost_rotor is the first of the pair)" causality="output" variability="discrete" min="0" max="3"/>
    <Int32 name="lost_rotor" valueReference="109" description="Rotor (1..4) the controller takes as lost, 0 if none" causality="output" variability="discrete" min="0" max="4"/>
    <Int32 name="detector.enable" valueReference="110" description="Thrust-fault detection from the attitude dynamics (allocation = 1): 1 = the measured body rates are compared with the torque the model gives for the measured rotor speeds, and a rotor whose fitted loss reaches detector.threshold gets effectiveness 1 - loss in the allocation and in the total-loss entry (multiplying the speed-based estimate); 0 = off (the paper)" causality="parameter" variability="tunable" initial="exact" start="0" min="0" max="1"/>
    <Float64 name="detector.threshold" valueReference="111" description="Fitted thrust loss at which the detector takes a rotor as damaged (released below half of it)" causality="parameter" variability="tunable" initial="exact" declaredType="1" start="0.3" min="0.01" max="1.0"/>
    <Float64 name="detector.time_constant" valueReference="112" description="Time constant of the first-order low-pass on the detector&apos;s per-sample loss fit" causality="parameter" variability="tunable" initial="exact" declaredType="s" start="0.01" min="0.0" max="1000.0"/>
    <Float64 name="detector.min_rotor_speed" valueReference="113" description="Below this measured speed a rotor&apos;s loss estimate is held (its torque signature is too small to fit)" causality="parameter" variability="tunable" initial="exact" declaredType="rad/s" start="50.0" min="0.0" max="1000000.0"/>
    <Float64 name="q.w" valueReference="114" description="Attitude quaternion, scalar part (body to world, world z up), used with attitude_input = 1" causality="input" variability="continuous" declaredType="1" start="1.0"/>
    <Float64 name="q.x" valueReference="115" description="Attitude quaternion, x component (body to world), used with attitude_input = 1" causality="input" variability="continuous" declaredType="1" start="0.0"/>
    <Float64 name="q.y" valueReference="116" description="Attitude quaternion, y component (body to world), used with attitude_input = 1" causality="input" variability="continuous" declaredType="1" start="0.0"/>
    <Float64 name="q.z" valueReference="117" description="Attitude quaternion, z component (body to world), used with attitude_input = 1" causality="input" variability="continuous" declaredType="1" start="0.0"/>
    <Int32 name="attitude_input" valueReference="118" description="Attitude input: 0 = the ZYX Euler angles phi, theta, psi (the paper); 1 = the quaternion q.* (normalised): the four-rotor law uses its ZYX angles, the total-loss mode its rotation (no yaw wrapping, no singularity at theta = +-90 deg)" causality="parameter" variability="tunable" initial="exact" start="0" min="0" max="1"/>
    <Int32 name="tuning" valueReference="119" description="Actuator and filter settings: 0 = as set (the defaults switch them off: the paper); 1 = every actuator.*, filter.* setting and estimator.activation_hysteresis left at 0 derived from the vehicle, estimator.motor_time_constant, actuator.delay_steps, the communication step and noise.* (design rule in the documentation); a setting given a non-zero value keeps it; gains.phi.k, gains.theta.k, gains.psi.k left at the paper&apos;s 500 are lowered where the noise they pass on would not fit the rotors&apos; headroom; with lagging motors (estimator.motor_time_constant &gt; 0) the loss estimate comes from the regression of the measured speed increments, so a loss present before the first sample is seen within estimator.time_constant" causality="parameter" variability="tunable" initial="exact" start="0" min="0" max="1"/>
    <Float64 name="noise.attitude" valueReference="120" description="Standard deviation of the Euler-angle measurement noise, used by the derived settings (tuning = 1)" causality="parameter" variability="tunable" initial="exact" declaredType="rad" start="0.0" min="0.0"/>
    <Float64 name="noise.body_rates" valueReference="121" description="Standard deviation of the body-rate measurement noise, used by the derived settings (tuning = 1)" causality="parameter" variability="tunable" initial="exact" declaredType="rad/s" start="0.0" min="0.0"/>
    <Float64 name="noise.position" valueReference="122" description="Standard deviation of the position measurement noise, used by the derived settings (tuning = 1)" causality="parameter" variability="tunable" initial="exact" declaredType="m" start="0.0" min="0.0"/>
    <Float64 name="noise.velocity" valueReference="123" description="Standard deviation of the velocity measurement noise, used by the derived settings (tuning = 1)" causality="parameter" variability="tunable" initial="exact" declaredType="m/s" start="0.0" min="0.0"/>
    <Float64 name="noise.rotor_speed" valueReference="124" description="Standard deviation of the rotor-speed measurement noise, used by the derived settings (tuning = 1)" causality="parameter" variability="tunable" initial="exact" declaredType="rad/s" start="0.0" min="0.0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="32" dependencies=""/>
    <Output valueReference="33" dependencies=""/>
    <Output valueReference="34" dependencies=""/>
    <Output valueReference="35" dependencies=""/>
    <Output valueReference="36" dependencies=""/>
    <Output valueReference="37" dependencies=""/>
    <Output valueReference="38" dependencies=""/>
    <Output valueReference="39" dependencies=""/>
    <Output valueReference="40" dependencies=""/>
    <Output valueReference="41" dependencies=""/>
    <Output valueReference="42" dependencies=""/>
    <Output valueReference="43" dependencies=""/>
    <Output valueReference="44" dependencies=""/>
    <Output valueReference="45" dependencies=""/>
    <Output valueReference="46" dependencies=""/>
    <Output valueReference="47" dependencies=""/>
    <Output valueReference="48" dependencies=""/>
    <Output valueReference="108" dependencies=""/>
    <Output valueReference="109" dependencies=""/>
    <InitialUnknown valueReference="32" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 107 114 115 116 117 118"/>
    <InitialUnknown valueReference="33" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 107 114 115 116 117 118"/>
    <InitialUnknown valueReference="34" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 107 114 115 116 117 118"/>
    <InitialUnknown valueReference="35" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 107 114 115 116 117 118"/>
    <InitialUnknown valueReference="36" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 107 114 115 116 117 118"/>
    <InitialUnknown valueReference="37" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 107 114 115 116 117 118"/>
    <InitialUnknown valueReference="38" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 107 114 115 116 117 118"/>
    <InitialUnknown valueReference="39" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 107 114 115 116 117 118"/>
    <InitialUnknown valueReference="40" dependencies="2 5 16 20 63 94 97"/>
    <InitialUnknown valueReference="41" dependencies="0 1 3 4 6 7 8 9 10 11 17 21 23 24 58 65 83 84 85 86 87 88 89 90 91 92 93 94 97 114 115 116 117 118"/>
    <InitialUnknown valueReference="42" dependencies="0 1 3 4 6 7 8 10 11 18 22 23 24 58 67 83 84 85 86 87 88 89 90 91 92 93 94 97 114 115 116 117 118"/>
    <InitialUnknown valueReference="43" dependencies="6 7 8 10 11 19 23 69 94 97 114 115 116 117 118"/>
    <InitialUnknown valueReference="44" dependencies="28 60 94 97"/>
    <InitialUnknown valueReference="45" dependencies="29 60 94"/>
    <InitialUnknown valueReference="46" dependencies="30 60 94"/>
    <InitialUnknown valueReference="47" dependencies="31 60 94 95 97"/>
    <InitialUnknown valueReference="48" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 107 114 115 116 117 118"/>
    <InitialUnknown valueReference="108" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 107 114 115 116 117 118"/>
    <InitialUnknown valueReference="109" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 107 114 115 116 117 118"/>
  </ModelStructure>
</fmiModelDescription>
