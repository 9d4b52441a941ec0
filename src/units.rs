//! Reduced units: every run is carried out in the units of its own scene, so that no
//! choice of D, density or initial temperature can overflow or underflow a moment.
//!
//! The homogeneous Boltzmann equation with white noise,
//! ∂f/∂t = nσ^(d−1) J[f, f] + D ∇²_v f, has one velocity scale and one time scale:
//! with v = v*·u and t = t*·s the collision term scales as n v* t* (rates ∝ n|g|) and
//! the noise as D t*/v*². Choosing t* = 1/(n v*) (the mean free time at speed v*)
//! and v* = (D/n)^(1/3) makes both 1: the reduced scene has density 1 and D = 1,
//! whatever D and n were. Multiplicative driving D0|v|^(2δ) gives
//! v* = (D0/n)^(1/(3−2δ)) (for 2δ < 3); free cooling and scenes without a driving
//! scale use v* = √T0. Every other dimensional parameter (T0, T_rot0, D_rot, a fixed
//! v0) is divided by its unit, computed through logarithms when the unit itself is
//! not representable.
//!
//! The reduced scene is what the engine runs; [`Units::restore`] converts the report
//! back. Dimensionless results (a2, kurtosis, histograms of c = v/√(2T), reduced
//! rates, ratios) are those of the reduced run bit for bit, so a scene and the
//! same scene with D or n scaled by 10^±300 give identical digests when T0 is left
//! to its default. A physical value that is not representable (T of 10⁴⁰⁰) is
//! reported through its logarithm, `log_<name>`, with a warning, never as inf or 0.

use crate::error::InputError;
use crate::observe::Estimate;
use crate::report::Report;
use crate::scene::{CollisionSpec, ForcingSpec, Scene};

/// ln v* and ln t* of a scene (physical = reduced × unit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Units {
    pub ln_velocity: f64,
    pub ln_time: f64,
}

/// What sets v*: the parameter that becomes exactly 1 in the reduced scene.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Anchor {
    Strength,
    RotationalStrength,
    MultiplicativeStrength,
    InitialTemperature,
}

impl Units {
    /// The scene's own units (see the module documentation).
    pub fn of(scene: &Scene) -> Units {
        let (ln_velocity, _) = Self::anchor(scene);
        Units { ln_velocity, ln_time: -libm::log(scene.density) - ln_velocity }
    }

    fn anchor(scene: &Scene) -> (f64, Anchor) {
        let ln_n = libm::log(scene.density);
        let from_temperature = (0.5 * libm::log(scene.initial_temperature.unwrap_or(1.0)), Anchor::InitialTemperature);
        match &scene.forcing {
            ForcingSpec::WhiteNoise { .. } => match scene.forcing.white_noise() {
                Some((d, _)) if d > 0.0 => ((libm::log(d) - ln_n) / 3.0, Anchor::Strength),
                Some((_, d_rot)) if d_rot > 0.0 => ((libm::log(d_rot) - ln_n) / 3.0, Anchor::RotationalStrength),
                _ => from_temperature,
            },
            ForcingSpec::Multiplicative { strength, delta, .. } if 2.0 * delta < 3.0 => {
                ((libm::log(*strength) - ln_n) / (3.0 - 2.0 * delta), Anchor::MultiplicativeStrength)
            }
            ForcingSpec::Multiplicative { .. } | ForcingSpec::None {} => from_temperature,
        }
    }

    /// ln of the unit of a quantity of dimension velocity^a · time^b.
    pub fn ln_unit(&self, velocity_power: f64, time_power: f64) -> f64 {
        let x = velocity_power * self.ln_velocity + time_power * self.ln_time;
        // Keep an exact zero exact (−0.0 and 0·ln from unit scenes).
        if x == 0.0 {
            0.0
        } else {
            x
        }
    }

