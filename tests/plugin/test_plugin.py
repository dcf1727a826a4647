"""Tests of the metab.energy MuJoCo sensor plugin from Python MuJoCo (3.17.0 or 4.2.0).

Run by scripts/test-plugin as
    python tests/plugin/test_plugin.py PLUGIN_SO [METAB_BINARY]
with a venv of scripts/plugin-env (mujoco==3.17.0 or 4.2.0: on 4.x the arm gets 3.17's
length ranges, harness.ARM_LENGTHRANGE_3_17). Each check prints `ok NAME` or
`FAIL NAME: why`; the last line is `N passed, N failed`. With METAB_BINARY (the 2.2 CLI),
the arm model and its control schedule are also run by `metab mujoco-muscles` and the
energies compared (written to target/plugin/compare-2.2-LABEL-RELEASE.json; on 4.x over
the first 0.4 s, before the arm meets a joint limit where the engines part).
"""

import copy
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import mujoco

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MODELS = os.path.join(ROOT, "crates", "mujoco-muscles", "models")
ARM_XML = os.path.join(MODELS, "arm.xml")
ARM_CTRL = os.path.join(MODELS, "arm-ctrl.csv")
ARM_TOML = os.path.join(MODELS, "arm-muscles.toml")

PLUGIN = os.path.abspath(sys.argv[1])
METAB = os.path.abspath(sys.argv[2]) if len(sys.argv) > 2 else None

from harness import arm_mjcf, check, finish, mujoco_major  # noqa: E402 - the shared harness


def arm_xml(config="", sensor=True, path=ARM_XML):
    """The 2.2 arm model for MuJoCo 3 (its <size> memory attributes are 2.2's) with the
    plugin instance configured by `config` (<config/> elements)."""
    xml = arm_mjcf(path)
    ext = (
        '<extension><plugin plugin="metab.energy"><instance name="energy">'
        f"{config}</instance></plugin></extension>"
    )
    sens = '<sensor><plugin name="metab" instance="energy"/></sensor>' if sensor else ""
    return xml.replace("</mujoco>", ext + sens + "</mujoco>")


def cfg(**kv):
    return "".join(f'<config key="{k}" value="{v}"/>' for k, v in kv.items())


def schedule():
    """arm-ctrl.csv as (times, {name: values}), interpolated as metab's ControlSchedule."""
    rows = [l.strip() for l in open(ARM_CTRL) if l.strip() and not l.startswith("#")]
    header = rows[0].split(",")
    data = np.array([[float(x) for x in r.split(",")] for r in rows[1:]])
    return data[:, 0], {h: data[:, i] for i, h in enumerate(header) if i > 0}


def apply_schedule(m, d, t, cols):
    """Sets each scheduled actuator's control (by name, at its control address) for the
    time of `d`."""
    for name, col in cols.items():
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        d.ctrl[m.actuator_ctrladr[i]] = np.interp(d.time, t, col)


def run(m, d, steps, per_actuator=False):
    """Steps under the arm schedule; returns (Σ power·dt, Σ per-actuator power·dt,
    Σ terms·dt) using the sensor read after each step (its value at the step's start)."""
    t, cols = schedule()
    nu = m.nu
    e_total, e_act, e_terms = 0.0, np.zeros(nu), np.zeros(4)
    dt = m.opt.timestep
    for _ in range(steps):
        apply_schedule(m, d, t, cols)
        mujoco.mj_step(m, d)
        s = d.sensordata
        e_total += s[0] * dt
        e_act += s[1 : 1 + nu] * dt
        if len(s) >= 1 + nu + 4:
            e_terms += s[1 + nu : 1 + nu + 4] * dt
    return e_total, e_act, e_terms


def load():
    mujoco.mj_loadPluginLibrary(PLUGIN)


def in_subprocess(code, timeout=120):
    """Runs `code` in a fresh Python with the plugin path as PLUGIN; returns the result."""
    prog = f"import mujoco, sys\nPLUGIN = {PLUGIN!r}\n" + code
    return subprocess.run(
        [sys.executable, "-c", prog], capture_output=True, text=True, timeout=timeout
    )


