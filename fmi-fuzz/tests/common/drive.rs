//! A deterministic closed loop for the concurrency and soak tests: inputs follow smooth
//! per-instance signals, the measured rotor speeds are the previous commands (with a
//! per-instance loss on rotor 4), so every output feeds back into the next step.

use fmi_fuzz::direct::Instance;
use fmi_fuzz::md::{ModelDescription, VarType};

/// The inputs the loop drives, in the order of [`Loop::step`]'s values: the altitude and
/// attitude measurements, the four measured rotor speeds, the four channels' references and
/// rotor 4's external effectiveness (the other inputs keep their start values).
fn inputs() -> Vec<String> {
    let mut names: Vec<String> = ["z", "vz", "phi", "theta", "psi", "p", "q", "r"]
        .map(String::from)
        .into();
    names.extend((1..=4).map(|i| format!("omega_meas[{i}]")));
    names.extend(["z", "phi", "theta", "psi"].map(|c| format!("ref.{c}")));
    names.push("k_ext[4]".into());
    names
}

/// The FMU's Real outputs, in description order: the controller's 16, rotor commands first
/// (which the loop feeds back as the measured rotor speeds).
pub fn outputs(md: &ModelDescription) -> Vec<&str> {
    md.with_causality("output")
        .filter(|v| v.ty == VarType::Real)
        .map(|v| v.name.as_str())
        .collect()
}

/// The loop of instance `i`: value references resolved once, state of the feedback.
pub struct Loop {
    pub i: usize,
    pub h: f64,
    pub k: u64,
    vin: Vec<u32>,
    vout: Vec<u32>,
    pub out: [f64; 16],
}

impl Loop {
    /// Instantiates and initialises instance `i` (allocation mode i mod 3).
    pub fn start<'a>(inst: &mut Instance<'a>, i: usize, h: f64) -> Result<Loop, String> {
        let vin = inputs()
            .iter()
            .map(|n| inst.vr(n))
            .collect::<Result<Vec<_>, _>>()?;
        let vout = outputs(inst.description())
            .iter()
            .map(|n| inst.vr(n))
            .collect::<Result<Vec<_>, _>>()?;
        if vout.len() != 16 {
            return Err(format!("{} Real outputs, the loop reads 16", vout.len()));
        }
        let allocation = inst.vr("allocation")?;
        inst.initialize(0.0, |x| x.set_integer(&[allocation], &[(i % 3) as i32]))?;
        let mut out = [0.0; 16];
        inst.get_real(&vout, &mut out)?;
        Ok(Loop {
            i,
            h,
            k: 0,
            vin,
            vout,
            out,
        })
    }

    /// One step: inputs at t_k from the signals and the last commands, doStep, read outputs.
    pub fn step(&mut self, inst: &mut Instance) -> Result<(), String> {
        let t = self.k as f64 * self.h;
        let a = self.i as f64;
        let loss = 1.0 - 0.02 * a;
        let w = |x: f64| x.sin();
        let v = [
            2.0 + 0.3 * w(0.7 * t + a),
            0.21 * (0.7 * t + a).cos(),
            0.1 * w(1.3 * t + 0.5 * a),
            0.1 * (1.1 * t + 0.3 * a).cos(),
            0.05 * w(0.5 * t),
            0.13 * (1.3 * t + 0.5 * a).cos(),
            -0.11 * w(1.1 * t + 0.3 * a),
            0.025 * (0.5 * t).cos(),
            self.out[0],
            self.out[1],
            self.out[2],
            self.out[3] * loss.sqrt(),
            2.0 + 0.1 * a,
            0.05 * w(0.5 * t),
            -0.05 * w(0.5 * t),
            0.02 * a,
            loss,
        ];
        inst.set_real(&self.vin, &v)?;
        inst.do_step(t, self.h)?;
        inst.get_real(&self.vout, &mut self.out)?;
        self.k += 1;
        Ok(())
    }
}