    /// The scene the engine runs: density 1, the anchoring parameter exactly 1, every
    /// other dimensional parameter divided by its unit. An error if one of them is
    /// not representable in these units (10^±308 away from the scene's scale).
    pub fn reduce(&self, scene: &Scene) -> Result<Scene, InputError> {
        let (_, anchor) = Self::anchor(scene);
        let mut s = scene.clone();
        let source = if scene.name.is_empty() { "scene".to_string() } else { scene.name.clone() };
        let convert = |key: &str, x: f64, ln_unit: f64| -> Result<f64, InputError> {
            reduce_value(x, ln_unit).ok_or_else(|| {
                InputError::new(
                    source.as_str(),
                    key,
                    format!(
                        "{x:e} is 10^{:.0} in the scene's own units (set by the forcing and the density): not representable; bring the parameters within 10^±300 of each other",
                        (libm::log(x) - ln_unit) / std::f64::consts::LN_10
                    ),
                )
            })
        };
        s.density = 1.0;
        let temperature_unit = self.ln_unit(2.0, 0.0);
        let strength_unit = self.ln_unit(2.0, -1.0);
        if let Some(t) = scene.initial_temperature {
            s.initial_temperature =
                Some(if anchor == Anchor::InitialTemperature { 1.0 } else { convert("initial_temperature", t, temperature_unit)? });
        }
        if let Some(t) = scene.initial_rotational_temperature {
            s.initial_rotational_temperature = Some(convert("initial_rotational_temperature", t, temperature_unit)?);
        }
        match &mut s.forcing {
            ForcingSpec::WhiteNoise { strength, rotational_strength, .. } => {
                if let Some(d) = strength.as_mut() {
                    *d = if anchor == Anchor::Strength { 1.0 } else { convert("forcing.strength", *d, strength_unit)? };
                }
                if let Some(d) = rotational_strength.as_mut() {
                    *d = if anchor == Anchor::RotationalStrength {
                        1.0
                    } else {
                        convert("forcing.rotational_strength", *d, strength_unit)?
                    };
                }
            }
            ForcingSpec::Multiplicative { strength, delta, .. } => {
                *strength = if anchor == Anchor::MultiplicativeStrength {
                    1.0
                } else {
                    convert("forcing.strength", *strength, self.ln_unit(2.0 - 2.0 * *delta, -1.0))?
                };
            }
            ForcingSpec::None {} => {}
        }
        if let CollisionSpec::Correlated { v0: Some(v0), .. } = &mut s.collision {
            *v0 = convert("collision.v0", *v0, self.ln_unit(1.0, 0.0))?;
        }
        // ν0 of the Maxwell kernel (its default too) is a rate: time^(−1).
        let maxwell = scene.collision.maxwell_frequency();
        if let (Some(nu), CollisionSpec::Constant { frequency, .. } | CollisionSpec::Random { frequency, .. }) = (maxwell, &mut s.collision) {
            *frequency = Some(convert("collision.frequency", nu, self.ln_unit(0.0, -1.0))?);
        }
        Ok(s)
    }

    /// Converts a report of the reduced scene back to the scene's units: dimensional
    /// observables, theory values and the trajectory. A value that is not
    /// representable is replaced by its logarithm (`log_<name>`) and a warning.
    pub fn restore(&self, report: &mut Report, scene: &Scene) {
        report.scene = scene.clone();
        let mut logs = Vec::new();
        for (name, e) in report.observables.iter_mut() {
            let Some((a, b)) = dimension(name) else { continue };
            if e.mean.is_nan() {
                continue;
            }
            let ln_u = self.ln_unit(a, b);
            let stderr = physical(e.stderr, ln_u);
            let between = e.stderr_between_replicas.map(|s| physical(s, ln_u));
            match (physical(e.mean, ln_u), stderr, between) {
                (Some(mean), Some(stderr), None | Some(Some(_))) => {
                    *e = Estimate { mean, stderr, stderr_between_replicas: between.flatten(), ..*e };
                }
                _ if e.mean > 0.0 => {
                    let log = Estimate {
                        mean: libm::log(e.mean) + ln_u,
                        stderr: e.stderr / e.mean,
                        stderr_between_replicas: e.stderr_between_replicas.map(|s| s / e.mean),
                        ..*e
                    };
                    logs.push((*name, log));
                    *e = Estimate::missing();
                }
                _ => *e = Estimate::missing(),
            }
        }
        // Logarithms measured directly (a reduced value that itself overflowed; its
        // plain entry is null, so the loop above made no log of it).
        for (name, e) in report.observables.iter_mut() {
            if let Some((a, b)) = name.strip_prefix("log_").and_then(dimension) {
                e.mean += self.ln_unit(a, b);
            }
        }
        for (name, log) in logs {
            let log_name = log_name(name);
            report.not_measured.insert(
                name,
                format!("not representable in f64 (ln = {:.4}); reported as {log_name}", log.mean),
            );
            report.diagnostics.warnings.push(format!(
                "{name} = 10^{:.2} in the scene's units is not representable in f64: reported as {log_name} (natural logarithm)",
                log.mean / std::f64::consts::LN_10
            ));
            report.observables.insert(log_name, log);
        }
        let mut theory_logs = Vec::new();
        for (name, t) in report.theory.iter_mut() {
            let Some((a, b)) = dimension(name) else { continue };
            let ln_u = self.ln_unit(a, b);
            match physical(*t, ln_u) {
                Some(x) => *t = x,
                None => {
                    theory_logs.push((*name, libm::log(*t) + ln_u));
                    *t = f64::NAN;
                }
            }
        }
        for (name, ln) in theory_logs {
            report.theory.remove(name);
            report.theory.insert(log_name(name), ln);
        }
        if let Some(tr) = report.trajectory.as_mut() {
            let (ln_t, ln_temp) = (self.ln_unit(0.0, 1.0), self.ln_unit(2.0, 0.0));
            let (ut, utemp) = (libm::exp(ln_t), libm::exp(ln_temp));
            let mut lost = false;
            for k in 0..tr.time.len() {
                tr.ln_time[k] += ln_t;
                tr.time[k] = physical(tr.time[k], ln_t).unwrap_or_else(|| {
                    lost = tr.time[k] > 0.0;
                    f64::NAN
                });
                tr.time_stderr[k] = tr.time_stderr[k].map(|s| s * ut).filter(|s| s.is_finite());
                tr.ln_temperature[k] += ln_temp;
                tr.temperature[k] = physical(tr.temperature[k], ln_temp).unwrap_or_else(|| {
                    lost = true;
                    f64::NAN
                });
                tr.temperature_stderr[k] = tr.temperature_stderr[k].map(|s| s * utemp).filter(|s| s.is_finite());
            }
            if lost {
                report.diagnostics.warnings.push(
                    "some trajectory times or temperatures are not representable in f64: they are null in the JSON; ln_time and ln_temperature hold them".into(),
                );
            }
        }
    }
}