@check
def loading_twice_from_two_paths_is_harmless():
    tmp = tempfile.mkdtemp()
    other = os.path.join(tmp, "libmetab_copy.so")
    shutil.copy(PLUGIN, other)
    r = in_subprocess(
        "mujoco.mj_loadPluginLibrary(PLUGIN)\n"
        "mujoco.mj_loadPluginLibrary(PLUGIN)\n"
        f"mujoco.mj_loadPluginLibrary({other!r})\n"
        "print('loaded')\n",
        timeout=60,
    )
    shutil.rmtree(tmp)
    assert r.returncode == 0 and "loaded" in r.stdout, (r.returncode, r.stdout, r.stderr)


load()
load()


@check
def mujoco_317_force_length_is_zero_below_lmin():
    # The mapping's CurveVersion::Mujoco3 says so; MuJoCo 2.2.2's goes negative there.
    prm = np.array([0.75, 1.05, 100.0, 1.0, 0.5, 1.6, 1.5, 1.3, 1.2])
    lr = np.array([0.0, 0.3])
    for L, fl in [(0.3, 0.0), (0.45, 0.0), (0.6, 0.08), (1.0, 1.0), (1.7, 0.0)]:
        got = -mujoco.mju_muscleGain((L - 0.75) * 1.0, 0.0, lr, 1.0, prm) / 100.0
        assert abs(got - fl) < 1e-12, (L, got, fl)


@check
def integrated_energy_equals_power_integral_and_terms_sum():
    m = mujoco.MjModel.from_xml_string(
        arm_xml(cfg(terms="true", energy="true", basal="5", ft="shoulder_flexor:47"))
    )
    assert m.nsensordata == 1 + m.nu + 4 + 1, m.nsensordata
    d = mujoco.MjData(m)
    e_total, e_act, e_terms = run(m, d, 500)
    mujoco.mj_forward(m, d)
    energy = d.sensordata[-1]
    assert energy > 0 and abs(energy - d.plugin_state[0]) == 0.0
    assert abs(energy - e_total) <= 1e-12 * e_total, (energy, e_total)
    s = d.sensordata
    nu = m.nu
    assert abs(s[0] - (s[1 : 1 + nu].sum() + 5.0)) <= 1e-12 * s[0]
    assert abs(s[1 + nu : 1 + nu + 4].sum() - (s[0] - 5.0)) <= 1e-9 * s[0]
    assert abs(e_terms.sum() + 5.0 * 500 * m.opt.timestep - e_total) <= 1e-9 * e_total


@check
def reset_zeroes_the_energy():
    m = mujoco.MjModel.from_xml_string(arm_xml(cfg(energy="true")))
    d = mujoco.MjData(m)
    run(m, d, 100)
    assert d.plugin_state[0] > 0
    mujoco.mj_resetData(m, d)
    assert d.plugin_state[0] == 0.0
    mujoco.mj_forward(m, d)
    assert d.sensordata[-1] == 0.0
    # Copies carry the energy and live on their own.
    run(m, d, 10)
    d2 = copy.copy(d)
    assert d2.plugin_state[0] == d.plugin_state[0]
    mujoco.mj_step(m, d2)
    del d2
    d3 = mujoco.MjData(m)
    mujoco.mj_copyData(d3, m, d)
    del d3
    mujoco.mj_step(m, d)
    assert np.isfinite(d.sensordata).all()


@check
def models_and_aerobic_factor_change_the_power():
    powers = {}
    for model in ["umb03", "umb10", "uchida16", "bhargava04", "bhargava04-force-dependent"]:
        m = mujoco.MjModel.from_xml_string(arm_xml(cfg(model=model)))
        d = mujoco.MjData(m)
        powers[model] = run(m, d, 200)[0]
        assert powers[model] > 0, (model, powers[model])
    assert len(set(round(p, 9) for p in powers.values())) == len(powers), powers
    m = mujoco.MjModel.from_xml_string(arm_xml(cfg(aerobic_factor="1.0")))
    d = mujoco.MjData(m)
    assert run(m, d, 200)[0] < powers["umb03"]


