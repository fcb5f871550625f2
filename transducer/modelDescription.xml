<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Transducer" guid="{2cfe0039-bf83-15e0-7df3-c3a6ae69cb4b}" description="A piezoelectric transducer as a Butterworth-Van Dyke equivalent circuit (C0 in parallel with R1-L1-C1, force factor N): transmit mode, the face displacement and velocity for a voltage input; receive mode, the voltage for the specimen's free-surface velocity at the aperture" generationTool="mpscrack" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Transducer" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="1" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="Ohm">
      <BaseUnit kg="1" m="2" s="-3" A="-2"/>
    </Unit>
    <Unit name="F">
      <BaseUnit kg="-1" m="-2" s="4" A="2"/>
    </Unit>
    <Unit name="H">
      <BaseUnit kg="1" m="2" s="-2" A="-2"/>
    </Unit>
    <Unit name="C/m">
      <BaseUnit m="-1" s="1" A="1"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="kg/(m2.s)">
      <BaseUnit kg="1" m="-2" s="-1"/>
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
    <Category name="logCircuit" description="The circuit at initialization: resonance frequencies, quality factor, time constants"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2e-5" stepSize="1e-8"/>
  <ModelVariables>
    <ScalarVariable name="source.voltage" valueReference="1" description="Open-circuit voltage V [V] of the source driving the transducer; within a communication step it is interpolated linearly from its derivative (fmi2SetRealInputDerivatives, order 1), held constant without one." causality="input" variability="continuous">
      <Real unit="V" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="load.force" valueReference="2" description="Load [N/m] (per unit depth) of the specimen on the radiating face, positive when it pushes the face back (against face.x, out of the specimen): MpsCrack's drive.force as it is. Times load.depth it is the force F [N] the motional branch feels through the force factor, as the voltage F / N against the current (L1 di_m/dt = v_t - R1 i_m - q1 / C1 - F / N); F face.v is the power delivered to the specimen. Interpolated within a step from its derivative (order 1) like source.voltage; 0 (the default) = no load beyond bvd.R1. In receive mode (transducer.mode = 2) it acts on top of the specimen's force computed from receive.velocity." causality="input" variability="continuous">
      <Real unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="receive.velocity" valueReference="3" description="Receive mode (transducer.mode = 2): the free-surface velocity v_f [m/s] of the specimen at the aperture, the velocity the surface would have without the transducer, positive along face.x (out of the transducer, into the specimen): MpsCrack's probe.v3 as it is for a receiver on the bottom face. The specimen's force on the face is then F = Z_s A (face.v - v_f), Z_s = specimen.impedance, A = receive.width x load.depth: the blocked force Z_s A v_f behind the radiation resistance Z_s A / N^2. Interpolated within a step from its derivative (order 1) like source.voltage. Ignored in transmit mode." causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="face.x" valueReference="100" description="Displacement x [m] of the radiating face, positive out of the transducer (into the specimen): x = q1 / N, q1 the charge on bvd.C1 and N bvd.forceFactor. Its derivative (order 1) is face.v." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="face.v" valueReference="101" description="Velocity v [m/s] of the radiating face, the derivative of face.x: v = i_m / N, i_m the motional current. Its derivative (order 1) is the face acceleration." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="face.u3" valueReference="105" description="-face.x [m]: the face displacement along MpsCrack's x3 (upwards) for a transmitter on the top face of the plate, i.e. MpsCrack's drive.amplitude in direct drive, for importers that do not apply the linear transformation of a connection (fmpy's SSP). Its derivative (order 1) is -face.v." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="source.current" valueReference="102" description="Current [A] delivered by the source into the transducer terminals (through C0 and the motional branch); in receive mode the current from receive.resistance (with source.voltage in series, 0 by default) into the terminals, (source.voltage - bvd.voltage) / receive.resistance." causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="bvd.voltage" valueReference="103" description="Voltage [V] across the transducer terminals (across bvd.C0); equal to source.voltage when source.resistance = 0. In receive mode the received voltage across receive.resistance." causality="output" variability="continuous" initial="calculated">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="bvd.motionalCurrent" valueReference="104" description="Current i_m [A] in the motional branch R1-L1-C1." causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="source.resistance" valueReference="200" description="Internal resistance Rs [Ohm] of the voltage source; 0 = an ideal source (the terminals follow source.voltage), 1e12 = practically open." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Ohm" min="0" max="1e12" start="50"/>
    </ScalarVariable>
    <ScalarVariable name="source.burstAmplitude" valueReference="201" description="Amplitude A [V] of an internal tone burst added to source.voltage: A sin(2 pi f t) for 0 &lt;= t &lt;= n / f, t the time since the start time, f = source.burstFrequency, n = source.burstCycles; within a step interpolated from its value and derivative at the step's start, as source.voltage is from its derivative. 0 (the default) = no burst. For a system without a signal source (an SSP file)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="V" min="0" max="1e6" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="source.burstFrequency" valueReference="202" description="Frequency f [Hz] of the internal tone burst (source.burstAmplitude)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" min="1" max="1e12" start="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="source.burstCycles" valueReference="203" description="Number of cycles n of the internal tone burst (source.burstAmplitude), its duration n / source.burstFrequency." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1e6" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="bvd.C0" valueReference="210" description="Static (clamped) capacitance C0 [F] of the piezoelectric element, in parallel with the motional branch." causality="parameter" variability="fixed" initial="exact">
      <Real unit="F" min="1e-15" max="1" start="1.5e-9"/>
    </ScalarVariable>
    <ScalarVariable name="bvd.R1" valueReference="211" description="Motional resistance R1 [Ohm]: mechanical losses and the acoustic load of the specimen and the backing, seen on the electrical side; with the specimen's load coupled through load.force, the losses and the backing only (docs/transducer.md)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Ohm" min="1e-6" max="1e9" start="50"/>
    </ScalarVariable>
    <ScalarVariable name="bvd.L1" valueReference="212" description="Motional inductance L1 [H]: the vibrating mass seen on the electrical side." causality="parameter" variability="fixed" initial="exact">
      <Real unit="H" min="1e-12" max="1e3" start="5.066e-5"/>
    </ScalarVariable>
    <ScalarVariable name="bvd.C1" valueReference="213" description="Motional capacitance C1 [F]: the compliance of the element seen on the electrical side." causality="parameter" variability="fixed" initial="exact">
      <Real unit="F" min="1e-18" max="1" start="5e-10"/>
    </ScalarVariable>
    <ScalarVariable name="bvd.forceFactor" valueReference="214" description="Electromechanical turns ratio (force factor) N [C/m = N/V]: the motional current is N times the face velocity, i_m = N v." causality="parameter" variability="fixed" initial="exact">
      <Real unit="C/m" min="1e-9" max="1e9" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="load.depth" valueReference="220" description="Depth D [m] of the aperture across the 2D plane: load.force [N/m] times D is the force [N] on the face (a 2D aperture of width W and depth D has the area W D)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="1e-9" max="1e3" start="0.019"/>
    </ScalarVariable>
    <ScalarVariable name="transducer.mode" valueReference="230" description="1 = transmit: source.voltage behind source.resistance drives the terminals, the face moves (face.x, face.v). 2 = receive: the face is bonded to a specimen whose free-surface velocity is receive.velocity; the terminals are across receive.resistance (in series with source.voltage, 0 by default) and bvd.voltage is the received voltage; the specimen's characteristic impedance specimen.impedance over the aperture receive.width x load.depth loads the motional branch." causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="receive.resistance" valueReference="231" description="Receive mode: the load resistance R_L [Ohm] across the terminals (the receiver's input resistance), in parallel with bvd.C0; 1e12 = practically open (the open-circuit voltage within 1e-9 at 1 MHz for the default C0)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Ohm" min="1e-3" max="1e12" start="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="receive.width" valueReference="232" description="Receive mode: the aperture's width W [m] in the 2D plane; the aperture's area is A = W x load.depth. The default pi d / 4 with load.depth = d = 19 mm gives the disc's area pi d^2 / 4." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="1e-9" max="1e3" start="0.014922565104551517"/>
    </ScalarVariable>
    <ScalarVariable name="specimen.impedance" valueReference="233" description="Receive mode: the characteristic impedance Z_s = rho c [kg/(m^2 s) = Rayl] of the specimen for the wave arriving at the aperture (plane longitudinal wave at normal incidence); the default 4.915e6 is the paper's CFRP through its thickness, rho = 1600 kg/m^3, c_P = sqrt(C33 / rho) = 3072 m/s." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/(m2.s)" min="1" max="1e9" start="4915282"/>
    </ScalarVariable>
    <ScalarVariable name="bvd.seriesResonance" valueReference="300" description="Series (motional) resonance frequency f_s = 1 / (2 pi sqrt(L1 C1)) [Hz]." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <ScalarVariable name="bvd.parallelResonance" valueReference="301" description="Parallel (anti-) resonance frequency f_p = f_s sqrt(1 + C1 / C0) [Hz]." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <ScalarVariable name="bvd.qualityFactor" valueReference="302" description="Quality factor Q = sqrt(L1 / C1) / R1 [1] of the motional branch at f_s." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="receive.radiationResistance" valueReference="303" description="Receive mode: the specimen's radiation resistance seen in the motional branch, Z_s A / N^2 [Ohm] (A = receive.width x load.depth, N = bvd.forceFactor), in series with bvd.R1." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Ohm"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
