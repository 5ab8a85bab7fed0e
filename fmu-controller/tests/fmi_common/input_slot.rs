//! The controller library's input that an FMU input name stands for, mapped by name and
//! independently of the FMU's variable table: the tests and the open-loop example (the
//! reference runner of the cross-tool tests) compare the FMU with the library through it.

use ftsta_control::ControllerInputs;

/// A mutable reference to the field of `inputs` that the FMU input `name` sets; `None` for a
/// name that is no input of the sliding-mode controller alone (the position references and the
/// attitude quaternion, read only by the position loop, the loss modes and with
/// `attitude_input` = 1) or no input at all.
pub fn input_slot<'a>(inputs: &'a mut ControllerInputs, name: &str) -> Option<&'a mut f64> {
    let m = &mut inputs.measurements;
    let r = &mut inputs.reference;
    let channel = |s: &str| ["z", "phi", "theta", "psi"].iter().position(|c| *c == s);
    let indexed = |s: &str, prefix: &str| -> Option<usize> {
        let i: usize = s.strip_prefix(prefix)?.strip_suffix(']')?.parse().ok()?;
        (1..=4).contains(&i).then(|| i - 1)
    };
    Some(match name {
        "x" => &mut m.position[0],
        "y" => &mut m.position[1],
        "z" => &mut m.position[2],
        "vx" => &mut m.velocity[0],
        "vy" => &mut m.velocity[1],
        "vz" => &mut m.velocity[2],
        "phi" => &mut m.euler[0],
        "theta" => &mut m.euler[1],
        "psi" => &mut m.euler[2],
        "p" => &mut m.body_rates[0],
        "q" => &mut m.body_rates[1],
        "r" => &mut m.body_rates[2],
        _ => {
            if let Some(i) = indexed(name, "omega_meas[") {
                &mut m.rotor_speeds[i]
            } else if let Some(i) = indexed(name, "k_ext[") {
                &mut inputs.k_ext[i]
            } else {
                let rest = name.strip_prefix("ref.")?;
                if let Some(c) = rest.strip_suffix("_ddot").and_then(channel) {
                    &mut r.accel[c]
                } else if let Some(c) = rest.strip_suffix("_dot").and_then(channel) {
                    &mut r.rate[c]
                } else {
                    &mut r.value[channel(rest)?]
                }
            }
        }
    })
}
