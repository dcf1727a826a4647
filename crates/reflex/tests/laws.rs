//! Each reflex law on hand-built sensor inputs: its sign, its state gating, and the delay
//! with which a sensor reaches the STIM through the runtime.

use metab_gait::names::{NQ, N_MUSCLES};
use metab_reflex::laws::{
    gastrocnemius, glutei, hamstrings, iliopsoas, leg_stims, rectus_femoris, soleus,
    tibialis_anterior, vasti, AnkleSensors, HipSensors, KneeSensors,
};
use metab_reflex::{geyer_herr_2010, BodySensors, GaitPhase, InitialPose, ReflexRuntime};

fn controller() -> metab_reflex::ReflexController {
    let mut q = [0.0; NQ];
    q[1] = 0.92;
    geyer_herr_2010(InitialPose {
        qpos: q,
        qvel: [0.0; NQ],
    })
}

const STANCE: [GaitPhase; 3] = [
    GaitPhase::EarlyStance,
    GaitPhase::LateStance,
    GaitPhase::Liftoff,
];
const SWING: [GaitPhase; 2] = [GaitPhase::Swing, GaitPhase::Landing];

#[test]
fn soleus_and_gastrocnemius_force_feedback_acts_in_stance_only() {
    let c = controller();
    let a = AnkleSensors {
        f_sol: 0.5,
        f_gas: 0.4,
        l_ta: 0.6,
    };
    for p in STANCE {
        assert!((soleus(&c, p, &a) - (0.01 + 1.2 * 0.5)).abs() < 1e-12);
        assert!((gastrocnemius(&c, p, &a) - (0.01 + 1.1 * 0.4)).abs() < 1e-12);
    }
    for p in SWING {
        assert_eq!(soleus(&c, p, &a), c.pre_stim);
        assert_eq!(gastrocnemius(&c, p, &a), c.pre_stim);
    }
    // more force, more stimulation (positive feedback)
    let more = AnkleSensors { f_sol: 0.9, ..a };
    assert!(soleus(&c, GaitPhase::LateStance, &more) > soleus(&c, GaitPhase::LateStance, &a));
}

#[test]
fn tibialis_anterior_answers_stretch_always_and_is_inhibited_by_soleus_in_stance() {
    let c = controller();
    let short = AnkleSensors {
        f_sol: 0.0,
        f_gas: 0.0,
        l_ta: 0.6,
    };
    let long = AnkleSensors { l_ta: 0.9, ..short };
    for p in GaitPhase::ALL {
        assert_eq!(tibialis_anterior(&c, p, &short), c.pre_stim, "{p:?}");
        let s = tibialis_anterior(&c, p, &long);
        assert!((s - (0.01 + 1.1 * (0.9 - 0.71))).abs() < 1e-12, "{p:?}");
    }
    let loaded = AnkleSensors { f_sol: 0.5, ..long };
    assert!(
        tibialis_anterior(&c, GaitPhase::EarlyStance, &loaded)
            < tibialis_anterior(&c, GaitPhase::EarlyStance, &long)
    );
    assert_eq!(
        tibialis_anterior(&c, GaitPhase::Swing, &loaded),
        tibialis_anterior(&c, GaitPhase::Swing, &long)
    );
}

#[test]
fn vasti_are_inhibited_when_the_knee_extends_near_straight_and_silent_in_swing() {
    let c = controller();
    let bent = KneeSensors {
        f_vas: 0.3,
        knee_flexion: 0.5,
        knee_flexion_rate: -1.0,
        contralateral_load_bw: 0.0,
    };
    let base = 0.09 + 1.15 * 0.3;
    assert!((vasti(&c, GaitPhase::EarlyStance, &bent) - base).abs() < 1e-12);
    // nearly straight and extending: minus k·(φ_off − φ)
    let straight = KneeSensors {
        knee_flexion: 0.05,
        ..bent
    };
    let expect = base - 2.0 * (10f64.to_radians() - 0.05);
    assert!((vasti(&c, GaitPhase::EarlyStance, &straight) - expect).abs() < 1e-12);
    // flexing: no inhibition
    let flexing = KneeSensors {
        knee_flexion_rate: 1.0,
        ..straight
    };
    assert!((vasti(&c, GaitPhase::EarlyStance, &flexing) - base).abs() < 1e-12);
    // lift-off: the other leg's load hands the body over
    let handed = KneeSensors {
        contralateral_load_bw: 0.6,
        ..bent
    };
    assert!((vasti(&c, GaitPhase::Liftoff, &handed) - (base - 0.5 * 0.6)).abs() < 1e-12);
    assert!((vasti(&c, GaitPhase::LateStance, &handed) - base).abs() < 1e-12);
    assert_eq!(vasti(&c, GaitPhase::Swing, &bent), c.pre_stim);
}

