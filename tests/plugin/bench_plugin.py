"""Benchmark (not a test): what the metab.energy sensor adds to mj_step on a 50-muscle
model, measured in one run.

    . scripts/plugin-env
    $METAB_PY tests/plugin/bench_plugin.py target/plugin/release/libmetab_mujoco_plugin.so

The model: a planar chain of 25 hinge joints (limited, damped), each moved by a flexor
and an extensor <muscle> on a fixed tendon (50 muscles, MuJoCo's default muscle
parameters and length ranges). The same model is compiled with and without the plugin
sensor (terms and energy on); rounds of mj_step(nstep=STEPS) under a sinusoidal control
alternate between the two (best of ROUNDS each, so load from other processes hits both
alike). Prints the mj_step time of each, the plugin's cost per step and per muscle per
step (ns), and as % of the plain mj_step.
"""

import os
import sys
import time

import numpy as np
import mujoco

PLUGIN = sys.argv[1]
JOINTS = 25
STEPS = 200
ROUNDS = int(os.environ.get("ROUNDS", "41"))


def model_xml(sensor):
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
    ext = sens = ""
    if sensor:
        ext = (
            '<extension><plugin plugin="metab.energy"><instance name="energy">'
            '<config key="terms" value="true"/><config key="energy" value="true"/>'
            "</instance></plugin></extension>"
        )
        sens = '<sensor><plugin name="metab" instance="energy"/></sensor>'
    return (
        '<mujoco><compiler angle="degree"/><option timestep="0.002" gravity="0 0 0"/>'
        f"{ext}<worldbody>{bodies}</worldbody><tendon>{tendons}</tendon>"
        f"<actuator>{acts}</actuator>{sens}</mujoco>"
    )


def main():
    mujoco.mj_loadPluginLibrary(PLUGIN)
    runs = {}
    for name, sensor in (("plain", False), ("plugin", True)):
        m = mujoco.MjModel.from_xml_string(model_xml(sensor))
        d = mujoco.MjData(m)
        runs[name] = (m, d)
    nmus = runs["plain"][0].nu
    phase = np.linspace(0, 2 * np.pi, nmus, endpoint=False)
    best = {k: float("inf") for k in runs}
    for r in range(ROUNDS):
        for name, (m, d) in runs.items():
            d.ctrl[:] = 0.5 + 0.45 * np.sin(2 * np.pi * 0.1 * r + phase)
            t0 = time.perf_counter_ns()
            mujoco.mj_step(m, d, nstep=STEPS)
            dt = (time.perf_counter_ns() - t0) / STEPS
            best[name] = min(best[name], dt)
    m, d = runs["plugin"]
    assert np.isfinite(d.sensordata).all() and d.sensordata[0] > 0
    extra = best["plugin"] - best["plain"]
    print(f"model: {JOINTS} joints, {nmus} muscles; {STEPS} steps x {ROUNDS} rounds, best round")
    print(f"mj_step plain      {best['plain']:10.0f} ns/step")
    print(f"mj_step + plugin   {best['plugin']:10.0f} ns/step")
    print(f"plugin cost        {extra:10.0f} ns/step = {extra / nmus:.1f} ns/muscle/step "
          f"= {100 * extra / best['plain']:.2f} % of mj_step")


main()
