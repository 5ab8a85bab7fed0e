//! The FMU's integer codes for the method's enums (`switching`, `allocation`, `outer_loop`,
//! `total_loss.rotor`, `mode`): they belong to
//! the FMU's variable table, not to the control library, which speaks in typed enums.

use ftsta_control::{AllocationMode, FlightMode, LossEntry, OuterLoop, SwitchingLaw};

/// The `switching` code of a law: 0 sign, 1 continuous, 2 super-twisting.
pub fn switching_code(law: &SwitchingLaw) -> i32 {
    match law {
        SwitchingLaw::Sign => 0,
        SwitchingLaw::Continuous { .. } => 1,
        SwitchingLaw::SuperTwisting => 2,
    }
}

/// The law of a `switching` code, with the continuous law's even exponent `n` and boundary
/// layer `width`; refuses an unknown code or invalid settings, naming the parameter.
pub fn switching_law(code: i32, n: u32, width: f64) -> Result<SwitchingLaw, String> {
    let law = match code {
        0 => SwitchingLaw::Sign,
        1 => SwitchingLaw::Continuous { n, width },
        2 => SwitchingLaw::SuperTwisting,
        _ => {
            return Err(format!(
                "parameter `switching` = {code} is out of range: allowed {{0, 1, 2}}"
            ))
        }
    };
    law.validate().map_err(|e| e.to_string())?;
    Ok(law)
}

/// The `allocation` code of a mode: 0 nominal, 1 estimated, 2 external.
pub fn allocation_code(mode: AllocationMode) -> i32 {
    match mode {
        AllocationMode::Nominal => 0,
        AllocationMode::Estimated => 1,
        AllocationMode::External => 2,
    }
}

/// The mode of an `allocation` code, naming the parameter on a bad value.
pub fn allocation_mode(code: i32) -> Result<AllocationMode, String> {
    match code {
        0 => Ok(AllocationMode::Nominal),
        1 => Ok(AllocationMode::Estimated),
        2 => Ok(AllocationMode::External),
        _ => Err(format!(
            "parameter `allocation` = {code} is out of range: allowed {{0, 1, 2}}"
        )),
    }
}

/// The outer loop of an `outer_loop` code: 0 attitude references from the inputs (the paper),
/// 1 position loop; names the parameter on a bad value.
pub fn outer_loop(code: i32) -> Result<OuterLoop, String> {
    match code {
        0 => Ok(OuterLoop::Attitude),
        1 => Ok(OuterLoop::Position),
        _ => Err(format!(
            "parameter `outer_loop` = {code} is out of range: allowed {{0, 1}}"
        )),
    }
}

/// The `outer_loop` code of an outer loop.
pub fn outer_loop_code(outer: OuterLoop) -> i32 {
    match outer {
        OuterLoop::Attitude => 0,
        OuterLoop::Position => 1,
    }
}

/// The entry of a `total_loss.rotor` code: −1 never, 0 automatic, 1..4 that rotor forced;
/// names the parameter on a bad value.
pub fn loss_entry(code: i32) -> Result<LossEntry, String> {
    match code {
        -1 => Ok(LossEntry::Disabled),
        0 => Ok(LossEntry::Automatic),
        1..=4 => Ok(LossEntry::Forced(code as usize - 1)),
        _ => Err(format!(
            "parameter `total_loss.rotor` = {code} is out of range: allowed {{-1, 0, 1, 2, 3, 4}}"
        )),
    }
}

/// The `total_loss.rotor` code of an entry.
pub fn loss_entry_code(entry: LossEntry) -> i32 {
    match entry {
        LossEntry::Disabled => -1,
        LossEntry::Automatic => 0,
        LossEntry::Forced(j) => j as i32 + 1,
    }
}

/// The `mode` output code: 0 normal, 1 spin-up after a rotor loss, 2 relaxed hover.
pub fn mode_code(mode: FlightMode) -> i32 {
    match mode {
        FlightMode::Normal => 0,
        FlightMode::SpinUp => 1,
        FlightMode::RelaxedHover => 2,
        FlightMode::TwoRotorSpin => 3,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_and_refusals_name_the_parameter() {
        for code in 0..3 {
            assert_eq!(switching_code(&switching_law(code, 2, 1.0).unwrap()), code);
            assert_eq!(allocation_code(allocation_mode(code).unwrap()), code);
        }
        assert!(switching_law(3, 2, 1.0).unwrap_err().contains("switching"));
        let e = switching_law(1, 3, 1.0).unwrap_err();
        assert!(e.contains("continuous_exponent"), "{e}");
        assert!(allocation_mode(-1).unwrap_err().contains("allocation"));
        for code in 0..2 {
            assert_eq!(outer_loop_code(outer_loop(code).unwrap()), code);
        }
        for code in -1..5 {
            assert_eq!(loss_entry_code(loss_entry(code).unwrap()), code);
        }
        assert!(outer_loop(2).unwrap_err().contains("`outer_loop`"));
        assert!(loss_entry(5).unwrap_err().contains("`total_loss.rotor`"));
    }
}