fn hip(pitch: f64, pitch_rate: f64, load_bw: f64) -> HipSensors {
    HipSensors {
        f_glu: 0.2,
        f_ham: 0.3,
        l_hfl: 0.8,
        l_ham: 0.9,
        l_rf: 1.0,
        pitch,
        pitch_rate,
        load_bw,
    }
}

#[test]
fn trunk_balance_extends_the_hip_when_the_trunk_pitches_forward_and_flexes_it_when_back() {
    let c = controller();
    let fwd = hip(0.105 + 0.1, 0.0, 1.0);
    let back = hip(0.105 - 0.1, 0.0, 1.0);
    let p = GaitPhase::LateStance;
    let constant = c.pre_stim + c.hamstrings.stance.stance_stim;
    // forward: extensors up by k_p·0.1, flexor at its constant
    assert!((hamstrings(&c, p, &fwd) - (constant + 1.91 * 0.1)).abs() < 1e-12);
    assert!((glutei(&c, p, &fwd) - (constant + 1.91 * 0.1)).abs() < 1e-12);
    assert!((iliopsoas(&c, p, &fwd) - constant).abs() < 1e-12);
    // backward: the flexor answers
    assert!((hamstrings(&c, p, &back) - constant).abs() < 1e-12);
    assert!((iliopsoas(&c, p, &back) - (constant + 1.91 * 0.1)).abs() < 1e-12);
    // pitching forward (rate) adds to the extensors
    let rate = hip(0.105, 1.0, 1.0);
    assert!((hamstrings(&c, p, &rate) - (constant + 0.25)).abs() < 1e-12);
    // an unloaded stance leg does not balance the trunk
    let unloaded = hip(0.105 + 0.1, 0.0, 0.0);
    assert!((hamstrings(&c, p, &unloaded) - constant).abs() < 1e-12);
}

#[test]
fn swing_initiation_shifts_hip_flexor_and_glutei_in_liftoff_only() {
    let c = controller();
    let h = hip(0.105, 0.0, 0.5);
    let ds = c.swing_initiation.stim_change;
    let glu = glutei(&c, GaitPhase::LateStance, &h);
    let hfl = iliopsoas(&c, GaitPhase::LateStance, &h);
    assert!((glutei(&c, GaitPhase::Liftoff, &h) - (glu - ds)).abs() < 1e-12);
    assert!((iliopsoas(&c, GaitPhase::Liftoff, &h) - (hfl + ds)).abs() < 1e-12);
}

#[test]
fn swing_hip_laws_brake_with_force_and_flex_with_stretch() {
    let c = controller();
    let h = hip(0.105, 0.0, 0.0);
    for p in SWING {
        assert!((hamstrings(&c, p, &h) - (0.01 + 0.65 * 0.3)).abs() < 1e-12);
        assert!((glutei(&c, p, &h) - (0.01 + 0.4 * 0.2)).abs() < 1e-12);
        // l_HFL 0.8 > 0.6 flexes; l_HAM 0.9 > 0.85 inhibits
        let expect = 0.01 + 0.35 * (0.8 - 0.6) - 4.0 * (0.9 - 0.85);
        assert!((iliopsoas(&c, p, &h) - expect).abs() < 1e-12, "{p:?}");
    }
}

#[test]
fn rectus_femoris_length_reflex_acts_in_liftoff_and_swing() {
    let c = controller();
    let h = hip(0.105, 0.0, 0.5);
    let on = 0.01 + 0.35 * (1.0 - 0.9);
    for p in [GaitPhase::Liftoff, GaitPhase::Swing] {
        assert!((rectus_femoris(&c, p, &h) - on).abs() < 1e-12, "{p:?}");
    }
    for p in [
        GaitPhase::EarlyStance,
        GaitPhase::LateStance,
        GaitPhase::Landing,
    ] {
        assert_eq!(rectus_femoris(&c, p, &h), c.pre_stim, "{p:?}");
    }
}

