//! proptest strategies for call sequences, built from the model description's variables.
//!
//! Sequences mostly follow a legal life cycle (instantiate, initialise, set inputs, step, read
//! outputs) so that deep states are reached, with every other function, illegal orders, wrong
//! references, non-finite / huge / denormal values, bad steps and mangled FMU states mixed in.

use proptest::collection::vec;
use proptest::prelude::*;

use crate::calls::{Call, Callbacks, Extreme, Guid, Mutation, Real, Sequence, Time, Var, SLOTS};
use crate::md::ModelDescription;

/// Variable names by role, taken from the model description.
#[derive(Debug, Clone)]
pub struct Names {
    pub(crate) inputs: Vec<String>,
    pub(crate) outputs: Vec<String>,
    pub(crate) real_params: Vec<String>,
    pub(crate) int_params: Vec<String>,
    pub(crate) bool_outputs: Vec<String>,
    pub(crate) categories: Vec<String>,
    guid: String,
}

impl Names {
    /// The Real outputs (a placeholder name if there are none).
    pub fn outputs(&self) -> &[String] {
        &self.outputs
    }

    /// Sorts the variables of `md` by role.
    pub fn of(md: &ModelDescription) -> Self {
        use crate::md::VarType;
        let pick = |f: &dyn Fn(&crate::md::Variable) -> bool| {
            md.variables
                .iter()
                .filter(|v| f(v))
                .map(|v| v.name.clone())
                .collect::<Vec<_>>()
        };
        let or_dummy = |v: Vec<String>| {
            if v.is_empty() {
                vec!["(none)".to_string()]
            } else {
                v
            }
        };
        Names {
            inputs: or_dummy(pick(&|v| v.causality == "input" && v.ty == VarType::Real)),
            outputs: or_dummy(pick(&|v| v.causality == "output" && v.ty == VarType::Real)),
            real_params: or_dummy(pick(&|v| {
                v.causality == "parameter" && v.ty == VarType::Real
            })),
            int_params: or_dummy(pick(&|v| {
                v.causality == "parameter" && v.ty == VarType::Integer
            })),
            bool_outputs: or_dummy(pick(&|v| {
                v.causality == "output" && v.ty == VarType::Boolean
            })),
            categories: md.log_categories.clone(),
            guid: md.guid.clone(),
        }
    }
}

pub(crate) fn slot() -> impl Strategy<Value = usize> {
    prop_oneof![8 => Just(0usize), 3 => Just(1usize), 1 => 2usize..SLOTS]
}

pub(crate) fn tame() -> impl Strategy<Value = Real> {
    (-1.0f64..=1.0).prop_map(Real)
}

/// NaN, ±inf, huge, denormal, signed zero, and any bit pattern.
pub fn wild() -> impl Strategy<Value = Real> {
    prop_oneof![
        Just(Real(f64::NAN)),
        Just(Real(f64::INFINITY)),
        Just(Real(f64::NEG_INFINITY)),
        Just(Real(1e300)),
        Just(Real(-f64::MAX)),
        Just(Real(f64::MIN_POSITIVE / 4.0)),
        Just(Real(-5e-324)),
        Just(Real(-0.0)),
        Just(Real(1e6)),
        any::<f64>().prop_map(Real),
    ]
}

pub(crate) fn real() -> impl Strategy<Value = Real> {
    prop_oneof![4 => tame(), 1 => wild()]
}

pub(crate) fn pick(names: &[String]) -> impl Strategy<Value = Var> {
    let names = names.to_vec();
    (0..names.len()).prop_map(move |i| Var::Name(names[i].clone()))
}

pub(crate) fn any_var(n: &Names) -> impl Strategy<Value = Var> {
    prop_oneof![
        3 => pick(&n.inputs),
        2 => pick(&n.outputs),
        2 => pick(&n.real_params),
        1 => pick(&n.int_params),
        1 => pick(&n.bool_outputs),
        1 => (0u32..128).prop_map(Var::Vr),
        1 => any::<u32>().prop_map(Var::Vr),
        1 => Just(Var::Name("no.such.variable".into())),
    ]
}

pub(crate) fn step_size() -> impl Strategy<Value = Real> {
    prop_oneof![
        8 => (1e-4f64..0.05).prop_map(Real),
        1 => Just(Real(0.0)),
        1 => Just(Real(-1e-3)),
        1 => wild(),
        1 => (0.1f64..1e4).prop_map(Real),
    ]
}

