"""Benchmark (not a test): what the metab.energy sensor adds to mj_step, measured in one
run, on a synthetic 50-muscle chain and on real MyoSuite models (package `myo-sim`,
which scripts/plugin-env installs; skipped with a message when it is absent).

    . scripts/plugin-env
    $METAB_PY tests/plugin/bench_plugin.py target/plugin/release/libmetab_mujoco_plugin.so [MODEL ...]

MODEL is `chain` (a planar chain of 25 limited, damped hinges, each moved by a flexor
and an extensor <muscle> on a fixed tendon: 50 muscles, MuJoCo's default muscle
parameters), or a myo-sim model name (`myoarm`: 63 muscles on wrapping tendons,
`myolegs`: 80, with ground contact); default: chain myoarm myolegs.

Each model is compiled with `metab.energy` (acceleration stage) and with
`metab.energy.fast` (position stage), terms and energy on, through MjSpec (the user's
model untouched), and without the sensor. Each round steps every compiled model STEPS
steps twice from the same state (`mj_getState`/`mj_setState`) under a slowly changing
control, once with sensors enabled and once with them disabled (`mjDSBL_SENSOR`), in
alternating order: the sensor's cost is the difference between the two, the same
steps on the *same* mjModel and mjData, which separately compiled copies cannot give
(their memory layouts alone move mj_step by ±2 % on MyoSuite's models, and their
trajectories' solver iterations by more). The model's own sensors (myolegs has 4) are disabled with it; their cost, the
same difference on the model without the plugin, is subtracted. Prints, per model and
variant, the mj_step time (median over rounds, sensors enabled, without the plugin),
the plugin's cost (the per-round difference: the mean of its medians over the rounds
that ran with sensors first and over those that ran them second, which cancels the
second run's warm caches; both in brackets), per step, per muscle per step and as % of
mj_step. Targets: <= 30 ns/muscle/step and <= 5 %. STEPS (default 5) and ROUNDS
(default 4000) set the sizes.
"""

import os
import sys
import time
import warnings

import numpy as np
import mujoco

JOINTS = 25
STEPS = int(os.environ.get("STEPS", "5"))
ROUNDS = int(os.environ.get("ROUNDS", "4000"))


def chain_spec():
    bodies, tendons, acts = "", "", ""
    for j in range(JOINTS):
        bodies += (
            f'<body pos="0.1 0 0"><joint name="j{j}" type="hinge" axis="0 0 1" '
            f'range="-60 60" limited="true" damping="0.2" armature="0.01"/>'
            f'<geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.01" mass="0.1"/>'
        )
        for side, coef in (("flex", 0.02), ("ext", -0.02)):
            tendons += f'<fixed name="t{side}{j}"><joint joint="j{j}" coef="{coef}"/></fixed>'
            acts += f'<muscle name="{side}{j}" tendon="t{side}{j}" force="100"/>'
    bodies += "</body>" * JOINTS
    return mujoco.MjSpec.from_string(
        '<mujoco><compiler angle="degree"/><option timestep="0.002" gravity="0 0 0"/>'
        f"<worldbody>{bodies}</worldbody><tendon>{tendons}</tendon>"
        f"<actuator>{acts}</actuator></mujoco>"
    )


def spec_of(name):
    if name == "chain":
        return chain_spec()
    try:
        import myo_sim
    except ImportError:
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return myo_sim.load_spec(name)


def with_sensor(spec, plugin):
    """Adds an instance of `plugin` and its sensor (terms and energy on) to `spec`."""
    spec.activate_plugin(plugin)
    p = spec.add_plugin(name="metab_energy", plugin_name=plugin, active=True)
    p.config = {"terms": "true", "energy": "true"}
    s = spec.add_sensor(name="metab", type=mujoco.mjtSensor.mjSENS_PLUGIN)
    s.plugin.name = "metab_energy"
    s.plugin.active = True
    return spec


SENSOR_OFF = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


def bench(name):
    runs = {}
    for label in ("plain", "metab.energy", "metab.energy.fast"):
        spec = spec_of(name)
        if spec is None:
            print(f"{name}: SKIPPED (myo-sim is not installed: pip install myo-sim)")
            return
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            m = (spec if label == "plain" else with_sensor(spec, label)).compile()
        d = mujoco.MjData(m)
        if m.nkey:
            mujoco.mj_resetDataKeyframe(m, d, 0)
        runs[label] = (m, d)
    m0 = runs["plain"][0]
    nmus = int(sum(m0.actuator_dyntype == mujoco.mjtDyn.mjDYN_MUSCLE))
    phase = np.linspace(0, 2 * np.pi, m0.nu, endpoint=False)
    on = {k: [] for k in runs}
    off = {k: [] for k in runs}
    spec_bits = int(mujoco.mjtState.mjSTATE_INTEGRATION)
    states = {k: np.empty(mujoco.mj_stateSize(m, spec_bits)) for k, (m, _) in runs.items()}
    for r in range(ROUNDS):
        for label, (m, d) in runs.items():
            d.ctrl[:] = 0.5 + 0.45 * np.sin(2 * np.pi * 0.01 * r + phase)
            state = states[label]
            mujoco.mj_getState(m, d, state, spec_bits)
            for sensors in (r % 2 == 0, r % 2 == 1):
                # Both from the same state: the same steps, with and without sensors.
                mujoco.mj_setState(m, d, state, spec_bits)
                if sensors:
                    m.opt.disableflags &= ~SENSOR_OFF
                else:
                    m.opt.disableflags |= SENSOR_OFF
                t0 = time.perf_counter_ns()
                mujoco.mj_step(m, d, nstep=STEPS)
                (on if sensors else off)[label].append((time.perf_counter_ns() - t0) / STEPS)
    for m, _ in runs.values():
        m.opt.disableflags &= ~SENSOR_OFF
    diff = {k: np.array(on[k]) - np.array(off[k]) for k in runs}
    # Rounds alternate which of the two runs goes first, and the second one is faster
    # (the first warms the caches): the differences of the two orders form two
    # clusters, whose pooled median is unstable. The cost is the mean of the two
    # orders' medians, in which the order effect cancels.
    on_first = np.arange(ROUNDS) % 2 == 0

    def order_medians(k):
        return [float(np.median(diff[k][o])) for o in (on_first, ~on_first)]

    own = 0.5 * sum(order_medians("plain")) if m0.nsensor else 0.0
    plain = float(np.median(on["plain"]))
    print(f"{name}: nu {m0.nu}, {nmus} muscles, nv {m0.nv}, nbody {m0.nbody}, "
          f"{m0.nsensor} sensors of its own ({own:.0f} ns/step); {STEPS} steps x "
          f"{ROUNDS} rounds")
    print(f"  mj_step                     {plain:10.0f} ns/step")
    for label in ("metab.energy", "metab.energy.fast"):
        m, d = runs[label]
        assert np.isfinite(d.sensordata).all()
        first, second = (x - own for x in order_medians(label))
        extra = 0.5 * (first + second)
        print(f"  + {label:<18} +{extra:6.0f} ns/step [{first:.0f} on first, {second:.0f} "
              "off first] = "
              f"{extra / nmus:5.1f} ns/muscle/step = {100 * extra / plain:5.2f} % of mj_step")


def main():
    mujoco.mj_loadPluginLibrary(sys.argv[1])
    for name in sys.argv[2:] or ["chain", "myoarm", "myolegs"]:
        bench(name)


if __name__ == "__main__":
    main()
