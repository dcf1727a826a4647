"""The plugin gives the same numbers on MuJoCo 3.17.0 and 4.2.0, and a library refuses a
MuJoCo release it was not built for.

    python tests/plugin/test_versions.py dump PLUGIN_SO OUT.json
        (in each release's venv) runs the same models through the same states and
        rollouts and writes the sensor values;
    python tests/plugin/test_versions.py compare A.json B.json
        checks that the two dumps agree (prints the largest differences);
    python tests/plugin/test_versions.py refused PLUGIN_SO BUILT_FOR
        (in a venv of another release) checks that the library, built for BUILT_FOR
        only, is refused with one message naming both releases, registers nothing and
        leaves a model using it failing to load, without a crash.

Run by scripts/test-plugin. What is compared, for metab.energy and metab.energy.fast:
  - states: the arm model (crates/mujoco-muscles/models/arm.xml) and MyoSuite's myoarm
    set to the same 30 states (qpos, qvel, act, ctrl from a seeded generator) and
    mj_forward: the sensor is then a function of the state and the compiled muscle
    parameters alone, so both releases must give the same values to rounding;
  - rollouts: the arm under its control schedule and myoarm under seeded random
    controls for 1 s: the integrated energy (the dynamics are the engine's, so the two
    releases may drift apart by the engine's own differences, which this bounds).
Each check prints `ok NAME` or `FAIL NAME: why`; the last line is `N passed, N failed`.
"""

import json
import os
import subprocess
import sys
import warnings

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ARM_XML = os.path.join(ROOT, "crates", "mujoco-muscles", "models", "arm.xml")
ARM_CTRL = os.path.join(ROOT, "crates", "mujoco-muscles", "models", "arm-ctrl.csv")
VARIANTS = ("metab.energy", "metab.energy.fast")
STATES = 30
# The sensor at the same state: the same arithmetic on the same inputs (the muscle
# parameters MuJoCo compiled, actuator lengths, moments and forces), so rounding only.
STATE_RTOL = 1e-12
# A rollout's energy: the engines' own trajectories may differ (solver, contact
# changes between releases); measured agreement is printed.
ROLLOUT_RTOL = {"arm": 1e-12, "myoarm": 2e-3}
# The arm's trajectories are the same to 1e-17 in both releases for 0.45 s; then a
# joint limit is met and they part (by 1.3 rad at 1 s: the constraint solver differs).
ARM_ROLLOUT_S = 0.4


def arm_spec(mujoco):
    from harness import arm_mjcf  # on 4.x with 3.17's length ranges (see there)
    return mujoco.MjSpec.from_string(arm_mjcf(ARM_XML))


def myoarm_spec(mujoco):
    import myo_sim
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return myo_sim.load_spec("myoarm")


def attach(mujoco, spec, plugin):
    spec.activate_plugin(plugin)
    p = spec.add_plugin(name="energy_instance", plugin_name=plugin, active=True)
    p.config = {"terms": "true", "energy": "true"}
    s = spec.add_sensor(name="metab", type=mujoco.mjtSensor.mjSENS_PLUGIN)
    s.plugin.name = "energy_instance"
    s.plugin.active = True
    return spec


def compiled(mujoco, make, plugin):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = attach(mujoco, make(mujoco), plugin).compile()
    sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, "metab")
    return m, int(m.sensor_adr[sid]), int(m.sensor_dim[sid])


def states(mujoco, m, d, adr, dim):
    rng = np.random.default_rng(7)
    out = []
    for _ in range(STATES):
        mujoco.mj_resetData(m, d)
        d.qpos[:] = m.qpos0 + rng.uniform(-0.3, 0.3, m.nq)
        mujoco.mj_normalizeQuat(m, d.qpos)
        d.qvel[:] = rng.uniform(-2.0, 2.0, m.nv)
        d.act[:] = rng.uniform(0.0, 1.0, m.na)
        d.ctrl[:] = rng.uniform(0.0, 1.0, m.nu)
        mujoco.mj_forward(m, d)
        out.append({
            "sensor": d.sensordata[adr : adr + dim].tolist(),
            # what the sensor reads of each actuator (the engine's part)
            "inputs": np.stack([d.actuator_length, d.actuator_velocity,
                                d.actuator_force]).T.tolist(),
        })
    return out


def arm_rollout(mujoco, m, d, adr, seconds=ARM_ROLLOUT_S):
    rows = [l.strip() for l in open(ARM_CTRL) if l.strip() and not l.startswith("#")]
    header = rows[0].split(",")
    data = np.array([[float(x) for x in r.split(",")] for r in rows[1:]])
    ids = {h: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, h) for h in header[1:]}
    mujoco.mj_resetData(m, d)
    e = 0.0
    for _ in range(int(round(seconds / m.opt.timestep))):
        for i, h in enumerate(header[1:], start=1):
            d.ctrl[m.actuator_ctrladr[ids[h]]] = np.interp(d.time, data[:, 0], data[:, i])
        mujoco.mj_step(m, d)
        e += d.sensordata[adr] * m.opt.timestep
    return e


