//! The energy-rate breakdown of one muscle state (UMB03 Eq. 7 and Eq. 18), and the
//! compiled per-muscle model that evaluates any of the variants.

use serde::{Deserialize, Serialize};

use crate::heat;
use crate::options::{Bhargava04Shortening, EnergyModel, EnergyOptions, HeatFloor, SlowTwitchCap};
use crate::params::EnergyParams;
use crate::smooth::{Exact, Smooth, Switches};
use crate::state::MuscleState;
use crate::{bhargava04, umb10, umberger};

/// Energy-rate breakdown of one muscle, W per kg of muscle: the same terms for every
/// [`EnergyModel`] (BHARGAVA04's Ȧ, Ṁ, Ṡ, Ẇ divided by the muscle mass).
///
/// `total = activation_heat + maintenance_heat + sl_heat + work_rate` (UMB03 Eq. 7)
/// holds exactly as computed here (same floating-point sum).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EnergyRates {
    /// Activation heat rate ḣA, W/kg (including its share of any resting-floor top-up).
    pub activation_heat: f64,
    /// Maintenance heat rate ḣM, W/kg (including its share of any resting-floor top-up).
    pub maintenance_heat: f64,
    /// Shortening (Ṽ ≤ 0) or lengthening (Ṽ > 0) heat rate ḣSL, W/kg.
    pub sl_heat: f64,
    /// CE mechanical work rate ẇCE, W/kg (negative while the CE is stretched).
    pub work_rate: f64,
    /// Total energy rate Ė, W/kg.
    pub total: f64,
}

impl EnergyRates {
    /// The breakdown of its four terms (W/kg), with `total` their sum in UMB03 Eq. 7's
    /// order, `ḣA + ḣM + ḣSL + ẇCE`.
    #[inline(always)]
    pub fn from_terms(
        activation_heat: f64,
        maintenance_heat: f64,
        sl_heat: f64,
        work_rate: f64,
    ) -> Self {
        EnergyRates {
            activation_heat,
            maintenance_heat,
            sl_heat,
            work_rate,
            total: activation_heat + maintenance_heat + sl_heat + work_rate,
        }
    }

    /// Heat rate `ḣA + ḣM + ḣSL`, W/kg.
    pub fn heat(&self) -> f64 {
        self.activation_heat + self.maintenance_heat + self.sl_heat
    }

    /// `Ok` if every term is finite, else [`crate::EnergyError::NonFiniteRate`] naming the
    /// first that is not, with `state` in words.
    ///
    /// # Errors
    /// As said.
    pub fn check_finite(&self, state: &MuscleState) -> Result<(), crate::EnergyError> {
        for (term, value) in [
            ("activation_heat", self.activation_heat),
            ("maintenance_heat", self.maintenance_heat),
            ("sl_heat", self.sl_heat),
            ("work_rate", self.work_rate),
            ("total", self.total),
        ] {
            if !value.is_finite() {
                return Err(crate::EnergyError::NonFiniteRate {
                    term,
                    value,
                    inputs: format!("{state:?}"),
                });
            }
        }
        Ok(())
    }

    /// The total in W for a muscle of `mass_kg`.
    pub fn total_w(&self, mass_kg: f64) -> f64 {
        self.total * mass_kg
    }
}

/// Splits a floor top-up over activation and maintenance heat in their current
/// proportion (40:60 at full overlap when both are zero).
#[inline]
pub(crate) fn top_up(act: f64, maint: f64, target_am: f64) -> (f64, f64) {
    let am = act + maint;
    let k = target_am / am;
    if am > 0.0 {
        (act * k, maint * k)
    } else {
        (
            heat::ACTIVATION_SHARE * target_am,
            (1.0 - heat::ACTIVATION_SHARE) * target_am,
        )
    }
}