@check
def other_actuators_are_left_out_with_one_warning():
    xml = arm_xml().replace(
        "</actuator>",
        '<motor name="helper" joint="elbow" gear="1"/>'
        '<general name="gen_muscle" tendon="elbow_flexor_path" dyntype="muscle" '
        'gaintype="muscle" biastype="none" gainprm="0.75 1.05 300 200 0.5 1.6 1.5 1.3 1.2"/>'
        "</actuator>",
    )
    r = in_subprocess(
        "mujoco.mj_loadPluginLibrary(PLUGIN)\n"
        f"m = mujoco.MjModel.from_xml_string({xml!r})\n"
        "d = mujoco.MjData(m); d2 = mujoco.MjData(m)\n"
        "d.ctrl[:] = 0.5\n"
        "for _ in range(50): mujoco.mj_step(m, d)\n"
        "s = d.sensordata; h = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, 'helper')\n"
        "g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, 'gen_muscle')\n"
        "print('helper', s[1 + h], 'general', s[1 + g])\n"
    )
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("not measured") == 1 and "helper" in r.stderr, r.stderr
    fields = r.stdout.split()
    assert float(fields[1]) == 0.0 and float(fields[3]) > 0.0, r.stdout


@check
def actuators_with_several_controls_before_the_muscles():
    # A <pid input="pos vel"> has two controls: the muscles after it have control
    # addresses one past their ids (MuJoCo 3.17: nu = 7, nactuator = 6 here). With kp =
    # kv = 0 it applies no force, so first or last, the muscles' energies are the same.
    pid = '<pid name="pid" joint="elbow" kp="0" kv="0" input="pos vel"/>'
    out = {}
    for where, xml in [
        ("first", arm_xml(cfg(energy="true")).replace("<actuator>", "<actuator>" + pid, 1)),
        ("last", arm_xml(cfg(energy="true")).replace("</actuator>", pid + "</actuator>", 1)),
    ]:
        m = mujoco.MjModel.from_xml_string(xml)
        assert m.nu == m.nactuator + 1 and m.sensor_dim[0] == 1 + m.nactuator + 1
        d = mujoco.MjData(m)
        t, cols = schedule()
        dt = m.opt.timestep
        per = {}
        for _ in range(300):
            apply_schedule(m, d, t, cols)
            mujoco.mj_step(m, d)
            for name in cols:
                i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
                per[name] = per.get(name, 0.0) + d.sensordata[1 + i] * dt
        out[where] = (d.sensordata[-1], per)
    assert out["first"][0] > 0 and out["first"][0] == out["last"][0], out
    for name, e in out["first"][1].items():
        assert e > 0 and abs(e - out["last"][1][name]) <= 1e-12 * e, (name, e, out["last"][1][name])


@check
def finite_difference_derivatives_see_controls_and_activations():
    # mjd_transitionFD perturbs ctrl and act with mj_stepSkip(skipstage=mjSTAGE_VEL): only
    # acceleration-stage sensors are recomputed. The sensor is one, so the derivative of
    # each muscle's power by its own control (stimulation enters the activation and
    # maintenance heat) and by its activation (the active force) is not zero.
    m = mujoco.MjModel.from_xml_string(arm_xml(cfg(energy="true")))
    d = mujoco.MjData(m)
    run(m, d, 100)
    nv, na, nu, ns = m.nv, m.na, m.nu, m.nsensordata
    A = np.zeros((2 * nv + na, 2 * nv + na))
    B = np.zeros((2 * nv + na, nu))
    C = np.zeros((ns, 2 * nv + na))
    D = np.zeros((ns, nu))
    mujoco.mjd_transitionFD(m, d, 1e-6, 1, A, B, C, D)
    for i in range(nu):
        assert abs(D[1 + i, i]) > 1e-3, (i, D[1 + i])
        assert abs(C[1 + i, 2 * nv + m.actuator_actadr[i]]) > 1e-3, (i, C[1 + i])


