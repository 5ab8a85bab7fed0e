//! Seeded measurement noise: what the flight computer sees of the true plant state.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::config::SensorNoise;
use crate::plant::PlantState;
use crate::vehicle::quaternion_from_euler;

/// Adds zero-mean Gaussian noise with the configured standard deviations to each measured
/// quantity. The stream is ChaCha8 from `seed`, so a run is reproducible on any machine.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SensorModel {
    noise: SensorNoise,
    pub(crate) rng: ChaCha8Rng,
}

impl SensorModel {
    /// A sensor model with the standard deviations of `noise` (validated with the plant
    /// configuration) and the random stream of `seed`.
    pub fn new(noise: &SensorNoise, seed: u64) -> Self {
        SensorModel {
            noise: *noise,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The measured state: `truth` with noise on position, velocity, Euler angles, body rates
    /// and rotor speeds (rotor speeds stay ≥ 0, a tachometer reads no negative speed); time,
    /// effectiveness untouched and the quaternion made consistent with the noisy angles.
    /// Identity, drawing nothing, when every standard deviation is zero.
    pub fn measure(&mut self, truth: &PlantState) -> PlantState {
        if self.noise.is_none() {
            return *truth;
        }
        let mut m = *truth;
        let n = self.noise;
        self.perturb(&mut m.position, n.position);
        self.perturb(&mut m.velocity, n.velocity);
        self.perturb(&mut m.euler, n.euler);
        self.perturb(&mut m.body_rates, n.body_rates);
        self.perturb(&mut m.rotor_speeds, n.rotor_speeds);
        m.rotor_speeds = m.rotor_speeds.map(|w| w.max(0.0));
        if n.euler > 0.0 {
            m.quaternion = quaternion_from_euler(m.euler);
        }
        m
    }

    fn perturb(&mut self, values: &mut [f64], sigma: f64) {
        if sigma == 0.0 {
            return;
        }
        for v in values {
            let z: f64 = StandardNormal.sample(&mut self.rng);
            *v += sigma * z;
        }
    }
}
