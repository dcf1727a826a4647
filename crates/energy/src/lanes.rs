//! The energy rates of `N` muscles at once (a simulation's muscles, every step), with the
//! same bits as [`MuscleEnergy::rates`] muscle by muscle: inputs and outputs as arrays,
//! and, when every muscle takes the exact UMB03 path with the same slow-twitch cap and
//! floor reading, those choices worked out once and the power `A^0.6` of all muscles
//! taken before the rest, so that the remaining arithmetic runs over the muscles without
//! branches per muscle.

use crate::heat;
use crate::options::{HeatFloor, SlowTwitchCap};
use crate::rates::{umb03_exact, EnergyRates, MuscleEnergy, Umb03Constants};
use crate::state::MuscleState;

/// The compiled energy models of `N` muscles, evaluated together by
/// [`EnergyLanes::rates`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyLanes<const N: usize> {
    models: [MuscleEnergy; N],
    /// The exact UMB03 path with these options for every muscle, or `None`.
    shared_umb03: Option<(SlowTwitchCap, HeatFloor)>,
    /// The constants of the exact UMB03 path, by constant (muscle `i` in lane `i`).
    c: Umb03Arrays<N>,
}

/// [`Umb03Constants`] of `N` muscles, one array per constant.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Umb03Arrays<const N: usize> {
    ft: [f64; N],
    h_am: [f64; N],
    s: [f64; N],
    alpha_s_st: [f64; N],
    alpha_s_ft: [f64; N],
    alpha_l: [f64; N],
    vmax_st: [f64; N],
    floor_w_per_kg: [f64; N],
    inv_mass: [f64; N],
}

impl<const N: usize> Umb03Arrays<N> {
    fn new(models: &[MuscleEnergy; N]) -> Self {
        let c = models.map(|m| m.umb03_constants());
        Umb03Arrays {
            ft: c.map(|c| c.ft),
            h_am: c.map(|c| c.h_am),
            s: c.map(|c| c.s),
            alpha_s_st: c.map(|c| c.alpha_s_st),
            alpha_s_ft: c.map(|c| c.alpha_s_ft),
            alpha_l: c.map(|c| c.alpha_l),
            vmax_st: c.map(|c| c.vmax_st),
            floor_w_per_kg: c.map(|c| c.floor_w_per_kg),
            inv_mass: c.map(|c| c.inv_mass),
        }
    }

    #[inline(always)]
    fn get(&self, i: usize) -> Umb03Constants {
        Umb03Constants {
            ft: self.ft[i],
            h_am: self.h_am[i],
            s: self.s[i],
            alpha_s_st: self.alpha_s_st[i],
            alpha_s_ft: self.alpha_s_ft[i],
            alpha_l: self.alpha_l[i],
            vmax_st: self.vmax_st[i],
            floor_w_per_kg: self.floor_w_per_kg[i],
            inv_mass: self.inv_mass[i],
        }
    }
}

/// The state of `N` muscles as the energy model sees it ([`MuscleState`] by field, each
/// an array borrowed from wherever the simulation keeps it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneStates<'a, const N: usize> {
    /// STIM of each muscle.
    pub stim: &'a [f64; N],
    /// ACT of each muscle.
    pub act: &'a [f64; N],
    /// LCE of each muscle, m.
    pub lce: &'a [f64; N],
    /// LCEOPT of each muscle, m.
    pub lce_opt: &'a [f64; N],
    /// VCE of each muscle, m/s (negative while shortening).
    pub vce: &'a [f64; N],
    /// FCE of each muscle, N.
    pub fce: &'a [f64; N],
    /// FISO of each muscle.
    pub fiso: &'a [f64; N],
    /// FPE (passive fibre force) of each muscle, N, or `None` for 0 in every muscle (none
    /// known, or no parallel elastic element): [`MuscleState::fpe`].
    pub fpe: Option<&'a [f64; N]>,
}