def both_variants_xml(xml, config=""):
    """`xml` (a model without the plugin) with a `metab.energy` instance and sensor
    (`acc`, first) and a `metab.energy.fast` one (`pos`), both configured by `config`."""
    ext = (
        '<extension><plugin plugin="metab.energy"><instance name="acc">'
        f"{config}</instance></plugin>"
        '<plugin plugin="metab.energy.fast"><instance name="pos">'
        f"{config}</instance></plugin></extension>"
        '<sensor><plugin name="acc" instance="acc"/><plugin name="pos" instance="pos"/></sensor>'
    )
    return xml.replace("</mujoco>", ext + "</mujoco>")


def arm_plain(edit=lambda x: x):
    return edit(arm_mjcf(ARM_XML))


def compare_variants(m, d, steps, before_step=None):
    """Steps under the arm schedule (by actuator name); returns the largest difference
    between the two sensors' values over the run, relative to the largest |value| of
    `metab.energy`'s at that step."""
    assert list(m.sensor_needstage[:2]) == [mujoco.mjtStage.mjSTAGE_ACC, mujoco.mjtStage.mjSTAGE_POS]
    t, cols = schedule()
    dim = m.sensor_dim[0]
    worst = 0.0
    for k in range(steps):
        apply_schedule(m, d, t, cols)
        if before_step:
            before_step(k)
        mujoco.mj_step(m, d)
        a, b = d.sensordata[:dim], d.sensordata[dim : 2 * dim]
        assert np.isfinite(a).all() and np.isfinite(b).all(), (k, a, b)
        worst = max(worst, float(np.max(np.abs(a - b)) / np.max(np.abs(a))))
    return worst


@check
def fast_variant_equals_the_acceleration_stage_one():
    config = cfg(terms="true", energy="true", basal="3")
    m = mujoco.MjModel.from_xml_string(both_variants_xml(arm_plain(), config))
    d = mujoco.MjData(m)
    worst = compare_variants(m, d, 1000)
    assert worst <= 1e-12, worst
    e = d.plugin_state
    assert e[0] > 0 and abs(e[0] - e[1]) <= 1e-12 * e[0], e
    print(f"  [arm] largest relative difference over 1000 steps: {worst:.1e}")
    for integrator in ("RK4", "implicitfast", "implicit"):
        m.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
        d = mujoco.MjData(m)
        worst = compare_variants(m, d, 300)
        assert worst <= 1e-12, (integrator, worst)
        e = d.plugin_state
        assert e[0] > 0 and abs(e[0] - e[1]) <= 1e-12 * e[0], (integrator, e)
    # BHARGAVA04 reads MuJoCo's passive force (its α takes active + passive fibre force):
    # the fast variant's (-bias) is the mapping's.
    for model in ("bhargava04", "bhargava04-force-dependent"):
        config = cfg(terms="true", model=model)
        m = mujoco.MjModel.from_xml_string(both_variants_xml(arm_plain(), config))
        d = mujoco.MjData(m)
        worst = compare_variants(m, d, 500)
        assert worst <= 1e-12, (model, worst)


@check
def fast_variant_gives_nan_where_the_acceleration_stage_one_does():
    # A NaN control of one muscle: its power and the whole-body power are NaN in both
    # variants, every other muscle's power is finite and the same.
    m = mujoco.MjModel.from_xml_string(both_variants_xml(arm_plain(), cfg(terms="true")))
    d = mujoco.MjData(m)
    compare_variants(m, d, 50)
    bad = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "elbow_flexor")
    d.ctrl[m.actuator_ctrladr[bad]] = np.nan
    mujoco.mj_forward(m, d)
    dim = m.sensor_dim[0]
    a, b = d.sensordata[:dim], d.sensordata[dim : 2 * dim]
    for out in (a, b):
        assert np.isnan(out[0]) and np.isnan(out[1 + bad]), out
    others = [1 + i for i in range(m.nu) if i != bad]
    assert np.isfinite(a[others]).all() and np.isfinite(b[others]).all(), (a, b)
    assert np.allclose(a[others], b[others], rtol=1e-12, atol=0), (a, b)