#[test]
fn leg_stims_are_clipped_to_zero_one() {
    let mut c = controller();
    c.soleus.force_gain = 10.0;
    c.tibialis_anterior.soleus_force_gain = 10.0;
    let a = AnkleSensors {
        f_sol: 1.0,
        f_gas: 0.0,
        l_ta: 0.5,
    };
    let s = leg_stims(
        &c,
        GaitPhase::LateStance,
        &hip(0.1, 0.0, 1.0),
        &KneeSensors::default(),
        &a,
    );
    assert_eq!(s[6], 1.0); // soleus saturates
    assert_eq!(s[7], 0.0); // tibialis anterior fully inhibited
    assert!(s.iter().all(|x| (0.0..=1.0).contains(x)));
}

/// A stance leg (loaded right foot under the hip), the left in swing.
fn sensors(f_sol: f64, pitch: f64, f_vas: f64) -> BodySensors {
    let mut s = BodySensors {
        length: [1.0; N_MUSCLES],
        pitch,
        load_bw: [1.0, 0.0],
        foot_ahead_m: [-0.05, 0.2],
        ..Default::default()
    };
    s.force[6] = f_sol; // soleus_r
    s.force[4] = f_vas; // vasti_r
    s
}

/// A step change of one sensor reaches its muscle's STIM exactly its delay later: soleus
/// (ankle, 20 ms = 10 steps of 2 ms), vasti (knee, 10 ms = 5 steps), hamstrings through the
/// trunk pitch (hip, 5 ms = 2.5 steps: half the change after 2 steps, all after 3).
#[test]
fn sensor_steps_reach_the_stims_after_their_neural_delays() {
    let c = controller();
    let h = 0.002;
    let mut rt = ReflexRuntime::new(&c, h);
    let before = sensors(0.2, 0.105, 0.2);
    let after = sensors(0.6, 0.205, 0.6);
    for _ in 0..20 {
        rt.step(&before);
    }
    assert_eq!(rt.phases()[0], GaitPhase::LateStance);
    let s0 = rt.step(&before);
    let mut trace = Vec::new();
    for _ in 0..12 {
        trace.push(rt.step(&after));
    }
    // trace[k] is k steps after the change
    let sol = |k: usize| trace[k][6];
    for k in 0..10 {
        assert_eq!(sol(k), s0[6], "soleus changed {k} steps after the change");
    }
    assert!((sol(10) - (s0[6] + 1.2 * 0.4)).abs() < 1e-12);
    let vas = |k: usize| trace[k][4];
    for k in 0..5 {
        assert_eq!(vas(k), s0[4], "vasti changed after {k} steps");
    }
    assert!(vas(5) > s0[4]);
    let ham = |k: usize| trace[k][2] - s0[2];
    assert_eq!(ham(1), 0.0);
    assert!((ham(2) - 0.5 * 1.91 * 0.1).abs() < 1e-12, "{}", ham(2));
    assert!((ham(3) - 1.91 * 0.1).abs() < 1e-12, "{}", ham(3));
}

/// The legs share their parameters: the mirrored senses give the mirrored STIMs.
#[test]
fn mirrored_senses_give_mirrored_stims() {
    let c = controller();
    let s = sensors(0.4, 0.15, 0.3);
    let mut m = s;
    for i in 0..8 {
        m.force.swap(i, i + 8);
        m.length.swap(i, i + 8);
    }
    m.load_bw.swap(0, 1);
    m.foot_ahead_m.swap(0, 1);
    m.knee_flexion.swap(0, 1);
    m.knee_flexion_rate.swap(0, 1);
    let (mut a, mut b) = (ReflexRuntime::new(&c, 0.002), ReflexRuntime::new(&c, 0.002));
    for _ in 0..30 {
        let x = a.step(&s);
        let y = b.step(&m);
        for i in 0..8 {
            assert_eq!(x[i], y[i + 8]);
            assert_eq!(x[i + 8], y[i]);
        }
    }
}
