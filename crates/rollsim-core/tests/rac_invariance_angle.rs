//! The calculation unit of the paper's RAC (eq. 13): δ^inv with
//! R(q_x, δ^inv) = target, or, where no root exists, the admissible angle that
//! minimises |R|.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rollsim_core::control::invariance_angle;
use rollsim_core::vehicle::{AxleForceDemand, ChassisState, Preset, VehicleModel};

const GRID: usize = 4001;

#[test]
fn invariance_angle_hits_the_target_or_minimises_r() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut roots, mut no_roots, mut tried) = (0, 0, 0);
    for preset in [Preset::Truck, Preset::TruckHighCg] {
        let model = VehicleModel::new(preset.params()).unwrap();
        let amax = model.actuator().angle_max;
        let grid: Vec<f64> = (0..GRID)
            .map(|i| -amax + 2.0 * amax * i as f64 / (GRID - 1) as f64)
            .collect();
        while roots + no_roots < 200 * if preset == Preset::Truck { 1 } else { 2 } {
            tried += 1;
            assert!(
                tried < 200_000,
                "could not draw enough boundary-layer states"
            );
            // Random chassis states; keep those in the boundary layer 0.85 ≤ |R| ≤ 1.
            let q = ChassisState {
                v: rng.random_range(14.0..25.0),
                beta: rng.random_range(-0.08..0.08),
                r: rng.random_range(-0.4..0.4),
                phi: rng.random_range(-0.14..0.14),
                phi_dot: rng.random_range(-0.6..0.6),
            };
            let xi1 = rng.random_range(-0.15..0.15);
            let demand = if rng.random_bool(0.3) {
                AxleForceDemand {
                    front: rng.random_range(-30e3..0.0),
                    rear: rng.random_range(-20e3..20e3),
                }
            } else {
                AxleForceDemand::default()
            };
            let r = model.rollover_coefficient_with(&q, xi1, demand);
            if !(0.85..=1.0).contains(&r.abs()) {
                continue;
            }
            let eps = rng.random_range(0.05..0.3);
            let target = r.signum() * (1.0 - eps);
            let delta_drv = rng.random_range(-0.3..0.3);
            let inv = invariance_angle(&model, &q, demand, target, delta_drv);
            assert!(inv.angle.abs() <= amax, "δ^inv = {} outside D", inv.angle);
            let r_inv = model.rollover_coefficient_with(&q, inv.angle, demand);
            assert_eq!(r_inv, inv.r);
            let vals: Vec<f64> = grid
                .iter()
                .map(|&d| model.rollover_coefficient_with(&q, d, demand))
                .collect();
            if inv.root_found {
                roots += 1;
                assert!(
                    (r_inv - target).abs() <= 1e-6,
                    "R(δ^inv) = {r_inv}, target {target} (q {q:?}, demand {demand:?})"
                );
            } else {
                no_roots += 1;
                let crossing = vals
                    .windows(2)
                    .any(|w| (w[0] - target) * (w[1] - target) <= 0.0);
                assert!(
                    !crossing,
                    "no root reported but R − target changes sign on the grid (q {q:?})"
                );
                let min = vals.iter().map(|v| v.abs()).fold(f64::INFINITY, f64::min);
                assert!(
                    r_inv.abs() <= min + 1e-9,
                    "|R(δ)| = {} is not minimal (grid minimum {min})",
                    r_inv.abs()
                );
            }
        }
    }
    println!("{roots} states with a root, {no_roots} without ({tried} drawn)");
    assert!(roots >= 100, "too few states with a root: {roots}");
    assert!(no_roots >= 20, "too few states without a root: {no_roots}");
}

#[test]
fn invariance_angle_steers_out_of_the_turn() {
    // A left turn near lift-off: δ^inv lies to the right of the driver's angle.
    let model = VehicleModel::new(Preset::TruckHighCg.params()).unwrap();
    let q = ChassisState {
        v: 20.0,
        beta: -0.01,
        r: 0.18,
        phi: 0.09,
        phi_dot: 0.1,
    };
    let drv = 0.05;
    let r = model.rollover_coefficient(&q, drv);
    assert!(r > 0.9, "test state must be in the boundary layer, R = {r}");
    let inv = invariance_angle(&model, &q, AxleForceDemand::default(), 0.9, drv);
    assert!(inv.root_found);
    assert!(inv.angle < drv);
    assert!((model.rollover_coefficient(&q, inv.angle) - 0.9).abs() < 1e-9);
    // Mirror image: the right turn gives the mirrored angle.
    let qm = ChassisState {
        beta: -q.beta,
        r: -q.r,
        phi: -q.phi,
        phi_dot: -q.phi_dot,
        ..q
    };
    let invm = invariance_angle(&model, &qm, AxleForceDemand::default(), -0.9, -drv);
    assert!((invm.angle + inv.angle).abs() < 1e-8);
}
