//! The operations of the random call sequences: every FMI 2.0 call with
//! valid, invalid and NULL arguments, and their weights.

use super::FUZZ_SPACING;
use fmi_export::state::Func;
use model_description::VARIABLES;
use proptest::prelude::*;

/// Which pointer of a call is NULL.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Null {
    None,
    /// vr[] (or the categories, the state slot).
    First,
    /// value[] (or the out-pointer).
    Second,
}

/// The communication point passed to fmi2DoStep.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Point {
    /// The FMU's time (fmi2LastSuccessfulTime).
    Current,
    /// The FMU's time plus an offset [s].
    Off(f64),
}

/// One FMI call and its arguments.
#[derive(Debug, Clone)]
pub(crate) enum Op {
    Setup {
        start: f64,
        tolerance: Option<f64>,
        stop: Option<f64>,
    },
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    CancelStep,
    DoStep {
        point: Point,
        h: f64,
    },
    /// fmi2GetReal/Integer/Boolean/String (kind 0-3) of these references.
    Get {
        kind: u8,
        vrs: Vec<u32>,
        null: Null,
    },
    SetReal {
        vr: u32,
        value: f64,
        null: Null,
    },
    SetInteger {
        vr: u32,
        value: i32,
        null: Null,
    },
    SetBoolean {
        vr: u32,
        value: i32,
        null: Null,
    },
    SetString {
        vr: u32,
        value: Option<&'static str>,
        null: Null,
    },
    InputDerivative {
        vr: u32,
        order: i32,
        value: f64,
        null: Null,
    },
    OutputDerivative {
        vr: u32,
        order: i32,
    },
    DirectionalDerivative,
    /// fmi2GetFMUstate into a new state (slot None), over an existing one,
    /// or with a NULL pointer.
    GetState {
        slot: Option<usize>,
        null: bool,
    },
    SetState {
        slot: usize,
        null: bool,
    },
    FreeState {
        slot: usize,
        null: bool,
    },
    /// Serialize a saved state and deserialize it into a new one.
    RoundTrip {
        slot: usize,
    },
    /// fmi2GetStatus / Real / Integer / Boolean / String (which 0-4).
    Status {
        which: u8,
        kind: i32,
        null: bool,
    },
    DebugLogging {
        on: bool,
        categories: Vec<&'static str>,
        null: bool,
    },
    /// Free every saved state and the instance, instantiate anew.
    Reinstantiate,
}

/// Values the fuzzer sets a Real variable to: valid ones that keep the
/// scene tiny and the time step within ~20-170 ns, and others the model
/// refuses (at the setter or at exitInit).
fn real_values(vr: u32) -> Vec<f64> {
    let name = VARIABLES
        .iter()
        .find(|v| v.vr == vr && v.kind == model_description::Kind::Real)
        .map_or("", |v| v.name);
    let mut v: Vec<f64> = match name {
        "drive.amplitude" => vec![1e-8, -2e-8, 0.0, 2e-4],
        "drive.frequency" => vec![1e6, 2e5],
        "drive.cycles" => vec![5.0, 1.0],
        "drive.width" => vec![0.05, 0.002, 0.0],
        "drive.x1" => vec![0.025, 0.0],
        "material.density" => vec![1600.0, 3000.0],
        "material.C11" => vec![125.5e9, 60e9],
        "material.C13" => vec![8e9, 50e9],
        "material.C33" => vec![15.1e9, 30e9],
        "material.C55" => vec![6.5e9, 8e9],
        "geometry.width" => vec![0.05, 0.03],
        "geometry.height" => vec![0.1, 0.04],
        "crack.x1" => vec![0.025, 0.01],
        "crack.x3" => vec![0.0375, 0.1],
        "crack.length" => vec![0.006, 1e-4],
        "crack.angle" => vec![0.0, 0.5],
        "crack.penalty" => vec![0.1, 1.99],
        "probe.x1" | "probe2.x1" => vec![0.025, 0.06],
        "probe.x3" | "probe2.x3" => vec![0.0, 0.09],
        "probe.gateStart" | "probe2.gateStart" => vec![0.0, 1e-6],
        "probe.gateEnd" | "probe2.gateEnd" => vec![1e3, 4e-5],
        "mesh.spacing" => vec![FUZZ_SPACING, 2.5e-3],
        "mesh.radius" => vec![2.1, 3.0],
        "solver.courant" => vec![0.3, 0.15, 1.95],
        _ => vec![0.0],
    };
    v.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1.0, 1e300]);
    v
}

fn integer_values() -> Vec<i32> {
    vec![0, 1, 2, 3, -1, 1000, i32::MIN, i32::MAX]
}

/// Every value reference, and some that are none.
fn any_vr() -> impl Strategy<Value = u32> {
    let mut all: Vec<u32> = VARIABLES.iter().map(|v| v.vr).collect();
    all.extend([0, 107, 9999, u32::MAX]);
    proptest::sample::select(all)
}

fn null() -> impl Strategy<Value = Null> {
    prop_oneof![8 => Just(Null::None), 1 => Just(Null::First), 1 => Just(Null::Second)]
}

fn step_size() -> impl Strategy<Value = f64> {
    proptest::sample::select(vec![
        1e-8,
        3e-8,
        1e-7,
        2e-7,
        5e-324,
        0.0,
        -1e-8,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        10.0,
        1e300,
        f64::MAX,
    ])
}

