//! `rollsim design [SCENARIO | --preset NAME]`: the design tool of the
//! discrete-time RAC (Theorem 2): T^d of the actuator, Ṙ^max over the
//! operating set and the parameter box ℛ, ε of eq. (12) and what it means.
//!
//! `rollsim design --controller rac-continuous [SCENARIO | --preset NAME]
//! [--actuator-order 2|3]`: design step 2 of the continuous-time RAC, the
//! constant braking bound U of eq. (8) (`control::rac_continuous::design_u_bound`).
//!
//! `rollsim design --adversarial N [--seed S]`: the seeded adversarial suite
//! (N drives) for no controller, rac-discrete over a grid of ε,
//! rac-predictive, rac-backup and rac-continuous: lifts, rollovers, override fraction on all
//! drives and on the drives that do not lift without a controller, RMS
//! override, max |R|, the controller's cost per sample (wall clock, mean and
//! worst) and its authority ceiling (the highest |R| a slow ramp steer on the
//! nominal truck reaches before the first override, both presets).
//! Reproducible: every case depends only on the seed and its index, and the
//! results (all but the timing) do not depend on how the core spreads the runs
//! over threads.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rollsim_core::control::design::{design, DesignConfig};
use rollsim_core::control::rac_continuous::design_u_bound;
use rollsim_core::control::ControllerKind;
use rollsim_core::numfmt::Short;

use super::choices::ControllerArg;
use super::suite_args::SuiteArgs;
use rollsim_core::experiments::adversarial::MAX_ADVERSARIAL;
use rollsim_core::scenario::Scenario;
use rollsim_core::vehicle::{ActuatorOrder, Preset, VehicleModel};

/// Arguments of `rollsim design`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario whose vehicle (and controller sample period) to design for.
    pub scenario: Option<PathBuf>,
    /// Override a key of the scenario, validated like the file (repeatable):
    /// `--set vehicle.h=2.0`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<rollsim_core::scenario::Setting>,
    /// Vehicle preset instead of a scenario: truck or truck-high-cg.
    #[arg(long, value_enum, conflicts_with = "scenario")]
    pub preset: Option<PresetArg>,
    /// Sample period Δt in seconds (default: the scenario's controller, else 0.01).
    #[arg(long)]
    pub sample_period: Option<f64>,
    /// Random samples of the Ṙ^max search (1 to 10 000 000).
    #[arg(long, default_value_t = 20_000)]
    pub samples: usize,
    /// Run the adversarial suite with N drives instead of the design (1 to 100 000).
    #[arg(long, value_name = "N")]
    pub adversarial: Option<usize>,
    /// The controller to design: rac-discrete (Theorem 2's ε) or
    /// rac-continuous (the constant bound U of eq. 8).
    #[arg(long, value_enum, default_value = "rac-discrete")]
    pub controller: ControllerArg,
    /// Steering actuator order for rac-continuous (default: the scenario's, else 3).
    #[arg(long, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub actuator_order: Option<u8>,
    /// The suite's options (`--adversarial N` is `rollsim campaign N`).
    #[command(flatten)]
    pub suite: SuiteArgs,
}

/// Most random samples of the Ṙ^max search.
pub const MAX_SAMPLES: usize = 10_000_000;

/// `--preset`: the vehicle presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PresetArg {
    /// h = 1.15 m.
    Truck,
    /// h = 1.8 m (the paper's experiment).
    TruckHighCg,
}

impl PresetArg {
    fn preset(self) -> (&'static str, Preset) {
        match self {
            Self::Truck => ("truck", Preset::Truck),
            Self::TruckHighCg => ("truck-high-cg", Preset::TruckHighCg),
        }
    }
}

/// Checks the arguments' ranges (before any work starts).
pub fn validate(args: &Args) -> anyhow::Result<()> {
    args.suite.validate()?;
    if args.samples == 0 || args.samples > MAX_SAMPLES {
        anyhow::bail!(
            "--samples {}: must be in 1..={MAX_SAMPLES} (Theorem 2's Ṙ^max needs samples to estimate from)",
            args.samples
        );
    }
    let campaign_only = args.suite.campaign_only_given();
    if args.adversarial.is_none() && !campaign_only.is_empty() {
        anyhow::bail!(
            "{}: only the campaign takes it: give --adversarial N (or run `rollsim campaign N`)",
            campaign_only.join(", ")
        );
    }
    if let Some(dt) = args.sample_period {
        if !(dt > 0.0 && dt <= 0.1) {
            anyhow::bail!("--sample-period {}: must be in (0, 0.1] s", Short(dt));
        }
    }
    Ok(())
}

