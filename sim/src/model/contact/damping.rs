//! The normal viscous term of MODEL.md §3: F_n = f_el(δ) + β_n·δ̇, clamped
//! at zero when the scene asks (otherwise damping may pull).

/// F_n from the elastic force `elastic` = f_el(δ) and the rate of approach
/// δ̇ (β_n: force per unit speed).
#[inline(always)]
pub fn normal_force(elastic: f64, approach_rate: f64, normal_damping: f64, clamp_attractive: bool) -> f64 {
    let damped = elastic + normal_damping * approach_rate;
    if clamp_attractive & (damped < 0.0) { 0.0 } else { damped }
}

/// The power dissipated by the viscous term, (F_n − f_el)·δ̇ (force × speed);
/// its work over a step is this times dt.
#[inline(always)]
pub fn power(normal: f64, elastic: f64, approach_rate: f64) -> f64 {
    (normal - elastic) * approach_rate
}
