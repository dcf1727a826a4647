"""MyoSuite 3 with metabolic cost as a reward term, beside MyoSuite's own effort term.

    pip install mujoco myosuite==3.0.0
    pip install crates/mujoco-plugin
    python tests/plugin/myosuite_reward.py [ENV_ID] [--steps N] [--policy zero|random]

Builds MyoSuite's `myoElbowPose1D6MRandom-v0` (by default) on MuJoCo 4.2 with the
`metab.energy` sensor added to its model through MjSpec: a MyoSuite model recipe
(`myosuite.core.model_builder.model_recipe`) that loads the env's own MJCF and applies a
transform adding the plugin instance and its sensor, passed to the env as
`model_recipe`. MyoSuite's installed files are not touched. A gymnasium wrapper then
reads the sensor's integrated energy after each env step (MyoSuite steps MuJoCo
`frame_skip` times per env step) and subtracts `weight` x the mean metabolic power over
the step (W, whole body: UMB03) from MyoSuite's reward. It prints, per block of steps
and over the rollout, the metabolic power beside MyoSuite's effort term `act_reg`
(-|a|/na, the L2 norm of the activations: MyoSuite's only effort measure).

Run by scripts/test-plugin (a short zero- and random-policy rollout each); the last line
is `N passed, N failed`.
"""

import argparse
import sys

import numpy as np
import gymnasium as gym
import mujoco

import metab_mujoco  # registers metab.energy (on MuJoCo 4.x `import mujoco` already has)
from myosuite import make_env
from myosuite.core.model_builder import ModelBuilder, model_recipe

SENSOR = "metab"


def add_metab_sensor(spec):
    """The MjSpec transform: one `metab.energy` instance (UMB03, integrated energy on)
    and its sensor."""
    spec.activate_plugin(metab_mujoco.PLUGIN_NAME)
    p = spec.add_plugin(name="metab_energy", plugin_name=metab_mujoco.PLUGIN_NAME,
                        active=True)
    p.config = {"model": "umb03", "energy": "true"}
    s = spec.add_sensor(name=SENSOR, type=mujoco.mjtSensor.mjSENS_PLUGIN)
    s.plugin.name = "metab_energy"
    s.plugin.active = True
    return spec


def with_metab(env_id):
    """The kwargs that make MyoSuite build `env_id` with the sensor: a model recipe of
    the env's own MJCF plus `add_metab_sensor`."""
    model_path = gym.spec(env_id).kwargs["model_path"]  # as MyoSuite registered it
    name = f"{env_id}+metab"

    @model_recipe(name)
    def _recipe(_builder):
        return ModelBuilder.from_xml_file(model_path).apply_transform(add_metab_sensor)

    return {"model_recipe": name}


class MetabolicCost(gym.Wrapper):
    """reward - weight * (mean metabolic power over the env step, W); adds
    `metabolic_power_w` and `metabolic_energy_j` to `info`."""

    def __init__(self, env, weight=1e-3):
        super().__init__(env)
        self.weight = weight
        m = env.unwrapped.model
        sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, SENSOR)
        if sid < 0:
            raise ValueError(f"the env's model has no sensor {SENSOR!r}")
        self._energy = int(m.sensor_adr[sid] + m.sensor_dim[sid] - 1)  # plugin state, J

    def _energy_j(self):
        return float(self.env.unwrapped.data.sensordata[self._energy])

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._last_j, self._last_t = self._energy_j(), self.env.unwrapped.data.time
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        d = self.env.unwrapped.data
        # The sensor's energy is that of the state before each mj_step (MuJoCo
        # integrates its plugin state in mj_step's advance), so this is the mean power
        # over the env step's frame_skip MuJoCo steps.
        e, t = self._energy_j(), d.time
        power = (e - self._last_j) / (t - self._last_t) if t > self._last_t else 0.0
        self._last_j, self._last_t = e, t
        info["metabolic_power_w"] = power
        info["metabolic_energy_j"] = e
        return obs, reward - self.weight * power, terminated, truncated, info


def rollout(env_id="myoElbowPose1D6MRandom-v0", steps=100, policy="random", seed=0,
            weight=1e-3, quiet=False):
    """Runs the policy; returns the per-step metabolic power (W), MyoSuite's act_reg,
    MyoSuite's reward and the reward with the metabolic term."""
    env = MetabolicCost(make_env(env_id, **with_metab(env_id)), weight=weight)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    rows = []
    for k in range(steps):
        if policy == "zero":
            action = np.zeros(env.action_space.shape, dtype=np.float32)
        else:
            action = rng.uniform(env.action_space.low, env.action_space.high).astype(
                np.float32)
        _, reward, terminated, truncated, info = env.step(action)
        act_reg = float(np.asarray(info["rwd_dict"]["act_reg"]).item())
        rows.append((info["metabolic_power_w"], act_reg,
                     reward + weight * info["metabolic_power_w"], reward))
        if not quiet and (k + 1) % 20 == 0:
            p, a, _, _ = np.mean(rows[-20:], axis=0)
            print(f"  steps {k - 18:3d}-{k + 1:3d}: metabolic power {p:8.3f} W   "
                  f"MyoSuite act_reg {a:+.4f}")
        if terminated or truncated:
            env.reset()
    env.close()
    rows = np.array(rows)
    if not quiet:
        p, a, r0, r1 = rows.mean(axis=0)
        e = info["metabolic_energy_j"]
        print(f"{env_id}, {policy} policy, {steps} steps: mean metabolic power {p:.3f} W "
              f"({e:.4f} J), mean act_reg {a:+.4f}; mean reward {r0:+.4f} -> {r1:+.4f} "
              f"with the metabolic term (weight {weight} per W)")
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("env_id", nargs="?", default="myoElbowPose1D6MRandom-v0")
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--policy", choices=["zero", "random"], default="random")
    ap.add_argument("--test", action="store_true", help="the checks scripts/test-plugin runs")
    args = ap.parse_args()
    if not args.test:
        rollout(args.env_id, args.steps, args.policy)
        return
    sys.path.insert(0, __file__.rsplit("/", 1)[0])
    from harness import check, finish

    @check
    def random_policy_has_metabolic_cost_and_effort():
        rows = rollout(args.env_id, 60, "random")
        power, act_reg = rows[:, 0], rows[:, 1]
        assert np.isfinite(rows).all()
        assert (power > 0).all(), power.min()
        assert (act_reg < 0).all()
        # the reward term is the reward less weight x power
        assert np.allclose(rows[:, 2] - rows[:, 3], 1e-3 * power)

    @check
    def zero_policy_costs_less():
        zero = rollout(args.env_id, 60, "zero")
        rand = rollout(args.env_id, 60, "random", quiet=True)
        assert np.isfinite(zero).all()
        assert zero[:, 0].mean() < rand[:, 0].mean(), (zero[:, 0].mean(), rand[:, 0].mean())
        # a zero action (which MyoSuite maps to a low excitation): the activations
        # settle from the reset's, and so does the power
        assert zero[-1, 0] < zero[0, 0], (zero[0, 0], zero[-1, 0])

    finish()


if __name__ == "__main__":
    main()