/// The resting floor on heat (UMB03, after Eq. 18) over exact or smooth switches: returns
/// `(ḣA, ḣM)` topped up as the reading `floor` says; `s` is the aerobic factor (1 for
/// BHARGAVA04). The top-up is `max(floor − heat, 0)` (a soft maximum, ε in W/kg, when
/// smooth), split over activation and maintenance heat by [`top_up`].
#[inline]
pub(crate) fn floor_heat<S: Switches>(
    sw: S,
    floor: HeatFloor,
    floor_w_per_kg: f64,
    s: f64,
    activation_heat: f64,
    maintenance_heat: f64,
    sl_heat: f64,
) -> (f64, f64) {
    let am = activation_heat + maintenance_heat;
    let top = match floor {
        HeatFloor::TotalHeatAfterS => sw.pos(floor_w_per_kg - (am + sl_heat), 1.0),
        HeatFloor::ActivationMaintenanceBeforeS => sw.pos(floor_w_per_kg * s - am, 1.0),
        HeatFloor::None => 0.0,
    };
    if top > 0.0 {
        top_up(activation_heat, maintenance_heat, am + top)
    } else {
        (activation_heat, maintenance_heat)
    }
}

/// The model of one muscle, compiled: the constants of UMB03 Eqs. 8–12 (or the
/// variant's) and the options worked out once, so that [`MuscleEnergy::rates`] does only
/// what depends on the state.
///
/// Build one per muscle at the start of a simulation (as MuJoCo compiles an `mjModel`),
/// then call [`MuscleEnergy::rates`] every step. The default options (exact UMB03) take a
/// dedicated path; the other models and the smooth forms share one generic one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleEnergy {
    pub(crate) ft: f64,
    pub(crate) h_am: f64,
    pub(crate) s: f64,
    pub(crate) alpha_s_st: f64,
    pub(crate) alpha_s_ft: f64,
    pub(crate) alpha_l: f64,
    pub(crate) vmax_st: f64,
    pub(crate) cap: crate::options::SlowTwitchCap,
    pub(crate) floor: HeatFloor,
    pub(crate) floor_w_per_kg: f64,
    pub(crate) mass_kg: f64,
    pub(crate) inv_mass: f64,
    /// Exact UMB03: the dedicated path.
    umb03_exact: bool,
    model: EnergyModel,
    smoothing: Option<Smooth>,
    /// UCHIDA16: recruited fibre fractions.
    pub(crate) recruitment: bool,
    /// UMB10: work counted only while shortening.
    pub(crate) work_shortening_only: bool,
    /// UCHIDA16: no negative total.
    pub(crate) no_negative_total: bool,
    /// FMAX, N (NaN when not known).
    pub(crate) fmax_n: f64,
}

impl MuscleEnergy {
    /// Compiles the model of one muscle.
    ///
    /// # Errors
    /// [`crate::EnergyError`] if `opts` is invalid (see [`EnergyOptions::validate`]), or
    /// [`crate::EnergyError::Missing`] `fmax_n` for BHARGAVA04 with force-dependent
    /// shortening heat when `params` has no FMAX.
    pub fn new(params: &EnergyParams, opts: &EnergyOptions) -> Result<Self, crate::EnergyError> {
        opts.validate()?;
        if opts.model
            == (EnergyModel::Bhargava04 {
                shortening: Bhargava04Shortening::ForceDependent,
            })
            && params.fmax_n().is_none()
        {
            return Err(crate::EnergyError::Missing {
                field: "fmax_n",
                needed_by: "BHARGAVA04 with force-dependent shortening heat",
            });
        }
        Ok(Self::compile(params, opts))
    }