@check
def fast_variant_with_force_limits_disabled_groups_and_no_bias():
    # forcerange clamps (some muscles hit it), a muscle in a disabled group (force 0),
    # actuation disabled for a while, and a <general> muscle without bias.
    lim = 'forcelimited="true" forcerange="-300 0"'
    def edit(x):
        x = re.sub(r'(<muscle name="shoulder_flexor")', rf'\1 {lim}', x)
        x = re.sub(r'(<muscle name="elbow_flexor")', rf'\1 {lim}', x)
        x = re.sub(r'(<muscle name="elbow_extensor")', r'\1 group="3"', x)
        return x.replace(
            "</actuator>",
            '<general name="gen_muscle" tendon="elbow_flexor_path" dyntype="muscle" '
            'gaintype="muscle" biastype="none" gainprm="0.75 1.05 300 200 0.5 1.6 1.5 1.3 1.2"/>'
            "</actuator>",
        )
    m = mujoco.MjModel.from_xml_string(both_variants_xml(arm_plain(edit), cfg(terms="true")))
    d = mujoco.MjData(m)
    flexors = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n)
               for n in ("shoulder_flexor", "elbow_flexor")]
    clamped = [0]

    def before_step(k):
        m.opt.disableactuator = (1 << 3) if 200 <= k < 400 else 0
        if 600 <= k < 650:
            m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_ACTUATION
        else:
            m.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_ACTUATION)
        clamped[0] += int(sum(d.actuator_force[i] == -300.0 for i in flexors))

    worst = compare_variants(m, d, 800, before_step)
    m.opt.disableactuator = 0
    m.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_ACTUATION)
    assert clamped[0] > 10, clamped
    assert worst <= 1e-12, worst
    print(f"  [limits] {clamped[0]} clamped forces; largest relative difference {worst:.1e}")


@check
def fast_variant_refuses_what_it_cannot_reproduce():
    cases = {
        "actearly": (lambda x: x.replace(
            "</actuator>",
            '<general name="early" tendon="elbow_flexor_path" dyntype="muscle" actearly="true" '
            'gaintype="muscle" biastype="muscle" gainprm="0.75 1.05 300 200 0.5 1.6 1.5 1.3 1.2" '
            'biasprm="0.75 1.05 300 200 0.5 1.6 1.5 1.3 1.2"/></actuator>'),
                     "actuator `early` has actearly"),
        "tendon_limit": (lambda x: re.sub(r'(<spatial name="elbow_flexor_path")',
                                          r'\1 actuatorfrcrange="-100 0"', x),
                         "actuator `elbow_flexor` is on a tendon with actuatorfrcrange"),
    }
    for key, (edit, needle) in cases.items():
        xml = arm_plain(edit)
        assert xml != arm_plain(), key
        ok = mujoco.MjModel.from_xml_string(arm_xml(cfg(energy="true")).replace(
            arm_mjcf(ARM_XML), xml))
        assert ok.nsensordata > 0  # metab.energy takes it
        r = in_subprocess(
            "import re\n"
            "mujoco.mj_loadPluginLibrary(PLUGIN)\n"
            f"xml = {xml!r}.replace('</mujoco>', '<extension><plugin plugin=\"metab.energy.fast\">"
            "<instance name=\"pos\"/></plugin></extension><sensor><plugin name=\"pos\" "
            "instance=\"pos\"/></sensor></mujoco>')\n"
            "try:\n"
            "    mujoco.MjModel.from_xml_string(xml); print('LOADED')\n"
            "except Exception as e:\n"
            "    print('REFUSED', e)\n"
        )
        assert "REFUSED" in r.stdout and needle in r.stderr, (key, r.stdout, r.stderr)
        assert r.stderr.count("metab.energy: ") == 1, (key, r.stderr)
    # Sleeping enabled: NaN, with one warning.
    r = in_subprocess(
        "import numpy as np\n"
        "mujoco.mj_loadPluginLibrary(PLUGIN)\n"
        f"m = mujoco.MjModel.from_xml_string({both_variants_xml(arm_plain())!r})\n"
        "m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP\n"
        "d = mujoco.MjData(m)\n"
        "for _ in range(20): mujoco.mj_step(m, d)\n"
        "dim = m.sensor_dim[0]\n"
        "print(np.isfinite(d.sensordata[:dim]).all(), np.isnan(d.sensordata[dim:]).all())\n"
    )
    assert r.stdout.split() == ["True", "True"], (r.stdout, r.stderr)
    assert r.stderr.count("sleeping is enabled") == 1, r.stderr