/// The scenario the design is for: the file, or the preset's vehicle (a
/// scenario of `[vehicle] preset = …`), with the `--set`s applied either way.
fn design_scenario(args: &Args) -> anyhow::Result<Scenario> {
    let sc = match &args.scenario {
        Some(path) => Scenario::load(path)?,
        None => {
            let (name, _) = args.preset.unwrap_or(PresetArg::TruckHighCg).preset();
            let text = format!("name = \"{name}\"\n[vehicle]\npreset = \"{name}\"\n");
            Scenario::from_str(&text, Path::new(&format!("--preset {name}")))?
        }
    };
    Ok(sc.with_settings(&args.set)?)
}

/// `--adversarial N`, checked: `rollsim design --adversarial N` is kept as
/// an alias of `rollsim campaign N` (the binary dispatches it there).
pub fn adversarial_alias(args: &Args) -> anyhow::Result<Option<usize>> {
    let Some(n) = args.adversarial else {
        return Ok(None);
    };
    validate(args)?;
    if args.scenario.is_some() || !args.set.is_empty() || args.preset.is_some() {
        anyhow::bail!(
            "--adversarial N runs the suite's own drives on both presets: a scenario, --preset and --set do not apply to it"
        );
    }
    if n == 0 || n > MAX_ADVERSARIAL {
        anyhow::bail!("--adversarial {n}: must be in 1..={MAX_ADVERSARIAL} drives");
    }
    Ok(Some(n))
}

/// Runs the subcommand (the design; see [`adversarial_alias`] for `--adversarial N`).
pub fn run(args: Args) -> anyhow::Result<()> {
    validate(&args)?;
    if args.adversarial.is_some() {
        anyhow::bail!("--adversarial N is `rollsim campaign N`");
    }
    match args.controller.0 {
        ControllerKind::RacContinuous => return continuous(&args),
        ControllerKind::RacDiscrete => {}
        other => anyhow::bail!(
            "--controller {other}: `rollsim design` designs rac-discrete (Theorem 2's ε) and rac-continuous (the bound U of eq. 8); for {other} run the campaign (--adversarial N)"
        ),
    }
    if args.actuator_order.is_some() {
        anyhow::bail!(
            "--actuator-order: only the rac-continuous design (--controller rac-continuous) takes it"
        );
    }
    let sc = design_scenario(&args)?;
    let (name, params) = (sc.name(), sc.vehicle_params()?);
    let dt = args
        .sample_period
        .or(sc.file().controller.sample_period())
        .unwrap_or(0.01);
    if !(dt > 0.0 && dt <= 0.1) {
        anyhow::bail!("sample period {dt}: must be in (0, 0.1] s");
    }
    let cfg = DesignConfig {
        sample_period: dt,
        samples: args.samples,
        seed: args.suite.seed,
        error_box: DesignConfig::default()
            .error_box
            .into_iter()
            .map(|(n, _)| (n, args.suite.error_box))
            .collect(),
        ..DesignConfig::default()
    };
    let start = Instant::now();
    let rep = design(&params, &cfg);
    if args.suite.json {
        println!("{}", serde_json::to_string_pretty(&rep)?);
        return Ok(());
    }
    let a = &rep.actuator;
    let p = &rep.rdot.point;
    println!(
        "rollsim design: {name} (h = {} m), Δt = {dt} s, ℛ = ±{:.0} %",
        params.h,
        100.0 * args.suite.error_box
    );
    println!(
        "  T^d (Assumption 2, within {} rad): {:.3} s for a 0.1 rad step; worst {:.3} s for {:+.2} → {:+.2} rad (rate limit alone {:.3} s)",
        a.tolerance, a.step_0_1, a.worst, a.worst_from, a.worst_to, a.worst_rate_limited
    );
    println!(
        "  Ṙ^max (eq. 11): {:.2} 1/s ({} points, best random sample {:.2} 1/s), at v = {:.1} km/h, β = {:.3}, r = {:.3} rad/s, φ = {:.3} rad, φ̇ = {:.3} rad/s, ξ1 = {:.3} rad, ξ̇1 = {:.2} rad/s, R = {:.3}",
        rep.rdot.max,
        rep.rdot.evaluations,
        rep.rdot.best_sample,
        p.v * 3.6,
        p.beta,
        p.r,
        p.phi,
        p.phi_dot,
        p.xi1,
        p.xi1_rate,
        p.rollover_coefficient
    );
    let errs: Vec<String> = cfg
        .error_box
        .iter()
        .zip(&p.errors)
        .map(|((n, _), e)| format!("{n} {:+.0} %", 100.0 * e))
        .collect();
    println!("    parameter errors there: {}", errs.join(", "));
    println!(
        "  eq. (12): ε = Ṙ^max (T^d + 2Δt) = {:.2} with the worst-case T^d, {:.2} with the 0.1 rad step",
        rep.epsilon, rep.epsilon_step_0_1
    );
    println!("  {}", rep.explanation());
    println!("  ({:.2} s)", start.elapsed().as_secs_f64());
    Ok(())
}

