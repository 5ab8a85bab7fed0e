//! Every exported function's signature, the callback struct and the constants, proved against the
//! official FMI 2.0 headers through `fmi-sys` (bindgen over `fmi2Functions.h`). A signature that
//! differs from the header's function type makes this file fail to compile.

use std::mem::{align_of, offset_of, size_of};

use fmi2_export::abi;
use fmi_sys::fmi2 as h;
use fmu_controller_cdylib::exports::*;

const _: h::fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
const _: h::fmi2GetVersionTYPE = Some(fmi2GetVersion);
const _: h::fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
const _: h::fmi2InstantiateTYPE = Some(instantiate_through_header_struct);
const _: h::fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
const _: h::fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
const _: h::fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
const _: h::fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
const _: h::fmi2TerminateTYPE = Some(fmi2Terminate);
const _: h::fmi2ResetTYPE = Some(fmi2Reset);
const _: h::fmi2GetRealTYPE = Some(fmi2GetReal);
const _: h::fmi2GetIntegerTYPE = Some(fmi2GetInteger);
const _: h::fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
const _: h::fmi2GetStringTYPE = Some(fmi2GetString);
const _: h::fmi2SetRealTYPE = Some(fmi2SetReal);
const _: h::fmi2SetIntegerTYPE = Some(fmi2SetInteger);
const _: h::fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
const _: h::fmi2SetStringTYPE = Some(fmi2SetString);
const _: h::fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
const _: h::fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
const _: h::fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
const _: h::fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
const _: h::fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
const _: h::fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
const _: h::fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);
const _: h::fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
const _: h::fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);
const _: h::fmi2DoStepTYPE = Some(fmi2DoStep);
const _: h::fmi2CancelStepTYPE = Some(fmi2CancelStep);
const _: h::fmi2GetStatusTYPE = Some(fmi2GetStatus);
const _: h::fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
const _: h::fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
const _: h::fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
const _: h::fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);

/// `fmi2Instantiate` takes the hand-declared callback struct, a distinct Rust type from the
/// header's: this adapter checks every other argument and the return type against the header,
/// and `callback_struct_layout_matches_the_header` checks the struct itself.
unsafe extern "C" fn instantiate_through_header_struct(
    instance_name: h::fmi2String,
    fmu_type: h::fmi2Type,
    guid: h::fmi2String,
    resource_location: h::fmi2String,
    functions: *const h::fmi2CallbackFunctions,
    visible: h::fmi2Boolean,
    logging_on: h::fmi2Boolean,
) -> h::fmi2Component {
    unsafe {
        fmi2Instantiate(
            instance_name,
            fmu_type,
            guid,
            resource_location,
            functions.cast(),
            visible,
            logging_on,
        )
    }
}

#[test]
fn callback_struct_layout_matches_the_header() {
    type Ours = abi::fmi2CallbackFunctions;
    type Theirs = h::fmi2CallbackFunctions;
    assert_eq!(size_of::<Ours>(), size_of::<Theirs>());
    assert_eq!(align_of::<Ours>(), align_of::<Theirs>());
    assert_eq!(offset_of!(Ours, logger), offset_of!(Theirs, logger));
    assert_eq!(
        offset_of!(Ours, allocateMemory),
        offset_of!(Theirs, allocateMemory)
    );
    assert_eq!(offset_of!(Ours, freeMemory), offset_of!(Theirs, freeMemory));
    assert_eq!(
        offset_of!(Ours, stepFinished),
        offset_of!(Theirs, stepFinished)
    );
    assert_eq!(
        offset_of!(Ours, componentEnvironment),
        offset_of!(Theirs, componentEnvironment)
    );
    // The field types: the header's function-pointer types must be the same Rust types as ours
    // up to the (identical) aliases, which these assignments check at compile time.
    let theirs = Theirs {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let _: abi::fmi2CallbackAllocateMemory = theirs.allocateMemory;
    let _: abi::fmi2CallbackFreeMemory = theirs.freeMemory;
    let _: abi::fmi2StepFinished = theirs.stepFinished;
    let _: abi::fmi2ComponentEnvironment = theirs.componentEnvironment;
}

#[test]
fn constants_match_the_header() {
    assert_eq!(abi::fmi2OK, h::fmi2Status_fmi2OK);
    assert_eq!(abi::fmi2Warning, h::fmi2Status_fmi2Warning);
    assert_eq!(abi::fmi2Discard, h::fmi2Status_fmi2Discard);
    assert_eq!(abi::fmi2Error, h::fmi2Status_fmi2Error);
    assert_eq!(abi::fmi2Fatal, h::fmi2Status_fmi2Fatal);
    assert_eq!(abi::fmi2Pending, h::fmi2Status_fmi2Pending);
    assert_eq!(abi::fmi2ModelExchange, h::fmi2Type_fmi2ModelExchange);
    assert_eq!(abi::fmi2CoSimulation, h::fmi2Type_fmi2CoSimulation);
    assert_eq!(abi::fmi2DoStepStatus, h::fmi2StatusKind_fmi2DoStepStatus);
    assert_eq!(abi::fmi2PendingStatus, h::fmi2StatusKind_fmi2PendingStatus);
    assert_eq!(
        abi::fmi2LastSuccessfulTime,
        h::fmi2StatusKind_fmi2LastSuccessfulTime
    );
    assert_eq!(abi::fmi2Terminated, h::fmi2StatusKind_fmi2Terminated);
    assert_eq!(abi::fmi2True, h::fmi2True as abi::fmi2Boolean);
    assert_eq!(abi::fmi2False, h::fmi2False as abi::fmi2Boolean);
}

#[test]
fn types_platform_and_version_are_the_headers() {
    let platform = unsafe { std::ffi::CStr::from_ptr(fmi2GetTypesPlatform()) };
    assert_eq!(platform.to_bytes_with_nul(), h::fmi2TypesPlatform);
    let version = unsafe { std::ffi::CStr::from_ptr(fmi2GetVersion()) };
    assert_eq!(version.to_bytes_with_nul(), h::fmi2Version);
}
