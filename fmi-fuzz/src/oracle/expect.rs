//! The oracle's expectations for setting values, reading them back and instantiating:
//! the parts of [`Oracle`] the call-by-call transition in the parent module delegates to.

use super::*;

impl<'a> Oracle<'a> {
    /// Expectation for setting one value; `R` dominates `A|R` dominates `A`.
    pub(super) fn set_one(
        &mut self,
        state: State,
        ty: VarType,
        vr: u32,
        value: Stored,
    ) -> (u8, bool) {
        let Some(var) = self.md.by_vr(ty, vr).cloned() else {
            self.kind(if self.md.variables.iter().any(|v| v.vr == vr) {
                "wrong-type-vr"
            } else {
                "unknown-vr"
            });
            return (R, false);
        };
        if family(var.ty) != family(ty) {
            self.kind("wrong-type-vr");
            return (R, false);
        }
        let settable = match (var.causality.as_str(), var.variability.as_str()) {
            ("input", _) => true,
            ("parameter", "fixed") => matches!(state, Instantiated | InitializationMode),
            ("parameter", "tunable") => true,
            _ => false,
        };
        if !settable {
            self.kind(if var.causality == "output" {
                "set-output"
            } else {
                "set-fixed-after-init"
            });
            return (R, false);
        }
        let is_input = var.causality == "input";
        match value {
            Stored::Real(x) => {
                if x.is_nan() {
                    self.kind("nan");
                    return (R, false);
                }
                if x.is_infinite() {
                    self.kind("inf");
                }
                if x != 0.0 && x.abs() < f64::MIN_POSITIVE {
                    self.kind("denormal");
                }
                if x.is_finite() && x.abs() > 1e100 {
                    self.kind("huge");
                }
                let below = var.min.is_some_and(|m| x < m);
                let above = var.max.is_some_and(|m| x > m);
                if below || above {
                    self.kind("out-of-range");
                    return (R, false);
                }
                let tame = if is_input {
                    x.is_finite() && x.abs() <= TAME_INPUT
                } else {
                    let s = var.start_number().unwrap_or(0.0);
                    s > 0.0 && x >= 0.5 * s && x <= 2.0 * s
                };
                if x.is_infinite() {
                    return (A | R, true);
                }
                (if tame { A } else { A | R }, !tame)
            }
            Stored::Int(n) => {
                if var.ty == VarType::Boolean {
                    if n != 0 && n != 1 {
                        self.kind("boolean-not-0-1");
                        return (A | R, false);
                    }
                    return (A, false);
                }
                let below = var.min.is_some_and(|m| (n as f64) < m);
                let above = var.max.is_some_and(|m| (n as f64) > m);
                if below || above {
                    self.kind("out-of-range");
                    return (R, false);
                }
                (A, false)
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn set(
        &mut self,
        c: usize,
        inst: &Inst,
        ty: VarType,
        vars: &[Var],
        values: &[Stored],
        null_arrays: bool,
        rec: &Record,
    ) -> Result<(), String> {
        let function = rec.function.clone();
        let vrs: Vec<u32> = vars.iter().map(|v| self.vr_of(v)).collect();
        let fill = if ty == VarType::Real {
            Stored::Real(0.0)
        } else {
            Stored::Int(0)
        };
        let vals: Vec<Stored> = if values.is_empty() {
            vec![fill; vrs.len()]
        } else {
            values.iter().cycle().take(vrs.len()).copied().collect()
        };
        let mut e = A;
        let mut wild = false;
        if vrs.is_empty() {
            e = A;
        } else if null_arrays {
            self.kind("null-array");
            e = R;
        } else {
            for (&vr, &v) in vrs.iter().zip(&vals) {
                let (one, w) = self.set_one(inst.state, ty, vr, v);
                wild |= w;
                if one == R {
                    e = R;
                } else if one == A | R && e == A {
                    e = A | R;
                }
            }
        }
        self.verify(c, &function, e, rec, "values against the model description")?;
        let status = rec.status.unwrap_or(FATAL);
        if (status == OK || status == WARNING) && !null_arrays {
            let i = self.inst[c].as_mut().expect("checked");
            i.wild |= wild;
            for (&vr, &v) in vrs.iter().zip(&vals) {
                i.values.insert((family(ty), vr), v);
            }
        }
        Ok(())
    }

    pub(super) fn check_values(
        &self,
        inst: &Inst,
        ty: VarType,
        vrs: &[u32],
        rec: &Record,
    ) -> Result<(), String> {
        let n = if ty == VarType::Real {
            rec.reals.len()
        } else {
            rec.ints.len()
        };
        if ty != VarType::String && n != vrs.len() {
            return Err(format!("{n} values reported for {} references", vrs.len()));
        }
        for (k, &vr) in vrs.iter().enumerate() {
            let var = self.md.by_vr(ty, vr).expect("checked");
            match ty {
                VarType::Real => {
                    let v = rec.reals[k].0;
                    if !v.is_finite() {
                        return Err(format!("`{}` = {v} read with fmi2OK: not finite", var.name));
                    }
                    if inst.state != Error {
                        if let Some(Stored::Real(x)) = inst.values.get(&(VarType::Real, vr)) {
                            if v != *x {
                                return Err(format!("`{}` reads {v}, it was set to {x}", var.name));
                            }
                        }
                    }
                }
                VarType::Boolean => {
                    let v = rec.ints[k];
                    if v != 0 && v != 1 {
                        return Err(format!("`{}` = {v}: not fmi2True/fmi2False", var.name));
                    }
                }
                VarType::Integer | VarType::Enumeration => {
                    let v = rec.ints[k];
                    if inst.state != Error {
                        if let Some(Stored::Int(x)) = inst.values.get(&(VarType::Integer, vr)) {
                            if v != *x {
                                return Err(format!("`{}` reads {v}, it was set to {x}", var.name));
                            }
                        }
                    }
                }
                VarType::String => {}
            }
        }
        Ok(())
    }

    pub(super) fn instantiate(
        &mut self,
        c: usize,
        name: &Option<String>,
        guid: &Guid,
        fmu_type: u32,
        callbacks: Callbacks,
        rec: &Record,
    ) -> Result<(), String> {
        if self.inst[c].is_some() {
            self.kind("interleaved-instances");
        }
        if self.inst.iter().flatten().count() > 0 {
            self.kind("interleaved-instances");
        }
        let guid_ok = match guid {
            Guid::Valid => true,
            Guid::Null => false,
            Guid::Text(t) => *t == self.md.guid,
        };
        if !guid_ok {
            self.kind("wrong-guid");
        }
        if fmu_type != 1 {
            self.kind("wrong-fmu-type");
        }
        let empty_name = name.as_deref() == Some("");
        if empty_name {
            self.kind("empty-instance-name");
        }
        match callbacks {
            Callbacks::Null => self.kind("null-callbacks"),
            Callbacks::NoLogger => self.kind("no-logger"),
            Callbacks::NoMemory => self.kind("no-memory-callbacks"),
            Callbacks::Full => {}
        }
        let created = rec.created.ok_or("no result reported")?;
        let must_fail = callbacks == Callbacks::Null || !guid_ok || fmu_type != 1;
        // NULL allocateMemory / freeMemory are ignored (canNotUseMemoryManagementFunctions).
        let may_fail = empty_name || callbacks == Callbacks::NoLogger;
        if created && must_fail {
            return Err("returned an instance for a wrong GUID, fmuType or NULL callbacks".into());
        }
        if !created && !must_fail && !may_fail {
            return Err("returned NULL for valid arguments".into());
        }
        if !created && callbacks == Callbacks::Full && rec.messages == 0 {
            return Err("returned NULL without logging why".into());
        }
        if created {
            self.inst[c] = Some(Inst {
                state: Instantiated,
                clock: 0.0,
                start: 0.0,
                stop: None,
                wild: false,
                has_logger: callbacks != Callbacks::NoLogger,
                values: self.fresh_values(),
            });
        }
        Ok(())
    }
}