@check
def fast_variant_reads_a_control_set_after_mj_step1_a_step_late():
    # As documented: it is computed inside mj_step1, so a control written between
    # mj_step1 and mj_step2 reaches its values one step later; metab.energy sees it.
    m = mujoco.MjModel.from_xml_string(both_variants_xml(arm_plain()))
    d = mujoco.MjData(m)
    dim = m.sensor_dim[0]
    for k in range(50):
        mujoco.mj_step1(m, d)
        d.ctrl[:] = 0.2 if k % 2 else 0.9
        mujoco.mj_step2(m, d)
    a, b = d.sensordata[:dim], d.sensordata[dim : 2 * dim]
    assert abs(a[0] - b[0]) > 1e-3 * a[0], (a[0], b[0])


BAD = {
    "model": (cfg(model="umb99"), "attribute `model`"),
    "aerobic_factor": (cfg(aerobic_factor="-1"), "attribute `aerobic_factor`"),
    "basal": (cfg(basal="-2"), "attribute `basal`"),
    "ft_range": (cfg(ft="elbow_flexor:140"), "attribute `ft`: actuator `elbow_flexor`"),
    "ft_unknown": (cfg(ft="nobody:40"), "attribute `ft`: actuator `nobody`"),
    "mass_negative": (cfg(mass="elbow_flexor:-0.1"), "attribute `mass`: actuator `elbow_flexor`"),
    "mass_unknown": (cfg(mass="nobody:0.1"), "attribute `mass`: actuator `nobody`"),
    "terms": (cfg(terms="maybe"), "attribute `terms`"),
    "muscles_missing": (cfg(muscles="/nonexistent/m.toml"), "attribute `muscles`: cannot read"),
    "muscles_and_ft": (cfg(muscles=ARM_TOML, ft="elbow_flexor:40"), "attribute `muscles`: give either"),
}


@check
def each_bad_config_fails_at_load_naming_the_attribute():
    for key, (config, needle) in BAD.items():
        xml = arm_xml(config)
        r = in_subprocess(
            "mujoco.mj_loadPluginLibrary(PLUGIN)\n"
            "try:\n"
            f"    m = mujoco.MjModel.from_xml_string({xml!r})\n"
            "    d = mujoco.MjData(m)\n"
            "    print('LOADED')\n"
            "except Exception as e:\n"
            "    print('REFUSED', e)\n"
        )
        assert r.returncode == 0, (key, r.returncode, r.stderr)
        assert "REFUSED" in r.stdout, (key, r.stdout)
        assert needle in r.stderr, (key, r.stderr)
        # Once per load (MuJoCo asks the plugin for the sensor size twice, then inits).
        assert r.stderr.count("metab.energy: ") == 1, (key, r.stderr)


@check
def a_bad_config_through_mjspec_is_reported_once():
    r = in_subprocess(
        f"sys.path.insert(0, {os.path.dirname(os.path.abspath(__file__))!r})\n"
        "from harness import arm_mjcf\n"
        "mujoco.mj_loadPluginLibrary(PLUGIN)\n"
        f"spec = mujoco.MjSpec.from_string(arm_mjcf({ARM_XML!r}))\n"
        "spec.activate_plugin('metab.energy')\n"
        "p = spec.add_plugin(name='energy', plugin_name='metab.energy', active=True)\n"
        "p.config = {'model': 'umb99'}\n"
        "s = spec.add_sensor(name='metab', type=mujoco.mjtSensor.mjSENS_PLUGIN)\n"
        "s.plugin.name = 'energy'; s.plugin.active = True\n"
        "try:\n"
        "    spec.compile(); print('LOADED')\n"
        "except Exception as e:\n"
        "    print('REFUSED', e)\n"
    )
    assert r.returncode == 0 and "REFUSED" in r.stdout, (r.returncode, r.stdout, r.stderr)
    assert r.stderr.count("metab.energy: ") == 1, r.stderr
    assert "attribute `model`" in r.stderr, r.stderr