/// `rollsim design --controller rac-continuous`: design step 2 (U of eq. 8)
/// for the scenario's or preset's vehicle and actuator order.
fn continuous(args: &Args) -> anyhow::Result<()> {
    let sc = design_scenario(args)?;
    let (name, params) = (sc.name(), sc.vehicle_params()?);
    let order = match args.actuator_order {
        Some(n) => ActuatorOrder::from_number(n)
            .ok_or_else(|| anyhow::anyhow!("--actuator-order {n}: must be 2 or 3"))?,
        None => sc.actuator_order()?,
    };
    let model = VehicleModel::new(params.clone())?.with_actuator_order(order);
    let eps = args.suite.continuous_epsilon;
    let start = Instant::now();
    let d = design_u_bound(&model, eps);
    if args.suite.json {
        println!("{}", serde_json::to_string_pretty(&d)?);
        return Ok(());
    }
    let r = d.order;
    println!(
        "rollsim design --controller rac-continuous: {name} (h = {} m), actuator order {r} (relative degree r = {r}), ε = {eps}",
        params.h
    );
    println!(
        "  step 1: h = ±R − (1 − ε), z_j = L_f^(j−1) h (j = 1..{r}), ż_{r} = b + a δ, δ = (u − b)/a (eq. 6); Lie derivatives by central differences along f, step {} s",
        rollsim_core::control::rac_continuous::LIE_STEP
    );
    println!(
        "  step 2 (eq. 8): U = {:.4} 1/s^{r} (u ≥ −U), the smallest constant braking whose Υ predicts the full-braking peak within {:.3} (= {} ε) over {} operating states ({} where no constant U > 0 does, left out)",
        d.u_bound,
        d.allowance,
        rollsim_core::control::rac_continuous::MODEL_ERROR_ALLOWANCE,
        d.states,
        d.infeasible
    );
    println!(
        "    open-loop states (steps, ramps, reversals) alone: U₀ = {:.4}; closed-loop passes (the RAC with U against bang-bang and sine drivers):",
        d.open_loop_u
    );
    for (k, it) in d.iterations.iter().enumerate() {
        println!(
            "      pass {}: drove with U = {:.4}, {} design drives lifted, {} states, their smallest U(x) = {:.4}",
            k + 1,
            it.u_bound,
            it.lifts,
            it.states,
            it.u_min
        );
    }
    if !d.converged {
        println!(
            "    NOT CONVERGED: a design drive still lifts a wheel with U = {:.4} although no state lowers U (the constant-U chain does not explain that braking); U is the last pass's",
            d.u_bound
        );
    }
    if let Some(w) = d.worst {
        println!(
            "    set by: {:.0} km/h, amplitude {:.3} rad, R = {:.3}, s·(R, Ṙ, R̈) = ({:.3}, {:.3}, {:.3}), full-braking peak R = {:.3}",
            w.speed_kmh, w.amplitude, w.r, w.z[0], w.z[1], w.z[2], w.r_peak
        );
    }
    println!(
        "    the instantaneous bound of eq. (8) with δ ∈ D alone, min over the set: {:.1} 1/s^{r} (it ignores the 0.6 rad/s rate limit)",
        d.instantaneous_min
    );
    if r == 2 {
        println!("  step 3: Υ(z) = z1 + max(z2, 0)²/(2U) (Fig. 2), Ĝ = {{Υ < 0}}");
    } else {
        println!(
            "  step 3: Υ(z) = max(z1, z1(t*)), z1(t) = z1 + z2 t + z3 t²/2 − U t³/6, t* = (z3 + sqrt(z3² + 2U z2))/U; Ĝ = {{Υ < 0}}"
        );
    }
    println!(
        "  step 4 (eq. 10): δ^drv inside Ĝ and on ∂Ĝ while Υ̇(z, δ^drv) ≤ 0 (the sample after an override: while the chain one sample ahead with δ^drv stays in Ĝ), else δ^inv from Υ̇ = 0 (eq. 9)"
    );
    println!(
        "  ({:.2} s, {} chassis evaluations)",
        start.elapsed().as_secs_f64(),
        d.evaluations
    );
    Ok(())
}
