//! Issue 14's calibration targets, computed on the model: the calibrated muscle set puts
//! every group's active fibre length inside its EMG window within 0.70–1.05 LCEOPT over
//! Winter's gait, the shipped set does not; the joint strengths against their bands.

use metab_gait::calibration::{calibration_report, format_report, ACTIVE_LREL_BAND};
use metab_gait::muscle_sets::{MuscleSetName, MuscleSource};
use metab_gait::names::MUSCLE_GROUPS;
use metab_gait::{GaitModel, GaitOptions, DEFAULT_MODEL_PATH};

fn model(set: MuscleSetName) -> GaitModel {
    GaitModel::load(
        DEFAULT_MODEL_PATH,
        &set.load().expect("set loads"),
        GaitOptions::default(),
    )
    .expect("model loads")
}

#[test]
fn calibrated_set_keeps_every_active_range_in_the_band() {
    let r = calibration_report(&model(MuscleSetName::Calibrated), "calibrated").unwrap();
    println!("{}", format_report(&r));
    assert_eq!(r.active.len(), MUSCLE_GROUPS.len());
    for a in &r.active {
        assert!(a.samples >= 5, "{}: {} samples", a.muscle, a.samples);
        assert!(
            ACTIVE_LREL_BAND[0] <= a.lrel_active[0] && a.lrel_active[1] <= ACTIVE_LREL_BAND[1],
            "{}: active {:?}",
            a.muscle,
            a.lrel_active
        );
        assert!(a.pass, "{}", a.muscle);
    }
}

#[test]
fn shipped_set_misses_the_band_where_issue_14_says() {
    let r = calibration_report(&model(MuscleSetName::Shipped), "shipped").unwrap();
    println!("{}", format_report(&r));
    let get = |g: &str| r.active.iter().find(|a| a.muscle == g).unwrap();
    // short while active: glutei, hamstrings, vasti, soleus; long: rectus femoris
    for g in ["glutei", "hamstrings", "vasti", "soleus"] {
        assert!(get(g).lrel_active[0] < 0.6, "{g}: {:?}", get(g).lrel_active);
        assert!(!get(g).pass);
    }
    assert!(get("rectus_femoris").lrel_active[1] > 1.3);
    assert!(r.active.iter().all(|a| !a.pass));
    assert!(!r.pass);
}

#[test]
fn strengths_against_the_bands() {
    for (set, passing) in [
        (
            MuscleSetName::Shipped,
            &[
                "hip_extension",
                "ankle_plantarflexion",
                "ankle_dorsiflexion",
            ][..],
        ),
        (
            MuscleSetName::Calibrated,
            &[
                "hip_extension",
                "knee_extension",
                "ankle_plantarflexion",
                "ankle_dorsiflexion",
            ][..],
        ),
    ] {
        let m = model(set);
        let r = calibration_report(&m, set.as_str()).unwrap();
        for c in &r.strength {
            assert_eq!(c.pass, passing.contains(&c.name.as_str()), "{set}: {c:?}");
            assert_eq!(c.pass, c.band[0] <= c.value && c.value <= c.band[1]);
            let sum: f64 = c.by_muscle_nm.iter().map(|(_, x)| x).sum();
            assert!((sum - c.moment_nm).abs() < 1e-9 && c.moment_nm > 0.0);
        }
        // hip and knee flexion cannot reach their bands with any tendon slack length:
        // FMAX x moment arm of the agonists, all at optimal length, is below the band
        for (name, agonists) in [
            ("hip_flexion", [(0usize, 0usize), (3, 0)]),
            ("knee_flexion", [(2, 1), (5, 1)]),
        ] {
            let c = r.strength.iter().find(|c| c.name == name).unwrap();
            let bound: f64 = agonists
                .iter()
                .map(|&(i, j)| {
                    m.muscle(i).spec().fmax_n
                        * m.moment_arm(i, metab_gait::names::Q_RIGHT + j).abs()
                })
                .sum();
            assert!(c.moment_nm <= bound, "{set} {name}");
            if name == "hip_flexion" {
                assert!(bound / m.body_mass_kg() < c.band[0], "{set} {name}");
            }
        }
    }
}

#[test]
fn a_bad_muscle_file_is_an_error() {
    assert!(MuscleSource::parse("/nonexistent/muscles.json")
        .load()
        .is_err());
    let dir = std::env::temp_dir().join("metab-calib-bad-set.json");
    std::fs::write(&dir, "{\"muscles\": 3}").unwrap();
    assert!(MuscleSource::parse(dir.to_str().unwrap()).load().is_err());
}