fn op() -> impl Strategy<Value = Op> {
    let times = || proptest::sample::select(vec![0.0, 1e-6, -1.0, f64::NAN, f64::INFINITY]);
    let opt = |v: Vec<f64>| prop_oneof![Just(None), proptest::sample::select(v).prop_map(Some)];
    let cats = proptest::sample::subsequence(
        vec![
            "logAll",
            "logEvents",
            "logStatusWarning",
            "logStatusError",
            "logProgress",
            "logScene",
            "bogus",
        ],
        0..3,
    );
    prop_oneof![
        1 => (
            times(),
            opt(vec![1e-6, f64::NAN]),
            opt(vec![1e-6, 1e-3, -1.0, f64::NAN])
        )
            .prop_map(|(start, tolerance, stop)| Op::Setup {
                start,
                tolerance,
                stop
            }),
        3 => Just(Op::EnterInit),
        3 => Just(Op::ExitInit),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        1 => Just(Op::CancelStep),
        8 => (
            prop_oneof![
                4 => Just(Point::Current),
                1 => proptest::sample::select(vec![1e-12, -1e-12, 1e-6, f64::NAN, f64::INFINITY])
                    .prop_map(Point::Off)
            ],
            step_size()
        )
            .prop_map(|(point, h)| Op::DoStep { point, h }),
        4 => (0u8..4, proptest::collection::vec(any_vr(), 0..4), null())
            .prop_map(|(kind, vrs, null)| Op::Get { kind, vrs, null }),
        4 => (any_vr(), any::<prop::sample::Index>(), null()).prop_map(|(vr, i, null)| {
            let v = real_values(vr);
            Op::SetReal { vr, value: v[i.index(v.len())], null }
        }),
        1 => (any_vr(), proptest::sample::select(integer_values()), null())
            .prop_map(|(vr, value, null)| Op::SetInteger { vr, value, null }),
        1 => (any_vr(), proptest::sample::select(vec![0, 1, 2, -1]), null())
            .prop_map(|(vr, value, null)| Op::SetBoolean { vr, value, null }),
        1 => (
            any_vr(),
            proptest::sample::select(vec![
                Some(""),
                Some("missing.toml"),
                Some("/nonexistent/scene.json"),
                None
            ]),
            null()
        )
            .prop_map(|(vr, value, null)| Op::SetString { vr, value, null }),
        1 => (
            any_vr(),
            proptest::sample::select(vec![1, 0, 2, -1]),
            proptest::sample::select(vec![0.0, 1e-3, f64::NAN, -f64::INFINITY]),
            null()
        )
            .prop_map(|(vr, order, value, null)| Op::InputDerivative {
                vr,
                order,
                value,
                null
            }),
        1 => (any_vr(), 0i32..3).prop_map(|(vr, order)| Op::OutputDerivative { vr, order }),
        1 => Just(Op::DirectionalDerivative),
        2 => (proptest::option::of(0usize..4), proptest::bool::weighted(0.1))
            .prop_map(|(slot, null)| Op::GetState { slot, null }),
        2 => (0usize..4, proptest::bool::weighted(0.1))
            .prop_map(|(slot, null)| Op::SetState { slot, null }),
        1 => (0usize..4, proptest::bool::weighted(0.2))
            .prop_map(|(slot, null)| Op::FreeState { slot, null }),
        1 => (0usize..4).prop_map(|slot| Op::RoundTrip { slot }),
        2 => (0u8..5, proptest::sample::select(vec![0, 1, 2, 3, 7, -1]), proptest::bool::weighted(0.1))
            .prop_map(|(which, kind, null)| Op::Status { which, kind, null }),
        1 => (any::<bool>(), cats, proptest::bool::weighted(0.1))
            .prop_map(|(on, categories, null)| Op::DebugLogging { on, categories, null }),
        1 => Just(Op::Reinstantiate),
    ]
}

/// The function an operation calls (its row of the call-sequence table).
pub(crate) fn func_of(op: &Op) -> Func {
    match op {
        Op::Setup { .. } => Func::SetupExperiment,
        Op::EnterInit => Func::EnterInitializationMode,
        Op::ExitInit => Func::ExitInitializationMode,
        Op::Terminate => Func::Terminate,
        Op::Reset => Func::Reset,
        Op::CancelStep => Func::CancelStep,
        Op::DoStep { .. } => Func::DoStep,
        Op::Get { kind, .. } => [
            Func::GetReal,
            Func::GetInteger,
            Func::GetBoolean,
            Func::GetString,
        ][*kind as usize],
        Op::SetReal { .. } => Func::SetReal,
        Op::SetInteger { .. } => Func::SetInteger,
        Op::SetBoolean { .. } => Func::SetBoolean,
        Op::SetString { .. } => Func::SetString,
        Op::InputDerivative { .. } => Func::SetRealInputDerivatives,
        Op::OutputDerivative { .. } => Func::GetRealOutputDerivatives,
        Op::DirectionalDerivative => Func::GetDirectionalDerivative,
        Op::GetState { .. } => Func::GetFMUstate,
        Op::SetState { .. } => Func::SetFMUstate,
        Op::FreeState { .. } => Func::FreeFMUstate,
        Op::RoundTrip { .. } => Func::SerializeFMUstate,
        Op::Status { which, .. } => [
            Func::GetStatus,
            Func::GetRealStatus,
            Func::GetIntegerStatus,
            Func::GetBooleanStatus,
            Func::GetStringStatus,
        ][*which as usize],
        Op::DebugLogging { .. } => Func::SetDebugLogging,
        Op::Reinstantiate => Func::Instantiate,
    }
}

/// A sequence that starts with a legal initialization half of the time, so
/// the stepping functions are reached often.
pub(crate) fn sequence() -> impl Strategy<Value = Vec<Op>> {
    (any::<bool>(), proptest::collection::vec(op(), 1..60)).prop_map(|(init, mut ops)| {
        if init {
            let head = vec![
                Op::Setup {
                    start: 0.0,
                    tolerance: None,
                    stop: None,
                },
                Op::EnterInit,
                Op::ExitInit,
            ];
            ops.splice(0..0, head);
        }
        ops
    })
}
