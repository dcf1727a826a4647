//! End-to-end tests of `metab energy` as a user runs it.

use std::io::Write;
use std::process::{Command, Stdio};

fn run_energy(args: &[&str], stdin: &str) -> (i32, String, String) {
    run_energy_bytes(args, stdin.as_bytes())
}

fn run_energy_bytes(args: &[&str], stdin: &[u8]) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_metab"))
        .arg("energy")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("metab runs");
    // a refused command line exits before reading its input: a broken pipe here is not
    // the test's concern (the exit code and output below are)
    let _ = child.stdin.take().unwrap().write_all(stdin);
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

const SOLEUS_VMAX: &str = r#"{"ft_percent":20,"stim":1,"act":1,"lce_m":0.055,"lce_opt_m":0.055,"vce_m_per_s":-0.66,"fce_n":0,"fmax_n":3000,"aerobic_factor":1}"#;

#[test]
fn one_line_of_rates_per_input_line() {
    let input = format!("{SOLEUS_VMAX}\n{SOLEUS_VMAX}\n");
    let (code, out, err) = run_energy(&[], &input);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    let v = &lines[0];
    let get = |k: &str| v[k].as_f64().unwrap();
    let heat = get("activation_heat") + get("maintenance_heat") + get("sl_heat");
    assert!((heat - 161.2).abs() < 1e-9, "heat {heat}");
    assert_eq!(get("total"), heat + get("work_rate"));
    let mass = 3000.0 / 0.25e6 * 1059.7 * 0.055;
    assert!((get("mass_kg") - mass).abs() < 1e-12);
    assert!((get("total_w") - get("total") * mass).abs() < 1e-9);
}

#[test]
fn bad_lines_are_reported_by_number_and_field_and_the_rest_still_run() {
    let bad_ft = SOLEUS_VMAX.replace("\"ft_percent\":20", "\"ft_percent\":120");
    let nan_stim = SOLEUS_VMAX.replace("\"stim\":1", "\"stim\":-0.5");
    let input = format!("{bad_ft}\n{SOLEUS_VMAX}\nnot json\n{nan_stim}\n");
    let (code, out, err) = run_energy(&[], &input);
    assert_eq!(code, 1);
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 4);
    assert_eq!(lines[0]["line"], 1);
    assert!(lines[0]["error"].as_str().unwrap().contains("ft_percent"));
    assert!(lines[1]["total"].is_number());
    assert_eq!(lines[2]["line"], 3);
    assert!(lines[3]["error"].as_str().unwrap().contains("stim"));
    assert!(err.contains("line 1") && err.contains("line 4"), "{err}");
}

#[test]
fn command_line_defaults_are_overridden_per_line() {
    let aerobic = SOLEUS_VMAX.replace(",\"aerobic_factor\":1", "");
    let (code, out, _) = run_energy(&["--aerobic-factor", "1.0"], &format!("{aerobic}\n"));
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let heat = ["activation_heat", "maintenance_heat", "sl_heat"]
        .iter()
        .map(|k| v[k].as_f64().unwrap())
        .sum::<f64>();
    assert!((heat - 161.2).abs() < 1e-9);
    let (code, out, _) = run_energy(&[], &format!("{aerobic}\n"));
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let heat15 = ["activation_heat", "maintenance_heat", "sl_heat"]
        .iter()
        .map(|k| v[k].as_f64().unwrap())
        .sum::<f64>();
    assert!((heat15 - 1.5 * 161.2).abs() < 1e-9);
}

#[test]
fn bad_arguments_exit_non_zero_with_a_message() {
    let (code, _, err) = run_energy(&["--aerobic-factor", "nan"], "");
    assert_ne!(code, 0);
    assert!(err.contains("aerobic_factor"), "{err}");
    let (code, _, err) = run_energy(&["/nonexistent/file.jsonl"], "");
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/file.jsonl"), "{err}");
}

fn rates_of(args: &[&str], line: &str) -> serde_json::Value {
    let (code, out, err) = run_energy(args, &format!("{line}\n"));
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(out.trim()).unwrap()
}

/// Soleus stretched at 2.4 LCEOPT/s under 1500 N, fully active, S = 1.
const SOLEUS_STRETCH: &str = r#"{"ft_percent":20,"stim":1,"act":1,"lce_m":0.055,"lce_opt_m":0.055,"vce_m_per_s":0.132,"fce_n":1500,"fmax_n":3000,"aerobic_factor":1}"#;