pub(crate) fn time() -> impl Strategy<Value = Time> {
    prop_oneof![
        12 => Just(Time::Next),
        1 => prop_oneof![Just(Real(1e-3)), Just(Real(-1.0)), Just(Real(1e-12)), wild()].prop_map(Time::NextPlus),
        1 => real().prop_map(Time::At),
    ]
}

pub(crate) fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => Just(Mutation::None),
        1 => (0usize..400).prop_map(Mutation::Truncate),
        1 => (any::<usize>(), 1u8..=255).prop_map(|(at, xor)| Mutation::Flip { at, xor }),
        1 => (1usize..64).prop_map(Mutation::Pad),
        1 => Just(Mutation::Empty),
        1 => (any::<u64>(), 0usize..600).prop_map(|(seed, len)| Mutation::Random { seed, len }),
        1 => (0usize..40).prop_map(Mutation::ShortPayload),
        1 => prop_oneof![0u64..64, Just(u64::MAX), Just(u64::MAX - 30)].prop_map(Mutation::PayloadLength),
        1 => any::<u8>().prop_map(Mutation::MachineCode),
        1 => Just(Mutation::NanTime),
        1 => (any::<usize>(), 1u8..=255).prop_map(|(at, xor)| Mutation::ModelByte { at, xor }),
        2 => (any::<usize>(), extreme()).prop_map(|(at, value)| Mutation::ModelValue { at, value }),
    ]
}

/// The extreme values [`Mutation::ModelValue`] writes (the named set of [`Extreme`]).
pub fn extreme() -> impl Strategy<Value = Extreme> {
    prop_oneof![
        Just(Extreme::Nan),
        Just(Extreme::Inf),
        Just(Extreme::NegInf),
        Just(Extreme::Huge),
        Just(Extreme::MinusOne),
        Just(Extreme::Zero),
        Just(Extreme::TwoPow63),
        Just(Extreme::LongString),
        Just(Extreme::DeepMap),
    ]
}

/// Mutations for the state campaign: mostly the structure-aware ones (a valid frame, so the
/// model's loader is what has to refuse), the CBOR-aware one the most, a few byte-level ones.
pub fn state_mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        12 => (any::<usize>(), extreme()).prop_map(|(at, value)| Mutation::ModelValue { at, value }),
        3 => (any::<usize>(), 1u8..=255).prop_map(|(at, xor)| Mutation::ModelByte { at, xor }),
        1 => (0usize..400).prop_map(Mutation::ShortPayload),
        1 => prop_oneof![0u64..64, Just(u64::MAX)].prop_map(Mutation::PayloadLength),
        1 => any::<u8>().prop_map(Mutation::MachineCode),
        1 => Just(Mutation::NanTime),
        1 => (any::<usize>(), 1u8..=255).prop_map(|(at, xor)| Mutation::Flip { at, xor }),
        1 => Just(Mutation::None),
    ]
}

fn kind() -> impl Strategy<Value = u32> {
    prop_oneof![4 => 0u32..4, 1 => any::<u32>()]
}

