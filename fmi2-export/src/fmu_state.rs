//! The FMU-state functions (get, set, free, serialized size, serialize, deserialize) over the
//! version-free snapshots and blobs of [`state`](crate::state). The FMI 2 and FMI 3 functions
//! differ only in their names and C types, so each body here takes the API version and the
//! function's name; `fmi2*` wrappers follow, the `fmi3*` ones are in [`fmi3`](crate::fmi3).

use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::abi::*;
use crate::call::{call_as, CallResult, Instance, Refusal, Version};
use crate::machine::mask;
use crate::state::Snapshot;
use crate::Model;

/// The frame of every FMU-state function: [`call_as`], allowed in every state but `fatal`.
///
/// # Safety
/// `c` as for [`call_as`].
unsafe fn state_call<M: Model>(
    (version, function): (Version, &'static str),
    c: fmi2Component,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    unsafe { call_as::<M>(version, c, function, mask::ANY_BUT_FATAL, args, body) }
}

/// `fmi2GetFMUstate`: a new state, or the given one overwritten.
///
/// # Safety
/// `state` NULL or valid; `*state` NULL or from this module.
pub(crate) unsafe fn get_fmu_state_as<M: Model>(
    (version, function): (Version, &'static str),
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        state_call::<M>((version, function), c, String::new, |inst| {
            if state.is_null() {
                return Err(Refusal::error("FMUstate pointer is NULL"));
            }
            let snap = inst.snapshot();
            if (*state).is_null() {
                *state = inst.states.insert(snap);
            } else {
                *inst.states.get_mut(*state).map_err(Refusal::error)? = snap;
            }
            Ok(fmi2OK)
        })
    }
}

/// `fmi2SetFMUstate`: the instance continues exactly from the saved state.
///
/// # Safety
/// `state` NULL or from this module.
pub(crate) unsafe fn set_fmu_state_as<M: Model>(
    (version, function): (Version, &'static str),
    c: fmi2Component,
    state: fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        state_call::<M>((version, function), c, String::new, |inst| {
            let s = inst.states.get_mut(state).map_err(Refusal::error)?.clone();
            inst.restore(&s);
            Ok(fmi2OK)
        })
    }
}

/// `fmi2FreeFMUstate`: frees the state and sets `*state` to NULL (a NULL `*state` is a no-op).
///
/// # Safety
/// `state` NULL or valid; `*state` NULL or from this module, not used afterwards.
pub(crate) unsafe fn free_fmu_state_as<M: Model>(
    (version, function): (Version, &'static str),
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        state_call::<M>((version, function), c, String::new, |inst| {
            if state.is_null() || (*state).is_null() {
                return Ok(fmi2OK);
            }
            let boxed = inst.states.remove(*state).map_err(Refusal::error)?;
            *state = std::ptr::null_mut();
            let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
            Ok(fmi2OK)
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `size` NULL or valid; `state` NULL or from this module.
pub(crate) unsafe fn serialized_fmu_state_size_as<M: Model>(
    (version, function): (Version, &'static str),
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        state_call::<M>((version, function), c, String::new, |inst| {
            if size.is_null() {
                return Err(Refusal::error("size is NULL"));
            }
            *size = inst
                .states
                .get_mut(state)
                .map_err(Refusal::error)?
                .serialize()
                .len();
            Ok(fmi2OK)
        })
    }
}

/// `fmi2SerializeFMUstate`: `size` must be at least `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `buffer` NULL or `size` writable bytes; `state` NULL or from this module.
pub(crate) unsafe fn serialize_fmu_state_as<M: Model>(
    (version, function): (Version, &'static str),
    c: fmi2Component,
    state: fmi2FMUstate,
    buffer: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        state_call::<M>(
            (version, function),
            c,
            || format!("size={size}"),
            |inst| {
                let bytes = inst
                    .states
                    .get_mut(state)
                    .map_err(Refusal::error)?
                    .serialize();
                if buffer.is_null() {
                    return Err(Refusal::error("serializedState is NULL"));
                }
                if size < bytes.len() {
                    return Err(Refusal::error(format!(
                    "size = {size} is too small: the state needs {} bytes ({}SerializedFMUstateSize)",
                    bytes.len(),
                    version.prefix()
                )));
                }
                std::ptr::copy_nonoverlapping(bytes.as_ptr(), buffer as *mut u8, bytes.len());
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2DeSerializeFMUstate`: a new state (or `*state` overwritten) from serialized bytes.
///
/// # Safety
/// `buffer` NULL or `size` readable bytes; `state` NULL or valid, `*state` NULL or from here.
pub(crate) unsafe fn deserialize_fmu_state_as<M: Model>(
    (version, function): (Version, &'static str),
    c: fmi2Component,
    buffer: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        state_call::<M>(
            (version, function),
            c,
            || format!("size={size}"),
            |inst| {
                if buffer.is_null() {
                    return Err(Refusal::error("serializedState is NULL"));
                }
                if state.is_null() {
                    return Err(Refusal::error("FMUstate pointer is NULL"));
                }
                let bytes = std::slice::from_raw_parts(buffer as *const u8, size);
                let snap = Snapshot::<M>::deserialize(bytes).map_err(Refusal::error)?;
                if (*state).is_null() {
                    *state = inst.states.insert(snap);
                } else {
                    *inst.states.get_mut(*state).map_err(Refusal::error)? = snap;
                }
                Ok(fmi2OK)
            },
        )
    }
}

/// The six FMU-state functions of one FMI version `$v` under its C types (instance, status,
/// state, byte) and names: the bodies above, with the version and the name for the messages.
macro_rules! fmu_state_functions {
    ($v:expr, $instance:ty, $status:ty, $state:ty, $byte:ty;
     $get:literal, $set:literal, $free:literal, $size:literal, $serialize:literal,
     $deserialize:literal) => {
        #[doc = concat!("`", $get, "`: a new state, or the given one overwritten.")]
        #[doc = ""]
        #[doc = "# Safety"]
        #[doc = "`state` NULL or valid; `*state` NULL or from this instance."]
        pub unsafe fn get_fmu_state<M: Model>(c: $instance, state: *mut $state) -> $status {
            unsafe { $crate::fmu_state::get_fmu_state_as::<M>(($v, $get), c, state) }
        }

        #[doc = concat!("`", $set, "`: the instance continues exactly from the saved state.")]
        #[doc = ""]
        #[doc = "# Safety"]
        #[doc = "`state` NULL or from this instance."]
        pub unsafe fn set_fmu_state<M: Model>(c: $instance, state: $state) -> $status {
            unsafe { $crate::fmu_state::set_fmu_state_as::<M>(($v, $set), c, state) }
        }

        #[doc = concat!("`", $free, "`: frees the state and sets `*state` to NULL (a NULL `*state` is a no-op).")]
        #[doc = ""]
        #[doc = "# Safety"]
        #[doc = "`state` NULL or valid; `*state` NULL or from this instance, not used afterwards."]
        pub unsafe fn free_fmu_state<M: Model>(c: $instance, state: *mut $state) -> $status {
            unsafe { $crate::fmu_state::free_fmu_state_as::<M>(($v, $free), c, state) }
        }

        #[doc = concat!("`", $size, "`.")]
        #[doc = ""]
        #[doc = "# Safety"]
        #[doc = "`size` NULL or valid; `state` NULL or from this instance."]
        pub unsafe fn serialized_fmu_state_size<M: Model>(
            c: $instance,
            state: $state,
            size: *mut usize,
        ) -> $status {
            unsafe {
                $crate::fmu_state::serialized_fmu_state_size_as::<M>(($v, $size), c, state, size)
            }
        }

        #[doc = concat!("`", $serialize, "`: `size` must be at least `", $size, "`.")]
        #[doc = ""]
        #[doc = "# Safety"]
        #[doc = "`buffer` NULL or `size` writable bytes; `state` NULL or from this instance."]
        pub unsafe fn serialize_fmu_state<M: Model>(
            c: $instance,
            state: $state,
            buffer: *mut $byte,
            size: usize,
        ) -> $status {
            unsafe {
                $crate::fmu_state::serialize_fmu_state_as::<M>(
                    ($v, $serialize),
                    c,
                    state,
                    buffer.cast(),
                    size,
                )
            }
        }

        #[doc = concat!("`", $deserialize, "`: a new state (or `*state` overwritten) from serialized bytes.")]
        #[doc = ""]
        #[doc = "# Safety"]
        #[doc = "`buffer` NULL or `size` readable bytes; `state` NULL or valid, `*state` NULL or from this instance."]
        pub unsafe fn deserialize_fmu_state<M: Model>(
            c: $instance,
            buffer: *const $byte,
            size: usize,
            state: *mut $state,
        ) -> $status {
            unsafe {
                $crate::fmu_state::deserialize_fmu_state_as::<M>(
                    ($v, $deserialize),
                    c,
                    buffer.cast(),
                    size,
                    state,
                )
            }
        }
    };
}
pub(crate) use fmu_state_functions;

fmu_state_functions!(
    Version::Fmi2, fmi2Component, fmi2Status, fmi2FMUstate, fmi2Byte;
    "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate"
);