#[test]
fn model_flag_selects_the_variant() {
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    let umb03 = rates_of(&[], SOLEUS_STRETCH);
    let umb10 = rates_of(&["--model", "umb10"], SOLEUS_STRETCH);
    assert_eq!(umb03["model"], "umb03");
    assert_eq!(umb10["model"], "umb10");
    // UMB10: lengthening heat 0.3/4 of UMB03's, negative work not counted.
    assert!((f(&umb10, "sl_heat") - 0.3 / 4.0 * f(&umb03, "sl_heat")).abs() < 1e-9);
    assert!(f(&umb03, "work_rate") < 0.0);
    assert_eq!(f(&umb10, "work_rate"), 0.0);
    // UCHIDA16: no negative total.
    let uchida = rates_of(&["--model", "uchida16"], SOLEUS_STRETCH);
    assert!(f(&umb03, "total") < 0.0);
    assert!(f(&uchida, "total").abs() < 1e-9);
    // BHARGAVA04 at full excitation, 20 % FT: Ȧ = 40·0.8 + 133·0.2, Ṁ = 74·0.8 + 111·0.2.
    let b = rates_of(&["--model", "bhargava04"], SOLEUS_VMAX);
    assert!((f(&b, "activation_heat") - 58.6).abs() < 1e-9, "{b}");
    assert!((f(&b, "maintenance_heat") - 81.4).abs() < 1e-9, "{b}");
    // Per-line model overrides the flag.
    let line = SOLEUS_STRETCH.replace('}', r#","model":"umb10"}"#);
    let per_line = rates_of(&["--model", "uchida16"], &line);
    assert_eq!(per_line["model"], "umb10");
    assert_eq!(f(&per_line, "sl_heat"), f(&umb10, "sl_heat"));
}

#[test]
fn smooth_flag_gives_the_smooth_form_close_to_the_exact_one() {
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    for model in ["umb03", "umb10", "uchida16", "bhargava04"] {
        let exact = rates_of(&["--model", model], SOLEUS_STRETCH);
        let coarse = rates_of(&["--model", model, "--smooth", "10"], SOLEUS_STRETCH);
        let fine = rates_of(&["--model", model, "--smooth", "10000"], SOLEUS_STRETCH);
        let (e, c, s) = (f(&exact, "total"), f(&coarse, "total"), f(&fine, "total"));
        assert!((s - e).abs() < 0.1, "{model}: {s} vs {e}");
        assert!((s - e).abs() < (c - e).abs(), "{model}: {c} {s} {e}");
    }
    let (code, _, err) = run_energy(&["--smooth=-1"], "");
    assert_ne!(code, 0);
    assert!(err.contains("smoothing.b"), "{err}");
}

#[test]
fn force_dependent_bhargava_needs_fmax_and_bad_model_names_fail() {
    let args = [
        "--model",
        "bhargava04",
        "--bhargava-shortening",
        "force-dependent",
    ];
    let with_fmax = rates_of(&args, SOLEUS_STRETCH);
    // Lengthening: Ṡ = −0.157·FCE·V per kg.
    let mass = 3000.0 / 0.25e6 * 1059.7 * 0.055;
    let expect = -0.157 * 1500.0 * 0.132 / mass;
    assert!((with_fmax["sl_heat"].as_f64().unwrap() - expect).abs() < 1e-9);
    // mass_kg and fmax_n together: the mass as given, FMAX for the model.
    let both = SOLEUS_STRETCH.replace(r#""fmax_n":3000"#, r#""fmax_n":3000,"mass_kg":0.2"#);
    let v = rates_of(&args, &both);
    assert_eq!(v["mass_kg"], 0.2);
    let mass_only = SOLEUS_STRETCH.replace(r#""fmax_n":3000"#, r#""mass_kg":0.2"#);
    let (code, out, _) = run_energy(&args, &format!("{mass_only}\n"));
    assert_eq!(code, 1);
    assert!(out.contains("fmax_n"), "{out}");
    let (code, _, err) = run_energy(&["--model", "umb99"], "");
    assert_eq!(code, 2);
    assert!(err.contains("umb99"), "{err}");
    let (code, _, err) = run_energy(&["--bhargava-shortening", "force-dependent"], "");
    assert_eq!(code, 2);
    assert!(err.contains("--model bhargava04"), "{err}");
}

#[test]
fn passive_fibre_force_enters_bhargava04_alpha_only() {
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    // Soleus shortening at 2.4 LCEOPT/s under 1500 N active and 400 N passive.
    let shortening = SOLEUS_STRETCH.replace(r#""vce_m_per_s":0.132"#, r#""vce_m_per_s":-0.132"#);
    let passive = shortening.replace('}', r#","fpe_n":400}"#);
    let mass = 3000.0 / 0.25e6 * 1059.7 * 0.055;
    for (args, alpha_active, alpha_passive) in [
        (vec!["--model", "bhargava04"], 0.25 * 1500.0, 0.25 * 1900.0),
        (
            vec![
                "--model",
                "bhargava04",
                "--bhargava-shortening",
                "force-dependent",
            ],
            0.16 * 3000.0 + 0.18 * 1500.0,
            0.16 * 3000.0 + 0.18 * 1900.0,
        ),
    ] {
        let (without, with) = (rates_of(&args, &shortening), rates_of(&args, &passive));
        assert!((f(&without, "sl_heat") - alpha_active * 0.132 / mass).abs() < 1e-9);
        assert!((f(&with, "sl_heat") - alpha_passive * 0.132 / mass).abs() < 1e-9);
        assert_eq!(f(&with, "work_rate"), f(&without, "work_rate"));
    }
    // The other models do not read it.
    for model in ["umb03", "umb10", "uchida16"] {
        let (a, b) = (
            rates_of(&["--model", model], &shortening),
            rates_of(&["--model", model], &passive),
        );
        assert_eq!(a, b, "{model}");
    }
    // A negative one is an error line naming it.
    let bad = shortening.replace('}', r#","fpe_n":-1}"#);
    let (code, out, _) = run_energy(&["--model", "bhargava04"], &format!("{bad}\n"));
    assert_eq!(code, 1);
    assert!(out.contains("fpe_n"), "{out}");
}

/// Issue #17, item 1: finite inputs whose rates overflow were printed as `null` with
/// exit 0; now each is an error line naming the input, and the command-line forms refuse
/// to start.
#[test]
fn inputs_whose_rates_overflow_are_errors_naming_the_input_never_null() {
    let huge_vce = r#"{"ft_percent":20,"stim":1,"act":1,"lce_m":0.055,"lce_opt_m":0.055,"vce_m_per_s":1e308,"fce_n":100,"mass_kg":0.2}"#;
    let huge_s = SOLEUS_VMAX.replace("\"aerobic_factor\":1", "\"aerobic_factor\":1e308");
    let tiny_mass = SOLEUS_VMAX.replace("\"fmax_n\":3000", "\"mass_kg\":1e-308");
    let input = format!("{huge_vce}\n{huge_s}\n{tiny_mass}\n{SOLEUS_VMAX}\n");
    let (code, out, _) = run_energy(&[], &input);
    assert_eq!(code, 1, "{out}");
    assert!(!out.contains("null"), "{out}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 4);
    for (v, field) in lines
        .iter()
        .zip(["vce_m_per_s", "aerobic_factor", "mass_kg"])
    {
        let e = v["error"]
            .as_str()
            .unwrap_or_else(|| panic!("no error: {v}"));
        assert!(e.contains(field), "{e}");
    }
    assert!(lines[3]["total"].as_f64().unwrap().is_finite());

    for args in [["--aerobic-factor", "1e308"], ["--smooth", "1e-308"]] {
        let (code, out, err) = run_energy(&args, &format!("{SOLEUS_VMAX}\n"));
        assert_eq!(code, 2, "{args:?}: {out}");
        assert!(out.is_empty(), "{out}");
        let name = if args[0] == "--smooth" {
            "smoothing"
        } else {
            "aerobic_factor"
        };
        assert!(err.contains(name), "{err}");
    }
}

/// Issue #17, item 8: one line that is not UTF-8 stopped the stream (exit 2, later lines
/// never evaluated); now it is that line's error and the next lines are evaluated.
#[test]
fn a_line_that_is_not_utf8_is_its_own_error_and_the_stream_goes_on() {
    let mut input = Vec::new();
    input.extend_from_slice(SOLEUS_VMAX.as_bytes());
    input.extend_from_slice(b"\n{\"ft_percent\":\xff\xfe20}\r\n");
    input.extend_from_slice(SOLEUS_VMAX.as_bytes());
    input.extend_from_slice(b"\r\n");
    let (code, out, err) = run_energy_bytes(&[], &input);
    assert_eq!(code, 1, "{out}\n{err}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3, "{out}");
    assert!(lines[0]["total"].as_f64().unwrap().is_finite());
    assert_eq!(lines[1]["line"], 2);
    assert!(
        lines[1]["error"].as_str().unwrap().contains("UTF-8"),
        "{out}"
    );
    assert_eq!(lines[2]["total"], lines[0]["total"], "{out}");
    assert!(err.contains("line 2"), "{err}");
}
