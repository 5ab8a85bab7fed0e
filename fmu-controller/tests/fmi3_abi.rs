//! Every exported FMI 3.0 function's signature proved against the official FMI 3.0 headers
//! through `fmi-sys` (bindgen over `fmi3Functions.h`): a signature that differs from the
//! header's function type makes this file fail to compile. Opt-in like `fmi_abi` (feature
//! `official-headers`, libclang at build time).

use fmi_sys::fmi3 as h;
use fmu_controller_cdylib::exports3::*;

const _: h::fmi3GetVersionTYPE = Some(fmi3GetVersion);
const _: h::fmi3SetDebugLoggingTYPE = Some(fmi3SetDebugLogging);
const _: h::fmi3InstantiateModelExchangeTYPE = Some(fmi3InstantiateModelExchange);
const _: h::fmi3InstantiateCoSimulationTYPE = Some(fmi3InstantiateCoSimulation);
const _: h::fmi3InstantiateScheduledExecutionTYPE = Some(fmi3InstantiateScheduledExecution);
const _: h::fmi3FreeInstanceTYPE = Some(fmi3FreeInstance);
const _: h::fmi3EnterInitializationModeTYPE = Some(fmi3EnterInitializationMode);
const _: h::fmi3ExitInitializationModeTYPE = Some(fmi3ExitInitializationMode);
const _: h::fmi3EnterEventModeTYPE = Some(fmi3EnterEventMode);
const _: h::fmi3TerminateTYPE = Some(fmi3Terminate);
const _: h::fmi3ResetTYPE = Some(fmi3Reset);
const _: h::fmi3GetFloat64TYPE = Some(fmi3GetFloat64);
const _: h::fmi3SetFloat64TYPE = Some(fmi3SetFloat64);
const _: h::fmi3GetInt32TYPE = Some(fmi3GetInt32);
const _: h::fmi3SetInt32TYPE = Some(fmi3SetInt32);
const _: h::fmi3GetBooleanTYPE = Some(fmi3GetBoolean);
const _: h::fmi3SetBooleanTYPE = Some(fmi3SetBoolean);
const _: h::fmi3GetFloat32TYPE = Some(fmi3GetFloat32);
const _: h::fmi3SetFloat32TYPE = Some(fmi3SetFloat32);
const _: h::fmi3GetInt8TYPE = Some(fmi3GetInt8);
const _: h::fmi3SetInt8TYPE = Some(fmi3SetInt8);
const _: h::fmi3GetUInt8TYPE = Some(fmi3GetUInt8);
const _: h::fmi3SetUInt8TYPE = Some(fmi3SetUInt8);
const _: h::fmi3GetInt16TYPE = Some(fmi3GetInt16);
const _: h::fmi3SetInt16TYPE = Some(fmi3SetInt16);
const _: h::fmi3GetUInt16TYPE = Some(fmi3GetUInt16);
const _: h::fmi3SetUInt16TYPE = Some(fmi3SetUInt16);
const _: h::fmi3GetUInt32TYPE = Some(fmi3GetUInt32);
const _: h::fmi3SetUInt32TYPE = Some(fmi3SetUInt32);
const _: h::fmi3GetInt64TYPE = Some(fmi3GetInt64);
const _: h::fmi3SetInt64TYPE = Some(fmi3SetInt64);
const _: h::fmi3GetUInt64TYPE = Some(fmi3GetUInt64);
const _: h::fmi3SetUInt64TYPE = Some(fmi3SetUInt64);
const _: h::fmi3GetStringTYPE = Some(fmi3GetString);
const _: h::fmi3SetStringTYPE = Some(fmi3SetString);
const _: h::fmi3GetBinaryTYPE = Some(fmi3GetBinary);
const _: h::fmi3SetBinaryTYPE = Some(fmi3SetBinary);
const _: h::fmi3GetClockTYPE = Some(fmi3GetClock);
const _: h::fmi3SetClockTYPE = Some(fmi3SetClock);
const _: h::fmi3GetNumberOfVariableDependenciesTYPE = Some(fmi3GetNumberOfVariableDependencies);
const _: h::fmi3GetVariableDependenciesTYPE = Some(fmi3GetVariableDependencies);
const _: h::fmi3GetFMUStateTYPE = Some(fmi3GetFMUState);
const _: h::fmi3SetFMUStateTYPE = Some(fmi3SetFMUState);
const _: h::fmi3FreeFMUStateTYPE = Some(fmi3FreeFMUState);
const _: h::fmi3SerializedFMUStateSizeTYPE = Some(fmi3SerializedFMUStateSize);
const _: h::fmi3SerializeFMUStateTYPE = Some(fmi3SerializeFMUState);
const _: h::fmi3DeserializeFMUStateTYPE = Some(fmi3DeserializeFMUState);
const _: h::fmi3GetDirectionalDerivativeTYPE = Some(fmi3GetDirectionalDerivative);
const _: h::fmi3GetAdjointDerivativeTYPE = Some(fmi3GetAdjointDerivative);
const _: h::fmi3EnterConfigurationModeTYPE = Some(fmi3EnterConfigurationMode);
const _: h::fmi3ExitConfigurationModeTYPE = Some(fmi3ExitConfigurationMode);
const _: h::fmi3GetIntervalDecimalTYPE = Some(fmi3GetIntervalDecimal);
const _: h::fmi3GetIntervalFractionTYPE = Some(fmi3GetIntervalFraction);
const _: h::fmi3GetShiftDecimalTYPE = Some(fmi3GetShiftDecimal);
const _: h::fmi3GetShiftFractionTYPE = Some(fmi3GetShiftFraction);
const _: h::fmi3SetIntervalDecimalTYPE = Some(fmi3SetIntervalDecimal);
const _: h::fmi3SetIntervalFractionTYPE = Some(fmi3SetIntervalFraction);
const _: h::fmi3SetShiftDecimalTYPE = Some(fmi3SetShiftDecimal);
const _: h::fmi3SetShiftFractionTYPE = Some(fmi3SetShiftFraction);
const _: h::fmi3EvaluateDiscreteStatesTYPE = Some(fmi3EvaluateDiscreteStates);
const _: h::fmi3UpdateDiscreteStatesTYPE = Some(fmi3UpdateDiscreteStates);
const _: h::fmi3EnterContinuousTimeModeTYPE = Some(fmi3EnterContinuousTimeMode);
const _: h::fmi3CompletedIntegratorStepTYPE = Some(fmi3CompletedIntegratorStep);
const _: h::fmi3SetTimeTYPE = Some(fmi3SetTime);
const _: h::fmi3SetContinuousStatesTYPE = Some(fmi3SetContinuousStates);
const _: h::fmi3GetContinuousStateDerivativesTYPE = Some(fmi3GetContinuousStateDerivatives);
const _: h::fmi3GetEventIndicatorsTYPE = Some(fmi3GetEventIndicators);
const _: h::fmi3GetContinuousStatesTYPE = Some(fmi3GetContinuousStates);
const _: h::fmi3GetNominalsOfContinuousStatesTYPE = Some(fmi3GetNominalsOfContinuousStates);
const _: h::fmi3GetNumberOfEventIndicatorsTYPE = Some(fmi3GetNumberOfEventIndicators);
const _: h::fmi3GetNumberOfContinuousStatesTYPE = Some(fmi3GetNumberOfContinuousStates);
const _: h::fmi3EnterStepModeTYPE = Some(fmi3EnterStepMode);
const _: h::fmi3GetOutputDerivativesTYPE = Some(fmi3GetOutputDerivatives);
const _: h::fmi3DoStepTYPE = Some(fmi3DoStep);
const _: h::fmi3ActivateModelPartitionTYPE = Some(fmi3ActivateModelPartition);

#[test]
fn status_codes_and_platform_types_match_the_header() {
    use fmi2_export::abi3 as ours;
    assert_eq!(ours::fmi3OK, h::fmi3Status_fmi3OK);
    assert_eq!(ours::fmi3Warning, h::fmi3Status_fmi3Warning);
    assert_eq!(ours::fmi3Discard, h::fmi3Status_fmi3Discard);
    assert_eq!(ours::fmi3Error, h::fmi3Status_fmi3Error);
    assert_eq!(ours::fmi3Fatal, h::fmi3Status_fmi3Fatal);
    assert_eq!(
        std::mem::size_of::<ours::fmi3Boolean>(),
        std::mem::size_of::<h::fmi3Boolean>()
    );
    assert_eq!(
        std::mem::size_of::<ours::fmi3ValueReference>(),
        std::mem::size_of::<h::fmi3ValueReference>()
    );
}