/// One call of any of the 34 functions.
pub fn call(n: &Names) -> BoxedStrategy<Call> {
    let n = n.clone();
    let inputs = n.inputs.clone();
    let outputs = n.outputs.clone();
    let params = n.real_params.clone();
    let ints = n.int_params.clone();
    let cats = n.categories.clone();
    let guid = n.guid.clone();
    prop_oneof![
        // The legal loop, heavily weighted so that long runs happen.
        20 => (slot(), time(), step_size(), any::<bool>())
            .prop_map(|(c, t, h, no_set_prior)| Call::DoStep { c, t, h, no_set_prior }),
        14 => (slot(), vec(pick(&inputs), 1..6), vec(real(), 1..6))
            .prop_map(|(c, vars, values)| Call::SetReal { c, vars, values, null_arrays: false }),
        10 => (slot(), vec(pick(&outputs), 0..6))
            .prop_map(|(c, vars)| Call::GetReal { c, vars, null_arrays: false }),
        3 => (slot(), vec(any_var(&n), 0..5), vec(real(), 0..5), prop::bool::weighted(0.1))
            .prop_map(|(c, vars, values, null_arrays)| Call::SetReal { c, vars, values, null_arrays }),
        3 => (slot(), vec(any_var(&n), 0..5), prop::bool::weighted(0.1))
            .prop_map(|(c, vars, null_arrays)| Call::GetReal { c, vars, null_arrays }),
        2 => (slot(), vec(pick(&params), 1..3), vec(prop_oneof![
                (0.6f64..1.8).prop_map(Real), wild(), (0.0f64..1e7).prop_map(Real)], 1..3))
            .prop_map(|(c, vars, values)| Call::SetReal { c, vars, values, null_arrays: false }),
        2 => (slot(), vec(prop_oneof![3 => pick(&ints), 1 => any_var(&n)], 0..3),
              vec(prop_oneof![0i32..3, any::<i32>()], 0..3), prop::bool::weighted(0.1))
            .prop_map(|(c, vars, values, null_arrays)| Call::SetInteger { c, vars, values, null_arrays }),
        2 => (slot(), vec(any_var(&n), 0..4), prop::bool::weighted(0.1))
            .prop_map(|(c, vars, null_arrays)| Call::GetInteger { c, vars, null_arrays }),
        2 => (slot(), vec(any_var(&n), 0..3), vec(any::<i32>(), 0..3), prop::bool::weighted(0.1))
            .prop_map(|(c, vars, values, null_arrays)| Call::SetBoolean { c, vars, values, null_arrays }),
        2 => (slot(), vec(any_var(&n), 0..3), prop::bool::weighted(0.1))
            .prop_map(|(c, vars, null_arrays)| Call::GetBoolean { c, vars, null_arrays }),
        1 => (slot(), vec(any_var(&n), 0..3), vec(prop::option::of("[a-z%]{0,6}"), 0..3), prop::bool::weighted(0.1))
            .prop_map(|(c, vars, values, null_arrays)| Call::SetString { c, vars, values, null_arrays }),
        1 => (slot(), vec(any_var(&n), 0..3), prop::bool::weighted(0.1))
            .prop_map(|(c, vars, null_arrays)| Call::GetString { c, vars, null_arrays }),
        1 => Just(Call::GetTypesPlatform),
        1 => Just(Call::GetVersion),
        2 => (slot(), prop_oneof![
                8 => Just(Guid::Valid), 1 => Just(Guid::Null),
                1 => Just(Guid::Text("{00000000-0000-0000-0000-000000000000}".into())),
                1 => Just(Guid::Text(guid.clone()[1..].to_string()))],
              prop_oneof![8 => Just(1u32), 1 => Just(0u32), 1 => any::<u32>()],
              prop_oneof![8 => Just(Callbacks::Full), 1 => Just(Callbacks::NoLogger),
                          1 => Just(Callbacks::NoMemory), 1 => Just(Callbacks::Null)],
              prop_oneof![8 => Just(None), 1 => Just(Some(String::new())), 1 => Just(Some("%s%n%d".to_string()))],
              any::<bool>())
            .prop_map(|(c, guid, fmu_type, callbacks, name, logging_on)| Call::Instantiate {
                c, name, guid, fmu_type, callbacks, logging_on }),
        1 => slot().prop_map(|c| Call::FreeInstance { c }),
        1 => (slot(), any::<bool>(), vec(prop_oneof![
                4 => (0..cats.len().max(1)).prop_map(move |i| cats.get(i).cloned().unwrap_or_default()),
                1 => Just("logNoSuchCategory".to_string())], 0..3), prop::bool::weighted(0.1))
            .prop_map(|(c, on, categories, null_array)| Call::SetDebugLogging { c, on, categories, null_array }),
        2 => (slot(), prop::option::of(real()), prop_oneof![4 => tame(), 1 => wild()], prop::option::of(real()))
            .prop_map(|(c, tolerance, start, stop)| Call::SetupExperiment { c, tolerance, start, stop }),
        3 => slot().prop_map(|c| Call::EnterInitializationMode { c }),
        3 => slot().prop_map(|c| Call::ExitInitializationMode { c }),
        1 => slot().prop_map(|c| Call::Terminate { c }),
        2 => slot().prop_map(|c| Call::Reset { c }),
        3 => (slot(), slot(), prop::bool::weighted(0.05))
            .prop_map(|(c, s, null_pointer)| Call::GetFMUstate { c, s, null_pointer }),
        3 => (slot(), slot()).prop_map(|(c, s)| Call::SetFMUstate { c, s }),
        2 => (slot(), slot(), prop::bool::weighted(0.05))
            .prop_map(|(c, s, null_pointer)| Call::FreeFMUstate { c, s, null_pointer }),
        1 => (slot(), slot(), prop::bool::weighted(0.1))
            .prop_map(|(c, s, null_size)| Call::SerializedFMUstateSize { c, s, null_size }),
        3 => (slot(), slot(), slot(), prop_oneof![6 => Just(0usize), 1 => 1usize..64], prop::bool::weighted(0.05))
            .prop_map(|(c, s, b, shrink, null_buffer)| Call::SerializeFMUstate { c, s, b, shrink, null_buffer }),
        3 => (slot(), slot(), slot(), mutation(), prop::bool::weighted(0.05))
            .prop_map(|(c, b, s, mutation, null_buffer)| Call::DeSerializeFMUstate { c, b, s, mutation, null_buffer }),
        1 => (slot(), vec(any_var(&n), 0..3), vec(any_var(&n), 0..3))
            .prop_map(|(c, unknowns, knowns)| Call::GetDirectionalDerivative { c, unknowns, knowns }),
        1 => (slot(), vec(any_var(&n), 0..3), vec(-1i32..4, 0..3), vec(real(), 0..3))
            .prop_map(|(c, vars, orders, values)| Call::SetRealInputDerivatives { c, vars, orders, values }),
        1 => (slot(), vec(any_var(&n), 0..3), vec(-1i32..4, 0..3))
            .prop_map(|(c, vars, orders)| Call::GetRealOutputDerivatives { c, vars, orders }),
        1 => slot().prop_map(|c| Call::CancelStep { c }),
        1 => (slot(), kind(), prop::bool::weighted(0.1)).prop_map(|(c, kind, null_value)| Call::GetStatus { c, kind, null_value }),
        2 => (slot(), prop_oneof![3 => Just(2u32), 1 => kind()], prop::bool::weighted(0.1))
            .prop_map(|(c, kind, null_value)| Call::GetRealStatus { c, kind, null_value }),
        1 => (slot(), kind(), prop::bool::weighted(0.1)).prop_map(|(c, kind, null_value)| Call::GetIntegerStatus { c, kind, null_value }),
        1 => (slot(), prop_oneof![3 => Just(3u32), 1 => kind()], prop::bool::weighted(0.1))
            .prop_map(|(c, kind, null_value)| Call::GetBooleanStatus { c, kind, null_value }),
        1 => (slot(), kind(), prop::bool::weighted(0.1)).prop_map(|(c, kind, null_value)| Call::GetStringStatus { c, kind, null_value }),
    ]
    .boxed()
}

