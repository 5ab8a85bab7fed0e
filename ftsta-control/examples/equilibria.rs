//! Prints the one-rotor-off equilibria of the Table 1 vehicle (the table in the crate docs):
//! `cargo run -p ftsta-control --example equilibria [tilt_deg]`.

use ftsta_control::relaxed_hover::equilibrium;
use ftsta_control::VehicleParams;

fn main() {
    let tilt_deg: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10.0);
    let p = VehicleParams::default();
    println!("Table 1 vehicle, spin-axis tilt {tilt_deg}° from body z");
    println!("| lost rotor | γ (N·m·s) | r (rad/s) | (p, q) (rad/s) | ω1 | ω2 | ω3 | ω4 (rad/s) | max ω / Ω_max |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for lost in 0..4 {
        for gamma in [0.0, 1e-3, 2e-3, 2.75e-3, 4e-3, 5e-3] {
            match equilibrium(&p, lost, tilt_deg.to_radians(), gamma) {
                Ok(eq) => {
                    let w = eq.rotor_speeds;
                    let max = w.iter().cloned().fold(0.0, f64::max);
                    println!(
                        "| {} | {gamma:.2e} | {:.1} | ({:.2}, {:.2}) | {:.0} | {:.0} | {:.0} | {:.0} | {:.2} |",
                        lost + 1,
                        eq.body_rates[2],
                        eq.body_rates[0],
                        eq.body_rates[1],
                        w[0],
                        w[1],
                        w[2],
                        w[3],
                        max / p.omega_max
                    );
                }
                Err(e) => println!("| {} | {gamma:.2e} | {e} |", lost + 1),
            }
        }
    }
}
