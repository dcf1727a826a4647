//! The physical ranges that values from outside (files, JSON Lines, the C ABI) must lie in.
//!
//! Each range is far wider than any human or animal muscle needs, and narrow enough that
//! every rate the models compute from values inside them is a finite number (a mass of
//! 1e-308 kg or a velocity of 1e308 m/s passes "finite and positive" but divides or
//! multiplies into infinity). [`crate::MuscleState::validate`],
//! [`crate::EnergyParams::new`] and [`crate::EnergyOptions::validate`] check them; the hot
//! path ([`crate::MuscleEnergy::rates`]) does not.

/// Muscle mass, kg: 1 µg to 10 t.
pub const MASS_KG: (f64, f64) = (1e-9, 1e4);
/// Maximal isometric force FMAX, N: 1 µN to 100 MN.
pub const FMAX_N: (f64, f64) = (1e-6, 1e8);
/// Optimal fibre length LCEOPT, m: 1 µm to 10 m.
pub const LCE_OPT_M: (f64, f64) = (1e-6, 10.0);
/// Fibre length LCE, m: (0, 100 m].
pub const LCE_M_MAX: f64 = 100.0;
/// Fibre velocity |VCE| / LCEOPT, LCEOPT/s: at most 1000 (ṼMAX_FT is 12 by default).
pub const VCE_REL_MAX: f64 = 1000.0;
/// Fibre force FCE, and passive fibre force FPE, N: [0, 1e9].
pub const FCE_N_MAX: f64 = 1e9;
/// Aerobic factor S: 0.1 to 10 (the paper's are 1.0 and 1.5).
pub const AEROBIC_FACTOR: (f64, f64) = (0.1, 10.0);
/// Resting heat floor, W/kg: [0, 1000] (the paper's is 1).
pub const HEAT_FLOOR_W_PER_KG_MAX: f64 = 1e3;
/// ṼMAX_FT, LCEOPT/s: 0.1 to 1000 (the paper's is 12).
pub const VMAX_FT: (f64, f64) = (0.1, 1e3);
/// ṼMAX_FT / ṼMAX_ST: 0.1 to 100 (the paper's is 2.5).
pub const FT_ST_VMAX_RATIO: (f64, f64) = (0.1, 100.0);
/// Smooth-form sharpness b: 1e-3 to 1e12 (100 to 1000 are typical).
pub const SMOOTHING_B: (f64, f64) = (1e-3, 1e12);
/// Smooth-form soft-max width ε: 1e-12 to 1e3 (1/b by default).
pub const SMOOTHING_EPSILON: (f64, f64) = (1e-12, 1e3);
/// Specific tension σ, Pa, and density ρ, kg/m³, of a mass computed from FMAX: 1 to 1e9.
pub const MATERIAL: (f64, f64) = (1.0, 1e9);