/// x / e^(ln_unit), exactly x when the unit is 1; `None` if the result is not a
/// positive finite number.
pub fn reduce_value(x: f64, ln_unit: f64) -> Option<f64> {
    physical(x, -ln_unit)
}

/// x · e^(ln_unit) as a positive finite number (x > 0), or `None` if it is not
/// representable. Zero stays zero.
pub fn physical(x: f64, ln_unit: f64) -> Option<f64> {
    if ln_unit == 0.0 || x == 0.0 {
        return Some(x);
    }
    let u = libm::exp(ln_unit);
    let y = x * u;
    if u.is_finite() && u > 0.0 && y.is_finite() && y != 0.0 && y.abs() >= f64::MIN_POSITIVE {
        return Some(y);
    }
    // The unit alone overflows while the product may not.
    if x > 0.0 {
        let y = libm::exp(libm::log(x) + ln_unit);
        if y.is_finite() && y >= f64::MIN_POSITIVE {
            return Some(y);
        }
    }
    None
}

/// The physical dimension (velocity power, time power) of an observable or theory
/// value; `None` for dimensionless ones.
pub fn dimension(name: &str) -> Option<(f64, f64)> {
    match name {
        "temperature" | "temperature_translational" | "temperature_rotational" | "temperature_second_sonine" => Some((2.0, 0.0)),
        "injection_rate" | "dissipation_rate" | "injection_moment" => Some((2.0, -1.0)),
        _ => None,
    }
}

/// The name under which a non-representable value is reported (its natural log).
pub fn log_name(name: &str) -> &'static str {
    match name {
        "temperature" => "log_temperature",
        "temperature_second_sonine" => "log_temperature_second_sonine",
        "temperature_translational" => "log_temperature_translational",
        "temperature_rotational" => "log_temperature_rotational",
        "injection_rate" => "log_injection_rate",
        "dissipation_rate" => "log_dissipation_rate",
        "injection_moment" => "log_injection_moment",
        other => unreachable!("{other} is dimensionless"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn physical_values_survive_units_that_overflow() {
        assert_eq!(physical(0.3, 0.0), Some(0.3));
        assert_eq!(physical(2.0, libm::log(4.0)), Some(8.0));
        // 10⁻³⁰⁰ × 10⁴⁰⁰ = 10¹⁰⁰ although 10⁴⁰⁰ overflows.
        let y = physical(1e-300, 400.0 * std::f64::consts::LN_10).unwrap();
        assert!((y / 1e100 - 1.0).abs() < 1e-12, "{y}");
        assert_eq!(physical(1.0, 400.0 * std::f64::consts::LN_10), None);
        assert_eq!(physical(1.0, -400.0 * std::f64::consts::LN_10), None);
    }
}
