//! Plain, in-process use of the FMU through its C ABI, for the concurrency and soak tests: one
//! [`Instance`] per `fmi2Component`, every call checked for fmi2OK.

use std::ffi::CString;
use std::ptr::null_mut;

use fmi_sys::fmi2::*;

use crate::fmu::Fmu;
use crate::md::ModelDescription;

/// A live instance; freed on drop.
pub struct Instance<'a> {
    fmu: &'a Fmu,
    component: fmi2Component,
    _callbacks: Box<fmi2CallbackFunctions>,
    _name: CString,
}

// SAFETY: an FMI instance may be used from any thread as long as calls on it are not
// concurrent; `&mut self` on every call guarantees that.
unsafe impl Send for Instance<'_> {}

fn check(function: &str, status: fmi2Status) -> Result<(), String> {
    if status == fmi2Status_fmi2OK {
        Ok(())
    } else {
        Err(format!("{function} returned status {status}"))
    }
}

impl<'a> Instance<'a> {
    /// `fmi2Instantiate` (Co-Simulation, logging off).
    pub fn new(fmu: &'a Fmu, name: &str) -> Result<Self, String> {
        let name = CString::new(name).map_err(|_| "name contains NUL")?;
        let guid = CString::new(fmu.md.guid.clone()).map_err(|_| "GUID contains NUL")?;
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: Some(libc::calloc),
            freeMemory: Some(libc::free),
            stepFinished: None,
            componentEnvironment: null_mut(),
        });
        // SAFETY: valid strings and callbacks that outlive the instance.
        let component = unsafe {
            fmu.api.fmi2Instantiate(
                name.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                fmu.resource_uri.as_ptr(),
                &*callbacks,
                0,
                0,
            )
        };
        if component.is_null() {
            return Err("fmi2Instantiate returned NULL".into());
        }
        Ok(Instance {
            fmu,
            component,
            _callbacks: callbacks,
            _name: name,
        })
    }

    /// The model description of the FMU this is an instance of.
    pub fn description(&self) -> &ModelDescription {
        &self.fmu.md
    }

    /// The value reference of `name`.
    pub fn vr(&self, name: &str) -> Result<u32, String> {
        self.fmu
            .md
            .by_name(name)
            .map(|v| v.vr)
            .ok_or_else(|| format!("no variable `{name}` in the model description"))
    }

    /// SetupExperiment(start), Enter- and ExitInitializationMode, with `before_exit` run in
    /// initialization mode (parameters, initial inputs).
    pub fn initialize(
        &mut self,
        start: f64,
        before_exit: impl FnOnce(&mut Self) -> Result<(), String>,
    ) -> Result<(), String> {
        let api = &self.fmu.api;
        // SAFETY: live component.
        unsafe {
            check(
                "fmi2SetupExperiment",
                api.fmi2SetupExperiment(self.component, 0, 0.0, start, 0, 0.0),
            )?;
            check(
                "fmi2EnterInitializationMode",
                api.fmi2EnterInitializationMode(self.component),
            )?;
        }
        before_exit(self)?;
        // SAFETY: live component.
        unsafe {
            check(
                "fmi2ExitInitializationMode",
                self.fmu.api.fmi2ExitInitializationMode(self.component),
            )
        }
    }

    /// `fmi2SetReal`.
    pub fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), String> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: arrays of equal length.
        check("fmi2SetReal", unsafe {
            self.fmu
                .api
                .fmi2SetReal(self.component, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    /// `fmi2SetInteger`.
    pub fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), String> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: arrays of equal length.
        check("fmi2SetInteger", unsafe {
            self.fmu
                .api
                .fmi2SetInteger(self.component, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    /// `fmi2GetReal` into `out`.
    pub fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), String> {
        assert_eq!(vr.len(), out.len());
        // SAFETY: arrays of equal length.
        check("fmi2GetReal", unsafe {
            self.fmu
                .api
                .fmi2GetReal(self.component, vr.as_ptr(), vr.len(), out.as_mut_ptr())
        })
    }

    /// `fmi2DoStep(t, h)`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        // SAFETY: live component.
        check("fmi2DoStep", unsafe {
            self.fmu.api.fmi2DoStep(self.component, t, h, 0)
        })
    }

    /// The current state, serialized (get, size, serialize, free).
    pub fn serialized_state(&mut self) -> Result<Vec<u8>, String> {
        let api = &self.fmu.api;
        let c = self.component;
        let mut state: fmi2FMUstate = null_mut();
        // SAFETY: live component, a state of this instance, buffer of the reported size.
        unsafe {
            check("fmi2GetFMUstate", api.fmi2GetFMUstate(c, &mut state))?;
            let mut size = 0usize;
            check(
                "fmi2SerializedFMUstateSize",
                api.fmi2SerializedFMUstateSize(c, state, &mut size),
            )?;
            let mut bytes = vec![0u8; size];
            check(
                "fmi2SerializeFMUstate",
                api.fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr() as *mut fmi2Byte, size),
            )?;
            check("fmi2FreeFMUstate", api.fmi2FreeFMUstate(c, &mut state))?;
            Ok(bytes)
        }
    }

    /// [`Instance::serialized_state`] → deserialize → set → free: the state round trip of the
    /// soak test. Returns the serialized size, bytes.
    pub fn state_round_trip(&mut self) -> Result<usize, String> {
        let bytes = self.serialized_state()?;
        let api = &self.fmu.api;
        let c = self.component;
        let mut restored: fmi2FMUstate = null_mut();
        // SAFETY: live component, a buffer of the serialized length, a state of this instance.
        unsafe {
            check(
                "fmi2DeSerializeFMUstate",
                api.fmi2DeSerializeFMUstate(
                    c,
                    bytes.as_ptr() as *const fmi2Byte,
                    bytes.len(),
                    &mut restored,
                ),
            )?;
            check("fmi2SetFMUstate", api.fmi2SetFMUstate(c, restored))?;
            check("fmi2FreeFMUstate", api.fmi2FreeFMUstate(c, &mut restored))?;
        }
        Ok(bytes.len())
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: live component, not used afterwards.
        unsafe { self.fmu.api.fmi2FreeInstance(self.component) };
    }
}