/// The legal start of a run on slot `c`: instantiate, optional experiment, initialise.
fn prologue(c: usize, start: f64) -> Vec<Call> {
    prologue_with(c, start, Vec::new())
}

/// [`prologue`] with the calls `in_initialization` (parameters, first inputs) made in
/// initialization mode.
pub fn prologue_with(c: usize, start: f64, in_initialization: Vec<Call>) -> Vec<Call> {
    let mut calls = vec![
        Call::Instantiate {
            c,
            name: None,
            guid: Guid::Valid,
            fmu_type: 1,
            callbacks: Callbacks::Full,
            logging_on: false,
        },
        Call::SetupExperiment {
            c,
            tolerance: None,
            start: Real(start),
            stop: None,
        },
        Call::EnterInitializationMode { c },
    ];
    calls.extend(in_initialization);
    calls.push(Call::ExitInitializationMode { c });
    calls
}

/// A few legal steps on slot `c`: set tame inputs, step, read outputs.
fn steps(n: &Names, c: usize) -> impl Strategy<Value = Vec<Call>> {
    let inputs = n.inputs.clone();
    let outputs = n.outputs.clone();
    vec(
        (
            vec(pick(&inputs), 1..5),
            vec(tame(), 1..5),
            (1e-4f64..0.02),
            vec(pick(&outputs), 1..4),
        ),
        1..8,
    )
    .prop_map(move |v| {
        v.into_iter()
            .flat_map(|(vars, values, h, outs)| {
                [
                    Call::SetReal {
                        c,
                        vars,
                        values,
                        null_arrays: false,
                    },
                    Call::DoStep {
                        c,
                        t: Time::Next,
                        h: Real(h),
                        no_set_prior: false,
                    },
                    Call::GetReal {
                        c,
                        vars: outs,
                        null_arrays: false,
                    },
                ]
            })
            .collect()
    })
}

/// Save, serialize, (mangle,) deserialize and restore a state of slot `c`.
fn state_round_trip(c: usize) -> impl Strategy<Value = Vec<Call>> {
    (slot(), slot(), slot(), mutation(), any::<bool>()).prop_map(
        move |(s, b, s2, mutation, free)| {
            let mut v = vec![
                Call::GetFMUstate {
                    c,
                    s,
                    null_pointer: false,
                },
                Call::SerializeFMUstate {
                    c,
                    s,
                    b,
                    shrink: 0,
                    null_buffer: false,
                },
                Call::DeSerializeFMUstate {
                    c,
                    b,
                    s: s2,
                    mutation,
                    null_buffer: false,
                },
                Call::SetFMUstate { c, s: s2 },
            ];
            if free {
                v.push(Call::FreeFMUstate {
                    c,
                    s,
                    null_pointer: false,
                });
            }
            v
        },
    )
}