    fn compile(params: &EnergyParams, opts: &EnergyOptions) -> Self {
        let vmax_st = opts.vmax_st();
        let alpha_s_st = heat::alpha_s_st(vmax_st);
        let model = opts.model;
        MuscleEnergy {
            ft: params.ft_fraction(),
            h_am: heat::h_am_max(params.ft_percent()),
            s: opts.aerobic_factor,
            alpha_s_st,
            alpha_s_ft: heat::alpha_s_ft(opts.vmax_ft),
            alpha_l: match model {
                EnergyModel::Umb10 => umb10::alpha_l(alpha_s_st),
                _ => heat::alpha_l(alpha_s_st),
            },
            vmax_st,
            cap: opts.slow_twitch_cap,
            floor: opts.heat_floor,
            floor_w_per_kg: opts.heat_floor_w_per_kg,
            mass_kg: params.mass_kg(),
            inv_mass: 1.0 / params.mass_kg(),
            umb03_exact: model == EnergyModel::Umb03 && opts.smoothing.is_none(),
            model,
            smoothing: opts.smoothing.map(|sm| Smooth {
                b: sm.b,
                eps: sm.epsilon(),
            }),
            recruitment: model == EnergyModel::Uchida16,
            work_shortening_only: model == EnergyModel::Umb10,
            no_negative_total: model == EnergyModel::Uchida16,
            fmax_n: params.fmax_n().unwrap_or(f64::NAN),
        }
    }

    /// Muscle mass, kg.
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// The model this muscle evaluates.
    pub fn model(&self) -> EnergyModel {
        self.model
    }

    /// Whether this is the smooth form.
    pub fn is_smooth(&self) -> bool {
        self.smoothing.is_some()
    }

    /// Energy-rate breakdown of one muscle state with the compiled model and form.
    ///
    /// `state` is not checked here (this runs every step of a simulation): use
    /// [`MuscleState::validate`] for states that come from outside. NaN in gives NaN out.
    #[inline]
    pub fn rates(&self, state: &MuscleState) -> EnergyRates {
        if self.umb03_exact {
            self.rates_umb03(state)
        } else {
            self.rates_variant(state)
        }
    }

    /// The rates of a state from outside: [`MuscleState::validate`] first, then the
    /// same rates as [`rates`](Self::rates), checked to be finite.
    ///
    /// # Errors
    /// [`crate::EnergyError`] naming the first bad field of `state`, or
    /// [`crate::EnergyError::NonFiniteRate`] if a term is not finite (the ranges of
    /// [`crate::limits`] are meant to make that impossible; this keeps it so).
    pub fn checked_rates(&self, state: &MuscleState) -> Result<EnergyRates, crate::EnergyError> {
        state.validate()?;
        let r = self.rates(state);
        r.check_finite(state)?;
        Ok(r)
    }

    /// Any model but exact UMB03 (kept out of line so the default path stays small).
    #[inline(never)]
    fn rates_variant(&self, state: &MuscleState) -> EnergyRates {
        match self.smoothing {
            None => self.rates_with(state, Exact),
            Some(sm) => self.rates_with(state, sm),
        }
    }

    #[inline]
    fn rates_with<S: Switches>(&self, state: &MuscleState, sw: S) -> EnergyRates {
        match self.model {
            EnergyModel::Bhargava04 { shortening } => {
                bhargava04::rates(self, state, sw, shortening)
            }
            _ => umberger::rates(self, state, sw),
        }
    }

    /// Exact UMB03 through the generic path shared by the variants (for tests that check
    /// it against the dedicated one).
    #[doc(hidden)]
    pub fn rates_generic_exact(&self, state: &MuscleState) -> EnergyRates {
        self.rates_with(state, Exact)
    }

    /// UMB03 energy-rate breakdown of one muscle state (Eq. 18 with Eqs. 7, 11, 13–17),
    /// exact: the default path.
    #[inline]
    fn rates_umb03(&self, state: &MuscleState) -> EnergyRates {
        let a = heat::activation_scaling(state.stim, state.act);
        umb03_exact(
            &self.umb03_constants(),
            state,
            a,
            heat::a_am(a),
            self.cap,
            self.floor,
        )
    }

    /// Whether [`MuscleEnergy::rates`] takes the dedicated exact UMB03 path, and with
    /// which slow-twitch cap and floor reading.
    #[inline]
    pub(crate) fn umb03_exact_options(&self) -> Option<(SlowTwitchCap, HeatFloor)> {
        self.umb03_exact.then_some((self.cap, self.floor))
    }

