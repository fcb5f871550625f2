<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="MpsCrack" guid="{745f6844-07ef-3da2-5be9-7b0efe2fa53d}" description="Nonlinear ultrasound in a cracked orthotropic (unidirectional CFRP) solid by the MPS particle method, with penalty contact between the crack faces (Noguchi &amp; Saitoh)" generationTool="mpscrack" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="MpsCrack" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="J/m">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="dB">
      <BaseUnit/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Calls of the FMI functions and changes of the instance state"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal"/>
    <Category name="logStatusPending" description="Messages with status fmi2Pending"/>
    <Category name="logAll" description="All messages"/>
    <Category name="logProgress" description="Progress of long communication steps"/>
    <Category name="logScene" description="The scene built at initialization: lattice, crack faces, time step"/>
    <Category name="logAdvice" description="Advice on the scene that changes nothing asked for (coarse spacing, the crack's line on the lattice), logged with fmi2OK"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="5.5e-5" stepSize="2e-8"/>
  <ModelVariables>
    <ScalarVariable name="drive.amplitude" valueReference="1" description="Drive amplitude [m], at most 0.05 mesh.spacing in magnitude (the small-strain range; larger values are refused). Burst mode (drive.mode = 1): the amplitude A of the internal tone burst u3 = -A sin(2 pi f t) on the top face (eq. 10). Direct mode (drive.mode = 2): the top-face displacement u3 itself, interpolated linearly within a step from the input derivative." causality="input" variability="continuous">
      <Real unit="m" start="1e-8"/>
    </ScalarVariable>
    <ScalarVariable name="probe.u1" valueReference="100" description="Displacement u1 [m] (along x1) at probe point A (probe.x1, probe.x3)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="probe.u3" valueReference="101" description="Displacement u3 [m] (along x3) at probe point A (probe.x1, probe.x3): the transmitted wave of the paper." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="probe2.u1" valueReference="102" description="Displacement u1 [m] (along x1) at the second probe point (probe2.x1, probe2.x3)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="probe2.u3" valueReference="103" description="Displacement u3 [m] (along x3) at the second probe point (probe2.x1, probe2.x3)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="crack.opening" valueReference="104" description="Mean normal opening [m] of the crack faces relative to their initial gap: positive when open, negative when pressed together; 0 without a crack." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="crack.contactRatio" valueReference="105" description="Fraction [1] of the crack-face particle pairs in penalty contact (eq. 9), from 0 to 1; 0 without a crack." causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="drive.u3" valueReference="106" description="Top-face displacement u3 [m] applied by the drive in this step, at the current communication point." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="crack.frictionEnergy" valueReference="107" description="Energy [J/m] (per unit thickness) dissipated by friction on the crack faces since the start; 0 without friction (crack.friction = 0)." causality="output" variability="continuous" initial="calculated">
      <Real unit="J/m"/>
    </ScalarVariable>
    <ScalarVariable name="probe.v1" valueReference="108" description="Velocity v1 [m/s] (along x1) at probe point A: the bilinear read of the particle velocities, as probe.u1 of the displacements. Interpolated to the communication point like probe.u1; each internal step's velocity is that of the step, (u_k - u_{k-1}) / dt (symplectic Euler), so the output is the velocity half an internal step (solver.timeStep / 2) before the communication point." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="probe.v3" valueReference="109" description="Velocity v3 [m/s] (along x3) at probe point A, read and interpolated as probe.v1: the velocity half an internal step before the communication point." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="probe2.v1" valueReference="110" description="Velocity v1 [m/s] (along x1) at the second probe point, read and interpolated as probe.v1: the velocity half an internal step before the communication point." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="probe2.v3" valueReference="111" description="Velocity v3 [m/s] (along x3) at the second probe point, read and interpolated as probe.v1: the velocity half an internal step before the communication point." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="probe.h2" valueReference="112" description="Level [dB] of u3 at probe point A at twice drive.frequency relative to the level at drive.frequency, 20 log10 (X(2 f0) / X(f0)), X the magnitudes of the exact-bin Fourier sums of the u3 samples of every internal step in the gate [probe.gateStart, probe.gateEnd) up to the communication point, as engine::analysis computes them from that record; updated every internal step. -300 dB (the floor) while the gate holds no sample with content at drive.frequency; clamped to [-300, 300] dB. Ahead of the wave the levels are those of the round-off-level precursor: read them once the wave has passed." causality="output" variability="continuous" initial="calculated">
      <Real unit="dB"/>
    </ScalarVariable>
    <ScalarVariable name="probe.h3" valueReference="113" description="Level [dB] of u3 at probe point A at three times drive.frequency relative to the level at drive.frequency, as probe.h2." causality="output" variability="continuous" initial="calculated">
      <Real unit="dB"/>
    </ScalarVariable>
    <ScalarVariable name="probe2.h2" valueReference="114" description="Level [dB] of u3 at the second probe point at twice drive.frequency relative to the level at drive.frequency, as probe.h2 over the gate [probe2.gateStart, probe2.gateEnd)." causality="output" variability="continuous" initial="calculated">
      <Real unit="dB"/>
    </ScalarVariable>
    <ScalarVariable name="probe2.h3" valueReference="115" description="Level [dB] of u3 at the second probe point at three times drive.frequency relative to the level at drive.frequency, as probe2.h2." causality="output" variability="continuous" initial="calculated">
      <Real unit="dB"/>
    </ScalarVariable>
    <ScalarVariable name="drive.force" valueReference="116" description="Reaction [N/m] (per unit thickness) of the plate on the driven face: the sum over the driven top-face particles of mass times the acceleration the rest of the plate gives them (eq. 6, before the drive's constraint overrides their motion); positive when the plate pushes the face outwards (+x3), so pressing the face in (u3 &lt; 0) gives a positive force. Each internal step's value is the reaction at the start of the step; interpolated to the communication point like drive.u3, the output is the reaction one internal step (solver.timeStep) before it, 0 before the first step. The work the face does on the plate in an internal step is -(F + F') / 2 v dt, F this step's reaction, F' the next step's and v its drive.velocity (the scheme's energy balance, exact). In either drive mode (after the burst the held face's reaction)." causality="output" variability="continuous" initial="calculated">
      <Real unit="N/m"/>
    </ScalarVariable>
    <ScalarVariable name="drive.velocity" valueReference="117" description="Velocity v3 [m/s] (along x3) the drive gave the driven face in the internal step, (u_k - u_{k-1}) / dt, interpolated like probe.v3: the face velocity half an internal step before the communication point." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="drive.mode" valueReference="200" description="Drive mode: 1 = burst, the internal tone burst of eq. (10) with amplitude drive.amplitude; 2 = direct, the input drive.amplitude is the top-face displacement." causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="drive.frequency" valueReference="201" description="Frequency f [Hz] of the tone burst (burst mode); the paper uses 1 MHz." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" min="1e3" max="1e8" start="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="drive.cycles" valueReference="202" description="Length of the tone burst in cycles [1] (burst mode); the paper uses 5." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.5" max="100" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="drive.width" valueReference="203" description="Width [m] of the transducer aperture on the top face, centred at drive.x1, over which the drive displacement is applied." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="drive.x1" valueReference="204" description="Position x1 [m] of the centre of the transducer aperture, from the left face." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="0.025"/>
    </ScalarVariable>
    <ScalarVariable name="material.density" valueReference="210" description="Mass density rho [kg/m3] (eq. 4); unidirectional CFRP: 1600." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" min="1" max="1e5" start="1600"/>
    </ScalarVariable>
    <ScalarVariable name="material.C11" valueReference="211" description="Stiffness C11 [Pa] along the fibres, x1 (eq. 5-6)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="0" max="1e13" start="1.255e11"/>
    </ScalarVariable>
    <ScalarVariable name="material.C13" valueReference="212" description="Coupling stiffness C13 = C31 [Pa] (eq. 5-6); may be negative." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="-1e13" max="1e13" start="8e9"/>
    </ScalarVariable>
    <ScalarVariable name="material.C33" valueReference="213" description="Stiffness C33 [Pa] across the fibres, x3 (eq. 5-6)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="0" max="1e13" start="1.51e10"/>
    </ScalarVariable>
    <ScalarVariable name="material.C55" valueReference="214" description="Shear stiffness C55 [Pa] in the x1-x3 plane (eq. 5-6)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="0" max="1e13" start="6.5e9"/>
    </ScalarVariable>
    <ScalarVariable name="geometry.width" valueReference="220" description="Width [m] of the rectangular domain along x1." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="geometry.height" valueReference="221" description="Height [m] of the rectangular domain along x3; the drive acts on the top face x3 = geometry.height." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="crack.enabled" valueReference="230" description="Whether the crack is present; false gives the intact reference solid." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="crack.x1" valueReference="231" description="Position x1 [m] of the crack centre, from the left face." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="0.025"/>
    </ScalarVariable>
    <ScalarVariable name="crack.x3" valueReference="232" description="Position x3 [m] of the crack centre, above the bottom face." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="0.0375"/>
    </ScalarVariable>
    <ScalarVariable name="crack.length" valueReference="233" description="Length [m] of the crack." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="2e-3"/>
    </ScalarVariable>
    <ScalarVariable name="crack.angle" valueReference="234" description="Angle [rad] of the crack to the x1 axis; 0 = horizontal, normal to the incident wave." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-3.1416" max="3.1416" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="crack.penalty" valueReference="235" description="Penalty factor k' [1] of the contact stiffness k = k' m / dt^2 between the crack faces (eq. 9). The paper uses 0.1 at a time step it does not give; the default 0.4 at solver.courant = 0.6 is the stiffness of 0.1 at Courant 0.3. When changing solver.courant, scale this by (C_new / C_old)^2 to keep the contact the same. A face pair is a spring of frequency sqrt(2 k') / dt, unstable under symplectic Euler from k' = 2 on (slightly less with the elastic stiffness: refused at initialization with the bound)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="2" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="crack.gap" valueReference="236" description="Initial opening [m] of the crack faces (0 = touching, the paper's): a face pair pushes only once it has closed by more than this; at most l0 (refused above). In a plane wave the faces close when the incident displacement reaches gap / 2." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="1e-3" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="crack.closurePressure" valueReference="237" description="Static pressure [Pa] pressing the crack faces together (residual stress; 0 = none, the paper's): the faces act as bonded until the wave's tensile stress across them exceeds it. Excludes crack.gap &gt; 0." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="0" max="1e9" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="crack.roughness" valueReference="238" description="Standard deviation [m] of a random initial gap added pair by pair (rough faces, seeded by crack.seed; 0 = smooth); at most l0." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="1e-3" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="crack.seed" valueReference="239" description="Seed of the crack.roughness sample (the same seed gives the same faces)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2147483647" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="probe.x1" valueReference="240" description="Position x1 [m] of probe point A, from the left face." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="0.025"/>
    </ScalarVariable>
    <ScalarVariable name="probe.x3" valueReference="241" description="Position x3 [m] of probe point A above the bottom face; 0 = on the bottom face, below the crack." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="probe2.x1" valueReference="242" description="Position x1 [m] of the second probe point, from the left face." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="0.025"/>
    </ScalarVariable>
    <ScalarVariable name="probe2.x3" valueReference="243" description="Position x3 [m] of the second probe point above the bottom face; by default 10 mm below the crack centre." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="0.0275"/>
    </ScalarVariable>
    <ScalarVariable name="probe.gateStart" valueReference="244" description="Start [s] of the gate of probe.h2 and probe.h3, in time since the start of the run (startTime, where the burst starts): the u3 samples of the internal steps at probe point A at times t from the start with probe.gateStart &lt;= t &lt; probe.gateEnd." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="1e3" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="probe.gateEnd" valueReference="245" description="End [s] of the gate of probe.h2 and probe.h3 (see probe.gateStart), after probe.gateStart. The default 1000 s takes the whole run, as the paper command reads probe A (not gated: on the bottom face its echo arrives with the direct wave)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="1e3" start="1e3"/>
    </ScalarVariable>
    <ScalarVariable name="probe2.gateStart" valueReference="246" description="Start [s] of the gate of probe2.h2 and probe2.h3, in time since the start of the run, as probe.gateStart for the second probe point." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="1e3" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="probe2.gateEnd" valueReference="247" description="End [s] of the gate of probe2.h2 and probe2.h3, after probe2.gateStart. The default is the paper command's gate for the default scene: one drive period before the echo from the bottom face reaches the second probe, (geometry.height + probe2.x3) / sqrt(C33 / rho) - 1 / drive.frequency = 40.503 us; it is not recomputed when the scene changes." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="1e3" start="4.0503211397329134e-5"/>
    </ScalarVariable>
    <ScalarVariable name="mesh.spacing" valueReference="250" description="Initial particle spacing l0 [m] of the square lattice; 0 = automatic: the largest l0 at which every plane wave (P along x1 and x3, S) at mesh.harmonics times drive.frequency has a measured phase-speed error of at most mesh.accuracy (logged at initialization)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="0.01" start="1.25e-4"/>
    </ScalarVariable>
    <ScalarVariable name="mesh.radius" valueReference="251" description="Influence radius r_e of the MPS operators (eq. 1-3) as a multiple of l0 [1]; above 1 so the nearest neighbours interact. 2.1 gives the 12 neighbours of the fast stencil." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1.01" max="4" start="2.1"/>
    </ScalarVariable>
    <ScalarVariable name="mesh.harmonics" valueReference="252" description="Automatic spacing (mesh.spacing = 0): the highest harmonic of drive.frequency the lattice must carry." causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="10" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="mesh.accuracy" valueReference="253" description="Automatic spacing (mesh.spacing = 0): the largest relative phase-speed error [1] allowed at that harmonic for every wave type (0.01: about 0.0645 mm for the paper's scene and 3 harmonics)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1e-3" max="0.2" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="solver.geometry" valueReference="260" description="Kinematics: 1 = linearised, MPS weights precomputed on the initial lattice; 2 = current configuration: with solver.formulation = 1 eq. (1)-(3) evaluated on the deformed positions (not energy conserving at large drive), with solver.formulation = 2 the Green-Lagrange strain energy (geometrically nonlinear, energy conserving; about 2.5 times the run time of its linearised form)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="solver.formulation" valueReference="261" description="Equations of motion: 1 = the paper's eq. (6) (its shear waves run at sqrt(2 C55 / rho)); 2 = the exact orthotropic equations (shear at sqrt(C55 / rho)) by second-order MPS operators; 3 (the default) = the exact equations by energy-stable summation-by-parts operators of order six on the lattice (phase error 2e-5 at 10 particles per wavelength; horizontal cracks only, on the nearest particle row; solver.geometry = 1 only). At the default spacing 3 is within 1 dB of the converged exact physics on the paper's probe 2 levels, 1 is not (docs/accuracy-speed.md, &quot;Choosing the defaults&quot;); 1 reproduces the paper (`fmu paper` uses it)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="3" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="solver.threads" valueReference="262" description="Number of worker threads; 0 = one per available core." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="256" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="solver.courant" valueReference="263" description="Courant number [1]: the internal time step is dt = solver.courant * l0 / c_max, c_max the fastest wave speed of the material. The limit is measured for each scene at initialization (1.95 for the paper's material with formulation 1, 1.12 with formulation 2) and a step above it is refused. The default 0.6 keeps the paper's harmonic levels within 0.2 dB of C = 0.1 at the same contact stiffness (docs/accuracy-speed.md)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1e-3" max="2" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="solver.flushSubnormals" valueReference="264" description="Store velocities and displacements smaller in magnitude than 1.0e-289 (m/s, m) as +0 in the sweeps (every solver.formulation), by a compare and select in the kernels' arithmetic: the numerical precursor ahead of the wave decays through the subnormal range (below 2.2e-308), which the processor computes slowly, and rows flushed to +0 count as at rest. On the paper's run at 0.125 mm, double precision, 2 threads: 5 to 20 % faster (docs/performance.md, &quot;The flush in the kernels&quot;); the outputs then differ from IEEE arithmetic by at most about 1e-279 m (examples/flush_error.rs). Off: bit-identical to the reference implementation. Always on with solver.singlePrecision (floor 8.1e-28)." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="solver.singlePrecision" valueReference="265" description="Hold the state (displacements, velocities, accelerations) in single precision, values below 8.1e-28 flushed to +0 (solver.flushSubnormals): about 2.4 times the particle updates per second with solver.formulation = 1 (the paper's scene at 0.125 mm on 2 cores: 664 against 278 million per second, docs/performance.md), about 1.4 times with solver.formulation = 3. Positions, coefficients, contact, drive and probes stay in double precision. The precision's effect on the harmonic levels and the probe 2 waveform stays far below the discretisation error on every rung of the paper's scene (docs/accuracy-speed.md, &quot;Single precision&quot;, per formulation). Applies to the formulations with a single-precision sweep: 1 (solver.geometry = 1, not periodic along x3) and 3; with the others the state stays in double precision and the log says so." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="scene.file" valueReference="270" description="Path of a TOML or JSON scene file, relative to the FMU resources directory or absolute; empty = none." causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="crack.friction" valueReference="280" description="Coulomb friction coefficient mu [1] of the crack faces (0 = frictionless, the paper's): pairs in contact carry a tangential penalty spring of the normal stiffness up to mu times their normal force (closure pressure included), then slip; the dissipated energy is the output crack.frictionEnergy." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="10" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="boundary.left" valueReference="290" description="The left face x1 = 0: 0 = free (traction-free, waves reflect; the paper's), 1 = absorbing (traction-free behind a graded damping layer of thickness boundary.layer inside the body, docs/method.md, &quot;Absorbing faces&quot;)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="boundary.right" valueReference="291" description="The right face x1 = geometry.width: 0 = free, 1 = absorbing (as boundary.left)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="boundary.bottom" valueReference="292" description="The bottom face x3 = 0: 0 = free, 1 = absorbing (as boundary.left). The top face carries the drive and is always free." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="boundary.layer" valueReference="293" description="Thickness L [m] of the damping layer of each absorbing face, inside the body (used only where a face is absorbing): at least 2 l0, the layers of left and right together thinner than geometry.width, the bottom's thinner than geometry.height. In metres like every length of the scene: what it absorbs depends on its thickness against the wavelength." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="0.0025"/>
    </ScalarVariable>
    <ScalarVariable name="boundary.strength" valueReference="294" description="Damping of the absorbing layers [1]: the velocities of a particle at depth d into a layer are multiplied by exp(-sigma dt) each step, sigma = sigma_max (d / L)^2, sigma_max = boundary.strength c / L with c the longitudinal wave speed along the face's normal (sqrt(C11 / rho) for left and right, sqrt(C33 / rho) for the bottom)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="100" start="10"/>
    </ScalarVariable>
    <ScalarVariable name="solver.timeStep" valueReference="300" description="Internal time step dt [s] of the symplectic Euler scheme (eq. 7-8), from solver.courant." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="solver.stabilityLimit" valueReference="301" description="Largest stable time step [s] measured for this scene at initialization." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="mesh.particles" valueReference="302" description="Number of particles in the scene." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
