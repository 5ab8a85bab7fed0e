//! proptest strategies for FMI 3.0 call sequences, on the value, variable, step and mutation
//! strategies of [`crate::gen`]: mostly a legal life cycle (instantiate, initialise, set
//! inputs, step, read outputs) so that Step Mode is reached, with illegal orders, the functions
//! of modes these FMUs lack, wrong references, extreme values, bad steps, FMU states and
//! damaged serialized states mixed in.

use proptest::collection::vec;
use proptest::prelude::*;

use super::{Call3, Guid, Real, Sequence3, Time, Var};
use crate::gen::{any_var, mutation, pick, real, slot, step_size, tame, time, Names};

fn var_list(n: &Names) -> impl Strategy<Value = Vec<Var>> {
    vec(any_var(n), 1..4)
}

/// One FMI 3.0 call, any function, any slot.
pub fn call3(n: &Names) -> BoxedStrategy<Call3> {
    let n = n.clone();
    let (inputs, outputs, params) = (n.inputs.clone(), n.outputs.clone(), n.real_params.clone());
    let (bools, ints, categories) = (
        n.bool_outputs.clone(),
        n.int_params.clone(),
        n.categories.clone(),
    );
    prop_oneof![
        10 => (slot(), vec(pick(&inputs), 1..4), vec(prop_oneof![6 => tame(), 1 => real()], 3))
            .prop_map(|(c, vars, mut values)| {
                values.truncate(vars.len());
                Call3::SetFloat64 { c, vars, values }
            }),
        10 => (slot(), prop_oneof![8 => Just(Real(1e-3)), 2 => step_size()], prop_oneof![8 => Just(Time::Next), 1 => time()])
            .prop_map(|(c, h, t)| Call3::DoStep { c, h, t }),
        8 => (slot(), vec(pick(&outputs), 1..4)).prop_map(|(c, vars)| Call3::GetFloat64 { c, vars }),
        2 => (slot(), var_list(&n)).prop_map(|(c, vars)| Call3::GetFloat64 { c, vars }),
        2 => (slot(), var_list(&n), vec(real(), 3)).prop_map(|(c, vars, mut values)| {
            values.truncate(vars.len());
            Call3::SetFloat64 { c, vars, values }
        }),
        2 => (slot(), vec(pick(&params), 1..3), vec(real(), 2)).prop_map(|(c, vars, mut values)| {
            values.truncate(vars.len());
            Call3::SetFloat64 { c, vars, values }
        }),
        2 => (slot(), vec(pick(&ints), 1..3)).prop_map(|(c, vars)| Call3::GetInt32 { c, vars }),
        1 => (slot(), vec(pick(&ints), 1..3), vec(any::<i32>(), 2)).prop_map(|(c, vars, mut values)| {
            values.truncate(vars.len());
            Call3::SetInt32 { c, vars, values }
        }),
        2 => (slot(), vec(pick(&bools), 1..3)).prop_map(|(c, vars)| Call3::GetBoolean { c, vars }),
        1 => (slot(), var_list(&n), vec(any::<bool>(), 3)).prop_map(|(c, vars, mut values)| {
            values.truncate(vars.len());
            Call3::SetBoolean { c, vars, values }
        }),
        2 => (slot(), slot()).prop_map(|(c, s)| Call3::GetFMUState { c, s }),
        2 => (slot(), slot()).prop_map(|(c, s)| Call3::SetFMUState { c, s }),
        1 => (slot(), slot()).prop_map(|(c, s)| Call3::FreeFMUState { c, s }),
        2 => (slot(), slot(), slot()).prop_map(|(c, s, b)| Call3::SerializeFMUState { c, s, b }),
        2 => (slot(), slot(), slot(), mutation())
            .prop_map(|(c, b, s, mutation)| Call3::DeserializeFMUState { c, b, s, mutation }),
        1 => slot().prop_map(|c| Call3::Terminate { c }),
        3 => slot().prop_map(|c| Call3::Reset { c }),
        1 => slot().prop_map(|c| Call3::EnterInitializationMode { c, start: Real(0.0), stop: None }),
        1 => slot().prop_map(|c| Call3::ExitInitializationMode { c }),
        1 => slot().prop_map(|c| Call3::EnterStepMode { c }),
        1 => slot().prop_map(|c| Call3::EnterConfigurationMode { c }),
        1 => slot().prop_map(|c| Call3::ExitConfigurationMode { c }),
        1 => (slot(), proptest::sample::subsequence(categories.clone(), 0..=categories.len().min(3)))
            .prop_map(|(c, categories)| Call3::SetDebugLogging { c, categories }),
        1 => (slot(), prop_oneof![4 => Just(Guid::Valid), 1 => Just(Guid::Text("{0}".into()))], any::<bool>())
            .prop_map(|(c, token, logger)| Call3::Instantiate { c, token, logger }),
        1 => slot().prop_map(|c| Call3::FreeInstance { c }),
        1 => Just(Call3::GetVersion),
    ]
    .boxed()
}

/// The legal way into Step Mode on slot `c`, starting at `start`.
pub fn prologue3(c: usize, start: f64) -> Vec<Call3> {
    vec![
        Call3::Instantiate {
            c,
            token: Guid::Valid,
            logger: true,
        },
        Call3::EnterInitializationMode {
            c,
            start: Real(start),
            stop: None,
        },
        Call3::ExitInitializationMode { c },
    ]
}

/// A legal stretch on slot 0: inputs set (tame), one step of 1 ms, outputs read.
fn legal_step(n: &Names) -> impl Strategy<Value = Vec<Call3>> {
    let (inputs, outputs) = (n.inputs.clone(), n.outputs.clone());
    (
        vec(pick(&inputs), 1..4),
        vec(tame(), 3),
        vec(pick(&outputs), 1..4),
    )
        .prop_map(|(vars, mut values, read)| {
            values.truncate(vars.len());
            // An FMU without inputs gets the placeholder name: no set then.
            let set = (vars != [Var::Name("(none)".into())]).then_some(Call3::SetFloat64 {
                c: 0,
                vars,
                values,
            });
            set.into_iter()
                .chain([
                    Call3::DoStep {
                        c: 0,
                        h: Real(1e-3),
                        t: Time::Next,
                    },
                    Call3::GetFloat64 { c: 0, vars: read },
                ])
                .collect::<Vec<_>>()
        })
}

/// A sequence: mostly a legal prologue on slot 0, then up to 30 pieces, each a legal step
/// (so that Step Mode lasts) or one call of [`call3`] (so that everything else happens there).
pub fn sequence3(n: &Names) -> impl Strategy<Value = Sequence3> {
    let piece = prop_oneof![
        2 => legal_step(n),
        3 => call3(n).prop_map(|c| vec![c]),
    ];
    (
        prop_oneof![6 => Just(true), 1 => Just(false)],
        prop_oneof![Just(0.0), (-10.0f64..10.0)],
        vec(piece, 0..30),
    )
        .prop_map(|(legal_start, start, pieces)| {
            let mut calls = if legal_start {
                prologue3(0, start)
            } else {
                Vec::new()
            };
            calls.extend(pieces.into_iter().flatten());
            Sequence3 {
                name: "proptest".into(),
                description: String::new(),
                calls,
            }
        })
}