    /// The constants [`umb03_exact`] reads.
    #[inline(always)]
    pub(crate) fn umb03_constants(&self) -> Umb03Constants {
        Umb03Constants {
            ft: self.ft,
            h_am: self.h_am,
            s: self.s,
            alpha_s_st: self.alpha_s_st,
            alpha_s_ft: self.alpha_s_ft,
            alpha_l: self.alpha_l,
            vmax_st: self.vmax_st,
            floor_w_per_kg: self.floor_w_per_kg,
            inv_mass: self.inv_mass,
        }
    }
}

/// The per-muscle constants of the exact UMB03 rates ([`MuscleEnergy`]'s fields of the
/// same names).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Umb03Constants {
    pub ft: f64,
    pub h_am: f64,
    pub s: f64,
    pub alpha_s_st: f64,
    pub alpha_s_ft: f64,
    pub alpha_l: f64,
    pub vmax_st: f64,
    pub floor_w_per_kg: f64,
    pub inv_mass: f64,
}

/// The exact UMB03 breakdown of one muscle state (Eq. 18 with Eqs. 7, 11, 13–17) given
/// its activation scaling `a` (Eq. 15) and `a_am = A_AM(a)` (Eq. 16), with the muscle's
/// constants `c`, slow-twitch cap and floor reading (a batch of muscles that share the
/// last two hoists them out of its loop, see [`crate::EnergyLanes`]). Written with
/// value selects rather than branches, so that a loop over muscles can run lanes in
/// parallel.
#[inline(always)]
pub(crate) fn umb03_exact(
    c: &Umb03Constants,
    state: &MuscleState,
    a: f64,
    a_am: f64,
    cap: SlowTwitchCap,
    floor_kind: HeatFloor,
) -> EnergyRates {
    let s = c.s;
    let length_factor = if state.beyond_optimum() {
        state.fiso
    } else {
        1.0
    };

    let (activation_heat, maintenance_heat) =
        heat::activation_maintenance_heat(c.h_am, a_am, length_factor, s);

    let v_rel = state.v_rel();
    let shortening =
        heat::shortening_heat_full(v_rel, c.ft, c.alpha_s_st, c.alpha_s_ft, c.vmax_st, cap)
            * length_factor
            * heat::a_s(a)
            * s;
    let lengthening = heat::lengthening_heat_full(v_rel, c.alpha_l) * length_factor * a * s;
    let sl_heat = if v_rel <= 0.0 {
        shortening
    } else {
        lengthening
    };

    let floor = c.floor_w_per_kg;
    let (below, target_am) = match floor_kind {
        HeatFloor::TotalHeatAfterS => (
            activation_heat + maintenance_heat + sl_heat < floor,
            floor - sl_heat,
        ),
        HeatFloor::ActivationMaintenanceBeforeS => {
            (activation_heat + maintenance_heat < floor * s, floor * s)
        }
        HeatFloor::None => (false, 0.0),
    };
    let (topped_a, topped_m) = top_up(activation_heat, maintenance_heat, target_am);
    let (activation_heat, maintenance_heat) = if below {
        (topped_a, topped_m)
    } else {
        (activation_heat, maintenance_heat)
    };

    let work_rate = heat::work_rate(state.fce, state.vce, 1.0) * c.inv_mass;
    EnergyRates::from_terms(activation_heat, maintenance_heat, sl_heat, work_rate)
}

/// Energy-rate breakdown of one muscle state (UMB03 by default, or the model `opts`
/// names): [`MuscleEnergy::rates`] without keeping the compiled model (convenient for
/// one-off evaluations).
///
/// `opts` is assumed valid (see [`EnergyOptions::validate`]); `state` is not checked.
/// BHARGAVA04 with force-dependent shortening and no FMAX in `params` gives NaN (use
/// [`MuscleEnergy::new`] to get the error instead).
#[inline]
pub fn rates(params: &EnergyParams, opts: &EnergyOptions, state: &MuscleState) -> EnergyRates {
    MuscleEnergy::compile(params, opts).rates(state)
}