@check
def a_relative_muscles_path_is_read_from_the_working_directory():
    # MuJoCo 3.17 gives plugins no model-file folder: a relative `muscles` path is taken
    # from the working directory, and the message names the absolute path tried.
    tmp = tempfile.mkdtemp()
    shutil.copy(ARM_TOML, os.path.join(tmp, "arm-muscles.toml"))
    xml = arm_xml(cfg(muscles="arm-muscles.toml", energy="true"))
    prog = (
        "mujoco.mj_loadPluginLibrary(PLUGIN)\n"
        "try:\n"
        f"    m = mujoco.MjModel.from_xml_string({xml!r}); print('LOADED', m.nsensordata)\n"
        "except Exception as e:\n"
        "    print('REFUSED', e)\n"
    )
    here = subprocess.run([sys.executable, "-c", f"import mujoco\nPLUGIN = {PLUGIN!r}\n" + prog],
                          capture_output=True, text=True, timeout=60, cwd=tmp)
    elsewhere = subprocess.run([sys.executable, "-c", f"import mujoco\nPLUGIN = {PLUGIN!r}\n" + prog],
                               capture_output=True, text=True, timeout=60, cwd=ROOT)
    shutil.rmtree(tmp)
    assert "LOADED" in here.stdout, (here.stdout, here.stderr)
    assert "REFUSED" in elsewhere.stdout, elsewhere.stdout
    tried = [os.path.join(r, "arm-muscles.toml") for r in (ROOT, os.path.realpath(ROOT))]
    assert any(f"(tried {t})" in elsewhere.stderr for t in tried), elsewhere.stderr
    assert "not the model's folder" in elsewhere.stderr, elsewhere.stderr


@check
def through_mjspec():
    spec = mujoco.MjSpec.from_string(arm_mjcf(ARM_XML))
    # As <extension><plugin plugin=…>: activate, add the instance, point a sensor at it
    # (by the instance's name; reading a sensor's plugin `config` crashes 3.17's
    # bindings, so it is not read).
    spec.activate_plugin("metab.energy")
    plugin = spec.add_plugin(name="energy", plugin_name="metab.energy", active=True)
    plugin.config = {"energy": "true"}
    sensor = spec.add_sensor(name="metab", type=mujoco.mjtSensor.mjSENS_PLUGIN)
    sensor.plugin.name = "energy"
    sensor.plugin.active = True
    m = spec.compile()
    assert m.nsensordata == 1 + m.nu + 1, m.nsensordata
    d = mujoco.MjData(m)
    e_total, _, _ = run(m, d, 100)
    mujoco.mj_forward(m, d)
    assert abs(d.sensordata[-1] - e_total) <= 1e-12 * e_total