/// The energy-rate breakdown of `N` muscles ([`EnergyRates`] by field), W/kg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneRates<const N: usize> {
    /// Activation heat rate of each muscle, W/kg.
    pub activation_heat: [f64; N],
    /// Maintenance heat rate of each muscle, W/kg.
    pub maintenance_heat: [f64; N],
    /// Shortening/lengthening heat rate of each muscle, W/kg.
    pub sl_heat: [f64; N],
    /// CE work rate of each muscle, W/kg.
    pub work_rate: [f64; N],
    /// Total energy rate of each muscle, W/kg.
    pub total: [f64; N],
}

impl<const N: usize> Default for LaneRates<N> {
    fn default() -> Self {
        LaneRates {
            activation_heat: [0.0; N],
            maintenance_heat: [0.0; N],
            sl_heat: [0.0; N],
            work_rate: [0.0; N],
            total: [0.0; N],
        }
    }
}

impl<const N: usize> LaneStates<'_, N> {
    /// The state of muscle `i`.
    #[inline(always)]
    pub fn get(&self, i: usize) -> MuscleState {
        MuscleState {
            stim: self.stim[i],
            act: self.act[i],
            lce: self.lce[i],
            lce_opt: self.lce_opt[i],
            vce: self.vce[i],
            fce: self.fce[i],
            fiso: self.fiso[i],
            fpe: self.fpe.map_or(0.0, |f| f[i]),
        }
    }
}

impl<const N: usize> LaneRates<N> {
    /// Stores the rates of muscle `i`.
    #[inline(always)]
    fn set(&mut self, i: usize, r: EnergyRates) {
        self.activation_heat[i] = r.activation_heat;
        self.maintenance_heat[i] = r.maintenance_heat;
        self.sl_heat[i] = r.sl_heat;
        self.work_rate[i] = r.work_rate;
        self.total[i] = r.total;
    }
}

impl<const N: usize> EnergyLanes<N> {
    /// The models of `N` muscles, each compiled with [`MuscleEnergy::new`].
    pub fn new(models: [MuscleEnergy; N]) -> Self {
        let first = models.first().and_then(MuscleEnergy::umb03_exact_options);
        let shared_umb03 =
            first.filter(|o| models.iter().all(|m| m.umb03_exact_options() == Some(*o)));
        EnergyLanes {
            c: Umb03Arrays::new(&models),
            models,
            shared_umb03,
        }
    }

    /// The model of muscle `i`.
    #[inline]
    pub fn model(&self, i: usize) -> &MuscleEnergy {
        &self.models[i]
    }

    /// The energy-rate breakdown of every muscle, written to `out`: the same values as
    /// [`MuscleEnergy::rates`] of each. States are not checked (NaN in gives NaN out).
    #[inline]
    pub fn rates(&self, states: &LaneStates<'_, N>, out: &mut LaneRates<N>) {
        let Some((cap, floor)) = self.shared_umb03 else {
            for i in 0..N {
                out.set(i, self.models[i].rates(&states.get(i)));
            }
            return;
        };
        // UMB03 Eqs. 15–16 first (A^0.6 goes through tables), then the rest
        let mut a = [0.0; N];
        let mut a_am = [0.0; N];
        for (i, a) in a.iter_mut().enumerate() {
            *a = heat::activation_scaling(states.stim[i], states.act[i]);
        }
        heat::a_am_lanes(&a, &mut a_am);
        // the rest, with the options as constants in each loop (so that it has no
        // branches and runs the muscles in parallel lanes)
        match (cap, floor) {
            (SlowTwitchCap::BeforeWeighting, HeatFloor::TotalHeatAfterS) => self.umb03_loop(
                states,
                &a,
                &a_am,
                SlowTwitchCap::BeforeWeighting,
                HeatFloor::TotalHeatAfterS,
                out,
            ),
            _ => self.umb03_loop(states, &a, &a_am, cap, floor, out),
        }
    }

    /// The exact UMB03 rates of every muscle given A and A_AM.
    #[inline(always)]
    fn umb03_loop(
        &self,
        states: &LaneStates<'_, N>,
        a: &[f64; N],
        a_am: &[f64; N],
        cap: SlowTwitchCap,
        floor: HeatFloor,
        out: &mut LaneRates<N>,
    ) {
        for i in 0..N {
            let r = umb03_exact(&self.c.get(i), &states.get(i), a[i], a_am[i], cap, floor);
            out.set(i, r);
        }
    }
}