def random_rollout(mujoco, m, d, adr):
    rng = np.random.default_rng(11)
    steps = int(round(1.0 / m.opt.timestep))
    blocks = [rng.uniform(0.0, 1.0, m.nu) for _ in range(steps // 50 + 1)]
    mujoco.mj_resetData(m, d)
    e = 0.0
    for k in range(steps):
        d.ctrl[:] = blocks[k // 50]
        mujoco.mj_step(m, d)
        e += d.sensordata[adr] * m.opt.timestep
    return e


def dump(plugin_so, out_path):
    import mujoco
    mujoco.mj_loadPluginLibrary(plugin_so)
    result = {"mujoco": mujoco.__version__, "models": {}}
    for name, make, rollout in (("arm", arm_spec, arm_rollout),
                                ("myoarm", myoarm_spec, random_rollout)):
        for plugin in VARIANTS:
            m, adr, dim = compiled(mujoco, make, plugin)
            d = mujoco.MjData(m)
            result["models"][f"{name} {plugin}"] = {
                "states": states(mujoco, m, d, adr, dim),
                "energy": rollout(mujoco, m, d, adr),
            }
    with open(out_path, "w") as f:
        json.dump(result, f)
    print(f"dumped MuJoCo {mujoco.__version__} values to {out_path}")


def compare(a_path, b_path):
    from harness import check, finish
    a, b = json.load(open(a_path)), json.load(open(b_path))
    assert a["mujoco"] != b["mujoco"], (a["mujoco"], b["mujoco"])
    print(f"comparing MuJoCo {a['mujoco']} with {b['mujoco']}")
    for key in a["models"]:
        def same_states(key=key):
            sa, sb = a["models"][key]["states"], b["models"][key]["states"]
            x = np.array([s["sensor"] for s in sa])
            y = np.array([s["sensor"] for s in sb])
            assert x.shape == y.shape, (x.shape, y.shape)
            assert np.isfinite(x).all() and np.isfinite(y).all()
            # The muscles whose inputs (actuator length, velocity, force: the engine's
            # kinematics and muscle model) agree in both releases must get the same
            # power; whole-body values, where every muscle's inputs agree.
            ia = np.array([s["inputs"] for s in sa])
            ib = np.array([s["inputs"] for s in sb])
            nu = ia.shape[1]
            scale = np.abs(ia).max(axis=(0, 1))
            same_in = (np.abs(ia - ib) <= 1e-12 * scale).all(axis=2)
            px, py = x[:, 1 : 1 + nu], y[:, 1 : 1 + nu]
            power_scale = np.abs(x[:, :1]).max()
            worst = np.abs(px - py)[same_in].max(initial=0.0) / power_scale
            whole = same_in.all(axis=1)
            worst_whole = (np.abs(x - y)[whole].max(initial=0.0) / power_scale)
            engine = sorted(set(np.flatnonzero(~same_in.all(axis=0)).tolist()))
            print(f"  [{key}] {x.shape[0]} states x {nu} actuators: largest power "
                  f"difference {worst:.1e} (of the largest whole-body power) where the "
                  f"engine's inputs agree, {worst_whole:.1e} over every value of the "
                  f"{int(whole.sum())} states where all agree; actuators whose inputs the "
                  f"releases compute differently: {engine or 'none'}")
            assert same_in.mean() > 0.9, same_in.mean()
            assert worst <= STATE_RTOL and worst_whole <= STATE_RTOL, (worst, worst_whole)
        same_states.__name__ = f"same_values_at_the_same_states[{key}]"
        check(same_states)

        def same_rollout(key=key):
            x, y = a["models"][key]["energy"], b["models"][key]["energy"]
            rel = abs(x - y) / abs(x)
            print(f"  [{key}] rollout energy {x:.9g} J vs {y:.9g} J: relative "
                  f"difference {rel:.1e}")
            assert rel <= ROLLOUT_RTOL[key.split()[0]], rel
        same_rollout.__name__ = f"same_rollout_energy[{key}]"
        check(same_rollout)
    finish()


def refused(plugin_so, built_for):
    from harness import check, finish
    import mujoco
    code = f"""
import mujoco, sys
mujoco.mj_loadPluginLibrary({plugin_so!r})
try:
    mujoco.MjModel.from_xml_string('''<mujoco><extension><plugin plugin="metab.energy"/>
        </extension></mujoco>''')
except Exception as e:
    print("LOADFAIL", e)
else:
    print("LOADED")
"""

    @check
    def a_library_for_another_release_is_refused_with_one_message():
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           timeout=120)
        assert r.returncode == 0, (r.returncode, r.stderr)
        lines = [l for l in r.stderr.splitlines() if "metab.energy" in l]
        assert len(lines) == 1, r.stderr
        line = lines[0]
        assert f"built for MuJoCo {built_for}" in line, line
        assert f"runs MuJoCo {mujoco.__version__}" in line, line
        assert "not registered" in line, line
        assert "LOADFAIL" in r.stdout and "metab.energy" in r.stdout, r.stdout
        print(f"  {line}")

    finish()


if __name__ == "__main__":
    mode = sys.argv[1]
    if mode == "dump":
        dump(os.path.abspath(sys.argv[2]), sys.argv[3])
    elif mode == "compare":
        compare(sys.argv[2], sys.argv[3])
    elif mode == "refused":
        refused(os.path.abspath(sys.argv[2]), sys.argv[3])
    else:
        sys.exit(f"unknown mode {mode}")