def compare_with_cli(xml_path, label, duration=None):
    """Runs the arm schedule with `metab mujoco-muscles` (MuJoCo 2.2.2) and the plugin
    (3.17) on the model at `xml_path`, both reading the same per-actuator TOML (the
    plugin through its `muscles` attribute); writes target/plugin/compare-2.2-LABEL-RELEASE.json
    and returns the report."""
    args = ["--duration", str(duration)] if duration is not None else []
    out = subprocess.run(
        [METAB, "mujoco-muscles", "--ctrl", ARM_CTRL, "--muscles", ARM_TOML, "--json", *args,
         xml_path],
        capture_output=True, text=True, check=True,
    )
    cli = json.loads(out.stdout)
    m = mujoco.MjModel.from_xml_string(
        arm_xml(cfg(muscles=ARM_TOML, terms="true", energy="true"), path=xml_path)
    )
    d = mujoco.MjData(m)
    e_total, e_act, e_terms = run(m, d, cli["steps"])
    rows = []
    for mm in cli["muscles"]:
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, mm["name"])
        # MuJoCo 3.17's own geometry of the muscle: L0 and F0 (acc0 enters F0 when
        # force < 0), to tell model differences from energy differences.
        g = m.actuator_gainprm[i]
        l0 = (m.actuator_lengthrange[i][1] - m.actuator_lengthrange[i][0]) / (g[1] - g[0])
        f0 = g[2] if g[2] >= 0 else g[3] / m.actuator_acc0[i]
        rows.append({
            "name": mm["name"],
            "cli_2_2_j": mm["total_j"],
            "plugin_j": float(e_act[i]),
            "rel_diff": float(e_act[i] / mm["total_j"] - 1.0),
            "l0_m": float(l0),
            "f0_n": float(f0),
            "lengthrange": [float(x) for x in m.actuator_lengthrange[i]],
        })
    report = {
        "model": xml_path,
        "steps": cli["steps"],
        "cli_2_2_total_j": cli["total_j"],
        "plugin_total_j": float(e_total),
        "rel_diff": float(e_total / cli["total_j"] - 1.0),
        "plugin_terms_j": dict(zip(["activation", "maintenance", "sl", "work"],
                                   [float(x) for x in e_terms])),
        "cli_terms_j": {k: sum(mm[k + "_j"] for mm in cli["muscles"])
                        for k in ["activation", "maintenance", "sl", "work"]},
        "muscles": rows,
    }
    os.makedirs(os.path.join(ROOT, "target", "plugin"), exist_ok=True)
    name = f"compare-2.2-{label}-{mujoco.__version__}.json"
    with open(os.path.join(ROOT, "target", "plugin", name), "w") as f:
        json.dump(report, f, indent=2)
    v = mujoco.__version__
    print(f"  [{label}] {cli['steps']} steps: 2.2 CLI {cli['total_j']:.6f} J, {v} plugin "
          f"{e_total:.6f} J, relative difference {report['rel_diff']:+.3e}")
    for r in rows:
        print(f"    {r['name']:<22} 2.2 {r['cli_2_2_j']:10.6f} J  {v} {r['plugin_j']:10.6f} J"
              f"  {r['rel_diff']:+.3e}")
    return report


@check
def agrees_with_metab_mujoco_muscles_on_mujoco_22():
    if METAB is None:
        print("  (skipped: no metab binary given)")
        return
    # 1. The model as it is: each engine computes the muscles' length ranges itself
    #    (mj_setLengthRange simulates; 2.2.2 and 3.17 converge to slightly different
    #    ranges, so L0 differs by up to ~2e-5 for the shoulder muscles).
    if mujoco_major() < 4:
        own = compare_with_cli(ARM_XML, "own-lengthrange")
        assert abs(own["rel_diff"]) < 1e-4, own["rel_diff"]
    else:
        print("  (own length ranges: MuJoCo 4.2 cannot compute the arm's, see "
              "harness.ARM_LENGTHRANGE_3_17; the same-length-range comparison follows)")
    # 2. The same model with 3.17's length ranges written into the MJCF (both engines
    #    then use them as given): the remaining difference is the engines' dynamics.
    m = mujoco.MjModel.from_xml_string(arm_xml())
    xml = open(ARM_XML).read()
    for i in range(m.nu):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i)
        lr = " ".join(repr(float(x)) for x in m.actuator_lengthrange[i])
        xml, n = re.subn(f'(<muscle name="{name}")', f'\\1 lengthrange="{lr}"', xml)
        assert n == 1, name
    tmp = tempfile.mkdtemp()
    path = os.path.join(tmp, "arm-lengthrange.xml")
    with open(path, "w") as f:
        f.write(xml)
    # On 4.x the whole schedule is not comparable: the arm meets a joint limit at 0.45 s,
    # where 4.2's constraint solver and 2.2's / 3.17's part (test_versions.py); before
    # that the trajectories, and so the energies, are the same.
    same = compare_with_cli(path, "same-lengthrange",
                            duration=None if mujoco_major() < 4 else 0.4)
    shutil.rmtree(tmp)
    assert abs(same["rel_diff"]) < 1e-12, same["rel_diff"]
    for r in same["muscles"]:
        assert abs(r["rel_diff"]) < 1e-12, r


finish()