/// One episode: legal steps, a state round trip, a recovery, or a few random calls.
fn episode(n: &Names) -> impl Strategy<Value = Vec<Call>> {
    let n1 = n.clone();
    let n2 = n.clone();
    prop_oneof![
        4 => slot().prop_flat_map(move |c| steps(&n1, c)),
        2 => slot().prop_flat_map(state_round_trip),
        1 => (slot(), -5.0f64..5.0).prop_map(|(c, start)| {
            let mut v = vec![Call::Reset { c }];
            v.extend(prologue(c, start).into_iter().skip(1));
            v
        }),
        4 => vec(call(&n2), 1..5),
    ]
}

/// A whole sequence: most start with one or two initialised instances, then episodes.
pub fn sequence(n: &Names) -> impl Strategy<Value = Sequence> {
    (
        prop_oneof![1 => Just(0usize), 4 => Just(1usize), 2 => Just(2usize)],
        prop_oneof![3 => Just(0.0f64), 1 => -10.0f64..10.0],
        vec(episode(n), 1..12),
    )
        .prop_map(|(instances, start, body)| {
            let mut calls: Vec<Call> = (0..instances).flat_map(|c| prologue(c, start)).collect();
            calls.extend(body.into_iter().flatten());
            Sequence {
                name: "generated".into(),
                description: String::new(),
                calls,
            }
        })
}

/// Saves the state of instance 0 in slot 0 and serializes it into blob 0: what a state
/// campaign mutates.
pub fn save_state_of_instance_0() -> [Call; 2] {
    [
        Call::GetFMUstate {
            c: 0,
            s: 0,
            null_pointer: false,
        },
        Call::SerializeFMUstate {
            c: 0,
            s: 0,
            b: 0,
            shrink: 0,
            null_buffer: false,
        },
    ]
}

/// One round of a state campaign on instance 0: blob 0 with `mutation` deserialized into slot 1
/// and set, the Real outputs `outputs` read (also before the step, what the restored state
/// shows, when `read_restored`), one step, the outputs read, and the clean state of slot 0 set
/// back (which also leaves the error state a refused call may have caused).
pub fn mutated_round(mutation: Mutation, outputs: &[Var], read_restored: bool) -> Vec<Call> {
    let read = || Call::GetReal {
        c: 0,
        vars: outputs.to_vec(),
        null_arrays: false,
    };
    let mut calls = vec![
        Call::DeSerializeFMUstate {
            c: 0,
            b: 0,
            s: 1,
            mutation,
            null_buffer: false,
        },
        Call::SetFMUstate { c: 0, s: 1 },
    ];
    if read_restored {
        calls.push(read());
    }
    calls.extend([
        Call::DoStep {
            c: 0,
            t: Time::Next,
            h: Real(1e-3),
            no_set_prior: false,
        },
        read(),
        Call::SetFMUstate { c: 0, s: 0 },
    ]);
    calls
}

/// A state-campaign sequence on slot 0: a legal start and a few steps, the state saved and
/// serialized once, then `rounds` times: the blob mutated ([`state_mutation`]) and
/// deserialized, set, stepped once, every Real output read, and the clean state set back (which
/// also leaves the error state a refused step may have caused).
pub fn state_sequence(
    n: &Names,
    rounds: std::ops::RangeInclusive<usize>,
) -> impl Strategy<Value = Sequence> {
    let outputs: Vec<Var> = n.outputs.iter().cloned().map(Var::Name).collect();
    let dummy = Var::Name("(none)".into());
    (steps(n, 0), vec(state_mutation(), rounds)).prop_map(move |(warm_up, mutations)| {
        let mut calls = prologue(0, 0.0);
        // An FMU without inputs (the reference) has only the placeholder name: setting it
        // would put the instance in the error state before the first state is taken.
        calls.extend(
            warm_up
                .into_iter()
                .filter(|c| !matches!(c, Call::SetReal { vars, .. } if vars.contains(&dummy))),
        );
        calls.extend(save_state_of_instance_0());
        for mutation in mutations {
            calls.extend(mutated_round(mutation, &outputs, false));
        }
        Sequence {
            name: "state-campaign".into(),
            description: String::new(),
            calls,
        }
    })
}
